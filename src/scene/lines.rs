//! Line options of materials: an inverted-hull outline (Guilty Gear Xrd, MToon, UTS) and the
//! colour and width of the material's lines in the post chain's edge detector. Plain data like
//! the rest of the scene; `render::hull_pass`, `shaders/scene/hull.wgsl` and
//! `shaders/post/edges.wgsl` give them meaning.

use serde::{Deserialize, Serialize};

use super::{Srgb, numbers};

/// What an outline's `width` is measured in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum OutlineSpace {
    /// Pixels on screen: the same line at any distance (before `near`/`far` thin it).
    #[default]
    Screen,
    /// Scene units: the line shrinks with distance like the model does (MToon's world mode).
    World,
}

/// The mesh's vertex-colour channel that multiplies an outline's width (Guilty Gear Xrd paints
/// thin lines where detail is dense). Meshes without vertex colours use 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum WidthChannel {
    #[default]
    Red,
    Green,
    Blue,
    /// Vertex colours leave the width alone.
    Off,
}

impl WidthChannel {
    /// The channel's index in an RGB vertex colour, or none.
    pub fn index(self) -> Option<usize> {
        match self {
            WidthChannel::Red => Some(0),
            WidthChannel::Green => Some(1),
            WidthChannel::Blue => Some(2),
            WidthChannel::Off => None,
        }
    }
}

/// An inverted-hull outline: the mesh's back faces drawn again in `color`, pushed out along the
/// welded smooth normals (so hard edges do not crack the hull) by `width`. Between `near` and
/// `far` (distance from the eye, scene units) the width falls off linearly to `min_scale` of
/// itself: UTS's "farthest distance to vanish" when `min_scale` is 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outline {
    /// Pixels (`Screen`) or scene units (`World`).
    #[serde(default = "default_width", deserialize_with = "numbers::non_negative")]
    pub width: f32,
    #[serde(default = "black", deserialize_with = "numbers::color")]
    pub color: Srgb,
    #[serde(default)]
    pub space: OutlineSpace,
    #[serde(default = "default_near", deserialize_with = "numbers::non_negative")]
    pub near: f32,
    #[serde(default = "default_far", deserialize_with = "numbers::non_negative")]
    pub far: f32,
    #[serde(default = "zero", deserialize_with = "numbers::unit")]
    pub min_scale: f32,
    #[serde(default)]
    pub width_channel: WidthChannel,
}

fn default_width() -> f32 {
    2.0
}
fn black() -> Srgb {
    [0.0; 3]
}
fn default_near() -> f32 {
    1000.0
}
fn default_far() -> f32 {
    2000.0
}
fn zero() -> f32 {
    0.0
}

impl Default for Outline {
    fn default() -> Self {
        Outline {
            width: default_width(),
            color: black(),
            space: OutlineSpace::default(),
            near: default_near(),
            far: default_far(),
            min_scale: zero(),
            width_channel: WidthChannel::default(),
        }
    }
}

impl Outline {
    /// The width's factor at `distance` from the eye: 1 up to `near`, `min_scale` from `far` on,
    /// linear between (what `hull.wgsl` computes per vertex).
    pub fn distance_scale(&self, distance: f32) -> f32 {
        if self.far <= self.near {
            return if distance < self.far {
                1.0
            } else {
                self.min_scale
            };
        }
        let t = ((distance - self.near) / (self.far - self.near)).clamp(0.0, 1.0);
        1.0 + (self.min_scale - 1.0) * t
    }
}

/// A material's own line in the post chain's edge detector (`shaders/post/edges.wgsl`): the lines
/// along this material's objects take this colour and width instead of the pass's own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Line {
    #[serde(default = "black", deserialize_with = "numbers::color")]
    pub color: Srgb,
    /// Pixels.
    #[serde(
        default = "default_line_width",
        deserialize_with = "numbers::non_negative"
    )]
    pub width: f32,
}

fn default_line_width() -> f32 {
    1.5
}

impl Default for Line {
    fn default() -> Self {
        Line {
            color: black(),
            width: default_line_width(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_width_falls_off_between_near_and_far_to_min_scale() {
        let o = Outline {
            near: 10.0,
            far: 20.0,
            min_scale: 0.25,
            ..Default::default()
        };
        assert_eq!(o.distance_scale(5.0), 1.0);
        assert_eq!(o.distance_scale(15.0), 0.625);
        assert_eq!(o.distance_scale(30.0), 0.25);
    }
}
