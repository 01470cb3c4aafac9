// Halftone: a dot screen by luminance, as in print and comics. Each cell of a grid turned by
// `angle` holds one dot at its centre whose area is the pixel's darkness (1 − tone), so dark areas
// fill with ink and light ones keep a few specks; dots darken the colour under them by `ink`.
#import toonbox::post::previous_here
#import toonbox::fullscreen::FullscreenVertex

struct Params {
    // @range(2.0, 64.0) @default(6.0) @step(1.0) @label("Cell size (px)") @px
    cell: f32,
    // @range(0.0, 90.0) @default(45.0) @step(1.0) @label("Angle (degrees)")
    angle: f32,
    // @range(0.0, 1.0) @default(0.3) @label("Ink: a dot's colour, times the colour under it")
    ink: f32,
};
@group(1) @binding(0) var<uniform> params: Params;

const PI: f32 = 3.14159265;

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let c = previous_here(in.clip.xy);
    let luminance = dot(clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(1.0)), vec3<f32>(0.2126, 0.7152, 0.0722));
    // Tone in a gamma-2 space, where equal steps look even.
    let darkness = 1.0 - sqrt(luminance);
    let a = radians(params.angle);
    let cell = max(params.cell, 1.0);
    let rotated = mat2x2<f32>(cos(a), -sin(a), sin(a), cos(a)) * in.clip.xy / cell;
    let q = fract(rotated) - 0.5;
    // A dot of area `darkness` (in cells): radius sqrt(darkness / π); it reaches the corners
    // (full ink) at darkness π/2.
    let radius = sqrt(darkness / PI);
    let edge = 0.5 / cell;
    // (No dot at all on white: the anti-aliased edge would leave a speck.)
    let ink = (1.0 - smoothstep(radius - edge, radius + edge, length(q))) * f32(darkness > 0.004);
    return vec4<f32>(mix(c.rgb, c.rgb * params.ink, ink), c.a);
}
