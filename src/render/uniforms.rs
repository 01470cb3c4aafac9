//! GPU-side uniform structs shared by the scene and sky passes.
//! Mirror: `shaders/common/frame.wgsl` (`Frame`, imported by every pass),
//! `shaders/common/scene.wgsl` (`Material`, `Object`) and `shaders/scene/toon.wgsl` (`Lights`). Every field is a vec4 or mat4, so the Rust and WGSL layouts
//! agree without padding rules; the size assertions catch drift.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

use crate::scene::{Lights, Scene, srgb_to_linear};

pub const MAX_DIRECTIONAL: usize = 8;
pub const MAX_POINT: usize = 16;
pub const MAX_SPOT: usize = 16;
/// `ramp(row, u)` with this row is the identity.
pub const NO_RAMP: u32 = u32::MAX;

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct FrameUniforms {
    pub view: [[f32; 4]; 4],
    pub proj: [[f32; 4]; 4],
    pub view_proj: [[f32; 4]; 4],
    pub sky_inv_view_proj: [[f32; 4]; 4],
    pub eye: [f32; 4],
    /// view mode, normal maps on, attenuation ramp row, ramp rows
    pub mode: [u32; 4],
    /// directional, point and spot light counts; w: shadows on (1) or off (0)
    pub counts: [u32; 4],
    pub depth_range: [f32; 4],
    /// The target's width and height in pixels, and their reciprocals.
    pub viewport: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<FrameUniforms>() == 336);

impl FrameUniforms {
    pub fn new(view: Mat4, proj: Mat4, eye: Vec3, near: f32, far: f32) -> Self {
        let rotation_only = Mat4::from_mat3(glam::Mat3::from_mat4(view));
        FrameUniforms {
            view: view.to_cols_array_2d(),
            proj: proj.to_cols_array_2d(),
            view_proj: (proj * view).to_cols_array_2d(),
            sky_inv_view_proj: (proj * rotation_only).inverse().to_cols_array_2d(),
            eye: eye.extend(1.0).to_array(),
            mode: [0; 4],
            counts: [0; 4],
            depth_range: [near, far, 0.0, 0.0],
            viewport: [1.0; 4],
        }
    }
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, Default)]
pub struct DirLightGpu {
    pub direction: [f32; 4],
    pub color: [f32; 4],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, Default)]
pub struct PointLightGpu {
    pub position: [f32; 4],
    pub color: [f32; 4],
    pub atten: [f32; 4],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, Default)]
pub struct SpotLightGpu {
    pub position: [f32; 4],
    pub direction: [f32; 4],
    pub color: [f32; 4],
    pub atten: [f32; 4],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct LightsUniform {
    pub ambient: [f32; 4],
    pub directional: [DirLightGpu; MAX_DIRECTIONAL],
    pub point: [PointLightGpu; MAX_POINT],
    pub spot: [SpotLightGpu; MAX_SPOT],
}
const _: () = assert!(std::mem::size_of::<LightsUniform>() == 16 + 32 * 8 + 48 * 16 + 64 * 16);

fn light_color(c: [f32; 3], intensity: f32) -> [f32; 4] {
    let l = srgb_to_linear(c);
    [l[0] * intensity, l[1] * intensity, l[2] * intensity, 1.0]
}

impl LightsUniform {
    /// The scene's lights (beyond the per-type maximum they are dropped; `counts` says how many).
    pub fn from_lights(lights: &Lights) -> (Self, [u32; 3]) {
        let mut u = LightsUniform::zeroed();
        u.ambient = light_color(lights.ambient.color, lights.ambient.intensity);
        for (dst, l) in u.directional.iter_mut().zip(&lights.directional) {
            *dst = DirLightGpu {
                direction: l.direction.normalize_or(Vec3::NEG_Y).extend(0.0).to_array(),
                color: light_color(l.color, l.intensity),
            };
        }
        let atten = |a: crate::scene::Attenuation, w: f32| [a.kc, a.kl, a.kq, w];
        for (dst, l) in u.point.iter_mut().zip(&lights.point) {
            *dst = PointLightGpu {
                position: l.position.extend(1.0).to_array(),
                color: light_color(l.color, l.intensity),
                atten: atten(l.attenuation, 0.0),
            };
        }
        for (dst, l) in u.spot.iter_mut().zip(&lights.spot) {
            let dir = l.direction.normalize_or(Vec3::NEG_Y);
            *dst = SpotLightGpu {
                position: l.position.extend(1.0).to_array(),
                direction: dir.extend(l.cone_deg.to_radians().cos()).to_array(),
                color: light_color(l.color, l.intensity),
                atten: atten(l.attenuation, l.exponent),
            };
        }
        let counts = [
            lights.directional.len().min(MAX_DIRECTIONAL) as u32,
            lights.point.len().min(MAX_POINT) as u32,
            lights.spot.len().min(MAX_SPOT) as u32,
        ];
        (u, counts)
    }

