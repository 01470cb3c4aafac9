// Outlines from the scene's buffers: Roberts cross on linear depth, normals and object ids, with
// taps `width` pixels apart (so the line width does not depend on the resolution) and a depth
// threshold that grows at grazing angles (where depth changes fast on a flat surface).
// Per-material lines: a line takes the colour and width of the material on its near side (the
// nearest of the four taps: the surface in front owns the silhouette) when that material has a
// `line` of its own, so rocks get brown lines and clouds pale ones.
// Each tap is one load (`load_surface`: id, normal, depth and line together), five in all.
#import toonbox::post::{previous, Surface, load_surface}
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

// The four taps of a Roberts cross `width` pixels wide around `p`: a–b and c–d are the diagonals.
struct Cross {
    a: Surface,
    b: Surface,
    c: Surface,
    d: Surface,
};

fn cross_at(p: vec2<f32>, width: f32) -> Cross {
    let h = 0.5 * width;
    return Cross(
        load_surface(p + vec2<f32>(-h, -h)),
        load_surface(p + vec2<f32>(h, h)),
        load_surface(p + vec2<f32>(h, -h)),
        load_surface(p + vec2<f32>(-h, h)),
    );
}

fn nearer(x: Surface, y: Surface) -> Surface {
    var n = x;
    if y.depth < x.depth {
        n = y;
    }
    return n;
}

// The surface in front among the taps: it owns the line between them.
fn nearest(t: Cross) -> Surface {
    return nearer(nearer(t.a, t.b), nearer(t.c, t.d));
}

// 1 where the taps straddle an edge, 0 elsewhere; `centre` is the surface at the pixel itself.
fn edge(t: Cross, centre: Surface) -> f32 {
    let dz = max(abs(t.a.depth - t.b.depth), abs(t.c.depth - t.d.depth))
        / max(min(min(t.a.depth, t.b.depth), min(t.c.depth, t.d.depth)), 1e-4);
    // Grazing compensation: a surface seen edge-on (normal.z near 0) changes depth fast.
    let facing = max(abs(centre.normal.z), 0.15);
    let depth_edge = step(params.depth_threshold / facing, dz);

    let dn = max(1.0 - dot(t.a.normal, t.b.normal), 1.0 - dot(t.c.normal, t.d.normal));
    // Only between surfaces: the background has no normal; ids and depth outline it.
    let on_geometry = (t.a.id != 0u) & (t.b.id != 0u) & (t.c.id != 0u) & (t.d.id != 0u);
    let normal_edge = step(params.normal_threshold, dn) * select(0.0, 1.0, on_geometry);

    // `|` and `&`, not `||` and `&&`: no branch on a uniform (see shared/notes/platform.md).
    let ids_differ = (t.a.id != t.b.id) | (t.c.id != t.d.id);
    let id_edge = select(0.0, 1.0, ids_differ & (params.object_edges != 0u));
    return max(max(depth_edge, normal_edge), id_edge);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    // Clamped to `previous`'s own size: in the edges view it is a 1×1 white texture.
    let here = min(vec2<u32>(in.clip.xy), textureDimensions(previous) - 1u);
    let color = textureLoad(previous, here, 0);
    // The pixel's own material sets how far apart the taps are; the nearest tap (the surface in
    // front) gives the line its colour. Across a silhouette between a material with its own
    // width and one without, the line reaches that width into the first and the pass's width
    // into the second.
    let centre = load_surface(in.clip.xy);
    let width = select(params.width, centre.line.w, centre.line.w > 0.0);
    let taps = cross_at(in.clip.xy, width);
    let front = nearest(taps);
    let own = front.line.w > 0.0;
    let line_color = select(params.line_color, front.line.rgb, own);
    let wanted = select(1.0, select(0.0, 1.0, own), params.material_lines_only != 0u);
    let e = edge(taps, centre) * wanted;
    return vec4<f32>(mix(color.rgb, line_color, e), max(color.a, e));
}
