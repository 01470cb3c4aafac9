// FXAA (after Lottes' FXAA 3.11, reduced): finds the local luma gradient, blurs along the edge
// with two pairs of taps, and keeps the wider blur only where it stays within the neighbourhood's
// luma range. Constant loop bounds and no uniform-driven branches (cheap on software GPUs).
#import toonbox::post::{previous, post_sampler, target_size, load_previous, luma}
#import toonbox::fullscreen::FullscreenVertex

struct Params {
    // @range(0.0, 1.0) @default(0.75) @label("Subpixel blend")
    strength: f32,
};
@group(1) @binding(0) var<uniform> params: Params;

fn sample_at(uv: vec2<f32>) -> vec3<f32> {
    return textureSampleLevel(previous, post_sampler, uv, 0.0).rgb;
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let px = 1.0 / target_size();
    let uv = in.uv;
    // The centre and its four diagonal neighbours sit on texel centres: loaded, not filtered
    // (the same values, at a fraction of a filtered sample's cost on a software GPU).
    let p = in.clip.xy;
    let centre = load_previous(p);
    let l_nw = luma(load_previous(p + vec2<f32>(-1.0, -1.0)).rgb);
    let l_ne = luma(load_previous(p + vec2<f32>(1.0, -1.0)).rgb);
    let l_sw = luma(load_previous(p + vec2<f32>(-1.0, 1.0)).rgb);
    let l_se = luma(load_previous(p + vec2<f32>(1.0, 1.0)).rgb);
    let l_m = luma(centre.rgb);
    let l_min = min(l_m, min(min(l_nw, l_ne), min(l_sw, l_se)));
    let l_max = max(l_m, max(max(l_nw, l_ne), max(l_sw, l_se)));

    var dir = vec2<f32>(-((l_nw + l_ne) - (l_sw + l_se)), (l_nw + l_sw) - (l_ne + l_se));
    let reduce = max((l_nw + l_ne + l_sw + l_se) * 0.03125, 1.0 / 128.0);
    let scale = 1.0 / (min(abs(dir.x), abs(dir.y)) + reduce);
    dir = clamp(dir * scale, vec2<f32>(-8.0), vec2<f32>(8.0)) * px;

    let a = 0.5 * (sample_at(uv + dir * (1.0 / 3.0 - 0.5)) + sample_at(uv + dir * (2.0 / 3.0 - 0.5)));
    let b = a * 0.5 + 0.25 * (sample_at(uv - dir * 0.5) + sample_at(uv + dir * 0.5));
    let l_b = luma(b);
    let blended = select(b, a, l_b < l_min || l_b > l_max);
    return vec4<f32>(mix(centre.rgb, blended, params.strength), centre.a);
}
