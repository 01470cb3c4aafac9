//! Shade ramps: the 1D textures that turn a clamped lighting term into a cel band.
//!
//! A ramp is authored as colour stops in the scene file and baked to one row of the ramp atlas
//! (`RAMP_WIDTH` texels, `Rgba8Unorm`). Ramp values are *linear intensity multipliers*, not sRGB
//! colours: a grey of 0.5 halves the light. `Step` ramps hold each stop's value until the next stop
//! (hard cel bands, the reference's look); `Linear` ramps interpolate (soft toon). The renderer samples
//! the atlas with nearest filtering and clamp-to-edge, so a baked row is exactly what the shader sees.
//!
//! A ramp may have a second axis (X-Toon, Barla et al. 2006): then it has several rows — `stops` is
//! the first, `rows` the others, or every row comes from a PNG (`image`) — and the second
//! coordinate (distance from the camera between two depths, or orientation n·v) picks the row.

use serde::{Deserialize, Serialize};

/// Texels in one baked ramp row.
pub const RAMP_WIDTH: u32 = 256;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum RampMode {
    /// Hold each stop's value up to the next stop: hard bands.
    #[default]
    Step,
    /// Interpolate linearly between stops.
    Linear,
}

/// One stop: at coordinate `at` (0..1) the ramp takes `value` (linear RGB multiplier).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stop {
    #[serde(deserialize_with = "super::numbers::finite")]
    pub at: f32,
    #[serde(deserialize_with = "super::numbers::color")]
    pub value: [f32; 3],
}

/// The most rows a 2D ramp has (a taller image is sampled down to this many).
pub const MAX_RAMP_ROWS: usize = 64;

/// What picks a 2D ramp's row, as a coordinate w in 0..1 over its rows (first row at 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum RampAxis {
    /// Distance from the camera: the first row at `near` and nearer, the last at `far` and beyond
    /// (X-Toon's level of abstraction).
    Depth {
        #[serde(deserialize_with = "super::numbers::non_negative")]
        near: f32,
        #[serde(deserialize_with = "super::numbers::non_negative")]
        far: f32,
    },
    /// Orientation n·v: the first row at the silhouette (n·v = 0), the last facing the camera
    /// (backlighting, X-Toon's orientation ramps).
    Facing,
}

