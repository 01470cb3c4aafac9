//! What a frame shows: the view (final image or one ingredient of it) and the background.

use std::fmt;
use std::str::FromStr;

/// The views `toonbox render --view` and the editor offer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum View {
    /// The finished frame (lit scene, sky, and the post chain once there is one).
    #[default]
    Final,
    /// All lights summed, before post-processing.
    Lit,
    Ambient,
    Directional,
    Point,
    Spot,
    Albedo,
    Normals,
    Depth,
    /// A false colour per object.
    Ids,
    /// False colour of each light type's ramp coordinate (r: directional, g: point, b: spot).
    RampCoords,
    /// Each light type's shadow term (r: directional, g: point, b: spot; white: lit by all).
    Shadows,
    /// The rim light term alone.
    Rim,
    /// Flat albedo with each inverted hull in false colour by its width's scale (black: full,
    /// orange: thinned by distance or vertex colour).
    Hull,
    /// The jump-flood distance field the wide-outline pass reads (bands 8 px apart; white: its
    /// objects; black: out of reach).
    Jfa,
    /// The lit scene with silhouette and crease strokes from the geometry (Figure 9).
    Silhouettes,
    /// Only the strokes, on white (Figure 10).
    SilhouetteWireframe,
    /// The lit scene with its triangles' edges (barycentric, by vertex pulling).
    Wireframe,
    /// The lit scene with a line along each vertex normal.
    NormalLines,
    /// Both overlays (Figure 12).
    WireframeNormals,
    /// Just the outlines: the chain's edge passes applied to white (Figure 7 of the reference).
    Edges,
}

impl View {
    pub const ALL: [View; 21] = [
        View::Final,
        View::Lit,
        View::Ambient,
        View::Directional,
        View::Point,
        View::Spot,
        View::Albedo,
        View::Normals,
        View::Depth,
        View::Ids,
        View::RampCoords,
        View::Shadows,
        View::Rim,
        View::Hull,
        View::Jfa,
        View::Edges,
        View::Silhouettes,
        View::SilhouetteWireframe,
        View::Wireframe,
        View::NormalLines,
        View::WireframeNormals,
    ];

    pub fn name(self) -> &'static str {
        match self {
            View::Final => "final",
            View::Lit => "lit",
            View::Ambient => "ambient",
            View::Directional => "directional",
            View::Point => "point",
            View::Spot => "spot",
            View::Albedo => "albedo",
            View::Normals => "normals",
            View::Depth => "depth",
            View::Edges => "edges",
            View::Silhouettes => "silhouettes",
            View::Wireframe => "wireframe",
            View::NormalLines => "normal-lines",
            View::WireframeNormals => "wireframe-normals",
            View::SilhouetteWireframe => "silhouette-wireframe",
            View::Ids => "ids",
            View::RampCoords => "ramp-coords",
            View::Shadows => "shadows",
            View::Rim => "rim",
            View::Hull => "hull",
            View::Jfa => "jfa",
        }
    }

    /// The scene shader's `frame.mode.x` for this view (see `shaders/scene/toon.wgsl`).
    pub fn shader_mode(self) -> u32 {
        match self {
            View::Final
            | View::Lit
            | View::Edges
            | View::Jfa
            | View::Silhouettes
            | View::SilhouetteWireframe
            | View::Wireframe
            | View::NormalLines
            | View::WireframeNormals => 0,
            View::Ambient => 1,
            View::Directional => 2,
            View::Point => 3,
            View::Spot => 4,
            View::Albedo | View::Hull => 5,
            View::Normals => 6,
            View::Depth => 7,
            View::Ids => 8,
            View::RampCoords => 9,
            View::Shadows => 10,
            View::Rim => 11,
        }
    }

    /// Whether the sky belongs in this view when no background is asked for.
    pub fn shows_sky(self) -> bool {
        matches!(self, View::Final | View::Lit)
    }
}

impl fmt::Display for View {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for View {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        View::ALL
            .into_iter()
            .find(|v| v.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = View::ALL.iter().map(|v| v.name()).collect();
                format!("unknown view `{s}`; expected one of: {}", names.join(", "))
            })
    }
}

/// What is behind the geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Background {
    Sky,
    /// Alpha 0, for sprites and compositing.
    Transparent,
    /// An sRGB colour.
    Color([f32; 3]),
}

impl FromStr for Background {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "sky" => Ok(Background::Sky),
            "transparent" => Ok(Background::Transparent),
            hex if hex.starts_with('#') && hex.len() == 7 => {
                let channel =
                    |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).map(|v| v as f32 / 255.0);
                match (channel(1), channel(3), channel(5)) {
                    (Ok(r), Ok(g), Ok(b)) => Ok(Background::Color([r, g, b])),
                    _ => Err(format!(
                        "`{s}` is not a colour; expected #RRGGBB in hexadecimal"
                    )),
                }
            }
            _ => Err(format!(
                "unknown background `{s}`; expected sky, transparent or #RRGGBB"
            )),
        }
    }
}

/// Per-frame choices that are not part of the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderSettings {
    pub view: View,
    /// Global normal-mapping switch (materials have their own).
    pub normal_maps: bool,
    /// `None`: the sky for final/lit views, black for the others.
    pub background: Option<Background>,
    /// Cast shadows from the lights that ask for them (`--shadows off` and the editor's toggle
    /// turn them all off).
    pub shadows: bool,
    /// Draw markers where the point and spot lights are (the editor's "light gizmos").
    pub gizmos: bool,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            view: View::Final,
            normal_maps: true,
            background: None,
            shadows: true,
            gizmos: false,
        }
    }
}

impl RenderSettings {
    pub fn effective_background(&self) -> Background {
        self.background.unwrap_or(if self.view.shows_sky() {
            Background::Sky
        } else {
            Background::Color([0.0; 3])
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_and_backgrounds_parse_and_name_what_was_expected() {
        for v in View::ALL {
            assert_eq!(v.name().parse::<View>(), Ok(v));
        }
        assert!(
            "sparkle"
                .parse::<View>()
                .unwrap_err()
                .contains("final, lit")
        );
        assert_eq!(
            "#ff8000".parse::<Background>(),
            Ok(Background::Color([1.0, 128.0 / 255.0, 0.0]))
        );
        assert_eq!(
            "transparent".parse::<Background>(),
            Ok(Background::Transparent)
        );
        assert!(
            "#zz0000"
                .parse::<Background>()
                .unwrap_err()
                .contains("#RRGGBB")
        );
    }
}
