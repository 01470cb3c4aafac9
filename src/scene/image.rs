//! Images as toonbox's textures hold them (sRGB RGBA8): decoding within a budget decided from the
//! header, placeholders, fitting to the device's limit, and an equirectangular sky cut into cube
//! faces. Its own module below the loaders (`assets`, `gltf`) that both decode images.

use glam::Vec3;

/// A decoded RGBA8 image.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Image {
    /// The placeholder for a texture that could not be loaded: an unmistakable magenta checker.
    pub fn checker() -> Image {
        let n = 64;
        let rgba = (0..n * n)
            .flat_map(|i| {
                if ((i % n) / 8 + (i / n) / 8) % 2 == 0 {
                    [255, 0, 255, 255]
                } else {
                    [40, 40, 40, 255]
                }
            })
            .collect();
        Image {
            width: n,
            height: n,
            rgba,
        }
    }

    pub fn solid(rgba: [u8; 4]) -> Image {
        Image {
            width: 1,
            height: 1,
            rgba: rgba.to_vec(),
        }
    }

    /// Decodes a PNG, JPEG, TGA, BMP, Radiance HDR or OpenEXR image within the default
    /// [`ImageBudget`].
    pub fn decode(bytes: &[u8]) -> Result<Image, String> {
        Image::decode_within(bytes, ImageBudget::DEFAULT, None)
    }

    /// Like [`Image::decode`], for a file called `name` (whose extension names formats that
    /// cannot be guessed from their bytes, as TGA).
    pub fn decode_file(bytes: &[u8], name: &str) -> Result<Image, String> {
        Image::decode_within(bytes, ImageBudget::DEFAULT, Some(name))
    }

    /// An image's width and height, from its header alone.
    pub fn dimensions(bytes: &[u8], name: Option<&str>) -> Result<(u32, u32), String> {
        reader(bytes, name)?
            .into_dimensions()
            .map_err(|e| e.to_string())
    }

    /// Decodes an image, refusing from its header alone one whose size is over `budget` (a tiny
    /// file can claim gigapixels).
    pub fn decode_within(
        bytes: &[u8],
        budget: ImageBudget,
        name: Option<&str>,
    ) -> Result<Image, String> {
        let reader = || reader(bytes, name);
        let (w, h) = Image::dimensions(bytes, name)?;
        if w > budget.max_side || h > budget.max_side || w as u64 * h as u64 > budget.max_pixels {
            return Err(format!(
                "{w}×{h} is larger than toonbox decodes ({0}×{0} at most, {1} Mpixel)",
                budget.max_side,
                budget.max_pixels / 1_000_000
            ));
        }
        let mut reader = reader()?;
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(budget.max_side);
        limits.max_image_height = Some(budget.max_side);
        // The decoder's buffer (up to RGBA f32 for HDR and EXR) plus the RGBA8 copy.
        limits.max_alloc = Some(budget.max_pixels * 20);
        reader.limits(limits);
        let img = srgb8(reader.decode().map_err(|e| e.to_string())?);
        debug_assert_eq!((img.width(), img.height()), (w, h));
        Ok(Image {
            width: img.width(),
            height: img.height(),
            rgba: img.into_raw(),
        })
    }

    /// A copy no larger than `max` on either side (aspect kept), for textures over the device's
    /// limit; `None` when it already fits.
    pub fn fit_within(&self, max: u32) -> Option<Image> {
        if self.width <= max && self.height <= max {
            return None;
        }
        let scale = max as f64 / self.width.max(self.height) as f64;
        let (w, h) = (
            ((self.width as f64 * scale) as u32).clamp(1, max),
            ((self.height as f64 * scale) as u32).clamp(1, max),
        );
        let img = image::ImageBuffer::<image::Rgba<u8>, &[u8]>::from_raw(
            self.width,
            self.height,
            &self.rgba[..],
        )?;
        let out = image::imageops::resize(&img, w, h, image::imageops::FilterType::Triangle);
        Some(Image {
            width: w,
            height: h,
            rgba: out.into_raw(),
        })
    }
}

/// A reader of `bytes` in the format they show (or, for TGA, which has no signature to guess
/// from, the one `name`'s extension says).
fn reader<'a>(
    bytes: &'a [u8],
    name: Option<&str>,
) -> Result<image::ImageReader<std::io::Cursor<&'a [u8]>>, String> {
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| e.to_string())?;
    if reader.format().is_none()
        && let Some(format) = name.and_then(|n| image::ImageFormat::from_path(n).ok())
    {
        reader.set_format(format);
    }
    Ok(reader)
}

