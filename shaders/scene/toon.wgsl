// The scene pass: the reference's ramp lighting (ambient + directional + point + spot, each clamped
// and looked up in a 1D shade ramp, then summed), cast shadows inside the ramp coordinate, a rim
// light, normal mapping, and the debug views.
// Writes lit colour to target 0 and the view-space normal to target 1.
// Mirrors: src/render/uniforms.rs (FrameUniforms, LightsUniform, ShadowsUniform, MaterialUniform,
// ObjectUniform).

#import toonbox::frame::Frame
#import toonbox::frame::linear_depth_of
#import toonbox::scene::{Material, Object, DirLight, PointLight, SpotLight, Lights}

// params: x: the part of the layer the map fills, y: normal-offset bias, z: the array's side,
// w: the layer; tile.xy: the map's corner in its layer (maps smaller than the array share one)
struct ShadowSlice { view_proj: mat4x4<f32>, params: vec4<f32>, tile: vec4<f32> };

struct Shadows {
    // Bit i: light i of the type (x directional, y point, z spot) has a shadow map.
    enabled: vec4<u32>,
    // Bit i: light i's map is read with the PCF filter.
    pcf: vec4<u32>,
    // x: the smallest attenuation the attenuation ramp turns into light: a point or spot light
    // reaches where its attenuation is at least this.
    reach: vec4<f32>,
    // The first slice of each light, four to a vec4 (a point light's six faces follow it).
    directional: array<vec4<u32>, 2>,
    point: array<vec4<u32>, 4>,
    spot: array<vec4<u32>, 4>,
    slices: array<ShadowSlice, 32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> lights: Lights;
@group(0) @binding(2) var ramp_atlas: texture_2d<f32>;
@group(0) @binding(3) var ramp_sampler: sampler;
@group(0) @binding(4) var material_sampler: sampler;
@group(0) @binding(5) var<uniform> shadows: Shadows;
@group(0) @binding(6) var shadow_maps: texture_depth_2d_array;
// A nearest comparison: one texel per lookup, hard edges. (One sampler only: GL binds a texture
// with a single sampler.)
@group(0) @binding(7) var shadow_sampler: sampler_comparison;
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var albedo_map: texture_2d<f32>;
@group(1) @binding(2) var normal_map: texture_2d<f32>;
// The material's MatCap and its mask (white when it has none).
@group(1) @binding(3) var matcap_map: texture_2d<f32>;
@group(1) @binding(4) var matcap_mask: texture_2d<f32>;
// The material's face-shadow threshold map (white when it has none).
@group(1) @binding(5) var face_shadow_map: texture_2d<f32>;
@group(2) @binding(0) var<uniform> object: Object;

// The pixel inspector (fs_probe only): the probed pixel in, its terms out. Per light:
// geometry = (N·L, R·V, attenuation, spot term), coords = (shadow term, diffuse ramp coordinate
// u, specular coordinate, second coordinate v), ramp = the diffuse ramp's value at u (rgb),
// diffuse and specular = the light's two terms (linear rgb).
struct ProbeLight {
    geometry: vec4<f32>,
    coords: vec4<f32>,
    ramp: vec4<f32>,
    diffuse: vec4<f32>,
    specular: vec4<f32>,
};
struct Probe {
    // xy: the pixel to probe (in); z: 1 once a fragment wrote it, w: that object's id (out)
    pixel: vec4<u32>,
    // xyz: world position, w: view depth
    position: vec4<f32>,
    geometric_normal: vec4<f32>,
    mapped_normal: vec4<f32>,
    albedo: vec4<f32>,
    ambient: vec4<f32>,
    rim: vec4<f32>,
    // The lit colour the scene pass wrote (linear; a: its alpha).
    lit: vec4<f32>,
    // Lights probed: directional, point, spot.
    counts: vec4<u32>,
    // Directional lights 0..8, point 8..24, spot 24..40.
    lights: array<ProbeLight, 40>,
    // The face shadow for the first directional light: threshold (0..1 of 180°), the light's
    // angle in degrees, 1 when the map is read mirrored, 1 when the material has one.
    face: vec4<f32>,
};
@group(3) @binding(0) var<storage, read_write> probe: Probe;
// The depth the pre-pass kept (the probe draws without a depth attachment).
@group(3) @binding(1) var probe_depth: texture_2d<f32>;

// Pipeline constants, set per pipeline by the scene pass (each is true unless it says otherwise):
// code behind a false one is compiled out. Software rasterisers run both sides of every `if` under
// a lane mask, so what no pixel of a draw needs must not be in its shader at all.
// SHADOWS: shadows are on and some light casts them; PCF: some light filters its map;
// POINT_SHADOWS / SPOT_SHADOWS: a shadowed point / spot light reaches this object (beyond a light's
// range its ramp gives nothing, shadowed or not, so the lookups are left out);
// FEATHER / RIM / HATCHING / MATCAP / FACE_SHADOW: this draw's material feathers its band edges /
// has a rim light / hatches / has a MatCap / has a face shadow.
override SHADOWS: bool = true;
override PCF: bool = true;
override POINT_SHADOWS: bool = true;
override SPOT_SHADOWS: bool = true;
override FEATHER: bool = true;
override RIM: bool = true;
override HATCHING: bool = true;
override MATCAP: bool = true;
override FACE_SHADOW: bool = true;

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
const MODE_SHADOWS: u32 = 10u;
const MODE_RIM: u32 = 11u;
const RIM_MASK_LIGHT: f32 = 1.0;
const RIM_MASK_UP: f32 = 2.0;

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
    // The albedo tint: a glTF model's vertex colour (COLOR_0, linear), else white.
    @location(4) albedo_tint: vec4<f32>,
};

