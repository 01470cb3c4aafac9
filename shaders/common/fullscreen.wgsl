// The full-screen triangle every screen-space pass draws: three vertices, no buffers.
// Include with `#import toonbox::fullscreen::{FullscreenVertex, fullscreen_vertex}`.
#define_import_path toonbox::fullscreen

struct FullscreenVertex {
    @builtin(position) clip: vec4<f32>,
    // 0..1, v down (texture rows)
    @location(0) uv: vec2<f32>,
};

fn fullscreen_vertex(index: u32) -> FullscreenVertex {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: FullscreenVertex;
    out.clip = vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
    out.uv = vec2<f32>(uv.x, 1.0 - uv.y);
    return out;
}
