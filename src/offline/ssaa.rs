//! Supersampling (`--ssaa k`): the frame is rendered k times larger and each k×k block averaged into
//! one output pixel, in linear light (a box filter over the output pixel's footprint: the exact
//! area average, so an edge's coverage becomes its grey). Lengths given in pixels — outline and
//! line widths, stroke widths, hatching spacing, `@px` post parameters — are multiplied by k, so
//! a line is as wide in the output as without supersampling. The large frame is read back and
//! averaged stripe by stripe: only one output row is held beside a stripe.

use crate::scene::Scene;
use crate::scene::lines::OutlineSpace;
use crate::scene::shading::HatchSpace;

/// `scene` with every length in pixels multiplied by `k`.
pub fn scaled_scene(scene: &Scene, k: f32) -> Scene {
    let mut scene = scene.clone();
    for m in scene.materials.values_mut() {
        if let Some(o) = m
            .outline
            .as_mut()
            .filter(|o| o.space == OutlineSpace::Screen)
        {
            o.width *= k;
        }
        if let Some(line) = &mut m.line {
            line.width *= k;
        }
        if let Some(h) = m
            .hatching
            .as_mut()
            .filter(|h| h.space == HatchSpace::Screen)
        {
            h.spacing *= k;
        }
    }
    let s = &mut scene.silhouettes;
    s.width_px *= k;
    s.texture_length_px *= k;
    s.wobble_px *= k;
    s.wobble_scale_px *= k;
    scene
}

/// Averages k×k blocks of a frame's rows (fed in order, any number at a time, in the frame's
/// format: RGBA8 sRGB or RGBA16 float) into a linear image 1/k the size.
pub struct Downsample {
    k: u32,
    format: wgpu::TextureFormat,
    width: u32,
    /// Linear sums of the output row being filled (RGBA).
    sums: Vec<f32>,
    out: image::Rgba32FImage,
}

impl Downsample {
    /// For a `k·w × k·h` frame of `format`.
    pub fn new(k: u32, (w, h): (u32, u32), format: wgpu::TextureFormat) -> Downsample {
        Downsample {
            k,
            format,
            width: w,
            sums: vec![0.0; 4 * w as usize],
            out: image::Rgba32FImage::new(w, h),
        }
    }

    /// Rows of the large frame from row `y` on (tightly packed, `k·w` pixels each).
    pub fn push(&mut self, y: u32, rows: &[u8]) {
        let texel = self.format.block_copy_size(None).unwrap_or(4) as usize;
        let big_row = texel * (self.k * self.width) as usize;
        for (i, row) in rows.chunks_exact(big_row).enumerate() {
            let y = y + i as u32;
            let pixels = crate::render::readback::linear_pixels(self.format, row);
            for (x, p) in pixels.enumerate() {
                let at = 4 * (x / self.k as usize);
                for (sum, value) in self.sums[at..at + 4].iter_mut().zip(p) {
                    *sum += value;
                }
            }
            if (y + 1).is_multiple_of(self.k) {
                self.finish_row(y / self.k);
            }
        }
    }

    fn finish_row(&mut self, out_y: u32) {
        let n = (self.k * self.k) as f32;
        if out_y < self.out.height() {
            for x in 0..self.width {
                let s = &self.sums[4 * x as usize..4 * x as usize + 4];
                self.out.put_pixel(
                    x,
                    out_y,
                    image::Rgba([s[0] / n, s[1] / n, s[2] / n, s[3] / n]),
                );
            }
        }
        self.sums.iter_mut().for_each(|s| *s = 0.0);
    }

    /// The averaged image, in linear light.
    pub fn finish(self) -> image::Rgba32FImage {
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_block_averages_in_linear_light() {
        // A 2×2 block of black and white, half each: linear 0.5, sRGB 188 (not 128).
        let mut d = Downsample::new(2, (1, 1), wgpu::TextureFormat::Rgba8UnormSrgb);
        d.push(0, &[0, 0, 0, 255, 255, 255, 255, 255]);
        d.push(1, &[255, 255, 255, 255, 0, 0, 0, 255]);
        let out = d.finish();
        assert_eq!(
            crate::color::srgb8_pixel(out.get_pixel(0, 0).0),
            [188, 188, 188, 255]
        );
    }
}
