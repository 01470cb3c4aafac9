//! The scene's lights as its file holds them: ambient, directional, point and spot lights (the
//! reference's four), their attenuation and the ramp it goes through, which cast shadows, and
//! which objects each lights and shadows (`linking`).

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::{ShadowMap, Srgb, numbers, one, white};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ambient {
    #[serde(default = "white", deserialize_with = "numbers::color")]
    pub color: Srgb,
    #[serde(default = "one", deserialize_with = "numbers::non_negative")]
    pub intensity: f32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Directional {
    /// The direction the light travels (from the light toward the scene).
    #[serde(deserialize_with = "numbers::direction")]
    pub direction: Vec3,
    #[serde(default = "white", deserialize_with = "numbers::color")]
    pub color: Srgb,
    #[serde(default = "one", deserialize_with = "numbers::non_negative")]
    pub intensity: f32,
    /// Cast shadows (see `shadow_map`); `--shadows off` turns every light's off.
    #[serde(default)]
    pub shadows: bool,
    #[serde(default)]
    pub shadow_map: ShadowMap,
    /// The objects (names or groups) this light lights; empty: every object (see `linking`).
    #[serde(default)]
    pub lights_only: Vec<String>,
    /// The objects (names or groups) its shadow falls on; empty: every object it lights.
    #[serde(default)]
    pub shadows_only: Vec<String>,
}

/// Attenuation `1 / (kc + kl·d + kq·d²)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Attenuation {
    #[serde(deserialize_with = "numbers::non_negative")]
    pub kc: f32,
    #[serde(deserialize_with = "numbers::non_negative")]
    pub kl: f32,
    #[serde(deserialize_with = "numbers::non_negative")]
    pub kq: f32,
}

impl Default for Attenuation {
    fn default() -> Self {
        Attenuation {
            kc: 1.0,
            kl: 0.0,
            kq: 0.0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Point {
    #[serde(deserialize_with = "numbers::vec3")]
    pub position: Vec3,
    #[serde(default = "white", deserialize_with = "numbers::color")]
    pub color: Srgb,
    #[serde(default = "one", deserialize_with = "numbers::non_negative")]
    pub intensity: f32,
    #[serde(default)]
    pub attenuation: Attenuation,
    /// Cast shadows (see `shadow_map`); `--shadows off` turns every light's off.
    #[serde(default)]
    pub shadows: bool,
    #[serde(default)]
    pub shadow_map: ShadowMap,
    /// The objects (names or groups) this light lights; empty: every object (see `linking`).
    #[serde(default)]
    pub lights_only: Vec<String>,
    /// The objects (names or groups) its shadow falls on; empty: every object it lights.
    #[serde(default)]
    pub shadows_only: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spot {
    #[serde(deserialize_with = "numbers::vec3")]
    pub position: Vec3,
    /// The direction the spot points (S).
    #[serde(deserialize_with = "numbers::direction")]
    pub direction: Vec3,
    #[serde(default = "white", deserialize_with = "numbers::color")]
    pub color: Srgb,
    #[serde(default = "one", deserialize_with = "numbers::non_negative")]
    pub intensity: f32,
    #[serde(default)]
    pub attenuation: Attenuation,
    /// Spot exponent p in `max(−S·L, 0)^p`.
    #[serde(default = "one", deserialize_with = "numbers::non_negative")]
    pub exponent: f32,
    /// Half-angle of the cone in degrees; outside it the spot gives nothing.
    #[serde(default = "default_cone", deserialize_with = "numbers::angle")]
    pub cone_deg: f32,
    /// Cast shadows (see `shadow_map`); `--shadows off` turns every light's off.
    #[serde(default)]
    pub shadows: bool,
    #[serde(default)]
    pub shadow_map: ShadowMap,
    /// The objects (names or groups) this light lights; empty: every object (see `linking`).
    #[serde(default)]
    pub lights_only: Vec<String>,
    /// The objects (names or groups) its shadow falls on; empty: every object it lights.
    #[serde(default)]
    pub shadows_only: Vec<String>,
}

fn default_cone() -> f32 {
    30.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lights {
    pub ambient: Ambient,
    #[serde(default)]
    pub directional: Vec<Directional>,
    #[serde(default)]
    pub point: Vec<Point>,
    #[serde(default)]
    pub spot: Vec<Spot>,
    /// The ramp point and spot attenuation goes through (`ramp(clamp(a))`); none = identity.
    #[serde(default)]
    pub attenuation_ramp: Option<String>,
}
