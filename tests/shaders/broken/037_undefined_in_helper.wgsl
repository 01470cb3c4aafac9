// expect: shaders/scene/toon.wgsl:46:12 no definition in scope
#import toonbox::frame::Frame

struct Object {
    model: mat4x4<f32>,
    normal_matrix: mat4x4<f32>,
    flags: vec4<u32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(2) @binding(0) var<uniform> object: Object;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
};

struct FsOut {
    @location(0) color: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) id: vec4<u32>,
};

@vertex
fn vs_main(in: VsIn) -> VsOut {
    var out: VsOut;
    out.clip = frame.view_proj * object.model * vec4<f32>(in.position, 1.0);
    out.normal = in.normal;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> FsOut {
    var out: FsOut;
    let n = normalize(in.normal);
    out.color = vec4<f32>(n * 0.5 + 0.5, 1.0);
    out.normal = vec4<f32>(n, 1.0);
    return out;
}

fn helper() -> f32 {
    return missing_value;
}
