// The hair shadow (lilToon's FakeShadow): on the objects whose material receives it, a pixel is
// darkened where a caster (hair) lies `width` pixels from it toward the first directional light
// on the screen, nearer the camera than the pixel. A screen-space pass over the scene's id target
// (object id and linear depth), multiplied into the lit colour (blend: colour × destination).
// Mirrors: src/render/hair_shadow_pass.rs (HairObject).

#import toonbox::frame::Frame
#import toonbox::scene::Lights
#import toonbox::fullscreen::{FullscreenVertex, fullscreen_vertex}

// Per object (by id − 1): flags x 1 when it casts, y 1 when it receives, z the receiver's width in
// pixels; color: what the shadow multiplies (linear).
struct HairObject { flags: vec4<f32>, color: vec4<f32> };

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> lights: Lights;
@group(1) @binding(0) var ids: texture_2d<u32>;
@group(1) @binding(1) var<storage, read> objects: array<HairObject>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(ids));
    let here = textureLoad(ids, vec2<i32>(in.clip.xy), 0);
    let count = arrayLength(&objects);
    var multiply = vec3<f32>(1.0);
    if here.x > 0u && here.x <= count && frame.counts.x > 0u {
        let receiver = objects[here.x - 1u];
        // The direction toward the light, on the screen (pixels: y down).
        let toward = frame.view_proj * vec4<f32>(-lights.directional[0].direction.xyz, 0.0);
        let screen = vec2<f32>(toward.x, -toward.y) * frame.viewport.xy;
        let length_px = length(screen);
        if receiver.flags.y > 0.5 && length_px > 1e-4 {
            let at = in.clip.xy + screen / length_px * receiver.flags.z;
            let there = textureLoad(ids, clamp(vec2<i32>(at), vec2<i32>(0), size - 1), 0);
            let caster = there.x > 0u && there.x <= count && objects[max(there.x, 1u) - 1u].flags.x > 0.5;
            let in_front = bitcast<f32>(there.z) < bitcast<f32>(here.z);
            if caster && in_front && there.x != here.x {
                multiply = receiver.color.rgb;
            }
        }
    }
    return vec4<f32>(multiply, 1.0);
}
