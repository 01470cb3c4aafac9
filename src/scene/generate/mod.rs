//! The deterministic generator of the built-in assets (`toonbox generate-assets DIR`).
//!
//! The default scene's meshes and textures are made here, procedurally, and the output is committed
//! under `assets/`, so the scene loads through tobj and image exactly like user content. The same
//! seed always gives the same files; `tests/library/builtin.rs` regenerates them and compares with the
//! committed copies, so the generator and the assets cannot drift apart.

mod forest;
mod meshes;
mod textures;

/// Cube-map face texel directions, shared with the equirectangular sky's conversion.
pub use textures::cube_direction;

use std::path::Path;

/// Every generated asset: project-relative path and file contents.
pub fn files() -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = meshes::all()
        .into_iter()
        .map(|(name, obj)| (format!("assets/meshes/{name}.obj"), obj.into_bytes()))
        .collect();
    for (path, image) in textures::all() {
        out.push((path, encode_png(&image)));
    }
    out.push(("scenes/forest.ron".into(), forest::scene().into_bytes()));
    out
}

/// Writes every generated asset below `dir` (a project folder).
pub fn write_all(dir: &Path) -> Result<Vec<String>, crate::files::FileError> {
    let mut written = Vec::new();
    for (path, bytes) in files() {
        crate::files::write_atomically(&dir.join(&path), &bytes)?;
        written.push(path);
    }
    Ok(written)
}

fn encode_png(image: &image::RgbaImage) -> Vec<u8> {
    let mut bytes = Vec::new();
    // Encoding an in-memory RGBA8 buffer to PNG cannot fail.
    let _ = image.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    );
    bytes
}

/// A small deterministic hash → 0..1, the only source of "randomness" in the generator.
pub(crate) fn hash(a: i32, b: i32, seed: u32) -> f32 {
    let mut h = (a as u32).wrapping_mul(0x8da6_b343)
        ^ (b as u32).wrapping_mul(0xd816_3841)
        ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    (h & 0x00ff_ffff) as f32 / 0x0100_0000 as f32
}

/// Smooth 2D value noise in 0..1.
pub(crate) fn value_noise(x: f32, y: f32, seed: u32) -> f32 {
    let (xi, yi) = (x.floor() as i32, y.floor() as i32);
    let (fx, fy) = (x - x.floor(), y - y.floor());
    let s = |t: f32| t * t * (3.0 - 2.0 * t);
    let (sx, sy) = (s(fx), s(fy));
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    lerp(
        lerp(hash(xi, yi, seed), hash(xi + 1, yi, seed), sx),
        lerp(hash(xi, yi + 1, seed), hash(xi + 1, yi + 1, seed), sx),
        sy,
    )
}
