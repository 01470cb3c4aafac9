// Strokes for the extracted edges: each segment becomes a camera-facing quad `width` pixels wide.
// Silhouette and boundary strokes lie entirely outside the shape: each end moves along its vertex's
// smooth normal projected to the screen (flipped to the outside of the segment), scaled by a clamped
// miter, so two segments meeting at a vertex share that corner and leave no gap. Crease strokes
// straddle the edge. Offsets are computed in pixels (NDC times half the resolution), so widths do
// not depend on direction or aspect. Depth is tested against the scene with a small bias.
// Style: a wobble moves every stroke end by a smooth noise of its screen position (the same at a
// shared end, so joins hold; the same in every frame while nothing moves), and an optional line
// texture runs along the stroke (u: the screen position along the segment's direction over the
// texture's length; v: across the stroke); texels under half opaque are gaps.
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
    // x: texture length (px), y: wobble (px), z: wobble wavelength (px), w: textured (1) or not
    style: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> stroke: Stroke;
@group(0) @binding(2) var<storage, read> segments: array<Segment>;
@group(0) @binding(3) var line_texture: texture_2d<f32>;
@group(0) @binding(4) var line_sampler: sampler;

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    // x: along the stroke (texture repeats), y: across it (0 on the line, 1 at its outer edge)
    @location(0) uv: vec2<f32>,
};

fn hash(p: vec2<f32>) -> vec2<f32> {
    let q = vec2<f32>(dot(p, vec2<f32>(127.1, 311.7)), dot(p, vec2<f32>(269.5, 183.3)));
    return fract(sin(q) * 43758.5453) * 2.0 - 1.0;
}

// Smooth value noise in -1..1 (per axis), wavelength 1.
fn noise(p: vec2<f32>) -> vec2<f32> {
    let i = floor(p);
    let f = fract(p);
    let t = f * f * (3.0 - 2.0 * f);
    let a = mix(hash(i), hash(i + vec2<f32>(1.0, 0.0)), t.x);
    let b = mix(hash(i + vec2<f32>(0.0, 1.0)), hash(i + vec2<f32>(1.0, 1.0)), t.x);
    return mix(a, b, t.y);
}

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
    // Smooth contours are lifted toward the eye along the view ray (same place on screen) so the
    // front faces they run behind do not hide them; edge strokes have no lift.
    let lift = s.normal_a.w;
    let world_a = s.a.xyz + normalize(frame.eye.xyz - s.a.xyz) * lift;
    let world_b = s.b.xyz + normalize(frame.eye.xyz - s.b.xyz) * lift;
    let a = frame.view_proj * vec4<f32>(world_a, 1.0);
    let b = frame.view_proj * vec4<f32>(world_b, 1.0);
    let here = select(a, b, end == 1u);
    let world = select(world_a, world_b, end == 1u);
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
    // The wobble: both corners of an end move together, by the noise at the end's own place.
    let at = to_pixels(here);
    offset += noise(at / stroke.style.z) * stroke.style.y;
    var clip = here;
    clip = vec4<f32>(clip.xy + offset / (0.5 * stroke.params.zw) * clip.w, clip.z - stroke.params.y * clip.w, clip.w);
    out.uv = vec2<f32>(dot(at, dir) / stroke.style.x, side);
    // Segments behind the camera collapse.
    out.clip = select(vec4<f32>(0.0, 0.0, 2.0, 1.0), clip, a.w > 0.0 && b.w > 0.0);
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    let texel = textureSample(line_texture, line_sampler, in.uv);
    let textured = stroke.style.w > 0.5;
    if textured && texel.a < 0.5 {
        discard;
    }
    return vec4<f32>(stroke.color.rgb * select(vec3<f32>(1.0), texel.rgb, textured), 1.0);
}
