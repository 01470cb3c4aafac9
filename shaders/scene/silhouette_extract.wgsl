// Silhouette, crease and boundary edges, found on the GPU each frame: one thread per edge of the
// mesh's adjacency list (src/scene/edges.rs). Facing is tested in object space against the eye
// brought into object space (the sign of a plane test survives any invertible affine transform).
// Survivors are appended to the segment buffer; the counter is the indirect draw's instance count.
// Smooth silhouettes (params.z = 1): instead of silhouette edges, each triangle where
// α = n·(eye − p) (vertex normals) changes sign gives the segment between the zero crossings on its
// two crossing edges, y = (α_a·b − α_b·a)/(α_a − α_b), moved onto the Phong surface of the edge's
// vertices; the crossing edge with the smaller key emits it, so each triangle's segment is emitted
// once. Creases and boundaries stay edges.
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
    // x: cos(crease angle), y: creases on (1) or off (0), z: smooth silhouettes (1) or edges (0)
    params: vec4<f32>,
};

// A stroke: world-space end points (w: 1 silhouette, 2 crease, 3 boundary) and smooth normals
// (normal_a.w: how far to lift the stroke toward the eye, world units: a smooth contour runs off
// the flat triangles, which can hide it by about as far as it runs off them).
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

// α at vertex v: which side of its smooth tangent plane the eye is on.
fn alpha(v: u32) -> f32 {
    return dot(vertices[v].normal.xyz, extract.eye_object.xyz - vertices[v].position.xyz);
}

// Where α = 0 on edge a–b (object space), and the normal interpolated there. The point is moved
// off the flat edge onto the Phong surface of the two vertices (Boubekeur & Alexa's Phong
// tessellation: the average of its projections onto both vertices' tangent planes), with shape
// factor ½, which puts a point of a circle's chord back on the circle to second order: the
// contour curves like the surface the normals describe instead of cutting its chords.
// (The third entry's x: how far the point moved off the edge.)
fn crossing(a: u32, b: u32) -> array<vec3<f32>, 3> {
    let aa = alpha(a);
    let ab = alpha(b);
    let t = aa / (aa - ab);
    let pa = vertices[a].position.xyz;
    let pb = vertices[b].position.xyz;
    let na = vertices[a].normal.xyz;
    let nb = vertices[b].normal.xyz;
    let p = mix(pa, pb, t);
    let onto_a = -dot(p - pa, na) * na;
    let onto_b = -dot(p - pb, nb) * nb;
    let moved = 0.5 * mix(onto_a, onto_b, t);
    return array<vec3<f32>, 3>(p + moved, normalize(mix(na, nb, t)), vec3<f32>(length(moved), 0.0, 0.0));
}

// Whether edge a–b comes before edge c–d (by their smaller, then larger, vertex index).
fn edge_before(a: u32, b: u32, c: u32, d: u32) -> bool {
    let first = vec2<u32>(min(a, b), max(a, b));
    let second = vec2<u32>(min(c, d), max(c, d));
    return (first.x < second.x) | ((first.x == second.x) & (first.y < second.y));
}

// The smooth contour's segment in triangle (v0, v1, opposite), if edge v0–v1 crosses it and is
// the one of its two crossing edges that emits it.
fn smooth_segment(v0: u32, v1: u32, opposite: u32) {
    let s0 = alpha(v0) >= 0.0;
    let s1 = alpha(v1) >= 0.0;
    let s2 = alpha(opposite) >= 0.0;
    if s0 == s1 {
        return;
    }
    // The triangle's other crossing edge: v1–opposite or opposite–v0.
    let via_v1 = s1 != s2;
    let c = select(opposite, v1, via_v1);
    let d = select(v0, opposite, via_v1);
    if !edge_before(v0, v1, c, d) {
        return;
    }
    let p = crossing(v0, v1);
    let q = crossing(c, d);
    // Oriented so the outside (the normal) is to the right on screen, as silhouette edges are.
    let eye = extract.eye_object.xyz;
    let n = normalize(p[1] + q[1]);
    let forward = dot(cross(q[0] - p[0], eye - p[0]), n) > 0.0;
    let a_point = select(q[0], p[0], forward);
    let a_normal = select(q[1], p[1], forward);
    let b_point = select(p[0], q[0], forward);
    let b_normal = select(p[1], q[1], forward);
    let slot = atomicAdd(&args.instance_count, 1u);
    if slot >= arrayLength(&segments) {
        return;
    }
    let pa = to_world(a_point);
    let pb = to_world(b_point);
    // Lift: twice the farther end's distance off the flat triangles (how deep the front faces
    // can cover the curve), in world units.
    let off = (extract.model * vec4<f32>(max(p[2].x, q[2].x), 0.0, 0.0, 0.0)).xyz;
    let lift = 2.0 * length(off);
    var s: Segment;
    s.a = vec4<f32>(pa.xyz, 1.0);
    s.b = vec4<f32>(pb.xyz, 1.0);
    s.normal_a = vec4<f32>(normal_to_world(a_normal).xyz, lift);
    s.normal_b = normal_to_world(b_normal);
    segments[slot] = s;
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
        kind = select(select(0u, 2u, crease), 1u, silhouette & (extract.params.z < 0.5));
        // Orient the segment so its front face winds a -> b.
        flip = silhouette & !front0;
    }
    if extract.params.z > 0.5 {
        smooth_segment(e.v0, e.v1, e.opposite0);
        if e.opposite1 != NO_VERTEX {
            smooth_segment(e.v1, e.v0, e.opposite1);
        }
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