    /// Warnings for lights beyond what the uniform holds.
    pub fn overflow_warnings(scene: &Scene) -> Vec<String> {
        let l = &scene.lights;
        [
            ("directional", l.directional.len(), MAX_DIRECTIONAL),
            ("point", l.point.len(), MAX_POINT),
            ("spot", l.spot.len(), MAX_SPOT),
        ]
        .iter()
        .filter(|(_, n, max)| n > max)
        .map(|(kind, n, max)| {
            format!("{n} {kind} lights, but at most {max} are drawn; the rest are ignored")
        })
        .collect()
    }
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct MaterialUniform {
    pub albedo: [f32; 4],
    pub coeffs: [f32; 4],
    /// diffuse, specular and rim ramp rows
    pub ramps: [u32; 4],
    /// shading shift, specular shift, feather, rim on
    pub shading: [f32; 4],
    /// rim colour (linear), rim power
    pub rim: [f32; 4],
    /// rim width, rim mask (0 none, 1 light, 2 up)
    pub rim_shape: [f32; 4],
    /// Per ramp (diffuse, specular, rim): its rows, its second axis (0 none, 1 depth, 2 facing),
    /// and the axis's near and far.
    pub axes: [[f32; 4]; 3],
    /// Inverted hull: outline colour (linear), width (pixels or scene units; 0: no outline)
    pub outline: [f32; 4],
    /// Inverted hull: space (0 screen, 1 world), near, far, min scale
    pub outline_shape: [f32; 4],
    /// Inverted hull: the vertex-colour channel that scales the width (one 1 in rgb, or none)
    pub outline_channel: [f32; 4],
    /// Hatching: tones (0: none), spacing, stroke width (share of the spacing), ink
    pub hatching: [f32; 4],
    /// Hatching: space (0 screen, 1 object)
    pub hatch_space: [f32; 4],
    /// Whether the light's colour tints the base, the shade, the highlight, the rim (1 or 0).
    pub light_tint: [f32; 4],
    /// MatCap: linear colour, strength
    pub matcap: [f32; 4],
    /// MatCap: blend (0 none, 1 add, 2 multiply, 3 mix)
    pub matcap_blend: [f32; 4],
    /// Face shadow: the head's forward axis (object space), 1 when on
    pub face_forward: [f32; 4],
    /// Face shadow: the head's right axis (object space), the edge's feather
    pub face_right: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<MaterialUniform>() == 304);
const _: () = assert!(SHADOWS_UNIFORM_SIZE == 3280);

/// Objects live in one buffer at this stride (the dynamic-offset alignment every adapter accepts).
pub const OBJECT_STRIDE: u64 = 256;

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct ObjectUniform {
    pub model: [[f32; 4]; 4],
    pub normal_matrix: [[f32; 4]; 4],
    pub flags: [u32; 4],
    /// Bit i of x, y, z: directional, point, spot light i lights it (`lit`) / shadows it.
    pub lit: [u32; 4],
    pub shadowed: [u32; 4],
    pub _pad: [u32; 20],
}
const _: () = assert!(std::mem::size_of::<ObjectUniform>() == OBJECT_STRIDE as usize);

impl ObjectUniform {
    /// `line`: its material's line in the edge detector, linear rgb and width in pixels (0: none
    /// of its own), packed into flags.w by [`pack_line`] for the id target.
    pub fn new(
        model: Mat4,
        normal_mapping: bool,
        id: u32,
        receive_shadows: bool,
        line: [f32; 4],
    ) -> Self {
        ObjectUniform {
            model: model.to_cols_array_2d(),
            normal_matrix: model.inverse().transpose().to_cols_array_2d(),
            flags: [
                normal_mapping as u32,
                id,
                receive_shadows as u32,
                pack_line(line),
            ],
            lit: [u32::MAX; 4],
            shadowed: [u32::MAX; 4],
            _pad: [0; 20],
        }
    }