impl RampAxis {
    /// The shader's (kind, near, far): 1 depth, 2 facing.
    pub fn gpu(self) -> [f32; 3] {
        match self {
            RampAxis::Depth { near, far } => [1.0, near, far],
            RampAxis::Facing => [2.0, 0.0, 1.0],
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ramp {
    #[serde(default)]
    pub mode: RampMode,
    /// The first row (the only one of a 1D ramp).
    pub stops: Vec<Stop>,
    /// A second axis: the ramp's rows are picked by it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<RampAxis>,
    /// The rows after the first, each a list of stops (with the ramp's mode).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rows: Vec<Vec<Stop>>,
    /// Every row from a PNG instead (project-relative; each image row is a ramp row, its texels
    /// linear multipliers as `stops` values are; resampled to the atlas's width).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image: Option<String>,
}

impl Ramp {
    /// A 1D ramp of these stops.
    pub fn new(mode: RampMode, stops: Vec<Stop>) -> Self {
        Ramp {
            mode,
            stops,
            axis: None,
            rows: Vec::new(),
            image: None,
        }
    }

    /// How many rows the ramp's stops give (an `image` ramp has the image's rows instead).
    pub fn row_count(&self) -> usize {
        1 + self.rows.len()
    }

    /// Row `k` (clamped to the last) as a 1D ramp with this ramp's mode.
    pub fn row(&self, k: usize) -> Ramp {
        let stops = match k.min(self.rows.len()) {
            0 => self.stops.clone(),
            k => self.rows[k - 1].clone(),
        };
        Ramp::new(self.mode, stops)
    }

    /// Replaces row `k` (a 1D ramp; its mode becomes the whole ramp's).
    pub fn set_row(&mut self, k: usize, row: Ramp) {
        self.mode = row.mode;
        match k.min(self.rows.len()) {
            0 => self.stops = row.stops,
            k => self.rows[k - 1] = row.stops,
        }
    }

    /// Bakes every row the stops give (`bake` of each).
    pub fn bake_rows(&self) -> Vec<Vec<[u8; 4]>> {
        (0..self.row_count()).map(|k| self.row(k).bake()).collect()
    }

    /// Evenly spaced hard bands of the given grey values, e.g. `[0.2, 0.6, 1.0]` for three bands.
    pub fn bands(values: &[f32]) -> Self {
        let n = values.len().max(1) as f32;
        Ramp::new(
            RampMode::Step,
            values
                .iter()
                .enumerate()
                .map(|(i, &v)| Stop {
                    at: i as f32 / n,
                    value: [v; 3],
                })
                .collect(),
        )
    }

    /// The ramp's value at `u` (clamped to 0..1), as the baked texel would hold it.
    pub fn evaluate(&self, u: f32) -> [f32; 3] {
        let u = u.clamp(0.0, 1.0);
        let mut stops: Vec<Stop> = self
            .stops
            .iter()
            .copied()
            .filter(|s| s.at.is_finite())
            .collect();
        stops.sort_by(|a, b| a.at.total_cmp(&b.at));
        let Some(first) = stops.first() else {
            return [1.0; 3];
        };
        if u <= first.at {
            return first.value;
        }
        for pair in stops.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            if u < b.at {
                return match self.mode {
                    RampMode::Step => a.value,
                    RampMode::Linear => {
                        let t = (u - a.at) / (b.at - a.at).max(f32::EPSILON);
                        std::array::from_fn(|i| a.value[i] + (b.value[i] - a.value[i]) * t)
                    }
                };
            }
        }
        stops[stops.len() - 1].value
    }

    /// Bakes the ramp to one atlas row of `RAMP_WIDTH` RGBA8 texels; texel `i` holds the value at
    /// its centre, `(i + 0.5) / RAMP_WIDTH`.
    pub fn bake(&self) -> Vec<[u8; 4]> {
        (0..RAMP_WIDTH)
            .map(|i| {
                let v = self.evaluate((i as f32 + 0.5) / RAMP_WIDTH as f32);
                let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
                [q(v[0]), q(v[1]), q(v[2]), 255]
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_band_ramp_bakes_to_exactly_three_values_in_order() {
        let row = Ramp::bands(&[0.2, 0.6, 1.0]).bake();
        assert_eq!(row.len(), RAMP_WIDTH as usize);
        let mut distinct: Vec<[u8; 4]> = row.clone();
        distinct.dedup();
        assert_eq!(
            distinct,
            vec![
                [51, 51, 51, 255],
                [153, 153, 153, 255],
                [255, 255, 255, 255]
            ]
        );
        // Band edges sit at the stops: texel 85 is at u = 0.334 (> 1/3), texel 84 below it.
        assert_eq!(row[84][0], 51);
        assert_eq!(row[85][0], 153);
    }

    #[test]
    fn linear_ramp_interpolates_and_clamps() {
        let ramp = Ramp::new(
            RampMode::Linear,
            vec![
                Stop {
                    at: 0.25,
                    value: [0.0; 3],
                },
                Stop {
                    at: 0.75,
                    value: [1.0; 3],
                },
            ],
        );
        assert_eq!(ramp.evaluate(0.0), [0.0; 3]);
        assert!((ramp.evaluate(0.5)[0] - 0.5).abs() < 1e-6);
        assert_eq!(ramp.evaluate(2.0), [1.0; 3]);
    }

    #[test]
    fn unsorted_and_empty_stops_do_not_panic() {
        let ramp = Ramp::new(
            RampMode::Step,
            vec![
                Stop {
                    at: 0.5,
                    value: [1.0; 3],
                },
                Stop {
                    at: 0.0,
                    value: [0.0; 3],
                },
            ],
        );
        assert_eq!(ramp.evaluate(0.25), [0.0; 3]);
        assert_eq!(ramp.evaluate(0.75), [1.0; 3]);
        let empty = Ramp::new(RampMode::Step, vec![]);
        assert_eq!(empty.bake()[0], [255, 255, 255, 255]);
    }
}