// Control values for the fragment shader's branches and loops, passed as flat varyings rather than
// read from uniforms: lavapipe specialises (re-JITs) shaders on uniform values that steer control
// flow, which cost seconds per frame and leaked memory. x: view mode, y: normal mapping on,
// z/w: point and spot light counts (the directional count rides in the mode's high bits).
// `shadowing`: which lights' shadows this object receives (x: directional bits, y: point, z: spot)
// and, in w, which of all of them filter (PCF) packed 8 | 12 | 12. `shading`: the material's
// feather, rim on, rim mask, and 1 where the light's colour tints the base and the shade apart.
struct VertexOutput {
    // Invariant: the depth pre-pass and the shading pass must compute bit-identical depth.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) tangent: vec4<f32>,
    @location(4) @interpolate(flat) control: vec4<u32>,
    @location(5) @interpolate(flat) shadowing: vec4<u32>,
    @location(6) @interpolate(flat) shading: vec4<f32>,
    // The object's own coordinates (object-space hatching).
    @location(7) local: vec3<f32>,
    @location(8) albedo_tint: vec3<f32>,
    // Bit i of x, y, z: directional, point, spot light i lights this object (light linking).
    @location(9) @interpolate(flat) linked: vec4<u32>,
};

struct FragmentOutput {
    @location(0) color: vec4<f32>,
    @location(1) normal: vec4<f32>,
    // What the post chain's edge detector reads in one load: x the object's id (1-based; 0 is the
    // background), y the view normal (three unorm10 of n * 0.5 + 0.5), z the linear depth (f32 bits),
    // w the material's own line (rgb unorm8, width in 1/16 px; 0: none). See `pack_surface`.
    @location(2) id: vec4<u32>,
};

@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
    var out: VertexOutput;
    let world = object.model * vec4<f32>(in.position, 1.0);
    out.clip = frame.view_proj * world;
    out.local = in.position;
    out.world = world.xyz;
    out.normal = (object.normal_matrix * vec4<f32>(in.normal, 0.0)).xyz;
    out.uv = in.uv;
    out.albedo_tint = in.albedo_tint.rgb;
    out.tangent = vec4<f32>((object.model * vec4<f32>(in.tangent.xyz, 0.0)).xyz, in.tangent.w);
    let normal_mapping = u32((object.flags.x != 0u) & (frame.mode.y != 0u));
    out.control = vec4<u32>(frame.mode.x | (frame.counts.x << 8u), normal_mapping, frame.counts.y, frame.counts.z);
    let receives = select(0u, 0xffffffffu, (object.flags.z != 0u) & (frame.counts.w != 0u));
    let pcf = (shadows.pcf.x & 0xffu) | ((shadows.pcf.y & 0xfffu) << 8u) | ((shadows.pcf.z & 0xfffu) << 20u);
    out.shadowing = vec4<u32>(shadows.enabled.xyz & vec3<u32>(receives) & object.shadowed.xyz, pcf);
    out.linked = object.lit;
    let split_tint = material.light_tint.x != material.light_tint.y;
    out.shading = vec4<f32>(material.shading.z, material.shading.w, material.rim_shape.y, f32(split_tint));
    return out;
}

// ramp(u): the row's texel at u, clamped; NO_RAMP is the identity.
fn ramp(row: u32, u: f32) -> vec3<f32> {
    let t = clamp(u, 0.0, 1.0);
    let v = (f32(row) + 0.5) / f32(frame.mode.w);
    let texel = textureSampleLevel(ramp_atlas, ramp_sampler, vec2<f32>(t, v), 0.0).rgb;
    return select(texel, vec3<f32>(t), row == NO_RAMP);
}

// ramp(u) averaged over [u - feather/2, u + feather/2]: a band edge `feather` wide instead of
// razor-hard (exact for one edge inside the window: the edge is found by bisection).
fn ramp_feathered(row: u32, u: f32, feather: f32) -> vec3<f32> {
    let plain = ramp(row, u);
    var result = plain;
    // One block the FEATHER constant keeps or drops; no early return (llvmpipe's GL driver crashes
    // on one here once the function is inlined into the probe's loops).
    if FEATHER {
        result = feathered(row, u, feather, plain);
    }
    return result;
}

fn feathered(row: u32, u: f32, feather: f32, plain: vec3<f32>) -> vec3<f32> {
    // Straight-line code: early returns and branches in here crash lavapipe's compiler (Mesa 22.3).
    let f = max(feather, 1e-6);
    let a = ramp(row, u - 0.5 * f);
    let b = ramp(row, u + 0.5 * f);
    var lo = u - 0.5 * f;
    var hi = u + 0.5 * f;
    for (var i = 0u; i < 7u; i++) {
        let mid = 0.5 * (lo + hi);
        let below = all(ramp(row, mid) == a);
        lo = select(lo, mid, below);
        hi = select(mid, hi, below);
    }
    let edge = 0.5 * (lo + hi);
    let soft = mix(a, b, clamp((u + 0.5 * f - edge) / f, 0.0, 1.0));
    return select(select(soft, a, all(a == b)), plain, feather <= 0.0);
}

