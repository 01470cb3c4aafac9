// What every post pass sees (group 0, fixed by the post pass contract), and helpers.
// Include with e.g. `#import toonbox::post::{previous, post_sampler, load_previous}`.
// Mirrors: src/render/post_chain.rs (the bind group), src/shader/contract.rs (POST).
#define_import_path toonbox::post

#import toonbox::frame::Frame

@group(0) @binding(0) var<uniform> frame: Frame;
// The previous pass's output (the lit scene for the first pass).
@group(0) @binding(1) var previous: texture_2d<f32>;
// The lit scene, whatever ran before.
@group(0) @binding(2) var scene_color: texture_2d<f32>;
// The 0..1 depth buffer (read with textureLoad; it cannot be filtered).
@group(0) @binding(3) var scene_depth: texture_2d<f32>;
// View-space normals in xyz (w = 0 on the background).
@group(0) @binding(4) var scene_normal: texture_2d<f32>;
// Object ids, 1-based; 0 is the background.
@group(0) @binding(5) var scene_id: texture_2d<u32>;
// Linear filtering, clamp to edge.
@group(0) @binding(6) var post_sampler: sampler;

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

// Linear view-space depth from the 0..1 depth buffer: n·f / (f − d·(f − n)).
fn linear_depth(p: vec2<f32>) -> f32 {
    let d = textureLoad(scene_depth, clamp_pixel(p), 0).r;
    let n = frame.depth_range.x;
    let f = frame.depth_range.y;
    return n * f / (f - d * (f - n));
}

fn luma(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.2126, 0.7152, 0.0722));
}
