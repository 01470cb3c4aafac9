//! `toonbox bake-face-shadow`: masks of a face's lit area at known light angles (black and white
//! images, any format toonbox reads) baked into one face-shadow threshold map (`scene::face_shadow`),
//! written as a greyscale PNG, atomically and never over a mask.

use std::path::{Path, PathBuf};

use crate::files::{self, FileKind};
use crate::scene::face_shadow::{self, Mask};

/// The largest mask side toonbox bakes (a 16k² mask is 256 M texels).
const MAX_SIDE: u32 = 8192;

/// What a bake made: the map's size and the milliseconds the bake itself took.
pub struct Baked {
    pub width: u32,
    pub height: u32,
    pub ms: f64,
}

/// Reads one mask: lit where its luminance is at least half.
pub fn read_mask(path: &Path, angle: f32) -> Result<Mask, String> {
    let shown = crate::text::shown_path(path);
    let bytes = files::read(path, FileKind::Image).map_err(|e| e.to_string())?;
    let not_image = |e: image::ImageError| format!("{shown}: not an image toonbox reads: {e}");
    let reader = || image::ImageReader::new(std::io::Cursor::new(&bytes)).with_guessed_format();
    // The size first: a file may claim any size, and nothing is decoded past the limit.
    let (w, h) = (reader().map_err(|e| e.to_string())?)
        .into_dimensions()
        .map_err(not_image)?;
    if w.max(h) > MAX_SIDE {
        return Err(format!(
            "{shown}: {w}x{h} is over the {MAX_SIDE} px toonbox bakes"
        ));
    }
    let image = (reader().map_err(|e| e.to_string())?)
        .decode()
        .map_err(not_image)?;
    let grey = image.to_luma8();
    Ok(Mask {
        name: shown.to_string(),
        angle,
        width: grey.width(),
        height: grey.height(),
        lit: grey.pixels().map(|p| p.0[0] >= 128).collect(),
    })
}

/// Bakes `masks` (one per angle, in degrees) into `output`.
pub fn bake_files(masks: &[PathBuf], angles: &[f32], output: &Path) -> Result<Baked, String> {
    if masks.len() != angles.len() {
        return Err(face_shadow::BakeError::Count {
            count: masks.len(),
            angles: angles.len(),
        }
        .to_string());
    }
    files::refuse_overwriting_inputs(output, masks.iter().map(PathBuf::as_path))?;
    let read: Vec<Mask> = (masks.iter().zip(angles))
        .map(|(path, &angle)| read_mask(path, angle))
        .collect::<Result<_, _>>()?;
    let (width, height) = (
        read.first().map_or(0, |m| m.width),
        read.first().map_or(0, |m| m.height),
    );
    let started = std::time::Instant::now();
    let map = face_shadow::bake(read).map_err(|e| e.to_string())?;
    let ms = started.elapsed().as_secs_f64() * 1000.0;
    let image = image::GrayImage::from_raw(
        width,
        height,
        map.iter().map(|t| (t * 255.0).round() as u8).collect(),
    )
    .ok_or("the baked map has the wrong size")?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    (image.write_to(&mut bytes, image::ImageFormat::Png)).map_err(|e| e.to_string())?;
    files::write_output(output, bytes.get_ref()).map_err(|e| e.to_string())?;
    Ok(Baked { width, height, ms })
}