// A 2D ramp's second coordinate (0..1 over its rows) at this pixel: depth between the axis's near
// and far, or n·v; 0 for a 1D ramp.
fn second_coordinate(axis: vec4<f32>, dist: f32, facing: f32) -> f32 {
    let depth = clamp((dist - axis.z) / max(axis.w - axis.z, 1e-6), 0.0, 1.0);
    return select(select(0.0, facing, axis.y == 2.0), depth, axis.y == 1.0);
}

// The atlas row a ramp is read from here: its first row plus the row its second axis picks.
fn ramp_row(first: u32, axis: vec4<f32>, dist: f32, facing: f32) -> u32 {
    let rows = max(axis.x, 1.0);
    let k = u32(min(floor(second_coordinate(axis, dist, facing) * rows), rows - 1.0));
    return select(first + k, first, first == NO_RAMP);
}

// The light's colour where `on` is 1, white where 0 (a term the material's `light_color` keeps
// out of the light's colour: its authored colour comes out as authored).
fn tinted(color: vec3<f32>, on: f32) -> vec3<f32> {
    return select(vec3<f32>(1.0), color, on > 0.5);
}

// One light's Phong terms through the ramps, its shadow term s inside the coordinates:
// ramp(s·clamp(N·L + shift))·Kd·Ic + ramp(s·clamp((R·V)^n + shift))·Ks·Ic, where Ic is the light's
// intensity shape (1, or its attenuation ramp's value) times its colour where the material lets
// the colour tint the term. A shadowed pixel (s = 0) takes each ramp's first band.
// `rows`: the diffuse and specular ramps' rows at this pixel (see `ramp_row`); `split`: the base
// and the shade take the light's colour differently (the first band is then looked up).
// One light's diffuse and specular terms (what `shade` sums; the probe reports them apart).
fn shade_terms(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>, shape: vec3<f32>, color: vec3<f32>, kd: vec3<f32>, s: f32, feather: f32, split: bool, rows: vec2<u32>) -> array<vec3<f32>, 2> {
    return shade_terms_at(lit_coordinate(n, l), n, l, v, shape, color, kd, s, feather, split, rows);
}

// `shade_terms` with the diffuse coordinate before shadow given (`u0`: clamp(N·L + shift), or a
// face shadow's coordinate).
fn shade_terms_at(u0: f32, n: vec3<f32>, l: vec3<f32>, v: vec3<f32>, shape: vec3<f32>, color: vec3<f32>, kd: vec3<f32>, s: f32, feather: f32, split: bool, rows: vec2<u32>) -> array<vec3<f32>, 2> {
    let nl = dot(n, l);
    let u = u0 * s;
    var base_on = material.light_tint.x;
    if split {
        let first_band = all(ramp(rows.x, u) == ramp(rows.x, 0.0));
        base_on = select(material.light_tint.x, material.light_tint.y, first_band);
    }
    let diffuse = ramp_feathered(rows.x, u, feather) * kd * (shape * tinted(color, base_on));
    let r = reflect(-l, n);
    let rv = pow(max(dot(r, v), 0.0), material.coeffs.w);
    let us = clamp(rv + material.shading.y, 0.0, 1.0) * s;
    let highlight = shape * tinted(color, material.light_tint.z);
    let specular = select(vec3<f32>(0.0), ramp_feathered(rows.y, us, feather) * material.coeffs.z * highlight, nl > 0.0);
    return array<vec3<f32>, 2>(diffuse, specular);
}

fn shade(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>, shape: vec3<f32>, color: vec3<f32>, kd: vec3<f32>, s: f32, feather: f32, split: bool, rows: vec2<u32>) -> vec3<f32> {
    let terms = shade_terms(n, l, v, shape, color, kd, s, feather, split, rows);
    return terms[0] + terms[1];
}

// A face shadow at a pixel of mesh coordinates `uv` for a light in direction `l` (toward it):
// x the light's angle around the head (0..1 of 180°: 0 in front), y the map's threshold there
// (read mirrored for a light on the face's left), z 1 when mirrored, w the ramp coordinate
// (0 shade, 1 lit, feathered over the material's width).
fn face_shadow_at(uv: vec2<f32>, l: vec3<f32>) -> vec4<f32> {
    let forward = normalize((object.model * vec4<f32>(material.face_forward.xyz, 0.0)).xyz);
    let right = normalize((object.model * vec4<f32>(material.face_right.xyz, 0.0)).xyz);
    let f = dot(l, forward);
    let r = dot(l, right);
    let angle = atan2(abs(r), f) / 3.14159265;
    let mirrored = r < 0.0;
    let at = vec2<f32>(select(uv.x, 1.0 - uv.x, mirrored), uv.y);
    let threshold = textureSampleLevel(face_shadow_map, material_sampler, at, 0.0).r;
    let w = max(material.face_right.w, 1e-4);
    let u = smoothstep(-w, w, threshold - angle);
    return vec4<f32>(angle, threshold, f32(mirrored), u);
}

