// Scene × mask: multiplies the lit scene by the previous pass's output (a mask such as
// edges_box's), which together with edges_box is the reference's "edge detection and masking".
#import toonbox::post::{previous, scene_color, post_sampler}
#import toonbox::fullscreen::FullscreenVertex

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let mask = textureSampleLevel(previous, post_sampler, in.uv, 0.0);
    let scene = textureSampleLevel(scene_color, post_sampler, in.uv, 0.0);
    return vec4<f32>(scene.rgb * mask.rgb, scene.a);
}
