//! Shade ramps: the 1D textures that turn a clamped lighting term into a cel band.
//!
//! A ramp is authored as colour stops in the scene file and baked to one row of the ramp atlas
//! (`RAMP_WIDTH` texels, `Rgba8Unorm`). Ramp values are *linear intensity multipliers*, not sRGB
//! colours: a grey of 0.5 halves the light. `Step` ramps hold each stop's value until the next stop
//! (hard cel bands, the reference's look); `Linear` ramps interpolate (soft toon). The renderer samples
//! the atlas with nearest filtering and clamp-to-edge, so a baked row is exactly what the shader sees.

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

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ramp {
    #[serde(default)]
    pub mode: RampMode,
    pub stops: Vec<Stop>,
}

impl Ramp {
    /// Evenly spaced hard bands of the given grey values, e.g. `[0.2, 0.6, 1.0]` for three bands.
    pub fn bands(values: &[f32]) -> Self {
        let n = values.len().max(1) as f32;
        Ramp {
            mode: RampMode::Step,
            stops: values
                .iter()
                .enumerate()
                .map(|(i, &v)| Stop {
                    at: i as f32 / n,
                    value: [v; 3],
                })
                .collect(),
        }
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
        let ramp = Ramp {
            mode: RampMode::Linear,
            stops: vec![
                Stop {
                    at: 0.25,
                    value: [0.0; 3],
                },
                Stop {
                    at: 0.75,
                    value: [1.0; 3],
                },
            ],
        };
        assert_eq!(ramp.evaluate(0.0), [0.0; 3]);
        assert!((ramp.evaluate(0.5)[0] - 0.5).abs() < 1e-6);
        assert_eq!(ramp.evaluate(2.0), [1.0; 3]);
    }

    #[test]
    fn unsorted_and_empty_stops_do_not_panic() {
        let ramp = Ramp {
            mode: RampMode::Step,
            stops: vec![
                Stop {
                    at: 0.5,
                    value: [1.0; 3],
                },
                Stop {
                    at: 0.0,
                    value: [0.0; 3],
                },
            ],
        };
        assert_eq!(ramp.evaluate(0.25), [0.0; 3]);
        assert_eq!(ramp.evaluate(0.75), [1.0; 3]);
        let empty = Ramp {
            mode: RampMode::Step,
            stops: vec![],
        };
        assert_eq!(empty.bake()[0], [255, 255, 255, 255]);
    }
}