    /// With the lights that light and shadow it (`scene::linking`).
    pub fn linked(self, links: crate::scene::linking::Links) -> Self {
        let [d, p, s] = links.lit;
        let [sd, sp, ss] = links.shadowed;
        ObjectUniform {
            lit: [d, p, s, 0],
            shadowed: [sd, sp, ss, 0],
            ..self
        }
    }
}

/// A line (linear rgb, width in pixels) as the id target's w channel: rgb unorm8 in the low three
/// bytes (`unpack4x8unorm` order), the width in sixteenths of a pixel in the top byte (at most
/// 255/16 ≈ 15.9 px; a width above 0 keeps at least 1/16, so it still reads as a line of its own).
pub fn pack_line([r, g, b, width]: [f32; 4]) -> u32 {
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u32;
    let width = match width {
        w if w > 0.0 => ((w * 16.0).round() as u32).clamp(1, 255),
        _ => 0,
    };
    byte(r) | byte(g) << 8 | byte(b) << 16 | width << 24
}

/// The most shadow slices a scene has (a directional or spot light takes one, a point light six);
/// lights beyond them cast no shadow, with a warning.
pub const MAX_SHADOW_SLICES: usize = 32;

/// One shadow map slice as the scene shader reads it.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, Default)]
pub struct ShadowSliceGpu {
    pub view_proj: [[f32; 4]; 4],
    /// x: the part of the layer the map fills (its resolution ÷ the array's side), y: the light's
    /// normal-offset bias, z: the array's side in texels, w: the layer.
    pub params: [f32; 4],
    /// xy: the tile's top-left corner in the layer, in 0..1.
    pub tile: [f32; 4],
}

/// Which lights cast shadows and where their slices are (`shaders/scene/toon.wgsl`'s `Shadows`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct ShadowsUniform {
    /// Bit i: light i of the type (x directional, y point, z spot) has a shadow map.
    pub enabled: [u32; 4],
    /// Bit i: light i's map is read with the PCF filter.
    pub pcf: [u32; 4],
    /// x: the smallest attenuation the attenuation ramp turns into light (a point or spot light
    /// reaches where its attenuation is at least this).
    pub reach: [f32; 4],
    /// The first slice of each light, four to a vec4.
    pub directional: [[u32; 4]; MAX_DIRECTIONAL / 4],
    pub point: [[u32; 4]; MAX_POINT / 4],
    pub spot: [[u32; 4]; MAX_SPOT / 4],
    pub slices: [ShadowSliceGpu; MAX_SHADOW_SLICES],
}
pub const SHADOWS_UNIFORM_SIZE: usize = 48 + 16 * (2 + 4 + 4) + 96 * MAX_SHADOW_SLICES;
const _: () = assert!(std::mem::size_of::<ShadowsUniform>() == SHADOWS_UNIFORM_SIZE);

/// One object's hair-shadow flags (mirrors `HairObject` in `shaders/scene/hair_shadow.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct HairObject {
    /// x: casts, y: receives, z: the receiver's width in pixels
    pub flags: [f32; 4],
    /// What the shadow multiplies (linear rgb).
    pub color: [f32; 4],
}
