// Outlines from the scene's buffers: Roberts cross on linear depth, normals and object ids, with
// taps `width` pixels apart (so the line width does not depend on the resolution) and a depth
// threshold that grows at grazing angles (where depth changes fast on a flat surface).
// Per-material lines: a line takes the colour and width of the material on its near side (the
// nearest of the four taps: the surface in front owns the silhouette) when that material has a
// `line` of its own, so rocks get brown lines and clouds pale ones.
#import toonbox::post::{previous, post_sampler, load_normal, load_id, linear_depth, object_line}
#import toonbox::fullscreen::FullscreenVertex

struct Params {
    // @range(0.5, 6.0) @default(1.5) @step(0.25) @label("Line width (px)") @px
    width: f32,
    // @range(0.0, 0.5) @default(0.06) @label("Depth threshold (relative)")
    depth_threshold: f32,
    // @range(0.0, 2.0) @default(0.35) @label("Normal threshold")
    normal_threshold: f32,
    // @bool @default(true) @label("Outline between objects")
    object_edges: u32,
    // @color @default(0.09, 0.07, 0.12) @label("Line colour")
    line_color: vec3<f32>,
    // @bool @default(false) @label("Only materials with their own line")
    material_lines_only: u32,
};
@group(1) @binding(0) var<uniform> params: Params;

// The line of the material in front near `p`: rgb its colour, w its width (0: no line of its
// own), from the nearest of the four taps `width` apart.
fn near_line(p: vec2<f32>) -> vec4<f32> {
    let h = 0.5 * params.width;
    let taps = array<vec2<f32>, 4>(
        p + vec2<f32>(-h, -h), p + vec2<f32>(h, h), p + vec2<f32>(h, -h), p + vec2<f32>(-h, h)
    );
    var nearest = taps[0];
    var nearest_z = linear_depth(taps[0]);
    for (var k = 1; k < 4; k++) {
        let z = linear_depth(taps[k]);
        nearest = select(nearest, taps[k], z < nearest_z);
        nearest_z = min(z, nearest_z);
    }
    return object_line(load_id(nearest));
}

// 1 where the pixel at `p` sits on an edge `width` pixels wide, 0 elsewhere.
fn edge(p: vec2<f32>, width: f32) -> f32 {
    let h = 0.5 * width;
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
    let line = near_line(in.clip.xy);
    let own = line.w > 0.0;
    let width = select(params.width, line.w, own);
    let line_color = select(params.line_color, line.rgb, own);
    let wanted = select(1.0, select(0.0, 1.0, own), params.material_lines_only != 0u);
    let e = edge(in.clip.xy, width) * wanted;
    return vec4<f32>(mix(color.rgb, line_color, e), max(color.a, e));
}
