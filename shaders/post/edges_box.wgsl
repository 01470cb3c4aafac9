// The reference's edge detection: a box filter over the scene colour; a pixel unlike the average
// of its neighbours is an edge. Outputs the black-and-white mask (black = edge). Pair it with
// mask_multiply to reproduce "edge detection and masking".
#import toonbox::post::{load_scene, luma}
#import toonbox::fullscreen::FullscreenVertex

struct Params {
    // @range(0.5, 4.0) @default(1.0) @step(0.5) @label("Neighbour distance (px)") @px
    radius: f32,
    // @range(0.0, 0.5) @default(0.08) @label("Difference threshold")
    threshold: f32,
};
@group(1) @binding(0) var<uniform> params: Params;

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = in.clip.xy;
    let r = params.radius;
    var sum = vec3<f32>(0.0);
    for (var i = 0; i < 9; i++) {
        let offset = vec2<f32>(f32(i % 3 - 1), f32(i / 3 - 1)) * r;
        sum += load_scene(p + offset).rgb;
    }
    let average = sum / 9.0;
    let difference = abs(luma(load_scene(p).rgb) - luma(average));
    let mask = select(1.0, 0.0, difference > params.threshold);
    return vec4<f32>(vec3<f32>(mask), 1.0);
}
