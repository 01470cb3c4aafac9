// Per-frame uniforms shared by every pass: camera matrices, eye, view mode, light counts, time.
// Include with `#import toonbox::frame::Frame`. Mirrors: src/render/uniforms.rs (FrameUniforms).
#define_import_path toonbox::frame

struct Frame {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    view_proj: mat4x4<f32>,
    sky_inv_view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    // x: view mode, y: normal maps on (global), z: attenuation ramp row, w: ramp rows in the atlas
    mode: vec4<u32>,
    // directional, point, spot light counts; w: shadows on (1) or off (0)
    counts: vec4<u32>,
    // x: near, y: far, z: time in seconds (the clock; reloads do not move it), w: unused
    depth_range: vec4<f32>,
    // x, y: the target's width and height in pixels; z, w: their reciprocals
    viewport: vec4<f32>,
};

// Linear view-space depth of a 0..1 depth-buffer value `d`, for `depth_range` (the frame's:
// x near, y far): n·f / (f − d·(f − n)).
fn linear_depth_of(depth_range: vec4<f32>, d: f32) -> f32 {
    let near = depth_range.x;
    let far = depth_range.y;
    return near * far / (far - d * (far - near));
}
