// Hatching: pen strokes by tone, a procedural tonal art map in screen space. Four tones by
// luminance: the lightest has no strokes, then one diagonal set, then a crossing set, then the
// crossing sets doubled; strokes darken the colour under them by `ink`.
#import toonbox::post::previous_here
#import toonbox::fullscreen::FullscreenVertex

struct Params {
    // @range(3.0, 32.0) @default(7.0) @step(1.0) @label("Stroke spacing (px)") @px
    spacing: f32,
    // @range(0.5, 8.0) @default(1.2) @label("Stroke width (px)") @px
    width: f32,
    // @range(0.0, 1.0) @default(0.35) @label("Ink: a stroke's colour, times the colour under it")
    ink: f32,
};
@group(1) @binding(0) var<uniform> params: Params;

// 1 on a stroke of the family of lines `dot(p, direction) = (k + phase) · spacing`, anti-aliased.
fn strokes(p: vec2<f32>, direction: vec2<f32>, spacing: f32, width: f32, phase: f32) -> f32 {
    let d = abs(fract(dot(p, direction) / spacing - phase + 0.5) - 0.5) * spacing;
    return 1.0 - smoothstep(0.5 * width - 0.5, 0.5 * width + 0.5, d);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let c = previous_here(in.clip.xy);
    let luminance = dot(clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(1.0)), vec3<f32>(0.2126, 0.7152, 0.0722));
    let tone = sqrt(luminance);
    let p = in.clip.xy;
    let s = max(params.spacing, 1.0);
    let w = params.width;
    let first = strokes(p, vec2<f32>(0.7071, 0.7071), s, w, 0.0);
    let second = strokes(p, vec2<f32>(0.7071, -0.7071), s, w, 0.0);
    // The darkest tone: the same two families again, halfway between the first ones.
    let third = strokes(p, vec2<f32>(0.7071, 0.7071), s, w, 0.5);
    let fourth = strokes(p, vec2<f32>(0.7071, -0.7071), s, w, 0.5);
    // Each darker tone adds a family of strokes to the lighter ones'.
    var ink = 0.0;
    ink = max(ink, first * f32(tone < 0.8));
    ink = max(ink, second * f32(tone < 0.6));
    ink = max(ink, max(third, fourth) * f32(tone < 0.4));
    return vec4<f32>(mix(c.rgb, c.rgb * params.ink, ink), c.a);
}
