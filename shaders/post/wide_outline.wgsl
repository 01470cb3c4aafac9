// Wide outlines of any width at the same cost (Ben Golus, "The Quest for Very Wide Outlines"):
// reads the jump-flood field, flooded for this pass from its outline group's objects as far as
// width + softness, and paints every pixel within `width` of them that is not one of them. The
// flood takes log2(width) steps, so a 256 px outline costs a few steps more than a 16 px one.
#import toonbox::post::{previous, post_sampler, load_flood}
#import toonbox::fullscreen::FullscreenVertex

struct Params {
    // @range(1.0, 256.0) @default(12.0) @step(1.0) @label("Width (px)") @px
    width: f32,
    // @range(0.0, 32.0) @default(1.0) @label("Softness (px)") @px
    softness: f32,
    // @range(0, 255) @default(0) @label("Outline group (0: every object)")
    group: u32,
    // @color @default(0.98, 0.78, 0.25) @label("Colour")
    color: vec3<f32>,
};
@group(1) @binding(0) var<uniform> params: Params;

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    // Sampled by uv, not loaded: in the edges view `previous` is a 1×1 white texture.
    let color = textureSampleLevel(previous, post_sampler, in.uv, 0.0);
    let d = load_flood(in.clip.xy).z;
    // Full strength out to `width`, then down to nothing over `softness` plus one pixel (the
    // edge's own anti-aliasing: half the pixel at d = width + 0.5 is inside); not on the objects.
    let fade = clamp((params.width + params.softness + 0.5 - d) / (params.softness + 1.0), 0.0, 1.0);
    let strength = fade * select(0.0, 1.0, d > 0.0);
    return vec4<f32>(mix(color.rgb, params.color, strength), max(color.a, strength));
}
