//! The toon-shading options beyond the reference's lighting: a light's shadow map, a material's
//! rim light, hatching, MatCap and which terms the light's colour tints. Plain data like the rest of the scene; `render::shadow_pass` and
//! `shaders/scene/toon.wgsl` give them meaning.

use serde::{Deserialize, Serialize};

use super::{Srgb, numbers};

/// The smallest and largest shadow map side toonbox accepts (the device may allow less; then the
/// map is made smaller, with a warning).
pub const SHADOW_RESOLUTION: std::ops::RangeInclusive<u32> = 16..=8192;

/// How a light's shadow map is made and read. Only used when the light has `shadows: true`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShadowMap {
    /// The map's side in texels (a point light has six such faces).
    #[serde(default = "default_resolution")]
    pub resolution: u32,
    /// How far (in scene units) a receiver is moved along its normal before it is looked up:
    /// larger removes acne (surfaces shadowing themselves), smaller keeps contact shadows.
    #[serde(default = "default_bias", deserialize_with = "numbers::non_negative")]
    pub bias: f32,
    /// A small percentage-closer filter (3×3 texels averaged): a soft band edge instead of a
    /// hard one.
    #[serde(default)]
    pub pcf: bool,
}

fn default_resolution() -> u32 {
    2048
}
fn default_bias() -> f32 {
    0.04
}

impl Default for ShadowMap {
    fn default() -> Self {
        ShadowMap {
            resolution: default_resolution(),
            bias: default_bias(),
            pcf: false,
        }
    }
}

/// Where a rim light shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum RimMask {
    /// All around the silhouette.
    #[default]
    None,
    /// On the side facing the first directional light (UTS, MToon).
    Light,
    /// On the side facing up (Team Fortress 2).
    Up,
}

/// A rim light: a term of the sum, `ramp(u) · color`, where
/// `u = clamp((1 − n·v − (1 − width)) / width, 0, 1)^power · mask`: 0 where n·v ≥ width, rising to 1 at the
/// silhouette. With a step ramp, the ring's inner edge is where n·v = width.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rim {
    #[serde(default = "white", deserialize_with = "numbers::color")]
    pub color: Srgb,
    #[serde(default = "one", deserialize_with = "numbers::non_negative")]
    pub power: f32,
    /// How far in from the silhouette the rim reaches, in n·v (0..1).
    #[serde(default = "default_width", deserialize_with = "numbers::unit")]
    pub width: f32,
    /// The ramp the rim coordinate goes through; none = identity.
    #[serde(default)]
    pub ramp: Option<String>,
    #[serde(default)]
    pub mask: RimMask,
}

fn white() -> Srgb {
    [1.0; 3]
}
fn one() -> f32 {
    1.0
}
fn default_width() -> f32 {
    0.3
}

/// Where a material's hatching strokes are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum HatchSpace {
    /// On the screen: strokes stay put while the model moves under them.
    #[default]
    Screen,
    /// On the model (its own coordinates): strokes move and turn with it, like ink on paper
    /// wrapped round it.
    Object,
}

/// Pen hatching from a procedural tonal art map, chosen by the lit ramp coordinate (the brightest
/// light's `s · clamp(N·L + shift)`): the lightest of `tones` has no strokes, each darker one adds
/// a family (diagonal, crossing, and both again halfway between). Strokes darken the colour under
/// them to `ink` of itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hatching {
    /// 2 to 4 tones.
    #[serde(default = "default_tones")]
    pub tones: u32,
    /// Stroke spacing: pixels (Screen) or object units (Object).
    #[serde(
        default = "default_spacing",
        deserialize_with = "numbers::non_negative"
    )]
    pub spacing: f32,
    /// A stroke's width as a share of the spacing.
    #[serde(default = "default_stroke", deserialize_with = "numbers::unit")]
    pub width: f32,
    #[serde(default = "default_ink", deserialize_with = "numbers::unit")]
    pub ink: f32,
    #[serde(default)]
    pub space: HatchSpace,
}

/// The tones a hatching may have.
pub const HATCH_TONES: std::ops::RangeInclusive<u32> = 2..=4;

fn default_tones() -> u32 {
    4
}
fn default_spacing() -> f32 {
    7.0
}
fn default_stroke() -> f32 {
    0.2
}
fn default_ink() -> f32 {
    0.3
}

impl Default for Hatching {
    fn default() -> Self {
        Hatching {
            tones: default_tones(),
            spacing: default_spacing(),
            width: default_stroke(),
            ink: default_ink(),
            space: HatchSpace::default(),
        }
    }
}

/// Which of a material's terms the light's colour tints (UTS's "scene light effectiveness",
/// lilToon's anti-overexposure). With a term's switch off, that term takes the light's intensity
/// shape (attenuation, spot cone, shadow, ramp) but not its colour: under a coloured light the
/// material's authored colours come out as authored. `base`: the diffuse term outside the ramp's
/// first band; `shade`: inside it; `highlight`: the specular term; `rim`: the rim light (by the
/// first directional light's colour; off by default, as before this switch existed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightColor {
    #[serde(default = "yes")]
    pub base: bool,
    #[serde(default = "yes")]
    pub shade: bool,
    #[serde(default = "yes")]
    pub highlight: bool,
    #[serde(default)]
    pub rim: bool,
}

fn yes() -> bool {
    true
}

impl Default for LightColor {
    fn default() -> Self {
        LightColor {
            base: true,
            shade: true,
            highlight: true,
            rim: false,
        }
    }
}

/// How a MatCap's texel meets the shading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum MatcapBlend {
    /// Added (a sheen, MToon's and lilToon's default).
    #[default]
    Add,
    /// Multiplied (a tint that darkens).
    Multiply,
    /// Mixed in: at strength 1 the texel replaces the shading.
    Mix,
}

/// A MatCap ("material capture"): a texture looked up by the view-space normal (its centre faces
/// the camera, its top is up), blended into the shading as `blend` says, scaled by `strength`,
/// `color` and the mask's red channel (a texture in the mesh's UV space; none: everywhere).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Matcap {
    /// An sRGB image, path relative to the project.
    pub texture: String,
    #[serde(default)]
    pub mask: Option<String>,
    #[serde(default)]
    pub blend: MatcapBlend,
    #[serde(default = "one", deserialize_with = "numbers::non_negative")]
    pub strength: f32,
    /// Multiplies the texel (MToon's `matcapFactor`).
    #[serde(default = "white", deserialize_with = "numbers::color")]
    pub color: Srgb,
}

/// A hair shadow on this material (lilToon's FakeShadow): where a material that casts it
/// (`casts_hair_shadow`) lies `width` pixels from a pixel toward the first directional light on
/// the screen, nearer the camera, the pixel is multiplied by `color`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HairShadow {
    #[serde(
        default = "default_hair_width",
        deserialize_with = "numbers::non_negative"
    )]
    pub width: f32,
    #[serde(default = "default_hair_color", deserialize_with = "numbers::color")]
    pub color: Srgb,
}

fn default_hair_width() -> f32 {
    10.0
}
fn default_hair_color() -> Srgb {
    [0.55, 0.45, 0.55]
}
