// Outlines from the scene's buffers: Roberts cross on linear depth, normals and object ids, with
// taps `width` pixels apart (so the line width does not depend on the resolution) and a depth
// threshold that grows at grazing angles (where depth changes fast on a flat surface).
#import toonbox::post::{previous, post_sampler, load_normal, load_id, linear_depth}
#import toonbox::fullscreen::FullscreenVertex

struct Params {
    // @range(0.5, 6.0) @default(1.5) @step(0.25) @label("Line width (px)")
    width: f32,
    // @range(0.0, 0.5) @default(0.06) @label("Depth threshold (relative)")
    depth_threshold: f32,
    // @range(0.0, 2.0) @default(0.35) @label("Normal threshold")
    normal_threshold: f32,
    // @bool @default(true) @label("Outline between objects")
    object_edges: u32,
    // @color @default(0.09, 0.07, 0.12) @label("Line colour")
    line_color: vec3<f32>,
};
@group(1) @binding(0) var<uniform> params: Params;

// 1 where the pixel at `p` sits on an edge, 0 elsewhere.
fn edge(p: vec2<f32>) -> f32 {
    let h = 0.5 * params.width;
    let a = p + vec2<f32>(-h, -h);
    let b = p + vec2<f32>(h, h);
    let c = p + vec2<f32>(h, -h);
    let d = p + vec2<f32>(-h, h);

    let za = linear_depth(a);
    let zb = linear_depth(b);
    let zc = linear_depth(c);
    let zd = linear_depth(d);
    let dz = max(abs(za - zb), abs(zc - zd)) / max(min(min(za, zb), min(zc, zd)), 1e-4);
    // Grazing compensation: a surface seen edge-on (normal.z near 0) changes depth fast.
    let n = load_normal(p);
    let facing = max(abs(n.z), 0.15);
    let depth_edge = step(params.depth_threshold / facing, dz);

    let na = load_normal(a);
    let nb = load_normal(b);
    let nc = load_normal(c);
    let nd = load_normal(d);
    let dn = max(1.0 - dot(na.xyz, nb.xyz), 1.0 - dot(nc.xyz, nd.xyz));
    // Only between surfaces (w = 1): the background has no normal; ids and depth outline it.
    let on_geometry = min(min(na.w, nb.w), min(nc.w, nd.w));
    let normal_edge = step(params.normal_threshold, dn) * on_geometry;

    // `|` and `&`, not `||` and `&&`: no branch on a uniform (see shared/notes/platform.md).
    let ids_differ = (load_id(a) != load_id(b)) | (load_id(c) != load_id(d));
    let id_edge = select(0.0, 1.0, ids_differ & (params.object_edges != 0u));
    return max(max(depth_edge, normal_edge), id_edge);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    // Sampled by uv, not loaded: in the edges view `previous` is a 1×1 white texture.
    let color = textureSampleLevel(previous, post_sampler, in.uv, 0.0);
    let e = edge(in.clip.xy);
    return vec4<f32>(mix(color.rgb, params.line_color, e), max(color.a, e));
}
