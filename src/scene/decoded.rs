//! A scene's decoded images: each content decoded once, all of them under one budget.
//!
//! A scene can name one file under many spellings (`t.png`, `./t.png`, `assets/../assets/t.png`),
//! a glTF can point 24 `images[]` at one PNG, an MTL can repeat a `map_Kd`: decoded one by one,
//! an 8192² texture named 24 times is 6 GB. Here an image is keyed by its bytes (a hash of the
//! content and its length: every spelling, link, buffer view or data URI of the same picture is
//! one key), decoded the first time and shared (`Arc`) after; the renderer uploads each shared
//! image once. The decoded images of one load share [`SceneImages::BUDGET`]; an image that would
//! pass it is refused from its header (before decoding), naming the images already held.

use std::collections::HashMap;
use std::sync::Arc;

use super::image::Image;

/// Decoded images of one scene load, by content.
pub struct SceneImages {
    decoded: HashMap<(u64, usize), Arc<Image>>,
    /// What each decoded image holds (name as first named, bytes), largest first when reported.
    held: Vec<(String, u64)>,
    /// The sum of `held`'s bytes, kept as they are added (a file of thousands of images).
    total: u64,
    budget: u64,
}

impl Default for SceneImages {
    fn default() -> Self {
        SceneImages::with_budget(SceneImages::BUDGET)
    }
}

fn mib(bytes: u64) -> String {
    format!("{:.0} MiB", bytes as f64 / (1024.0 * 1024.0))
}

impl SceneImages {
    /// 1 GiB of RGBA8 (four 8192² textures, or 256 at 1024²).
    pub const BUDGET: u64 = 1 << 30;

    pub fn with_budget(budget: u64) -> SceneImages {
        SceneImages {
            decoded: HashMap::new(),
            held: Vec::new(),
            total: 0,
            budget,
        }
    }

    /// The bytes the decoded images hold in all.
    pub fn total(&self) -> u64 {
        self.total
    }

    /// Counts an image made from decoded ones (a tinted copy, an image read before this load)
    /// against the budget: refused, naming what is held, when it would pass it.
    pub fn hold(&mut self, name: &str, need: u64) -> Result<(), String> {
        self.fits(need)?;
        self.add(name, need);
        Ok(())
    }

    fn add(&mut self, name: &str, need: u64) {
        self.held.push((name.to_string(), need));
        self.total += need;
    }

    fn fits(&self, need: u64) -> Result<(), String> {
        if self.total + need <= self.budget {
            return Ok(());
        }
        let mut held = self.held.clone();
        held.sort_by_key(|h| std::cmp::Reverse(h.1));
        let named: Vec<String> = (held.iter().take(4))
            .map(|(n, b)| format!("{} ({})", crate::text::shown(n), mib(*b)))
            .collect();
        Err(format!(
            "it needs {} decoded, and the scene's images already hold {} of their {} budget \
             ({}{}): use smaller textures, or fewer",
            mib(need),
            mib(self.total()),
            mib(self.budget),
            named.join(", "),
            if held.len() > 4 { ", …" } else { "" }
        ))
    }

    /// `bytes` (a file `name`d so, for messages and for formats known by extension) decoded, or
    /// the image already decoded from the same bytes.
    pub fn decode(&mut self, bytes: &[u8], name: &str) -> Result<Arc<Image>, String> {
        let key = (crate::files::content_hash(bytes), bytes.len());
        if let Some(image) = self.decoded.get(&key) {
            return Ok(image.clone());
        }
        let (w, h) = Image::dimensions(bytes, Some(name))?;
        let need = w as u64 * h as u64 * 4;
        self.fits(need).map_err(|e| format!("{w}×{h}: {e}"))?;
        let image = Arc::new(Image::decode_file(bytes, name)?);
        self.add(name, need);
        self.decoded.insert(key, image.clone());
        Ok(image)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png(w: u32, h: u32, shade: u8) -> Vec<u8> {
        let img = image::RgbaImage::from_pixel(w, h, image::Rgba([shade, 0, 0, 255]));
        crate::files::png_bytes(&img).unwrap()
    }

    #[test]
    fn one_content_is_decoded_once_and_the_budget_names_what_it_holds() {
        let mut images = SceneImages::with_budget(3 * 64 * 64 * 4);
        let a = images.decode(&png(64, 64, 1), "a.png").unwrap();
        let again = images.decode(&png(64, 64, 1), "./a.png").unwrap();
        assert!(Arc::ptr_eq(&a, &again), "the same bytes decode once");
        assert_eq!(images.total(), 64 * 64 * 4);
        images.decode(&png(64, 64, 2), "b.png").unwrap();
        images.decode(&png(64, 64, 3), "c.png").unwrap();
        let refused = images.decode(&png(64, 64, 4), "d.png").unwrap_err();
        assert!(
            refused.contains("a.png") && refused.contains("budget"),
            "{refused}"
        );
        assert_eq!(
            images.total(),
            3 * 64 * 64 * 4,
            "a refused image holds nothing"
        );
    }
}