// A directional light's diffuse coordinate before shadow: the face shadow's where the material
// has one, else clamp(N·L + shift).
// (FACE_SHADOW is true exactly for the materials with one: no branch here reads a uniform, which
// lavapipe would specialise the shader on per draw.)
fn directional_coordinate(n: vec3<f32>, l: vec3<f32>, uv: vec2<f32>) -> f32 {
    var u = lit_coordinate(n, l);
    if FACE_SHADOW {
        u = face_shadow_at(uv, l).w;
    }
    return u;
}

// The rim's tint: the first directional light's colour where the material lets it tint the rim.
fn rim_tint(directional_count: u32) -> vec3<f32> {
    let color = select(vec3<f32>(1.0), lights.directional[0].color.rgb, directional_count > 0u);
    return tinted(color, material.light_tint.w);
}

// The diffuse ramp coordinate of a light from `l`, before shadow: clamp(N·L + shift).
fn lit_coordinate(n: vec3<f32>, l: vec3<f32>) -> f32 {
    return clamp(dot(n, l) + material.shading.x, 0.0, 1.0);
}

// 1 on a stroke of the family `value = k` (k whole), `width` of the spacing wide, anti-aliased
// over a pixel (by the value's screen derivative).
fn stroke(value: f32, width: f32) -> f32 {
    let d = abs(fract(value + 0.5) - 0.5);
    let aa = max(fwidth(value), 1e-4);
    return 1.0 - smoothstep(0.5 * width - 0.5 * aa, 0.5 * width + 0.5 * aa, d);
}

// How much ink a pixel of lit coordinate `tone` takes: a tonal art map of up to four stroke
// families on the screen (`frag`, pixels) or on the object (`local`), the lightest tone none,
// each darker tone one family more (diagonal; crossing; both again halfway between).
fn hatch_ink(tone: f32, frag: vec2<f32>, local: vec3<f32>) -> f32 {
    let h = material.hatching;
    let tones = max(h.x, 1.0);
    let on_object = material.hatch_space.x > 0.5;
    // Two directions across the screen, or two across the object's diagonal planes.
    let a = select(dot(frag, vec2<f32>(0.7071, 0.7071)), dot(local, vec3<f32>(0.5774, 0.5774, 0.5774)), on_object);
    let b = select(dot(frag, vec2<f32>(0.7071, -0.7071)), dot(local, vec3<f32>(0.7071, 0.0, -0.7071)), on_object);
    let s = max(h.y, 1e-3);
    let families = array<f32, 4>(stroke(a / s, h.z), stroke(b / s, h.z), stroke(a / s + 0.5, h.z), stroke(b / s + 0.5, h.z));
    // Tone level 0 (lightest) .. tones − 1 (darkest); the darkest has all four families, the
    // ones between their share of them.
    let level = clamp(floor((1.0 - tone) * tones), 0.0, tones - 1.0);
    let count = round(level / max(tones - 1.0, 1.0) * 4.0);
    var ink = 0.0;
    for (var k = 0; k < 4; k++) {
        ink = max(ink, families[k] * select(0.0, 1.0, f32(k) < count));
    }
    return ink;
}

// 1 where `world` is lit in shadow slice `slice`, 0 where a caster is nearer the light (between
// for PCF). A point outside the map is lit: nothing there casts.
fn shadow_term(slice: u32, world: vec3<f32>, pcf: bool) -> f32 {
    let s = shadows.slices[slice];
    let clip = s.view_proj * vec4<f32>(world, 1.0);
    let ndc = clip.xyz / clip.w;
    let uv01 = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    let outside = clip.w <= 0.0 || any(uv01 < vec2<f32>(0.0)) || any(uv01 > vec2<f32>(1.0));
    let depth = clamp(ndc.z, 0.0, 1.0);
    let side = s.params.z;
    let layer = u32(s.params.w);
    let uv = s.tile.xy + uv01 * s.params.x;
    var lit = textureSampleCompareLevel(shadow_maps, shadow_sampler, uv, layer, depth);
    if PCF && pcf {
        // The 3×3 texels around it (kept inside the tile), averaged: a soft band edge.
        let t = 1.0 / side;
        let lo = s.tile.xy + vec2<f32>(0.5 * t);
        let hi = s.tile.xy + vec2<f32>(s.params.x - 0.5 * t);
        var sum = 0.0;
        for (var dy = -1; dy <= 1; dy++) {
            for (var dx = -1; dx <= 1; dx++) {
                let at = clamp(uv + vec2<f32>(f32(dx), f32(dy)) * t, lo, hi);
                sum += textureSampleCompareLevel(shadow_maps, shadow_sampler, at, layer, depth);
            }
        }
        lit = sum / 9.0;
    }
    return select(lit, 1.0, outside);
}

// The receiver moved along its surface normal by the light's bias (against acne).
fn biased(slice: u32, world: vec3<f32>, normal: vec3<f32>) -> vec3<f32> {
    return world + normal * shadows.slices[slice].params.y;
}

