// Present: a full-screen copy of one texture into another. `fs_copy` copies as is (also the
// benchmark's fullscreen-copy floor); `fs_encode_srgb` writes sRGB-encoded values into a linear
// 8-bit target, which is what egui expects of the textures it shows.
// Mirrors: src/render/present_pass.rs.

@group(0) @binding(0) var source: texture_2d<f32>;
@group(0) @binding(1) var source_sampler: sampler;

#import toonbox::fullscreen::{FullscreenVertex, fullscreen_vertex}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_copy(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return textureSampleLevel(source, source_sampler, in.uv, 0.0);
}

fn encode(c: vec3<f32>) -> vec3<f32> {
    let low = c * 12.92;
    let high = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(high, low, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_encode_srgb(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let c = textureSampleLevel(source, source_sampler, in.uv, 0.0);
    return vec4<f32>(encode(clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(1.0))), c.a);
}
