// What every post pass sees (group 0, fixed by the post pass contract), and helpers.
// Include with e.g. `#import toonbox::post::{previous, post_sampler, load_previous}`.
// Mirrors: src/render/post_chain.rs (the bind group), src/shader/contract.rs (POST).
#define_import_path toonbox::post

#import toonbox::frame::{Frame, linear_depth_of}

@group(0) @binding(0) var<uniform> frame: Frame;
// The previous pass's output (the lit scene for the first pass).
@group(0) @binding(1) var previous: texture_2d<f32>;
// The lit scene, whatever ran before.
@group(0) @binding(2) var scene_color: texture_2d<f32>;
// The 0..1 depth buffer (read with textureLoad; it cannot be filtered).
@group(0) @binding(3) var scene_depth: texture_2d<f32>;
// View-space normals in xyz (w = 0 on the background).
@group(0) @binding(4) var scene_normal: texture_2d<f32>;
// Object ids in x, 1-based; 0 is the background. y, z, w hold what an edge detector needs beside
// the id, so that one load returns all of it: read them with `load_surface`.
@group(0) @binding(5) var scene_id: texture_2d<u32>;
// Linear filtering, clamp to edge.
@group(0) @binding(6) var post_sampler: sampler;
// The jump-flood field: each pixel's nearest seed pixel, packed x | y << 16 (x = NO_SEED: none; read
// it with `load_flood`). A pass that reads it
// has it flooded, before it runs, from the objects of its `group` parameter (0: every object) as
// far as its `width` + `softness` parameters (in pixels) reach.
@group(0) @binding(7) var scene_flood: texture_2d<u32>;
// Per object id (x), two rows (y) of four f32 bit patterns: row 0 its material's line colour
// (linear rgb) and width in pixels (0: the material has no line of its own); row 1 its outline
// group.
@group(0) @binding(8) var scene_objects: texture_2d<u32>;

const NO_SEED: u32 = 0xffffu;

// The frame's size in pixels (the scene's buffers; `previous` may be smaller, e.g. the 1×1
// white input of the edges view).
fn target_size() -> vec2<f32> {
    return vec2<f32>(textureDimensions(scene_color));
}

fn clamp_pixel(p: vec2<f32>) -> vec2<i32> {
    return clamp(vec2<i32>(floor(p)), vec2<i32>(0), vec2<i32>(target_size()) - 1);
}

// The previous output at this fragment's own pixel (`in.clip.xy`): one unclamped load, the
// cheapest read for single-tap passes.
fn previous_here(frag: vec2<f32>) -> vec4<f32> {
    return textureLoad(previous, vec2<i32>(frag), 0);
}

// Colours and scene buffers at a pixel position (in pixels, clamped to the image).
fn load_previous(p: vec2<f32>) -> vec4<f32> {
    return textureLoad(previous, clamp_pixel(p), 0);
}

fn load_scene(p: vec2<f32>) -> vec4<f32> {
    return textureLoad(scene_color, clamp_pixel(p), 0);
}

fn load_normal(p: vec2<f32>) -> vec4<f32> {
    return textureLoad(scene_normal, clamp_pixel(p), 0);
}

fn load_id(p: vec2<f32>) -> u32 {
    return textureLoad(scene_id, clamp_pixel(p), 0).r;
}

// Everything the scene pass wrote at a pixel that an edge detector compares, from one load.
struct Surface {
    // The object's id (0: the background).
    id: u32,
    // The view-space normal (unit length to about 0.2%; 0 on the background).
    normal: vec3<f32>,
    // Linear view-space depth, as `linear_depth` computes it (the far plane on the background).
    depth: f32,
    // The object's material line: rgb colour (linear), w its width in pixels (0: none of its own).
    line: vec4<f32>,
};

fn load_surface(p: vec2<f32>) -> Surface {
    let s = textureLoad(scene_id, clamp_pixel(p), 0);
    let background = s.x == 0u;
    // Three unorm10 components of n * 0.5 + 0.5 (toon.wgsl's `pack_surface`).
    let n10 = vec3<u32>(s.y, s.y >> 10u, s.y >> 20u) & vec3<u32>(1023u);
    let n = (vec3<f32>(n10) * (2.0 / 1023.0) - 1.0) * select(1.0, 0.0, background);
    let line = unpack4x8unorm(s.w);
    return Surface(
        s.x,
        n,
        select(bitcast<f32>(s.z), frame.depth_range.y, background),
        vec4<f32>(line.rgb, line.a * (255.0 / 16.0)),
    );
}

// Linear view-space depth from the 0..1 depth buffer: n·f / (f − d·(f − n)).
fn linear_depth(p: vec2<f32>) -> f32 {
    return linear_depth_of(frame.depth_range, textureLoad(scene_depth, clamp_pixel(p), 0).r);
}

// The nearest seed pixel's centre to `p` and the distance to it (in pixels); a distance of
// 1e9 where no seed was found within the flood's reach.
fn load_flood(p: vec2<f32>) -> vec3<f32> {
    let packed = textureLoad(scene_flood, clamp_pixel(p), 0).x;
    let seed = vec2<u32>(packed & 0xffffu, packed >> 16u);
    let centre = vec2<f32>(seed) + 0.5;
    let found = seed.x != NO_SEED;
    return vec3<f32>(centre, select(1e9, distance(centre, floor(p) + 0.5), found));
}

// Object `id`'s material line: rgb colour (linear), a width in pixels (0: none of its own).
fn object_line(id: u32) -> vec4<f32> {
    let size = textureDimensions(scene_objects);
    let line = textureLoad(scene_objects, vec2<u32>(min(id, size.x - 1u), 0u), 0);
    return select(vec4<f32>(0.0), bitcast<vec4<f32>>(line), id < size.x);
}

fn luma(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.2126, 0.7152, 0.0722));
}
