// Debug wireframe without geometry shaders or line polygons: the mesh is drawn again by vertex
// pulling (the index and vertex buffers read as storage), each corner gets a barycentric
// coordinate, and the fragment keeps only pixels near an edge (a width in pixels via fwidth).
// Mirrors: src/render/debug_pass.rs (Object, Overlay). Vertices are 12 floats: position, normal,
// uv, tangent (src/scene/mesh.rs, MeshVertex).

#import toonbox::frame::Frame

struct Object {
    model: mat4x4<f32>,
    normal_matrix: mat4x4<f32>,
    flags: vec4<u32>,
};

struct Overlay {
    color: vec4<f32>,
    // x: line width in pixels, y: depth bias, z: normal length (world units)
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> overlay: Overlay;
@group(1) @binding(0) var<storage, read> vertices: array<f32>;
@group(1) @binding(1) var<storage, read> indices: array<u32>;
@group(2) @binding(0) var<uniform> object: Object;

fn position(v: u32) -> vec3<f32> {
    return vec3<f32>(vertices[v * 12u], vertices[v * 12u + 1u], vertices[v * 12u + 2u]);
}

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) barycentric: vec3<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> VertexOutput {
    let corner = i % 3u;
    let world = object.model * vec4<f32>(position(indices[i]), 1.0);
    var out: VertexOutput;
    let clip = frame.view_proj * world;
    out.clip = vec4<f32>(clip.xy, clip.z - overlay.params.y * clip.w, clip.w);
    out.barycentric = vec3<f32>(f32(corner == 0u), f32(corner == 1u), f32(corner == 2u));
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    let d = in.barycentric / max(fwidth(in.barycentric), vec3<f32>(1e-6));
    let distance_px = min(d.x, min(d.y, d.z));
    if distance_px > overlay.params.x {
        discard;
    }
    return overlay.color;
}
