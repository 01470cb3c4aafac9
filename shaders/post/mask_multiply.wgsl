// Scene × mask: multiplies the lit scene by the previous pass's output (a mask such as
// edges_box's), which together with edges_box is the reference's "edge detection and masking".
#import toonbox::post::{previous_here, scene_color}
#import toonbox::fullscreen::FullscreenVertex

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let mask = previous_here(in.clip.xy);
    let scene = textureLoad(scene_color, vec2<i32>(in.clip.xy), 0);
    return vec4<f32>(scene.rgb * mask.rgb, scene.a);
}
