// Strokes for the extracted edges: each segment becomes a camera-facing quad `width` pixels wide.
// Silhouette and boundary strokes lie entirely outside the shape: each end moves along its vertex's
// smooth normal projected to the screen (flipped to the outside of the segment), scaled by a clamped
// miter, so two segments meeting at a vertex share that corner and leave no gap. Crease strokes
// straddle the edge. Offsets are computed in pixels (NDC times half the resolution), so widths do
// not depend on direction or aspect. Depth is tested against the scene with a small bias.
// Mirrors: src/render/silhouette_pass.rs (DrawUniform, Segment).

#import toonbox::frame::Frame

struct Segment {
    a: vec4<f32>,
    b: vec4<f32>,
    normal_a: vec4<f32>,
    normal_b: vec4<f32>,
};

struct Stroke {
    // linear RGB, a: 1
    color: vec4<f32>,
    // x: width in pixels, y: depth bias (clip-space z, toward the camera), zw: target size
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> stroke: Stroke;
@group(0) @binding(2) var<storage, read> segments: array<Segment>;

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
};

fn to_pixels(clip: vec4<f32>) -> vec2<f32> {
    return clip.xy / clip.w * 0.5 * stroke.params.zw;
}

@vertex
fn vs_main(@builtin(vertex_index) vertex: u32, @builtin(instance_index) instance: u32) -> VertexOutput {
    var out: VertexOutput;
    let count = arrayLength(&segments);
    let s = segments[min(instance, count - 1u)];
    // Corners: (end, side) for two triangles: (0,0) (1,0) (1,1) / (0,0) (1,1) (0,1).
    let ends = array<u32, 6>(0u, 1u, 1u, 0u, 1u, 0u);
    let sides = array<f32, 6>(0.0, 0.0, 1.0, 0.0, 1.0, 1.0);
    let end = ends[vertex];
    let side = sides[vertex];
    let a = frame.view_proj * vec4<f32>(s.a.xyz, 1.0);
    let b = frame.view_proj * vec4<f32>(s.b.xyz, 1.0);
    let here = select(a, b, end == 1u);
    let world = select(s.a.xyz, s.b.xyz, end == 1u);
    let normal = select(s.normal_a.xyz, s.normal_b.xyz, end == 1u);

    let dir = normalize(to_pixels(b) - to_pixels(a) + vec2<f32>(1e-6, 0.0));
    // Segments are oriented so their front face winds a -> b, counter-clockwise on screen: the
    // face is on the left, so the outside of the silhouette is on the right.
    let perp = vec2<f32>(dir.y, -dir.x);
    let ahead = frame.view_proj * vec4<f32>(world + normal * 0.01, 1.0);
    var offset_dir = to_pixels(ahead) - to_pixels(here);
    offset_dir = select(perp, normalize(offset_dir), length(offset_dir) > 1e-4);
    let kind = s.a.w;
    // Silhouettes: onto the outside; miter clamped so sharp corners stay bounded. Boundaries
    // (open rims) have no inside: they follow the smooth normal.
    let silhouette = kind < 1.5;
    offset_dir = select(offset_dir, -offset_dir, silhouette && dot(offset_dir, perp) < 0.0);
    let miter = select(1.0, 1.0 / max(dot(offset_dir, perp), 0.35), silhouette);
    let width = stroke.params.x;
    var offset = offset_dir * width * miter * side;
    // Creases straddle the edge along the plain perpendicular.
    offset = select(offset, perp * width * (side - 0.5), kind > 1.5 && kind < 2.5);
    var clip = here;
    clip = vec4<f32>(clip.xy + offset / (0.5 * stroke.params.zw) * clip.w, clip.z - stroke.params.y * clip.w, clip.w);
    // Segments behind the camera collapse.
    out.clip = select(vec4<f32>(0.0, 0.0, 2.0, 1.0), clip, a.w > 0.0 && b.w > 0.0);
    return out;
}

@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return stroke.color;
}
