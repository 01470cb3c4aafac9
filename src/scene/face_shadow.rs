//! SDF face shadows (the Genshin-style technique): a material's directional-light term on a face
//! comes from a threshold map in the face's UV space instead of N·L, so the shadow's shape is the
//! one painted and moves smoothly and one way as the light turns. The light's angle θ around the
//! head (0° in front, 180° behind, in the plane of the head's `forward` and `right` axes) lights a
//! texel when θ ≤ its threshold (the map's value × 180°); the map is drawn for a light on the
//! face's right (+`right`) and read mirrored (u → 1 − u) for one on the left.
//!
//! The baker makes the map from masks of the lit area at known angles: each texel's threshold
//! interpolates, by signed distance to the two masks' boundaries, between the angles of the masks
//! it changes between (lit in one, unlit in the next).

use serde::{Deserialize, Serialize};

use crate::numbers;

/// A material's face shadow: the threshold map and the head's axes in object space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaceShadow {
    /// A greyscale image (the red channel is read), path relative to the project.
    pub map: String,
    /// The way the face looks, in the object's coordinates.
    #[serde(deserialize_with = "numbers::direction")]
    pub forward: glam::Vec3,
    /// The face's right (the map's light side), in the object's coordinates.
    #[serde(deserialize_with = "numbers::direction")]
    pub right: glam::Vec3,
    /// How soft the shadow's edge is, in threshold units (0..1 of 180°): 0 is hard.
    #[serde(default = "default_feather", deserialize_with = "numbers::unit")]
    pub feather: f32,
}

fn default_feather() -> f32 {
    0.01
}

/// The light's angle around the head in degrees (0 in front, 180 behind) and whether it is on the
/// face's left (the map then read mirrored), from the direction toward the light.
pub fn light_angle(to_light: glam::Vec3, forward: glam::Vec3, right: glam::Vec3) -> (f32, bool) {
    let (f, r) = (to_light.dot(forward), to_light.dot(right));
    (r.abs().atan2(f).to_degrees(), r < 0.0)
}

/// Why masks cannot be baked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BakeError {
    #[error("expected at least two masks, found {0}")]
    TooFew(usize),
    #[error("{count} masks but {angles} angles: give one angle per mask")]
    Count { count: usize, angles: usize },
    #[error("{first} is {a}, {other} is {b}: every mask must have the same size")]
    Sizes {
        first: String,
        a: String,
        other: String,
        b: String,
    },
    #[error("angle {0}: expected degrees in 0..=180, each once")]
    Angle(f32),
    #[error(
        "the masks are not nested: texel ({x}, {y}) is unlit in {unlit} ({unlit_deg}°) but lit in \
         {lit} ({lit_deg}°), farther round; the lit area may only shrink as the light goes from \
         front to back"
    )]
    NotNested {
        x: u32,
        y: u32,
        unlit: String,
        unlit_deg: f32,
        lit: String,
        lit_deg: f32,
    },
}

/// One mask: its name (for messages), the light's angle, and whether each texel is lit.
pub struct Mask {
    pub name: String,
    pub angle: f32,
    pub width: u32,
    pub height: u32,
    pub lit: Vec<bool>,
}

