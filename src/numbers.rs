//! Numbers from scene files and screenshot metadata, checked where they are parsed.
//!
//! Every `f32` of a scene goes through one of these deserializers (`#[serde(deserialize_with)]`),
//! so a NaN, an infinity (RON reads `1e39` as one) or a value out of its range is an error at the
//! value's own line and column, naming what was expected. The ranges are generous: they keep the
//! arithmetic of the renderer finite, not the artist's choices small.

use glam::Vec3;
use serde::de::Error;
use serde::{Deserialize, Deserializer};

/// The largest coordinate (positions, directions, offsets) toonbox accepts, in scene units. Beyond
/// it, products in the view and lighting maths overflow `f32`.
pub const MAX_COORD: f32 = 1.0e6;
/// The largest intensity, coefficient or exponent.
pub const MAX_SCALAR: f32 = 1.0e6;
/// Colour components (sRGB; above 1 over-brightens).
pub const MAX_COLOR: f32 = 100.0;

/// `x` when it is finite and in [lo, hi] (with `open`: in (lo, hi)), else what was expected of
/// `what` and what was found. Also the check of the numbers a glTF file gives (`scene::gltf`).
pub fn checked(x: f32, lo: f32, hi: f32, open: bool, what: &str) -> Result<f32, String> {
    let ok = x.is_finite()
        && if open {
            x > lo && x < hi
        } else {
            x >= lo && x <= hi
        };
    if ok {
        Ok(x)
    } else if !x.is_finite() {
        Err(format!("expected a finite number for {what}, found {x}"))
    } else {
        let (l, r) = if open { ("(", ")") } else { ("[", "]") };
        Err(format!("{what} must be in {l}{lo}, {hi}{r}, found {x}"))
    }
}

fn in_range<E: Error>(x: f32, lo: f32, hi: f32, open: bool, what: &str) -> Result<f32, E> {
    checked(x, lo, hi, open, what).map_err(|e| match x.is_finite() {
        true => E::custom(e),
        false => E::custom(format!(
            "{e} (RON reads numbers beyond ±3.4e38 as infinite)"
        )),
    })
}

/// Any finite number (post parameters; their `@range` is applied later).
pub fn finite<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    in_range(
        f32::deserialize(d)?,
        f32::MIN,
        f32::MAX,
        false,
        "this value",
    )
}

/// A coordinate: finite, within ±`MAX_COORD`.
pub fn coord<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    in_range(
        f32::deserialize(d)?,
        -MAX_COORD,
        MAX_COORD,
        false,
        "a coordinate",
    )
}

/// A point, direction, rotation or scale: three coordinates.
pub fn vec3<'de, D: Deserializer<'de>>(d: D) -> Result<Vec3, D::Error> {
    let v = Vec3::deserialize(d)?;
    for x in v.to_array() {
        in_range::<D::Error>(x, -MAX_COORD, MAX_COORD, false, "a coordinate")?;
    }
    Ok(v)
}

/// A direction: three coordinates, not all zero.
pub fn direction<'de, D: Deserializer<'de>>(d: D) -> Result<Vec3, D::Error> {
    let v = vec3(d)?;
    if v.length_squared() < 1e-12 {
        return Err(D::Error::custom("a direction must not be (0, 0, 0)"));
    }
    Ok(v)
}

/// An sRGB colour: components in [0, `MAX_COLOR`].
pub fn color<'de, D: Deserializer<'de>>(d: D) -> Result<[f32; 3], D::Error> {
    let c = <[f32; 3]>::deserialize(d)?;
    for x in c {
        in_range::<D::Error>(x, 0.0, MAX_COLOR, false, "a colour component")?;
    }
    Ok(c)
}

/// An intensity, coefficient or exponent: in [0, `MAX_SCALAR`].
pub fn non_negative<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    in_range(f32::deserialize(d)?, 0.0, MAX_SCALAR, false, "this value")
}

/// A clip distance: in (0, `MAX_COORD`).
pub fn distance<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    in_range(
        f32::deserialize(d)?,
        0.0,
        MAX_COORD,
        true,
        "a clip distance",
    )
}

/// A field of view or a cone angle in degrees: in (0, 180).
pub fn angle<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    in_range(
        f32::deserialize(d)?,
        0.0,
        180.0,
        true,
        "an angle in degrees",
    )
}

/// A crease angle in degrees: in [0, 180].
pub fn crease<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    in_range(f32::deserialize(d)?, 0.0, 180.0, false, "a crease angle")
}

/// A small signed offset (depth bias): in [-1, 1].
pub fn bias<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    in_range(f32::deserialize(d)?, -1.0, 1.0, false, "a depth bias")
}

/// A fraction: in [0, 1] (rim width, feather).
pub fn unit<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    in_range(f32::deserialize(d)?, 0.0, 1.0, false, "a value")
}

/// A shift of a ramp coordinate: in [-1, 1].
pub fn shift<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    in_range(
        f32::deserialize(d)?,
        -1.0,
        1.0,
        false,
        "a ramp-coordinate shift",
    )
}

/// Vectors of any finite numbers (post parameters).
pub fn finite_array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f32; N], D::Error>
where
    [f32; N]: Deserialize<'de>,
{
    let v = <[f32; N]>::deserialize(d)?;
    for x in v {
        in_range::<D::Error>(x, f32::MIN, f32::MAX, false, "this value")?;
    }
    Ok(v)
}
