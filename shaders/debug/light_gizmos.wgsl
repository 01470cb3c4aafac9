// Light gizmos: where the scene's point and spot lights are, drawn over the frame as flat toon
// markers (a disc for a point light, a ring for a spot light, in the light's colour with a dark
// outline), a fixed size in pixels and never hidden by geometry. One instance per light, six
// vertices each; nothing but the scene's frame group (camera and lights) is read.
// Mirrors: src/render/light_gizmo_pass.rs (RADIUS_PX); the lights are `toonbox::scene::Lights`.

#import toonbox::frame::Frame
#import toonbox::scene::Lights

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> lights: Lights;

// The marker's radius in pixels, and its outline's width.
const RADIUS_PX: f32 = 9.0;
const OUTLINE_PX: f32 = 2.0;

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    // The pixel's offset from the marker's centre, in pixels.
    @location(0) offset: vec2<f32>,
    @location(1) @interpolate(flat) color: vec3<f32>,
    // 0: a point light (disc), 1: a spot light (ring).
    @location(2) @interpolate(flat) kind: u32,
};

@vertex
fn vs_main(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> VertexOutput {
    let points = frame.counts.y;
    var position: vec3<f32>;
    var color: vec3<f32>;
    var kind = 0u;
    if i < points {
        position = lights.point[i].position.xyz;
        color = lights.point[i].color.rgb;
    } else {
        position = lights.spot[i - points].position.xyz;
        color = lights.spot[i - points].color.rgb;
        kind = 1u;
    }
    // Two triangles covering the marker's square.
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let corner = corners[v % 6u];
    let centre = frame.view_proj * vec4<f32>(position, 1.0);
    var out: VertexOutput;
    out.offset = corner * RADIUS_PX;
    // The light's hue at full brightness (an intensity of 30 and of 0.3 look alike).
    out.color = color / max(max(color.r, max(color.g, color.b)), 1e-4);
    out.kind = kind;
    if centre.w <= 1e-4 {
        // Behind the camera: no marker.
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
        return out;
    }
    let ndc = centre.xy / centre.w + corner * RADIUS_PX * 2.0 * frame.viewport.zw;
    // Depth 0: over everything the scene drew.
    out.clip = vec4<f32>(ndc, 0.0, 1.0);
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    let r = length(in.offset);
    if r > RADIUS_PX {
        discard;
    }
    let inner = RADIUS_PX - OUTLINE_PX;
    // A spot light's ring is hollow inside its inner outline.
    if in.kind == 1u && r < inner - 3.0 - OUTLINE_PX {
        discard;
    }
    let outline = r > inner || (in.kind == 1u && r < inner - 3.0);
    if outline {
        return vec4<f32>(0.02, 0.02, 0.03, 1.0);
    }
    return vec4<f32>(in.color, 1.0);
}