/// Squared distance transform of one row or column (Felzenszwalb and Huttenlocher): `f` holds
/// 0 at feature texels and a large value elsewhere; `d` gets each texel's squared distance.
fn distance_1d(f: &[f32], d: &mut [f32], v: &mut [usize], z: &mut [f32]) {
    let n = f.len();
    // Where the parabolas from texels q and p cross.
    let cross = |q: usize, p: usize| {
        ((f[q] + (q * q) as f32) - (f[p] + (p * p) as f32)) / (2 * q - 2 * p) as f32
    };
    let mut k = 0;
    v[0] = 0;
    z[0] = f32::NEG_INFINITY;
    z[1] = f32::INFINITY;
    for q in 1..n {
        let mut s = cross(q, v[k]);
        // z[0] is −∞, so this stops at k = 0 at the latest.
        while s <= z[k] {
            k -= 1;
            s = cross(q, v[k]);
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f32::INFINITY;
    }
    k = 0;
    for (q, out) in d.iter_mut().enumerate() {
        while z[k + 1] < q as f32 {
            k += 1;
        }
        let p = v[k];
        *out = (q as f32 - p as f32).powi(2) + f[p];
    }
}

/// The exact Euclidean distance from each texel to the nearest texel where `feature` is true.
fn distance(feature: &[bool], w: usize, h: usize) -> Vec<f32> {
    let far = ((w * w + h * h) as f32) * 4.0 + 1.0;
    let mut grid: Vec<f32> = feature.iter().map(|&f| if f { 0.0 } else { far }).collect();
    let n = w.max(h);
    let (mut f, mut d) = (vec![0.0; n], vec![0.0; n]);
    let (mut v, mut z) = (vec![0usize; n], vec![0.0f32; n + 1]);
    for x in 0..w {
        for y in 0..h {
            f[y] = grid[y * w + x];
        }
        distance_1d(&f[..h], &mut d[..h], &mut v, &mut z);
        for y in 0..h {
            grid[y * w + x] = d[y];
        }
    }
    for y in 0..h {
        let row = &mut grid[y * w..(y + 1) * w];
        f[..w].copy_from_slice(row);
        distance_1d(&f[..w], &mut d[..w], &mut v, &mut z);
        for (out, sq) in row.iter_mut().zip(&d[..w]) {
            *out = sq.sqrt();
        }
    }
    grid
}

/// Signed distance to a mask's boundary: positive inside the lit area, negative outside, the
/// boundary halfway between a lit texel and an unlit one.
fn signed_distance(lit: &[bool], w: usize, h: usize) -> Vec<f32> {
    let unlit: Vec<bool> = lit.iter().map(|l| !l).collect();
    let (to_unlit, to_lit) = (distance(&unlit, w, h), distance(lit, w, h));
    (lit.iter().zip(to_unlit.iter().zip(&to_lit)))
        .map(|(&l, (&out, &inn))| if l { out - 0.5 } else { 0.5 - inn })
        .collect()
}

/// The threshold map (0..1 of 180°, one value a texel) baked from `masks`.
pub fn bake(mut masks: Vec<Mask>) -> Result<Vec<f32>, BakeError> {
    if masks.len() < 2 {
        return Err(BakeError::TooFew(masks.len()));
    }
    let (w, h) = (masks[0].width, masks[0].height);
    if let Some(m) = masks.iter().find(|m| (m.width, m.height) != (w, h)) {
        return Err(BakeError::Sizes {
            first: masks[0].name.clone(),
            a: format!("{w}x{h}"),
            other: m.name.clone(),
            b: format!("{}x{}", m.width, m.height),
        });
    }
    masks.sort_by(|a, b| a.angle.total_cmp(&b.angle));
    for pair in masks.windows(2) {
        if pair[0].angle == pair[1].angle {
            return Err(BakeError::Angle(pair[0].angle));
        }
    }
    if let Some(m) = masks.iter().find(|m| !(0.0..=180.0).contains(&m.angle)) {
        return Err(BakeError::Angle(m.angle));
    }
    // Nested: lit at a larger angle only where lit at every smaller one.
    for pair in masks.windows(2) {
        let (near, far) = (&pair[0], &pair[1]);
        if let Some(i) = (0..near.lit.len()).find(|&i| far.lit[i] && !near.lit[i]) {
            return Err(BakeError::NotNested {
                x: i as u32 % w,
                y: i as u32 / w,
                unlit: near.name.clone(),
                unlit_deg: near.angle,
                lit: far.name.clone(),
                lit_deg: far.angle,
            });
        }
    }
    let (wu, hu) = (w as usize, h as usize);
    // The masks' signed distances, two at a time over the cores.
    let sdfs: Vec<Vec<f32>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (masks.iter())
            .map(|m| scope.spawn(move || signed_distance(&m.lit, wu, hu)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_default())
            .collect()
    });
    let last = masks.len() - 1;
    let map = (0..wu * hu)
        .map(|i| {
            // The last mask that lights the texel; it changes between that one and the next.
            match (0..=last).rev().find(|&k| masks[k].lit[i]) {
                None => 0.0,
                Some(k) if k == last => 1.0,
                Some(k) => {
                    let (a, b) = (sdfs[k][i], sdfs[k + 1][i]);
                    let t = (a / (a - b).max(1e-6)).clamp(0.0, 1.0);
                    (masks[k].angle + t * (masks[k + 1].angle - masks[k].angle)) / 180.0
                }
            }
        })
        .collect();
    Ok(map)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mask(name: &str, angle: f32, w: u32, h: u32, lit: impl Fn(u32, u32) -> bool) -> Mask {
        Mask {
            name: name.into(),
            angle,
            width: w,
            height: h,
            lit: (0..w * h).map(|i| lit(i % w, i / w)).collect(),
        }
    }

    #[test]
    fn the_distance_transform_is_exact() {
        let (w, h) = (40, 30);
        let feature: Vec<bool> = (0..w * h)
            .map(|i| i == 7 * w + 11 || i == 25 * w + 33)
            .collect();
        let d = distance(&feature, w, h);
        for y in 0..h {
            for x in 0..w {
                let e = |fx: usize, fy: usize| {
                    (((x as f32 - fx as f32).powi(2)) + ((y as f32 - fy as f32).powi(2))).sqrt()
                };
                let want = e(11, 7).min(e(33, 25));
                assert!((d[y * w + x] - want).abs() < 1e-3, "({x}, {y})");
            }
        }
    }

    #[test]
    fn a_threshold_moves_the_boundary_between_two_masks() {
        // Lit left of x = 20 at 30°, left of x = 10 at 90°: the boundary at 60° is near x = 15.
        let a = mask("a", 30.0, 40, 4, |x, _| x < 20);
        let b = mask("b", 90.0, 40, 4, |x, _| x < 10);
        let map = bake(vec![b, a]).unwrap();
        let lit_at = |deg: f32| (0..40).filter(|&x| map[x] * 180.0 >= deg).count();
        assert_eq!(lit_at(30.0), 20);
        assert_eq!(lit_at(90.0), 10);
        assert!((14..=16).contains(&lit_at(60.0)), "{}", lit_at(60.0));
    }

    #[test]
    fn bad_masks_are_refused_naming_what_is_wrong() {
        let a = || mask("a.png", 20.0, 8, 8, |x, _| x < 4);
        assert_eq!(bake(vec![a()]), Err(BakeError::TooFew(1)));
        let small = mask("s.png", 60.0, 4, 8, |_, _| false);
        assert!(matches!(
            bake(vec![a(), small]),
            Err(BakeError::Sizes { .. })
        ));
        // Lit again farther round: (6, 0) is unlit at 20° but lit at 60°.
        let b = mask("b.png", 60.0, 8, 8, |x, _| x < 2 || x == 6);
        let e = bake(vec![a(), b]).unwrap_err();
        assert_eq!(
            e,
            BakeError::NotNested {
                x: 6,
                y: 0,
                unlit: "a.png".into(),
                unlit_deg: 20.0,
                lit: "b.png".into(),
                lit_deg: 60.0
            }
        );
        assert!(e.to_string().contains("texel (6, 0)"));
    }
}
