// Posterize: quantises each channel to `levels` steps in a gamma-2 space (close to sRGB, where
// steps look even; sqrt and a square are much cheaper than pow on a software GPU).
#import toonbox::post::previous_here
#import toonbox::fullscreen::FullscreenVertex

struct Params {
    // @range(2.0, 16.0) @default(5.0) @step(1.0) @label("Levels")
    levels: f32,
};
@group(1) @binding(0) var<uniform> params: Params;

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let c = previous_here(in.clip.xy);
    let steps = max(params.levels - 1.0, 1.0);
    let encoded = sqrt(clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(1.0)));
    let quantised = round(encoded * steps) / steps;
    return vec4<f32>(quantised * quantised, c.a);
}
