// The jump flood (Rong & Tan 2006; Ben Golus, "The Quest for Very Wide Outlines"): every pixel
// ends up knowing the nearest seed pixel, in log2(reach) full-screen steps whatever the reach.
// fs_seed: pixels of the seeded objects hold their own position, the rest NO_SEED. fs_step: each
// pixel looks at itself and its 8 neighbours `offset` pixels away and keeps the nearest seed any
// of them knows; offsets halve from step to step down to 1. Large offsets run on a half-resolution
// field (`scale` 2: each texel stands for 2×2 pixels, positions stay full-resolution): fs_down
// brings the seeded field down, fs_up back (each pixel keeps the nearer of its own seed and its
// coarse texel's), and the last steps at full resolution make every pixel exact again.
// A seed is stored packed in one u32, x | y << 16 (NO_SEED: none). Each step is a fragment entry
// point (fs_*) and, where the adapter has compute and storage textures, a compute one (cs_*)
// writing `output`: the same function of the pixel either way.
// Mirrors: src/render/flood_pass.rs.

#import toonbox::fullscreen::{FullscreenVertex, fullscreen_vertex}

struct Step {
    // This step's neighbour distance in pixels (fs_step).
    offset: i32,
    // Seed only objects of this outline group; 0: every object (fs_seed).
    group: u32,
    // Full-resolution pixels per texel of the field drawn (1, or 2 at half resolution).
    scale: u32,
    _pad: u32,
};

@group(0) @binding(0) var ids: texture_2d<u32>;
// Per object id, row 1: its outline group (f32 bits, in x).
@group(0) @binding(1) var objects: texture_2d<u32>;
// The previous step's field.
@group(0) @binding(2) var source: texture_2d<u32>;
@group(0) @binding(3) var<uniform> step: Step;
// The half-resolution field (fs_up).
@group(0) @binding(4) var coarse: texture_2d<u32>;
// The field a compute step writes (cs_*; the fragment steps draw into it instead).
@group(0) @binding(5) var output: texture_storage_2d<r32uint, write>;

const NO_SEED: u32 = 0xffffu;

fn pack(seed: vec2<u32>) -> u32 {
    return (seed.x & 0xffffu) | (seed.y << 16u);
}

fn unpack(packed: u32) -> vec2<u32> {
    return vec2<u32>(packed & 0xffffu, packed >> 16u);
}

