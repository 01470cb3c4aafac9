//! Procedural textures of the default scene: brick albedo and its normal map, and the six faces of a
//! seamless toon sky (each texel is a function of its direction, so the cube has no seams).
//!
//! The sky's faces are 1024² and each texel averages 2×2 directions: a band's edge is a smooth
//! curve at a pixel or two of softness, where 128² faces drew it as a staircase of soft steps (the
//! "lighter rectangle" at the top of the default view). Flat bands compress to a few kilobytes.

use std::f32::consts::TAU;

use glam::Vec3;
use image::{Rgba, RgbaImage};

use super::hash;

const BRICK_SIZE: u32 = 256;
const BRICK_ROWS: u32 = 8;
const BRICK_COLS: u32 = 4;
const MORTAR: f32 = 0.07;
const SKY_SIZE: u32 = 1024;
/// Directions averaged per sky texel, along each axis.
const SKY_SAMPLES: u32 = 2;
/// Where the sky's horizon sits: `d.y` of its lowest light band. The default scene's sea is a
/// finite plane cut by the cameras' far planes, so its edge is seen a little below the true horizon
/// (1.76° below at the `main` camera, 1.67° at `castle`; the `high` camera does not see it). The
/// sky's haze band starts just below that, so the sea hides the band's foot and the band rests on
/// the sea's edge (tests/library/sky.rs checks it in a render). A sea reaching the horizon itself would draw a
/// thick depth edge there (the edges pass sees depth jump between grazing pixels).
pub const SKY_HORIZON_Y: f32 = -0.031;

/// Height of the brick wall at texel (x, y): 1 on a brick, 0 in the mortar, bevelled between.
/// Also returns the brick's (column, row) so its colour can vary. Wraps, so the texture tiles.
fn brick_at(x: i32, y: i32) -> (f32, i32, i32) {
    let n = BRICK_SIZE as i32;
    let (x, y) = (x.rem_euclid(n), y.rem_euclid(n));
    let row_h = BRICK_SIZE as f32 / BRICK_ROWS as f32;
    let col_w = BRICK_SIZE as f32 / BRICK_COLS as f32;
    let row = (y as f32 / row_h).floor();
    let shift = if row as i32 % 2 == 1 {
        col_w * 0.5
    } else {
        0.0
    };
    let xs = (x as f32 + 0.5 + shift).rem_euclid(BRICK_SIZE as f32);
    let col = (xs / col_w).floor();
    let fx = xs / col_w - col;
    let fy = (y as f32 + 0.5) / row_h - row;
    // Distance to the nearest mortar line, in units of the brick's height.
    let edge = (fx.min(1.0 - fx) * col_w / row_h).min(fy.min(1.0 - fy));
    let height = ((edge - MORTAR) / 0.08).clamp(0.0, 1.0);
    (height, col as i32 % BRICK_COLS as i32, row as i32)
}

fn brick_albedo() -> RgbaImage {
    RgbaImage::from_fn(BRICK_SIZE, BRICK_SIZE, |x, y| {
        let (h, col, row) = brick_at(x as i32, y as i32);
        let tint = 0.85 + 0.3 * hash(col, row, 5);
        let grain = 0.92 + 0.08 * hash(x as i32, y as i32, 9);
        let brick = [0.70 * tint, 0.36 * tint, 0.26 * tint];
        let mortar = [0.78, 0.75, 0.68];
        let mix = |b: f32, m: f32| {
            ((m + (b - m) * h) * grain * 255.0)
                .round()
                .clamp(0.0, 255.0) as u8
        };
        Rgba([
            mix(brick[0], mortar[0]),
            mix(brick[1], mortar[1]),
            mix(brick[2], mortar[2]),
            255,
        ])
    })
}