fn directional_shadow(i: u32, bits: vec4<u32>, world: vec3<f32>, normal: vec3<f32>) -> f32 {
    if !SHADOWS || (bits.x & (1u << i)) == 0u {
        return 1.0;
    }
    let slice = shadows.directional[i / 4u][i % 4u];
    return shadow_term(slice, biased(slice, world, normal), (bits.w & (1u << i)) != 0u);
}

fn spot_shadow(i: u32, bits: vec4<u32>, world: vec3<f32>, normal: vec3<f32>) -> f32 {
    if !SHADOWS || !SPOT_SHADOWS || (bits.z & (1u << i)) == 0u {
        return 1.0;
    }
    let slice = shadows.spot[i / 4u][i % 4u];
    return shadow_term(slice, biased(slice, world, normal), (bits.w & (1u << (20u + i))) != 0u);
}

// A point light's face: the major axis of the direction from the light (+X, -X, +Y, -Y, +Z, -Z).
fn cube_face(d: vec3<f32>) -> u32 {
    let a = abs(d);
    if a.x >= a.y && a.x >= a.z {
        return select(1u, 0u, d.x > 0.0);
    }
    if a.y >= a.z {
        return select(3u, 2u, d.y > 0.0);
    }
    return select(5u, 4u, d.z > 0.0);
}

fn point_shadow(i: u32, bits: vec4<u32>, world: vec3<f32>, normal: vec3<f32>, light: vec3<f32>) -> f32 {
    if !SHADOWS || !POINT_SHADOWS || (bits.y & (1u << i)) == 0u {
        return 1.0;
    }
    let first = shadows.point[i / 4u][i % 4u];
    let p = biased(first, world, normal);
    return shadow_term(first + cube_face(p - light), p, (bits.w & (1u << (8u + i))) != 0u);
}

// The rim coordinate: 0 where n·v ≥ width, rising to 1 at the silhouette, shaped by the power and
// masked toward the first directional light or upward.
fn rim_coordinate(n: vec3<f32>, v: vec3<f32>, mask: f32, directional_count: u32) -> f32 {
    let width = max(material.rim_shape.x, 1e-4);
    let edge = clamp((width - max(dot(n, v), 0.0)) / width, 0.0, 1.0);
    var u = pow(edge, material.rim.w);
    if mask == RIM_MASK_LIGHT {
        let l = select(vec3<f32>(0.0, 1.0, 0.0), normalize(-lights.directional[0].direction.xyz), directional_count > 0u);
        u *= clamp(dot(n, l), 0.0, 1.0);
    } else if mask == RIM_MASK_UP {
        u *= clamp(n.y, 0.0, 1.0);
    }
    return u;
}

// A spot light at `world`: the direction to it, whether `world` is inside its cone, the cone
// term max(−S·L, 0)^p (0 outside) and the attenuation coordinate clamp(cone · 1/(kc + kl·d + kq·d²)).
struct SpotAt {
    l: vec3<f32>,
    inside: bool,
    spot: f32,
    a: f32,
};

fn spot_at(light: SpotLight, world: vec3<f32>) -> SpotAt {
    let to_light = light.position.xyz - world;
    let d = length(to_light);
    var out: SpotAt;
    out.l = to_light / max(d, 1e-6);
    let cone = dot(-normalize(light.direction.xyz), out.l);
    out.inside = cone >= light.direction.w;
    out.spot = select(0.0, pow(max(cone, 0.0), light.atten.w), out.inside);
    out.a = clamp(out.spot * attenuation(light.atten, d), 0.0, 1.0);
    return out;
}

fn attenuation(atten: vec4<f32>, d: f32) -> f32 {
    return 1.0 / max(atten.x + atten.y * d + atten.z * d * d, 1e-4);
}

// What a fragment's lighting starts from: the albedo, the normal before and after normal mapping,
// the direction to the eye, the distance from the camera and n·v (2D ramps' second axes), and the
// diffuse and specular ramp rows they pick.
struct Surface {
    albedo: vec3<f32>,
    n: vec3<f32>,
    geometric: vec3<f32>,
    v: vec3<f32>,
    dist: f32,
    facing: f32,
    rows: vec2<u32>,
};

// The textures are sampled by the caller, in uniform control flow.
fn surface_of(in: VertexOutput, front: bool, albedo_texel: vec3<f32>, normal_texel: vec3<f32>) -> Surface {
    var out: Surface;
    out.albedo = material.albedo.rgb * select(vec3<f32>(1.0), albedo_texel, material.albedo.w > 0.5) * in.albedo_tint;
    var n = normalize(in.normal);
    if !front {
        n = -n;
    }
    // The surface normal before normal mapping: shadow lookups move the receiver along it.
    out.geometric = n;
    if in.control.y != 0u {
        let t = normalize(in.tangent.xyz - n * dot(n, in.tangent.xyz));
        let b = in.tangent.w * cross(n, t);
        let m = normal_texel * 2.0 - 1.0;
        n = normalize(m.x * t + m.y * b + m.z * n);
    }
    out.n = n;
    out.v = normalize(frame.eye.xyz - in.world);
    out.dist = -(frame.view * vec4<f32>(in.world, 1.0)).z;
    out.facing = clamp(dot(n, out.v), 0.0, 1.0);
    out.rows = vec2<u32>(
        ramp_row(material.ramps.x, material.axes[0], out.dist, out.facing),
        ramp_row(material.ramps.y, material.axes[1], out.dist, out.facing),
    );
    return out;
}