fn load_seed(field: texture_2d<u32>, at: vec2<i32>) -> vec2<u32> {
    return unpack(textureLoad(field, at, 0).x);
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

// Squared distance from `here` (full-resolution pixel coordinates) to `seed`'s centre; huge for
// NO_SEED.
fn distance2(seed: vec2<u32>, here: vec2<f32>) -> f32 {
    let d = vec2<f32>(seed) + 0.5 - here;
    return select(dot(d, d), 3.0e38, seed.x == NO_SEED);
}

// The seed pass: a seeded object's pixel holds itself.
fn seed_at(pixel: vec2<i32>) -> vec2<u32> {
    let id = textureLoad(ids, pixel, 0).r;
    let size = textureDimensions(objects);
    let group = u32(bitcast<f32>(textureLoad(objects, vec2<u32>(min(id, size.x - 1u), 1u), 0).x));
    let seeded = (id != 0u) & (id < size.x) & ((step.group == 0u) | (group == step.group));
    return select(vec2<u32>(NO_SEED), vec2<u32>(pixel), seeded);
}

// One flood step at `pixel` of a field of `step.scale` pixels per texel.
fn step_at(pixel: vec2<i32>) -> vec2<u32> {
    let size = vec2<i32>(textureDimensions(source));
    // This texel's centre in full-resolution pixels.
    let here = (vec2<f32>(pixel) + 0.5) * f32(step.scale);
    var best = vec2<u32>(NO_SEED);
    var best_d2 = 3.0e38;
    for (var k = 0; k < 9; k++) {
        // A neighbour past the border reads the border texel: a real seed (or none), so it can
        // only offer a candidate that is really there.
        let at = clamp(pixel + step.offset * vec2<i32>(k % 3 - 1, k / 3 - 1), vec2<i32>(0), size - 1);
        let seed = load_seed(source, at);
        let d2 = distance2(seed, here);
        best = select(best, seed, d2 < best_d2);
        best_d2 = min(d2, best_d2);
    }
    return best;
}

// Half-resolution texel ← one of its 2×2 pixels' seeds: the outermost, the one farthest out
// along the way the seeds thin out around the block (its 4×4 neighbourhood's empty side). All
// four pixel centres are as near the texel's centre, and a far pixel must find the boundary
// pixel, not one a pixel inside it: picking the first of equals cost wide rings up to a pixel.
fn down_at(texel: vec2<i32>) -> vec2<u32> {
    let size = vec2<i32>(textureDimensions(source));
    let base = 2 * texel;
    let centre = vec2<f32>(base) + 1.0;
    var occupied = vec2<f32>(0.0);
    var count = 0.0;
    for (var k = 0; k < 16; k++) {
        let at = clamp(base + vec2<i32>(k % 4 - 1, k / 4 - 1), vec2<i32>(0), size - 1);
        let seeded = load_seed(source, at).x != NO_SEED;
        occupied += select(vec2<f32>(0.0), vec2<f32>(at) + 0.5, seeded);
        count += select(0.0, 1.0, seeded);
    }
    let outward = centre - occupied / max(count, 1.0);
    var best = vec2<u32>(NO_SEED);
    var best_score = -3.0e38;
    for (var k = 0; k < 4; k++) {
        let at = min(base + vec2<i32>(k % 2, k / 2), size - 1);
        let seed = load_seed(source, at);
        let score = select(dot(vec2<f32>(seed) + 0.5 - centre, outward), -3.0e38, seed.x == NO_SEED);
        best = select(best, seed, score > best_score);
        best_score = max(score, best_score);
    }
    return best;
}

// Full-resolution pixel ← the nearer of its own seed (`source`, the seeded field) and its
// half-resolution texel's.
fn up_at(pixel: vec2<i32>) -> vec2<u32> {
    let here = vec2<f32>(pixel) + 0.5;
    let own = load_seed(source, pixel);
    let half = min(pixel / 2, vec2<i32>(textureDimensions(coarse)) - 1);
    let flooded = load_seed(coarse, half);
    return select(own, flooded, distance2(flooded, here) < distance2(own, here));
}

@fragment
fn fs_seed(in: FullscreenVertex) -> @location(0) u32 {
    return pack(seed_at(vec2<i32>(in.clip.xy)));
}

@fragment
fn fs_step(in: FullscreenVertex) -> @location(0) u32 {
    return pack(step_at(vec2<i32>(in.clip.xy)));
}

@fragment
fn fs_down(in: FullscreenVertex) -> @location(0) u32 {
    return pack(down_at(vec2<i32>(in.clip.xy)));
}

@fragment
fn fs_up(in: FullscreenVertex) -> @location(0) u32 {
    return pack(up_at(vec2<i32>(in.clip.xy)));
}

// The compute steps: one thread per texel of `output`.
fn inside(id: vec3<u32>) -> bool {
    return all(id.xy < textureDimensions(output));
}

@compute @workgroup_size(8, 8)
fn cs_seed(@builtin(global_invocation_id) id: vec3<u32>) {
    if inside(id) {
        textureStore(output, id.xy, vec4<u32>(pack(seed_at(vec2<i32>(id.xy))), 0u, 0u, 0u));
    }
}

@compute @workgroup_size(8, 8)
fn cs_step(@builtin(global_invocation_id) id: vec3<u32>) {
    if inside(id) {
        textureStore(output, id.xy, vec4<u32>(pack(step_at(vec2<i32>(id.xy))), 0u, 0u, 0u));
    }
}

@compute @workgroup_size(8, 8)
fn cs_down(@builtin(global_invocation_id) id: vec3<u32>) {
    if inside(id) {
        textureStore(output, id.xy, vec4<u32>(pack(down_at(vec2<i32>(id.xy))), 0u, 0u, 0u));
    }
}

@compute @workgroup_size(8, 8)
fn cs_up(@builtin(global_invocation_id) id: vec3<u32>) {
    if inside(id) {
        textureStore(output, id.xy, vec4<u32>(pack(up_at(vec2<i32>(id.xy))), 0u, 0u, 0u));
    }
}

// The `jfa` view: the field as a picture. Seeds white; elsewhere bands 8 px wide whose brightness
// falls with the distance to the nearest seed (over 256 px); black where no seed was in reach.
@fragment
fn fs_show(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    let seed = load_seed(source, pixel);
    let d = distance(vec2<f32>(seed), vec2<f32>(pixel));
    let band = select(0.55, 1.0, (u32(d / 8.0) & 1u) == 0u);
    let fade = 1.0 - clamp(d / 256.0, 0.0, 1.0);
    let far = vec3<f32>(0.1, 0.2, 0.9);
    let near = vec3<f32>(1.0, 0.55, 0.1);
    let shade = mix(far, near, fade) * band;
    let c = select(shade, vec3<f32>(1.0), d < 0.5);
    return vec4<f32>(select(c, vec3<f32>(0.0), seed.x == NO_SEED), 1.0);
}