/// Tangent-space normals from the brick height map by central differences. Texture rows run down,
/// and the loader's tangent frame has B along increasing v (rows), so green encodes −∂h/∂row.
fn brick_normal() -> RgbaImage {
    let strength = 3.0;
    RgbaImage::from_fn(BRICK_SIZE, BRICK_SIZE, |x, y| {
        let h = |dx: i32, dy: i32| brick_at(x as i32 + dx, y as i32 + dy).0;
        let du = (h(1, 0) - h(-1, 0)) * 0.5 * strength;
        let dv = (h(0, 1) - h(0, -1)) * 0.5 * strength;
        let n = Vec3::new(-du, -dv, 1.0).normalize();
        let q = |v: f32| ((v * 0.5 + 0.5) * 255.0).round() as u8;
        Rgba([q(n.x), q(n.y), q(n.z), 255])
    })
}

/// The direction through texel (s, t) in -1..1 of cube face `face` (wgpu/Vulkan layer order
/// +X, −X, +Y, −Y, +Z, −Z).
pub fn cube_direction(face: usize, s: f32, t: f32) -> Vec3 {
    match face {
        0 => Vec3::new(1.0, -t, -s),
        1 => Vec3::new(-1.0, -t, s),
        2 => Vec3::new(s, 1.0, t),
        3 => Vec3::new(s, -1.0, -t),
        4 => Vec3::new(s, -t, 1.0),
        _ => Vec3::new(-s, -t, -1.0),
    }
    .normalize()
}

/// The toon sky in a direction: banded gradient, a hard-edged sun, a sea-blue band below the horizon
/// ([`SKY_HORIZON_Y`]).
pub fn sky_color(d: Vec3) -> [f32; 3] {
    let sun = Vec3::new(0.8, 0.5, 0.25).normalize();
    if d.dot(sun) > 0.9985 {
        return [1.0, 0.97, 0.82];
    }
    if d.dot(sun) > 0.997 {
        return [1.0, 0.9, 0.6];
    }
    let bands = [
        (-1.0, [0.23, 0.53, 0.80]),
        (SKY_HORIZON_Y, [0.80, 0.90, 0.98]),
        (0.08, [0.62, 0.80, 0.97]),
        (0.25, [0.45, 0.68, 0.94]),
        (0.5, [0.33, 0.56, 0.90]),
    ];
    bands
        .iter()
        .rev()
        .find(|(from, _)| d.y >= *from)
        .map_or(bands[0].1, |b| b.1)
}

fn sky_face(face: usize) -> RgbaImage {
    let n = (SKY_SIZE * SKY_SAMPLES) as f32;
    let weight = 1.0 / (SKY_SAMPLES * SKY_SAMPLES) as f32;
    RgbaImage::from_fn(SKY_SIZE, SKY_SIZE, |x, y| {
        let mut c = Vec3::ZERO;
        for j in 0..SKY_SAMPLES {
            for i in 0..SKY_SAMPLES {
                let s = 2.0 * ((x * SKY_SAMPLES + i) as f32 + 0.5) / n - 1.0;
                let t = 2.0 * ((y * SKY_SAMPLES + j) as f32 + 0.5) / n - 1.0;
                c += Vec3::from(sky_color(cube_direction(face, s, t))) * weight;
            }
        }
        let q = |v: f32| (v * 255.0).round() as u8;
        Rgba([q(c.x), q(c.y), q(c.z), 255])
    })
}

/// Tileable value noise (period `p` cells) for the grass.
fn tiled_noise(x: f32, y: f32, p: i32, seed: u32) -> f32 {
    let (xi, yi) = (x.floor() as i32, y.floor() as i32);
    let (fx, fy) = (x - x.floor(), y - y.floor());
    let s = |t: f32| t * t * (3.0 - 2.0 * t);
    let h = |a: i32, b: i32| hash(a.rem_euclid(p), b.rem_euclid(p), seed);
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    lerp(
        lerp(h(xi, yi), h(xi + 1, yi), s(fx)),
        lerp(h(xi, yi + 1), h(xi + 1, yi + 1), s(fx)),
        s(fy),
    )
}

