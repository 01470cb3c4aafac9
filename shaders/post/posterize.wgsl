// Posterize: quantises each channel to `levels` steps, in sRGB space (where steps look even).
#import toonbox::post::{previous, post_sampler}
#import toonbox::fullscreen::FullscreenVertex

struct Params {
    // @range(2.0, 16.0) @default(5.0) @step(1.0) @label("Levels")
    levels: f32,
};
@group(1) @binding(0) var<uniform> params: Params;

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let c = textureSampleLevel(previous, post_sampler, in.uv, 0.0);
    let steps = max(params.levels - 1.0, 1.0);
    let encoded = pow(clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(1.0)), vec3<f32>(1.0 / 2.2));
    let quantised = round(encoded * steps) / steps;
    return vec4<f32>(pow(quantised, vec3<f32>(2.2)), c.a);
}