@fragment
fn fs_main(in: VertexOutput, @builtin(front_facing) front: bool) -> FragmentOutput {
    // Sample in uniform control flow, decide afterwards.
    let albedo_texel = textureSample(albedo_map, material_sampler, in.uv).rgb;
    let normal_texel = textureSample(normal_map, material_sampler, in.uv).xyz;
    return shade_fragment(in, surface_of(in, front, albedo_texel, normal_texel));
}

// Where the view-space normal `vn` looks up a MatCap: its centre faces the camera, its top is up.
fn matcap_uv(vn: vec3<f32>) -> vec2<f32> {
    return vec2<f32>(vn.x * 0.5 + 0.5, 0.5 - vn.y * 0.5);
}

// The MatCap term at a pixel of view-space normal `vn`: its texel (level 0: the lookup is not in
// uniform control flow) times its colour.
fn matcap_term(vn: vec3<f32>) -> vec3<f32> {
    return textureSampleLevel(matcap_map, material_sampler, matcap_uv(vn), 0.0).rgb * material.matcap.rgb;
}

// `color` with the material's MatCap blended in, by its strength and the mask's red channel at
// `uv`: added, multiplied (toward the term) or mixed (toward the term).
fn with_matcap(color: vec3<f32>, vn: vec3<f32>, uv: vec2<f32>) -> vec3<f32> {
    let term = matcap_term(vn);
    let amount = material.matcap.w * textureSampleLevel(matcap_mask, material_sampler, uv, 0.0).r;
    let blend = material.matcap_blend.x;
    let a = clamp(amount, 0.0, 1.0);
    // Straight-line (no branch on a uniform: lavapipe re-specialises shaders on those).
    let added = color + term * amount;
    let multiplied = color * mix(vec3<f32>(1.0), term, a);
    let mixed = mix(color, term, a);
    return select(select(select(color, mixed, blend == 3.0), multiplied, blend == 2.0), added, blend == 1.0);
}

// The id target's four channels (FragmentOutput::id): `depth` is the 0..1 depth buffer value,
// stored linear (what `linear_depth` in toonbox::post computes from it); `line` is already packed
// (ObjectUniform's flags.w).
fn pack_surface(id: u32, normal: vec3<f32>, depth: f32, line: u32) -> vec4<u32> {
    let n10 = vec3<u32>(round(clamp(normal * 0.5 + 0.5, vec3<f32>(0.0), vec3<f32>(1.0)) * 1023.0));
    let linear = linear_depth_of(frame.depth_range, depth);
    return vec4<u32>(id, n10.x | (n10.y << 10u) | (n10.z << 20u), bitcast<u32>(linear), line);
}

