// The jump flood (Rong & Tan 2006; Ben Golus, "The Quest for Very Wide Outlines"): every pixel
// ends up knowing the nearest seed pixel, in log2(reach) full-screen steps whatever the reach.
// fs_seed: pixels of the seeded objects hold their own position, the rest NO_SEED. fs_step: each
// pixel looks at itself and its 8 neighbours `offset` pixels away and keeps the nearest seed any
// of them knows; offsets halve from step to step down to 1.
// Mirrors: src/render/flood_pass.rs.

#import toonbox::fullscreen::{FullscreenVertex, fullscreen_vertex}

struct Step {
    // This step's neighbour distance in pixels (fs_step).
    offset: i32,
    // Seed only objects of this outline group; 0: every object (fs_seed).
    group: u32,
    _pad: vec2<u32>,
};

@group(0) @binding(0) var ids: texture_2d<u32>;
// Per object id, row 1: its outline group (f32 bits, in x).
@group(0) @binding(1) var objects: texture_2d<u32>;
// The previous step's field.
@group(0) @binding(2) var source: texture_2d<u32>;
@group(0) @binding(3) var<uniform> step: Step;

const NO_SEED: u32 = 0xffffu;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_seed(in: FullscreenVertex) -> @location(0) vec2<u32> {
    let pixel = vec2<u32>(in.clip.xy);
    let id = textureLoad(ids, pixel, 0).r;
    let size = textureDimensions(objects);
    let group = u32(bitcast<f32>(textureLoad(objects, vec2<u32>(min(id, size.x - 1u), 1u), 0).x));
    let seeded = (id != 0u) & (id < size.x) & ((step.group == 0u) | (group == step.group));
    return select(vec2<u32>(NO_SEED), pixel, seeded);
}

@fragment
fn fs_step(in: FullscreenVertex) -> @location(0) vec2<u32> {
    let pixel = vec2<i32>(in.clip.xy);
    let size = vec2<i32>(textureDimensions(source));
    var best = vec2<u32>(NO_SEED);
    var best_d2 = 0x7fffffff;
    for (var k = 0; k < 9; k++) {
        let at = pixel + step.offset * vec2<i32>(k % 3 - 1, k / 3 - 1);
        let inside = all(at >= vec2<i32>(0)) & all(at < size);
        let seed = textureLoad(source, clamp(at, vec2<i32>(0), size - 1), 0).xy;
        let d = vec2<i32>(seed) - pixel;
        let d2 = d.x * d.x + d.y * d.y;
        let nearer = inside & (seed.x != NO_SEED) & (d2 < best_d2);
        best = select(best, seed, nearer);
        best_d2 = select(best_d2, d2, nearer);
    }
    return best;
}

// The `jfa` view: the field as a picture. Seeds white; elsewhere bands 8 px wide whose brightness
// falls with the distance to the nearest seed (over 256 px); black where no seed was in reach.
@fragment
fn fs_show(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    let seed = textureLoad(source, pixel, 0).xy;
    let d = distance(vec2<f32>(seed), vec2<f32>(pixel));
    let band = select(0.55, 1.0, (u32(d / 8.0) & 1u) == 0u);
    let fade = 1.0 - clamp(d / 256.0, 0.0, 1.0);
    let far = vec3<f32>(0.1, 0.2, 0.9);
    let near = vec3<f32>(1.0, 0.55, 0.1);
    let shade = mix(far, near, fade) * band;
    let c = select(shade, vec3<f32>(1.0), d < 0.5);
    return vec4<f32>(select(c, vec3<f32>(0.0), seed.x == NO_SEED), 1.0);
}
