// The scene pass: the reference's ramp lighting (ambient + directional + point + spot, each clamped
// and looked up in a 1D shade ramp, then summed), normal mapping, and the debug views.
// Writes lit colour to target 0 and the view-space normal to target 1.
// Mirrors: src/render/uniforms.rs (FrameUniforms, LightsUniform, MaterialUniform, ObjectUniform).

#import toonbox::frame::Frame


struct DirLight { direction: vec4<f32>, color: vec4<f32> };
struct PointLight { position: vec4<f32>, color: vec4<f32>, atten: vec4<f32> };
// direction.w: cos(cone half-angle); atten.w: spot exponent p
struct SpotLight { position: vec4<f32>, direction: vec4<f32>, color: vec4<f32>, atten: vec4<f32> };

struct Lights {
    ambient: vec4<f32>,
    directional: array<DirLight, 8>,
    point: array<PointLight, 16>,
    spot: array<SpotLight, 16>,
};

struct Material {
    // rgb: linear albedo colour; w: 1 when an albedo texture multiplies it
    albedo: vec4<f32>,
    // ka, kd, ks, shininess n
    coeffs: vec4<f32>,
    // diffuse ramp row, specular ramp row
    ramps: vec4<u32>,
};

struct Object {
    model: mat4x4<f32>,
    normal_matrix: mat4x4<f32>,
    // x: normal mapping on for this object, y: object id
    flags: vec4<u32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> lights: Lights;
@group(0) @binding(2) var ramp_atlas: texture_2d<f32>;
@group(0) @binding(3) var ramp_sampler: sampler;
@group(0) @binding(4) var material_sampler: sampler;
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var albedo_map: texture_2d<f32>;
@group(1) @binding(2) var normal_map: texture_2d<f32>;
@group(2) @binding(0) var<uniform> object: Object;

const NO_RAMP: u32 = 0xffffffffu;
const MODE_ALL: u32 = 0u;
const MODE_AMBIENT: u32 = 1u;
const MODE_DIRECTIONAL: u32 = 2u;
const MODE_POINT: u32 = 3u;
const MODE_SPOT: u32 = 4u;
const MODE_ALBEDO: u32 = 5u;
const MODE_NORMALS: u32 = 6u;
const MODE_DEPTH: u32 = 7u;
const MODE_IDS: u32 = 8u;
const MODE_RAMP_COORDS: u32 = 9u;

// A distinct colour per object id (a hash of the id), in linear RGB.
fn id_color(id: u32) -> vec3<f32> {
    let h = id * 2654435761u;
    let c = vec3<f32>(f32(h & 255u), f32((h >> 8u) & 255u), f32((h >> 16u) & 255u)) / 255.0;
    return pow(0.25 + 0.75 * c, vec3<f32>(2.2));
}

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) tangent: vec4<f32>,
};

// Control values for the fragment shader's branches and loops, passed as flat varyings rather than
// read from uniforms: lavapipe specialises (re-JITs) shaders on uniform values that steer control
// flow, which cost seconds per frame and leaked memory. x: view mode, y: normal mapping on,
// z/w: point and spot light counts (the directional count rides in the mode's high bits).
struct VertexOutput {
    // Invariant: the depth pre-pass and the shading pass must compute bit-identical depth.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) tangent: vec4<f32>,
    @location(4) @interpolate(flat) control: vec4<u32>,
};

struct FragmentOutput {
    @location(0) color: vec4<f32>,
    @location(1) normal: vec4<f32>,
    // The object's id (1-based; 0 is the background), for outlines between objects.
    @location(2) id: u32,
};

@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
    var out: VertexOutput;
    let world = object.model * vec4<f32>(in.position, 1.0);
    out.clip = frame.view_proj * world;
    out.world = world.xyz;
    out.normal = (object.normal_matrix * vec4<f32>(in.normal, 0.0)).xyz;
    out.uv = in.uv;
    out.tangent = vec4<f32>((object.model * vec4<f32>(in.tangent.xyz, 0.0)).xyz, in.tangent.w);
    let normal_mapping = u32((object.flags.x != 0u) & (frame.mode.y != 0u));
    out.control = vec4<u32>(frame.mode.x | (frame.counts.x << 8u), normal_mapping, frame.counts.y, frame.counts.z);
    return out;
}

// ramp(u): the row's texel at u, clamped; NO_RAMP is the identity.
fn ramp(row: u32, u: f32) -> vec3<f32> {
    let t = clamp(u, 0.0, 1.0);
    let v = (f32(row) + 0.5) / f32(frame.mode.w);
    let texel = textureSampleLevel(ramp_atlas, ramp_sampler, vec2<f32>(t, v), 0.0).rgb;
    return select(texel, vec3<f32>(t), row == NO_RAMP);
}

// One light's Phong terms through the ramps: ramp(clamp(N·L))·Kd·Ic + ramp(clamp((R·V)^n))·Ks·Ic.
fn shade(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>, ic: vec3<f32>, kd: vec3<f32>) -> vec3<f32> {
    let nl = dot(n, l);
    let diffuse = ramp(material.ramps.x, nl) * kd * ic;
    let r = reflect(-l, n);
    let rv = pow(max(dot(r, v), 0.0), material.coeffs.w);
    let specular = select(vec3<f32>(0.0), ramp(material.ramps.y, rv) * material.coeffs.z * ic, nl > 0.0);
    return diffuse + specular;
}

