// Debug normal lines: one line per vertex, from the position along the normal, pulled from the
// mesh's vertex buffer read as storage (no geometry shader, no extra buffers).
// Mirrors: src/render/debug_pass.rs (Object, Overlay), src/scene/mesh.rs (12 floats a vertex).

#import toonbox::frame::Frame

struct Object {
    model: mat4x4<f32>,
    normal_matrix: mat4x4<f32>,
    flags: vec4<u32>,
};

struct Overlay {
    color: vec4<f32>,
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> overlay: Overlay;
@group(1) @binding(0) var<storage, read> vertices: array<f32>;
@group(1) @binding(1) var<storage, read> indices: array<u32>;
@group(2) @binding(0) var<uniform> object: Object;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let v = i / 2u;
    let p = vec3<f32>(vertices[v * 12u], vertices[v * 12u + 1u], vertices[v * 12u + 2u]);
    let n = vec3<f32>(vertices[v * 12u + 3u], vertices[v * 12u + 4u], vertices[v * 12u + 5u]);
    let world = object.model * vec4<f32>(p, 1.0);
    let normal = normalize((object.normal_matrix * vec4<f32>(n, 0.0)).xyz);
    let end = world.xyz + normal * overlay.params.z * f32(i % 2u);
    let clip = frame.view_proj * vec4<f32>(end, 1.0);
    return vec4<f32>(clip.xy, clip.z - overlay.params.y * clip.w, clip.w);
}

@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return overlay.color;
}
