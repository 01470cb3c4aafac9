// The skybox: a full-screen triangle at depth 1 (drawn after opaque geometry with LessEqual and no
// depth write) whose per-pixel direction comes from the inverse of the rotation-only
// view-projection, so the sky follows the camera and cannot be escaped.
// Mirrors: src/render/sky_pass.rs; the Frame uniform comes from shaders/common/frame.wgsl.

#import toonbox::frame::Frame

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var sky: texture_cube<f32>;
@group(0) @binding(2) var sky_sampler: sampler;

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> VertexOutput {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    let ndc = uv * 2.0 - 1.0;
    var out: VertexOutput;
    out.clip = vec4<f32>(ndc, 1.0, 1.0);
    out.ndc = ndc;
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    let far = frame.sky_inv_view_proj * vec4<f32>(in.ndc, 1.0, 1.0);
    let direction = normalize(far.xyz / far.w);
    return vec4<f32>(textureSample(sky, sky_sampler, direction).rgb, 1.0);
}
