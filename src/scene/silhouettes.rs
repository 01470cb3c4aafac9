//! Silhouette and crease strokes drawn from the meshes' edges, as the scene file holds them
//! (drawn by `render::silhouette_pass`).

use serde::{Deserialize, Serialize};

use super::{Srgb, numbers, yes};

/// Silhouette and crease strokes drawn from the meshes' edges (see `render::silhouette_pass`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Silhouettes {
    /// Drawn in the final view (the `silhouettes` views always draw them).
    #[serde(default)]
    pub enabled: bool,
    /// Where silhouette strokes run: along the mesh's edges between front and back faces, or
    /// along the smooth contour (the zero of n·v interpolated from the vertex normals).
    #[serde(default)]
    pub method: SilhouetteMethod,
    #[serde(
        default = "default_stroke_width",
        deserialize_with = "numbers::non_negative"
    )]
    pub width_px: f32,
    /// Creases: edges whose faces meet at more than this angle.
    #[serde(default = "default_crease", deserialize_with = "numbers::crease")]
    pub crease_deg: f32,
    #[serde(default = "yes")]
    pub creases: bool,
    #[serde(default = "default_stroke_color", deserialize_with = "numbers::color")]
    pub color: Srgb,
    /// Clip-space depth bias toward the camera, so strokes are not eaten by their own surface.
    #[serde(default = "default_stroke_bias", deserialize_with = "numbers::bias")]
    pub depth_bias: f32,
    /// A line texture (PNG, path relative to the project): a strip whose columns run along the
    /// stroke and rows across it, repeating every `texture_length_px`; its colour multiplies the
    /// stroke colour, and texels under half opaque leave gaps (dashes, pencil grain).
    #[serde(default)]
    pub texture: Option<String>,
    #[serde(
        default = "default_texture_length",
        deserialize_with = "numbers::non_negative"
    )]
    pub texture_length_px: f32,
    /// How far (pixels) strokes wander off the geometry: a smooth noise of the screen position,
    /// so it holds still while nothing moves. 0: none.
    #[serde(default, deserialize_with = "numbers::non_negative")]
    pub wobble_px: f32,
    /// The wobble's wavelength in pixels.
    #[serde(
        default = "default_wobble_scale",
        deserialize_with = "numbers::non_negative"
    )]
    pub wobble_scale_px: f32,
}

/// How silhouettes are found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum SilhouetteMethod {
    /// Mesh edges between a front and a back face: exact for the polygons, jagged on coarse
    /// meshes (the contour zigzags between rings of vertices).
    #[default]
    Edges,
    /// The reference's smooth silhouette: in each triangle where n·v (from the vertex normals)
    /// changes sign, the segment between the two edges' zero crossings,
    /// y = (α_a·b − α_b·a) / (α_a − α_b): a curve as smooth as the normals.
    Smooth,
}

fn default_texture_length() -> f32 {
    16.0
}
fn default_wobble_scale() -> f32 {
    24.0
}

fn default_stroke_width() -> f32 {
    2.0
}
fn default_crease() -> f32 {
    40.0
}
fn default_stroke_color() -> Srgb {
    [0.08, 0.06, 0.1]
}
fn default_stroke_bias() -> f32 {
    0.0005
}

impl Default for Silhouettes {
    fn default() -> Self {
        Silhouettes {
            enabled: false,
            method: SilhouetteMethod::default(),
            width_px: default_stroke_width(),
            crease_deg: default_crease(),
            creases: true,
            color: default_stroke_color(),
            depth_bias: default_stroke_bias(),
            texture: None,
            texture_length_px: default_texture_length(),
            wobble_px: 0.0,
            wobble_scale_px: default_wobble_scale(),
        }
    }
}
