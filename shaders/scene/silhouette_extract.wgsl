// Silhouette, crease and boundary edges, found on the GPU each frame: one thread per edge of the
// mesh's adjacency list (src/scene/edges.rs). Facing is tested in object space against the eye
// brought into object space (the sign of a plane test survives any invertible affine transform).
// Survivors are appended to the segment buffer; the counter is the indirect draw's instance count.
// Mirrors: src/render/silhouette_pass.rs (ExtractUniform, Segment, the draw arguments).

struct Edge {
    v0: u32,
    v1: u32,
    // The vertex opposite the edge in the triangle that winds v0 -> v1 (the edge's first face).
    opposite0: u32,
    // ... in the other triangle, or NO_VERTEX at a boundary or non-manifold edge.
    opposite1: u32,
};

struct Extract {
    model: mat4x4<f32>,
    normal_matrix: mat4x4<f32>,
    eye_object: vec4<f32>,
    // x: cos(crease angle), y: creases on (1) or off (0)
    params: vec4<f32>,
};

// A stroke: world-space end points (w: 1 silhouette, 2 crease, 3 boundary) and smooth normals.
struct Segment {
    a: vec4<f32>,
    b: vec4<f32>,
    normal_a: vec4<f32>,
    normal_b: vec4<f32>,
};

struct DrawArgs {
    vertex_count: u32,
    instance_count: atomic<u32>,
    first_vertex: u32,
    first_instance: u32,
};

const NO_VERTEX: u32 = 0xffffffffu;

@group(0) @binding(0) var<uniform> extract: Extract;
// Welded vertices: position (w = 1) and smooth normal (w = 0). Four storage buffers in all, the
// downlevel limit.
struct Vertex {
    position: vec4<f32>,
    normal: vec4<f32>,
};

@group(0) @binding(1) var<storage, read> vertices: array<Vertex>;
@group(0) @binding(2) var<storage, read> edges: array<Edge>;
@group(0) @binding(3) var<storage, read_write> segments: array<Segment>;
@group(0) @binding(4) var<storage, read_write> args: DrawArgs;

fn to_world(p: vec3<f32>) -> vec4<f32> {
    return extract.model * vec4<f32>(p, 1.0);
}

fn normal_to_world(n: vec3<f32>) -> vec4<f32> {
    return vec4<f32>(normalize((extract.normal_matrix * vec4<f32>(n, 0.0)).xyz), 0.0);
}

@compute @workgroup_size(64)
fn extract_edges(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&edges) {
        return;
    }
    let e = edges[i];
    let p0 = vertices[e.v0].position.xyz;
    let p1 = vertices[e.v1].position.xyz;
    let eye = extract.eye_object.xyz;
    let n0 = cross(p1 - p0, vertices[e.opposite0].position.xyz - p0);
    let front0 = dot(n0, eye - p0) > 0.0;
    var kind = 0u;
    var flip = false;
    if e.opposite1 == NO_VERTEX {
        kind = 3u;
    } else {
        // The second face winds v1 -> v0.
        let n1 = cross(p0 - p1, vertices[e.opposite1].position.xyz - p1);
        let front1 = dot(n1, eye - p1) > 0.0;
        // No branch on uniform values (`&`, `select`): see shared/notes/platform.md.
        let silhouette = front0 != front1;
        let sharp = dot(normalize(n0), normalize(n1)) < extract.params.x;
        let crease = front0 & front1 & (extract.params.y > 0.5) & sharp;
        kind = select(select(0u, 2u, crease), 1u, silhouette);
        // Orient the segment so its front face winds a -> b.
        flip = silhouette & !front0;
    }
    if kind == 0u {
        return;
    }
    let slot = atomicAdd(&args.instance_count, 1u);
    if slot >= arrayLength(&segments) {
        return;
    }
    var a = e.v0;
    var b = e.v1;
    if flip {
        a = e.v1;
        b = e.v0;
    }
    var s: Segment;
    s.a = vec4<f32>(to_world(vertices[a].position.xyz).xyz, f32(kind));
    s.b = vec4<f32>(to_world(vertices[b].position.xyz).xyz, f32(kind));
    s.normal_a = normal_to_world(vertices[a].normal.xyz);
    s.normal_b = normal_to_world(vertices[b].normal.xyz);
    segments[slot] = s;
}