fn shade_fragment(in: VertexOutput, sf: Surface) -> FragmentOutput {
    let albedo = sf.albedo;
    let n = sf.n;
    let surface = sf.geometric;
    let v = sf.v;
    let mode = in.control.x & 0xffu;
    let kd = albedo * material.coeffs.y;
    let feather = in.shading.x;
    let split = in.shading.w > 0.5;
    let bits = in.shadowing;
    let directional_count = in.control.x >> 8u;
    // Each light type's shadow terms, multiplied (the `shadows` view).
    var shadowed = vec3<f32>(1.0);
    // 2D ramps: the distance from the camera and n·v pick their rows.
    let dist = sf.dist;
    let facing = sf.facing;
    let rows = sf.rows;

    var color = vec3<f32>(0.0);
    // The brightest light's diffuse ramp coordinate, shadow and attenuation included (hatching
    // picks its tone by it).
    var tone = 0.0;
    if mode == MODE_ALL || mode == MODE_AMBIENT {
        color += lights.ambient.rgb * material.coeffs.x * albedo;
    }
    if mode == MODE_ALL || mode == MODE_DIRECTIONAL || mode == MODE_SHADOWS {
        for (var i = 0u; i < directional_count; i++) {
            // A light that does not light this object gives it nothing (linking).
            if ((in.linked.x >> i) & 1u) != 0u {
                let light = lights.directional[i];
                let l = normalize(-light.direction.xyz);
                let s = directional_shadow(i, bits, in.world, surface);
                shadowed.x *= s;
                let u0 = directional_coordinate(n, l, in.uv);
                tone = max(tone, s * u0);
                let terms = shade_terms_at(u0, n, l, v, vec3<f32>(1.0), light.color.rgb, kd, s, feather, split, rows);
                color += terms[0] + terms[1];
            }
        }
    }
    if mode == MODE_ALL || mode == MODE_POINT || mode == MODE_SHADOWS {
        for (var i = 0u; i < in.control.z; i++) {
            if ((in.linked.y >> i) & 1u) != 0u {
                let light = lights.point[i];
                let to_light = light.position.xyz - in.world;
                let d = length(to_light);
                // The shadow scales the attenuation coordinate too: the light's own first band.
                let s = point_shadow(i, bits, in.world, surface, light.position.xyz);
                let a = clamp(attenuation(light.atten, d), 0.0, 1.0);
                // The shadows view: only where the light reaches at all.
                shadowed.y *= select(1.0, s, a >= shadows.reach.x);
                let shape = ramp(frame.mode.z, a * s);
                tone = max(tone, a * s * lit_coordinate(n, to_light / max(d, 1e-6)));
                color += shade(n, to_light / max(d, 1e-6), v, shape, light.color.rgb, kd, s, feather, split, rows);
            }
        }
    }
    if mode == MODE_ALL || mode == MODE_SPOT || mode == MODE_SHADOWS {
        for (var i = 0u; i < in.control.w; i++) {
            if ((in.linked.z >> i) & 1u) != 0u {
                let light = lights.spot[i];
                let at = spot_at(light, in.world);
                let l = at.l;
                let a = at.a;
                let inside = at.inside;
                let s = spot_shadow(i, bits, in.world, surface);
                // The shadows view: only where the spot gives light (inside its cone, in reach).
                shadowed.z *= select(1.0, s, inside && a >= shadows.reach.x);
                let shape = ramp(frame.mode.z, a * s);
                tone = max(tone, a * s * lit_coordinate(n, l));
                color += shade(n, l, v, shape, light.color.rgb, kd, s, feather, split, rows);
            }
        }
    }
    var rim = vec3<f32>(0.0);
    if RIM && in.shading.y > 0.0 && (mode == MODE_ALL || mode == MODE_RIM) {
        let u = rim_coordinate(n, v, in.shading.z, directional_count);
        rim = ramp(ramp_row(material.ramps.z, material.axes[2], dist, facing), u) * material.rim.rgb * rim_tint(directional_count);
        color += rim;
    }
    let view_normal = normalize((frame.view * vec4<f32>(n, 0.0)).xyz);
    if MATCAP && (mode == MODE_ALL) {
        color = with_matcap(color, view_normal, in.uv);
    }
    // Hatching, in uniform control flow (its strokes are anti-aliased with derivatives): only the
    // finished views take ink.
    if HATCHING {
        let ink = hatch_ink(tone, in.clip.xy, in.local);
        let finished = (mode == MODE_ALL) & (material.hatching.x > 0.0);
        color = select(color, mix(color, color * material.hatching.w, ink), finished);
    }
    if mode == MODE_SHADOWS {
        // Each light type's shadow term (1 lit, 0 shadowed), multiplied over its lights (in the
        // loops above; point and spot lights only where they reach): red directional, green
        // point, blue spot; white is lit by all.
        color = pow(shadowed, vec3<f32>(2.2));
    } else if mode == MODE_RIM {
        color = rim;
    } else if mode == MODE_ALBEDO {
        color = albedo;
    } else if mode == MODE_NORMALS {
        // Shown as an image: encode -1..1 as 0..1 and undo the sRGB target's encoding.
        color = pow(view_normal * 0.5 + 0.5, vec3<f32>(2.2));
    } else if mode == MODE_DEPTH {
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
            let l = normalize(-lights.directional[0].direction.xyz);
            coords.x = directional_coordinate(n, l, in.uv);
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
    // The ramp-coords view's alpha: the diffuse ramp's second coordinate, scaled to 0..254/255 for
    // a 2D ramp, 1 for a 1D ramp (so alpha < 1 marks a 2D ramp). Every other view is opaque.
    let second = second_coordinate(material.axes[0], dist, facing) * (254.0 / 255.0);
    let alpha = select(1.0, select(1.0, second, material.axes[0].y != 0.0), mode == MODE_RAMP_COORDS);
    var out: FragmentOutput;
    out.color = vec4<f32>(color, alpha);
    out.normal = vec4<f32>(view_normal, 1.0);
    out.id = pack_surface(object.flags.y, view_normal, in.clip.z, object.flags.w);
    return out;
}

// The pixel inspector: the same shading as fs_main (shade_fragment), and at the probed pixel the
// terms of one light (`probe.counts.w`, its slot: directional 0..8, point 8..24, spot 24..40), from
// the same functions, into `probe`; the renderer draws it once per light. (One light per draw, no
// loop: llvmpipe's GL driver miscompiles the feathered ramp lookups inside a loop here.) A shader
// that writes to a buffer runs for fragments the depth test then rejects, so the probe draws
// without one and only the fragment at the depth the frame kept (`probe_depth`) writes.
@fragment
fn fs_probe(in: VertexOutput, @builtin(front_facing) front: bool) -> FragmentOutput {
    let albedo_texel = textureSample(albedo_map, material_sampler, in.uv).rgb;
    let normal_texel = textureSample(normal_map, material_sampler, in.uv).xyz;
    let sf = surface_of(in, front, albedo_texel, normal_texel);
    let out = shade_fragment(in, sf);
    let kept = textureLoad(probe_depth, vec2<i32>(in.clip.xy), 0).r;
    // The fragment the frame kept: at the depth its pre-pass stored (to a rounding: GL reads the
    // depth back through another path than its depth test).
    let here = all(vec2<u32>(in.clip.xy) == probe.pixel.xy) & (abs(in.clip.z - kept) <= 1e-6);
    write_probe(in, sf, out, here);
    return out;
}

fn probe_light(sf: Surface, l: vec3<f32>, shape: vec3<f32>, color: vec3<f32>, s: f32, a: f32, spot: f32, split: bool) -> ProbeLight {
    return probe_light_at(lit_coordinate(sf.n, l), sf, l, shape, color, s, a, spot, split);
}

// `probe_light` with the diffuse coordinate before shadow given (see `shade_terms_at`).
// `split`: the flat varying's (a uniform steering a branch would make lavapipe specialise the
// shader per draw).
fn probe_light_at(u0: f32, sf: Surface, l: vec3<f32>, shape: vec3<f32>, color: vec3<f32>, s: f32, a: f32, spot: f32, split: bool) -> ProbeLight {
    let kd = sf.albedo * material.coeffs.y;
    let terms = shade_terms_at(u0, sf.n, l, sf.v, shape, color, kd, s, material.shading.z, split, sf.rows);
    let nl = dot(sf.n, l);
    let rv = pow(max(dot(reflect(-l, sf.n), sf.v), 0.0), material.coeffs.w);
    let u = u0 * s;
    let us = clamp(rv + material.shading.y, 0.0, 1.0) * s;
    let v = second_coordinate(material.axes[0], sf.dist, sf.facing);
    var light: ProbeLight;
    light.geometry = vec4<f32>(nl, rv, a, spot);
    light.coords = vec4<f32>(s, u, us, v);
    light.ramp = vec4<f32>(ramp_feathered(sf.rows.x, u, material.shading.z), 0.0);
    light.diffuse = vec4<f32>(terms[0], 0.0);
    light.specular = vec4<f32>(terms[1], 0.0);
    return light;
}

fn write_probe(in: VertexOutput, sf: Surface, out: FragmentOutput, here: bool) {
    let bits = in.shadowing;
    let directional_count = min(in.control.x >> 8u, 8u);
    let point_count = min(in.control.z, 16u);
    let spot_count = min(in.control.w, 16u);
    let slot = probe.counts.w;
    let split = in.shading.w > 0.5;
    var t: ProbeLight;
    // A light that does not light this object (linking) reports nothing, as it gives nothing.
    let linked = select(select(select(false, ((in.linked.z >> (slot - 24u)) & 1u) != 0u, slot >= 24u),
        ((in.linked.y >> (slot - 8u)) & 1u) != 0u, (slot >= 8u) & (slot < 24u)),
        ((in.linked.x >> slot) & 1u) != 0u, slot < 8u);
    if linked & (slot < min(directional_count, 8u)) {
        let light = lights.directional[slot];
        let l = normalize(-light.direction.xyz);
        let s = directional_shadow(slot, bits, in.world, sf.geometric);
        let u0 = directional_coordinate(sf.n, l, in.uv);
        t = probe_light_at(u0, sf, l, vec3<f32>(1.0), light.color.rgb, s, 1.0, 1.0, split);
    } else if linked & (slot >= 8u) & (slot < 8u + point_count) {
        let i = slot - 8u;
        let light = lights.point[i];
        let to_light = light.position.xyz - in.world;
        let d = length(to_light);
        let s = point_shadow(i, bits, in.world, sf.geometric, light.position.xyz);
        let a = clamp(attenuation(light.atten, d), 0.0, 1.0);
        t = probe_light(sf, to_light / max(d, 1e-6), ramp(frame.mode.z, a * s), light.color.rgb, s, a, 1.0, split);
    } else if linked & (slot >= 24u) & (slot < 24u + spot_count) {
        let i = slot - 24u;
        let light = lights.spot[i];
        let at = spot_at(light, in.world);
        let s = spot_shadow(i, bits, in.world, sf.geometric);
        t = probe_light(sf, at.l, ramp(frame.mode.z, at.a * s), light.color.rgb, s, at.a, at.spot, split);
    }
    var rim = vec3<f32>(0.0);
    if RIM && in.shading.y > 0.0 {
        let u = rim_coordinate(sf.n, sf.v, in.shading.z, directional_count);
        rim = ramp(ramp_row(material.ramps.z, material.axes[2], sf.dist, sf.facing), u) * material.rim.rgb * rim_tint(directional_count);
    }
    if here {
        probe.pixel.z = 1u;
        probe.pixel.w = object.flags.y;
        probe.position = vec4<f32>(in.world, sf.dist);
        probe.geometric_normal = vec4<f32>(sf.geometric, 0.0);
        probe.mapped_normal = vec4<f32>(sf.n, 0.0);
        probe.albedo = vec4<f32>(sf.albedo, 0.0);
        probe.ambient = vec4<f32>(lights.ambient.rgb * material.coeffs.x * sf.albedo, 0.0);
        probe.rim = vec4<f32>(rim, 0.0);
        probe.lit = out.color;
        probe.counts = vec4<u32>(directional_count, point_count, spot_count, slot);
        probe.face = vec4<f32>(0.0);
        if FACE_SHADOW && directional_count > 0u {
            let face = face_shadow_at(in.uv, normalize(-lights.directional[0].direction.xyz));
            probe.face = vec4<f32>(face.y, face.x * 180.0, face.z, 1.0);
        }
        if slot < 40u {
            probe.lights[slot] = t;
        }
    }
}