/// A tiling normal map of soft grass tufts: three octaves of value noise as height.
fn grass_normal() -> RgbaImage {
    const SIZE: u32 = 128;
    let height = |x: i32, y: i32| {
        let (u, v) = (x as f32 / SIZE as f32, y as f32 / SIZE as f32);
        [(8, 0.6), (16, 0.3), (32, 0.1)]
            .iter()
            .map(|&(p, w)| w * tiled_noise(u * p as f32, v * p as f32, p, 31 + p as u32))
            .sum::<f32>()
    };
    let strength = 3.5;
    RgbaImage::from_fn(SIZE, SIZE, |x, y| {
        let (x, y) = (x as i32, y as i32);
        let du = (height(x + 1, y) - height(x - 1, y)) * 0.5 * strength;
        let dv = (height(x, y + 1) - height(x, y - 1)) * 0.5 * strength;
        let n = Vec3::new(-du, -dv, 1.0).normalize();
        let q = |v: f32| ((v * 0.5 + 0.5) * 255.0).round() as u8;
        Rgba([q(n.x), q(n.y), q(n.z), 255])
    })
}

/// The face lab's face-shadow map, baked (as `bake-face-shadow` does) from masks of the head's
/// lit area drawn analytically at 20°, 60°, 100° and 160°: lit right of a wavy line that moves right
/// as the light goes round, the whole face at 20°.
fn face_shadow() -> RgbaImage {
    use crate::scene::face_shadow::{Mask, bake};
    let side = 256;
    let masks = [20.0f32, 60.0, 100.0, 160.0].map(|deg| {
        let t = deg / 180.0;
        let lit = (0..side * side)
            .map(|i| {
                let (u, v) = (
                    (i % side) as f32 / side as f32,
                    (i / side) as f32 / side as f32,
                );
                u > -0.15 + 1.2 * t + 0.06 * (TAU * v).sin() * t * (1.0 - t)
            })
            .collect();
        Mask {
            name: format!("mask {deg}"),
            angle: deg,
            width: side,
            height: side,
            lit,
        }
    });
    let map = bake(masks.into()).unwrap_or_default();
    RgbaImage::from_fn(side, side, |x, y| {
        let t = map.get((y * side + x) as usize).copied().unwrap_or(0.0);
        let v = (t * 255.0).round() as u8;
        Rgba([v, v, v, 255])
    })
}

/// A studio MatCap: a soft key light up and to the left, a rim below, as such captures look.
fn matcap() -> RgbaImage {
    let side = 128;
    RgbaImage::from_fn(side, side, |x, y| {
        let (u, v) = (
            (x as f32 + 0.5) / side as f32 * 2.0 - 1.0,
            1.0 - (y as f32 + 0.5) / side as f32 * 2.0,
        );
        let r2 = u * u + v * v;
        let n = Vec3::new(u, v, (1.0 - r2).max(0.0).sqrt());
        let key = n
            .dot(Vec3::new(-0.45, 0.6, 0.66).normalize())
            .max(0.0)
            .powf(18.0);
        let rim = (1.0 - n.z).powf(3.0) * (0.5 - 0.5 * v);
        let c = (0.08 + 0.9 * key + 0.35 * rim).min(1.0);
        let q = |k: f32| (c * k * 255.0).round() as u8;
        Rgba([q(1.0), q(0.97), q(0.92), 255])
    })
}

/// Every generated texture by project-relative path.
pub fn all() -> Vec<(String, RgbaImage)> {
    let mut out = vec![
        (
            "assets/textures/brick_albedo.png".to_string(),
            brick_albedo(),
        ),
        (
            "assets/textures/brick_normal.png".to_string(),
            brick_normal(),
        ),
        (
            "assets/textures/grass_normal.png".to_string(),
            grass_normal(),
        ),
        ("assets/textures/face_shadow.png".to_string(), face_shadow()),
        ("assets/textures/matcap.png".to_string(), matcap()),
    ];
    for (i, name) in ["px", "nx", "py", "ny", "pz", "nz"].iter().enumerate() {
        out.push((format!("assets/sky/{name}.png"), sky_face(i)));
    }
    out
}
