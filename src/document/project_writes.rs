//! The project files the editor writes, through the document, which knows the project: a ramp
//! as a PNG under `assets/ramps/` (the ramp painter's "save ramp as PNG", from the ramp's baked
//! rows) and a source file from the built-in code editor. Both are atomic; neither leaves the
//! project folder.

use std::path::PathBuf;

use super::Document;
use crate::scene::Ramp;
use crate::scene::ramp::RAMP_WIDTH;

impl Document {
    /// Writes `text` as the project file `path` (project-relative: the code editor's Ctrl+S),
    /// atomically; live reload takes it from there, as for an external editor. Refused in the
    /// built-in project (read-only) and for a path that leads outside the project folder.
    pub fn write_source(&self, path: &str, text: &str) -> Result<PathBuf, String> {
        let full = match self.project().resolve(path) {
            Ok(Some(full)) => full,
            Ok(None) => {
                return Err(
                    "the built-in project is read-only: `toonbox init DIR` makes an editable copy"
                        .into(),
                );
            }
            Err(e) => return Err(e.to_string()),
        };
        crate::files::write_atomically(&full, text.as_bytes()).map_err(|e| e.to_string())?;
        Ok(full)
    }

    /// Writes ramp `name` as `assets/ramps/NAME.png` of the project; `None` when there is no
    /// project or no such ramp.
    pub fn save_ramp_png(&self, name: &str) -> Option<Result<PathBuf, String>> {
        let root = self.project().root()?;
        let ramp = self.scene().ramps.get(name)?;
        let rows = self.assets().baked_ramps().remove(name).unwrap_or_default();
        Some(save_png(root, name, ramp, &rows))
    }
}

/// Writes a ramp as a PNG under the project's `assets/ramps/`: a 1D ramp as 256×16, a 2D ramp one
/// image row per ramp row (what `image:` reads back). `rows`: the ramp's baked rows. Refuses to
/// write over the ramp's own source image (an output never replaces an input).
pub fn save_png(
    root: &std::path::Path,
    name: &str,
    ramp: &Ramp,
    rows: &[Vec<[u8; 4]>],
) -> Result<std::path::PathBuf, String> {
    let path = root.join("assets/ramps").join(format!("{name}.png"));
    if let Some(source) = &ramp.image {
        // The same check as every output's (by file identity: links included).
        crate::files::refuse_overwriting_inputs(&path, [root.join(source).as_path()]).map_err(
            |_| {
                format!(
                    "{}: this is ramp \"{name}\"'s own image, which the scene reads; not overwritten",
                    path.display()
                )
            },
        )?;
    }
    let first = rows.first().cloned().unwrap_or_else(|| ramp.bake());
    let height = if ramp.axis.is_some() {
        rows.len().max(1) as u32
    } else {
        16
    };
    let image = image::RgbaImage::from_fn(RAMP_WIDTH, height, |x, y| {
        let row = if ramp.axis.is_some() {
            rows.get(y as usize).unwrap_or(&first)
        } else {
            &first
        };
        image::Rgba(row.get(x as usize).copied().unwrap_or([255; 4]))
    });
    crate::files::write_png_atomically(&path, &image)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::RampAxis;

    #[test]
    fn saving_a_ramp_never_overwrites_its_own_image() {
        let root = std::env::temp_dir().join(format!("toonbox-ramp-save-{}", std::process::id()));
        std::fs::create_dir_all(root.join("assets/ramps")).unwrap();
        let source = root.join("assets/ramps/fade.png");
        std::fs::write(&source, b"the user's image").unwrap();
        let mut ramp = Ramp::bands(&[0.2, 1.0]);
        ramp.axis = Some(RampAxis::Facing);
        ramp.image = Some("assets/ramps/fade.png".into());
        let rows = vec![ramp.bake(), ramp.bake()];
        let e = save_png(&root, "fade", &ramp, &rows).unwrap_err();
        assert!(e.contains("own image"), "{e}");
        assert_eq!(std::fs::read(&source).unwrap(), b"the user's image");
        // Under another name it is written, one image row per ramp row.
        let written = save_png(&root, "copy", &ramp, &rows).unwrap();
        let image = image::open(&written).unwrap();
        assert_eq!((image.width(), image.height()), (RAMP_WIDTH, 2));
        std::fs::remove_dir_all(&root).ok();
    }
}
