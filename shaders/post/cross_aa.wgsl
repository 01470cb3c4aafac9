// Anti-aliasing for cel-shaded frames in five loads (the pixel and its four edge neighbours), no
// filtered samples: FXAA 3.11's sub-pixel step on its own. Where the local contrast is high
// enough to be an edge, the pixel blends toward the neighbour across that edge, by how much the
// pixel differs from its neighbours' average (FXAA's sub-pixel amount: a one-pixel step on a
// staircase moves most, a flat band edge least). It leaves out FXAA's search along the edge, so
// it smooths the steps of a staircase less than fxaa.wgsl does, at about a third of its cost on a
// software GPU (filtered taps cost several loads each there). The lines of edges.wgsl are hard
// one-pixel-exact steps; this softens their stairs without widening them.
#import toonbox::post::{previous, luma}
#import toonbox::fullscreen::FullscreenVertex

struct Params {
    // @range(0.0, 1.0) @default(0.75) @label("Sub-pixel blend")
    strength: f32,
    // @range(0.0, 0.5) @default(0.125) @label("Edge threshold (relative)")
    threshold: f32,
};
@group(1) @binding(0) var<uniform> params: Params;

// Perceptual luma (of the linear colour): what the thresholds compare.
fn tone(c: vec4<f32>) -> f32 {
    return sqrt(luma(c.rgb));
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    // Integer pixel positions, the neighbours clamped to the image.
    let q = vec2<i32>(in.clip.xy);
    let last = vec2<i32>(textureDimensions(previous)) - 1;
    let m = textureLoad(previous, q, 0);
    let n = textureLoad(previous, vec2<i32>(q.x, max(q.y - 1, 0)), 0);
    let s = textureLoad(previous, vec2<i32>(q.x, min(q.y + 1, last.y)), 0);
    let e = textureLoad(previous, vec2<i32>(min(q.x + 1, last.x), q.y), 0);
    let w = textureLoad(previous, vec2<i32>(max(q.x - 1, 0), q.y), 0);
    let lm = tone(m);
    let ln = tone(n);
    let ls = tone(s);
    let le = tone(e);
    let lw = tone(w);
    let lo = min(lm, min(min(ln, ls), min(le, lw)));
    let hi = max(lm, max(max(ln, ls), max(le, lw)));
    let range = hi - lo;
    // FXAA's early exit, as a weight: too little contrast (relative, with a floor for the darks).
    let is_edge = range >= max(1.0 / 32.0, hi * params.threshold);

    // FXAA's sub-pixel amount: the pixel against its neighbours' average, smoothstepped, squared.
    let average = 0.25 * (ln + ls + le + lw);
    let t = clamp(abs(average - lm) / max(range, 1e-4), 0.0, 1.0);
    let smooth_t = t * t * (3.0 - 2.0 * t);
    let amount = smooth_t * smooth_t * params.strength * select(0.0, 1.0, is_edge);

    // The edge runs horizontally where luma changes more up-down than left-right; the pixel
    // across it is the neighbour on the steeper side.
    let horizontal = abs(ln + ls - 2.0 * lm) >= abs(le + lw - 2.0 * lm);
    let vertical_side = select(s, n, abs(ln - lm) >= abs(ls - lm));
    let horizontal_side = select(e, w, abs(lw - lm) >= abs(le - lm));
    let across = select(horizontal_side, vertical_side, horizontal);
    return vec4<f32>(mix(m.rgb, across.rgb, amount), m.a);
}