/// An image as the sRGB RGBA8 toonbox's textures hold. Float images (HDR, EXR) hold linear light:
/// they are encoded to sRGB, values above 1 clipped; 8- and 16-bit ones are taken as sRGB already.
fn srgb8(decoded: image::DynamicImage) -> image::RgbaImage {
    use image::DynamicImage::{ImageRgb32F, ImageRgba32F};
    if !matches!(decoded, ImageRgb32F(_) | ImageRgba32F(_)) {
        return decoded.to_rgba8();
    }
    let linear = decoded.to_rgba32f();
    let mut out = image::RgbaImage::new(linear.width(), linear.height());
    for (o, p) in out.pixels_mut().zip(linear.pixels()) {
        // Infinite alpha is no alpha: opaque.
        let a = if p.0[3].is_finite() { p.0[3] } else { 1.0 };
        o.0 = crate::color::srgb8_pixel([p.0[0], p.0[1], p.0[2], a]);
    }
    out
}

/// How large an image toonbox decodes: decided from the header, before any pixel is decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImageBudget {
    pub max_side: u32,
    pub max_pixels: u64,
}

impl ImageBudget {
    /// 8192 on a side and 64 Mpixel (256 MiB as RGBA8): beyond what a toon texture needs, and
    /// bounded in memory and time.
    pub const DEFAULT: ImageBudget = ImageBudget {
        max_side: 8192,
        max_pixels: 8192 * 8192,
    };
}

/// The six cube faces (wgpu's layer order: +X, −X, +Y, −Y, +Z, −Z) an equirectangular image
/// shows, each a quarter of its width on a side (at most 2048), sampled bilinearly (wrapping
/// around in longitude).
pub fn cube_faces_from_equirect(image: &Image) -> Vec<Image> {
    let n = (image.width / 4).clamp(1, 2048);
    let (w, h) = (image.width as f32, image.height as f32);
    let texel = |x: i64, y: i64| {
        let x = x.rem_euclid(image.width as i64) as usize;
        let y = y.clamp(0, image.height as i64 - 1) as usize;
        let at = 4 * (y * image.width as usize + x);
        let p = &image.rgba[at..at + 4];
        [p[0], p[1], p[2], p[3]].map(f32::from)
    };
    let sample = |d: Vec3| {
        let d = d.normalize();
        let u = 0.5 + d.x.atan2(-d.z) / std::f32::consts::TAU;
        let v = d.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
        let (x, y) = (u * w - 0.5, v * h - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let mix =
            |a: [f32; 4], b: [f32; 4], t: f32| std::array::from_fn(|c| a[c] + (b[c] - a[c]) * t);
        let top = mix(texel(x0, y0), texel(x0 + 1, y0), fx);
        let bottom = mix(texel(x0, y0 + 1), texel(x0 + 1, y0 + 1), fx);
        mix(top, bottom, fy).map(|c: f32| c.round().clamp(0.0, 255.0) as u8)
    };
    // For face k, the direction through (s, t) in −1..1 (s right, t down), as cube maps look up.
    let direction = super::generate::cube_direction;
    (0..6)
        .map(|k| {
            let mut rgba = Vec::with_capacity(4 * (n * n) as usize);
            for j in 0..n {
                for i in 0..n {
                    let s = (i as f32 + 0.5) / n as f32 * 2.0 - 1.0;
                    let t = (j as f32 + 0.5) / n as f32 * 2.0 - 1.0;
                    rgba.extend(sample(direction(k, s, t)));
                }
            }
            Image {
                width: n,
                height: n,
                rgba,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_equirectangular_sky_becomes_the_faces_it_shows() {
        // Each texel says where it is: red = longitude (0..255 across), green = latitude (top 0).
        let (w, h) = (256u32, 128u32);
        let mut rgba = Vec::new();
        for y in 0..h {
            for x in 0..w {
                rgba.extend([x as u8, (y * 2) as u8, 0, 255]);
            }
        }
        let faces = cube_faces_from_equirect(&Image {
            width: w,
            height: h,
            rgba,
        });
        assert_eq!(faces.len(), 6);
        let centre = |f: &Image| {
            let at = 4 * ((f.height / 2) * f.width + f.width / 2) as usize;
            [f.rgba[at], f.rgba[at + 1]]
        };
        // −Z looks at the image's centre, +X a quarter to the right, +Z at the seam; up is the
        // top row, down the bottom one; the horizon is half way down.
        let near = |got: u8, want: f32| (got as f32 - want).abs() <= 3.0;
        let [r, g] = centre(&faces[5]);
        assert!(near(r, 128.0) && near(g, 128.0), "−Z: {r}, {g}");
        let [r, g] = centre(&faces[0]);
        assert!(near(r, 192.0) && near(g, 128.0), "+X: {r}, {g}");
        let [r, g] = centre(&faces[1]);
        assert!(near(r, 64.0) && near(g, 128.0), "−X: {r}, {g}");
        assert!(centre(&faces[2])[1] < 8, "+Y looks up");
        assert!(centre(&faces[3])[1] > 245, "−Y looks down");
    }
}
