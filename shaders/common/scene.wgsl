// The per-material and per-object uniforms of the passes that draw the scene's objects (the toon
// shader and the inverted hull), and the lights uniform (the toon shader, the light gizmos).
// Include with `#import toonbox::scene::{Material, Object}` or `{Lights, ...}`.
// Mirrors: src/render/uniforms.rs (MaterialUniform, ObjectUniform, LightsUniform).
#define_import_path toonbox::scene

struct Material {
    // rgb: linear albedo colour; w: 1 when an albedo texture multiplies it
    albedo: vec4<f32>,
    // ka, kd, ks, shininess n
    coeffs: vec4<f32>,
    // diffuse ramp row, specular ramp row, rim ramp row
    ramps: vec4<u32>,
    // shading shift, specular shift, feather, rim on (1) or off (0)
    shading: vec4<f32>,
    // rim colour (linear), rim power
    rim: vec4<f32>,
    // rim width, rim mask (0 none, 1 toward the light, 2 up)
    rim_shape: vec4<f32>,
    // Per ramp (diffuse, specular, rim): rows, second axis (0 none, 1 depth, 2 facing), near, far
    axes: array<vec4<f32>, 3>,
    // The inverted hull's (shaders/scene/hull.wgsl): colour and width; space, near, far,
    // min scale; the vertex-colour channel that scales the width
    outline: vec4<f32>,
    outline_shape: vec4<f32>,
    outline_channel: vec4<f32>,
    // Hatching: tones (0 none), spacing (px or object units), stroke width (share of the spacing),
    // ink; x of hatch_space: 0 screen, 1 object
    hatching: vec4<f32>,
    hatch_space: vec4<f32>,
    // Whether the light's colour tints the base (diffuse outside the ramp's first band), the
    // shade (inside it), the highlight and the rim: 1 or 0
    light_tint: vec4<f32>,
    // MatCap: linear colour, strength; x of matcap_blend: 0 none, 1 add, 2 multiply, 3 mix
    matcap: vec4<f32>,
    matcap_blend: vec4<f32>,
    // Face shadow: the head's forward axis (object space) and 1 when on; its right axis and the
    // edge's feather (threshold units)
    face_forward: vec4<f32>,
    face_right: vec4<f32>,
};

struct Object {
    model: mat4x4<f32>,
    normal_matrix: mat4x4<f32>,
    // x: normal mapping on for this object, y: object id, z: receives shadows
    flags: vec4<u32>,
    // Bit i of x, y, z: directional, point, spot light i lights this object (`lit`), and its
    // shadow falls on it (`shadowed`): light and shadow linking
    lit: vec4<u32>,
    shadowed: vec4<u32>,
};

// The scene frame group's lights (binding 1).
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
