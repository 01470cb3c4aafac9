// The shadow pass: each caster's depth as one light sees it (one slice of the shadow map array).
// Depth only; the scene pass compares against it. Mirrors: src/render/shadow_pass.rs.

struct Slice {
    view_proj: mat4x4<f32>,
};

struct Object {
    model: mat4x4<f32>,
    normal_matrix: mat4x4<f32>,
    flags: vec4<u32>,
};

@group(0) @binding(0) var<uniform> slice: Slice;
@group(1) @binding(0) var<uniform> object: Object;

@vertex
fn vs_main(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    return slice.view_proj * object.model * vec4<f32>(position, 1.0);
}
