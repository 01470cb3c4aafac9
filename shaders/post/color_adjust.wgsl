// Colour adjustment: multiply and add RGB as the reference does, then brightness, contrast and
// saturation (around mid-grey and the pixel's luma).
#import toonbox::post::{previous_here, luma}
#import toonbox::fullscreen::FullscreenVertex

struct Params {
    // @color @default(1.0, 1.0, 1.0) @label("Multiply")
    multiply: vec3<f32>,
    // @range(-1.0, 1.0) @default(0.0) @label("Brightness")
    brightness: f32,
    // @default(0.0, 0.0, 0.0) @label("Add")
    add: vec3<f32>,
    // @range(0.0, 2.0) @default(1.0) @label("Contrast")
    contrast: f32,
    // @range(0.0, 2.0) @default(1.0) @label("Saturation")
    saturation: f32,
};
@group(1) @binding(0) var<uniform> params: Params;

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let c = previous_here(in.clip.xy);
    var rgb = c.rgb * params.multiply + params.add;
    rgb = (rgb - 0.5) * params.contrast + 0.5 + params.brightness;
    rgb = mix(vec3<f32>(luma(rgb)), rgb, params.saturation);
    return vec4<f32>(max(rgb, vec3<f32>(0.0)), c.a);
}
