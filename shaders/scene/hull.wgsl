// The inverted hull: each outlined object's back faces drawn once more, pushed out along the
// welded smooth normals, in the material's outline colour. Where the pushed shell sticks out past
// the object it is the outline; elsewhere the object's own depth hides it.
// Screen space: the push is `width` pixels in the direction the normal points on screen (exact at
// the silhouette, where the normal lies in the screen plane). World space: `width` scene units
// along the normal, so the line thins with distance. Between the outline's near and far distances
// the width falls to `min_scale` of itself; a vertex colour channel scales it too.
// Mirrors: src/render/hull_pass.rs.

#import toonbox::frame::Frame
#import toonbox::scene::{Material, Object}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(1) @binding(0) var<uniform> material: Material;
@group(2) @binding(0) var<uniform> object: Object;

// The `hull` view: each hull in false colour by its width's scale (black: full width, orange: thin)
// instead of its outline colour.
override HEAT: bool = false;

struct VertexInput {
    @location(0) position: vec3<f32>,
    // xyz: the welded, angle-weighted smooth normal
    @location(4) smooth_normal: vec4<f32>,
    // rgb: the vertex colour (white when the mesh has none)
    @location(5) color: vec4<f32>,
};

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    // The width's scale at this vertex (distance fall-off times the vertex colour).
    @location(0) scale: f32,
};

// The width's factor at `distance` from the eye: 1 up to near, min scale from far on.
fn distance_scale(distance: f32) -> f32 {
    let shape = material.outline_shape;
    let t = clamp((distance - shape.y) / max(shape.z - shape.y, 1e-6), 0.0, 1.0);
    return mix(1.0, shape.w, t);
}

@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
    let world = object.model * vec4<f32>(in.position, 1.0);
    let n = normalize((object.normal_matrix * vec4<f32>(in.smooth_normal.xyz, 0.0)).xyz);
    let channel = material.outline_channel.rgb;
    let from_color = dot(in.color.rgb, channel) + 1.0 - (channel.r + channel.g + channel.b);
    let scale = distance_scale(distance(world.xyz, frame.eye.xyz)) * from_color;
    let width = material.outline.w * scale;

    // World space: move the vertex itself.
    let pushed = frame.view_proj * vec4<f32>(world.xyz + n * width, 1.0);
    // Screen space: the direction the normal points on screen is the derivative of the vertex's
    // normalised device position along it; move `width` pixels that way.
    var clip = frame.view_proj * world;
    let along = frame.view_proj * vec4<f32>(n, 0.0);
    let towards = (along.xy * clip.w - clip.xy * along.w) * frame.viewport.xy;
    let length_px = length(towards);
    let direction = select(vec2<f32>(0.0), towards / length_px, length_px > 1e-12);
    clip = vec4<f32>(clip.xy + direction * width * 2.0 * frame.viewport.zw * clip.w, clip.zw);

    var out: VertexOutput;
    out.clip = select(clip, pushed, material.outline_shape.x > 0.5);
    out.scale = scale;
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    if HEAT {
        let thin = vec3<f32>(1.0, 0.35, 0.0);
        return vec4<f32>(mix(thin, vec3<f32>(0.0), clamp(in.scale, 0.0, 1.0)), 1.0);
    }
    return vec4<f32>(material.outline.rgb, 1.0);
}