fn attenuation(atten: vec4<f32>, d: f32) -> f32 {
    return 1.0 / max(atten.x + atten.y * d + atten.z * d * d, 1e-4);
}

@fragment
fn fs_main(in: VertexOutput, @builtin(front_facing) front: bool) -> FragmentOutput {
    // Sample in uniform control flow, decide afterwards.
    let albedo_texel = textureSample(albedo_map, material_sampler, in.uv).rgb;
    let normal_texel = textureSample(normal_map, material_sampler, in.uv).xyz;
    let albedo = material.albedo.rgb * select(vec3<f32>(1.0), albedo_texel, material.albedo.w > 0.5);
    var n = normalize(in.normal);
    if !front {
        n = -n;
    }
    if in.control.y != 0u {
        let t = normalize(in.tangent.xyz - n * dot(n, in.tangent.xyz));
        let b = in.tangent.w * cross(n, t);
        let m = normal_texel * 2.0 - 1.0;
        n = normalize(m.x * t + m.y * b + m.z * n);
    }
    let v = normalize(frame.eye.xyz - in.world);
    let mode = in.control.x & 0xffu;
    let kd = albedo * material.coeffs.y;

    var color = vec3<f32>(0.0);
    if mode == MODE_ALL || mode == MODE_AMBIENT {
        color += lights.ambient.rgb * material.coeffs.x * albedo;
    }
    if mode == MODE_ALL || mode == MODE_DIRECTIONAL {
        for (var i = 0u; i < (in.control.x >> 8u); i++) {
            let light = lights.directional[i];
            color += shade(n, normalize(-light.direction.xyz), v, light.color.rgb, kd);
        }
    }
    if mode == MODE_ALL || mode == MODE_POINT {
        for (var i = 0u; i < in.control.z; i++) {
            let light = lights.point[i];
            let to_light = light.position.xyz - in.world;
            let d = length(to_light);
            let ic = ramp(frame.mode.z, attenuation(light.atten, d)) * light.color.rgb;
            color += shade(n, to_light / max(d, 1e-6), v, ic, kd);
        }
    }
    if mode == MODE_ALL || mode == MODE_SPOT {
        for (var i = 0u; i < in.control.w; i++) {
            let light = lights.spot[i];
            let to_light = light.position.xyz - in.world;
            let d = length(to_light);
            let l = to_light / max(d, 1e-6);
            let facing = dot(-normalize(light.direction.xyz), l);
            let inside = facing >= light.direction.w;
            let a = select(0.0, pow(max(facing, 0.0), light.atten.w) * attenuation(light.atten, d), inside);
            let ic = ramp(frame.mode.z, a) * light.color.rgb;
            color += shade(n, l, v, ic, kd);
        }
    }
    let view_normal = normalize((frame.view * vec4<f32>(n, 0.0)).xyz);
    if mode == MODE_ALBEDO {
        color = albedo;
    } else if mode == MODE_NORMALS {
        // Shown as an image: encode -1..1 as 0..1 and undo the sRGB target's encoding.
        color = pow(view_normal * 0.5 + 0.5, vec3<f32>(2.2));
    } else if mode == MODE_DEPTH {
        let dist = -(frame.view * vec4<f32>(in.world, 1.0)).z;
        let near = frame.depth_range.x;
        let far = frame.depth_range.y;
        let d = clamp(log(max(dist, near) / near) / log(far / near), 0.0, 1.0);
        color = vec3<f32>(pow(d, 2.2));
    } else if mode == MODE_IDS {
        color = id_color(object.flags.y);
    } else if mode == MODE_RAMP_COORDS {
        // Each light type's ramp coordinate for its first light: red = directional clamp(N·L),
        // green = point attenuation, blue = spot attenuation (as the ramps see them).
        var coords = vec3<f32>(0.0);
        if (in.control.x >> 8u) > 0u {
            coords.x = clamp(dot(n, normalize(-lights.directional[0].direction.xyz)), 0.0, 1.0);
        }
        if in.control.z > 0u {
            let d = length(lights.point[0].position.xyz - in.world);
            coords.y = clamp(attenuation(lights.point[0].atten, d), 0.0, 1.0);
        }
        if in.control.w > 0u {
            let light = lights.spot[0];
            let to_light = light.position.xyz - in.world;
            let facing = dot(-normalize(light.direction.xyz), normalize(to_light));
            let a = pow(max(facing, 0.0), light.atten.w) * attenuation(light.atten, length(to_light));
            coords.z = clamp(select(0.0, a, facing >= light.direction.w), 0.0, 1.0);
        }
        color = pow(coords, vec3<f32>(2.2));
    }
    var out: FragmentOutput;
    out.color = vec4<f32>(color, 1.0);
    out.normal = vec4<f32>(view_normal, 1.0);
    out.id = object.flags.y;
    return out;
}
