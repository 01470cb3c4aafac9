//! Screenshots that remember how they were made: the PNG carries the scene (with its post chain),
//! the camera, the view and the project folder as iTXt chunks, so `toonbox render --from-png
//! SHOT.png` renders the same frame again.

use std::path::{Path, PathBuf};

use crate::render::View;
use crate::scene::{Camera, Scene};

const SCENE_KEY: &str = "toonbox:scene";
const CAMERA_KEY: &str = "toonbox:camera";
const VIEW_KEY: &str = "toonbox:view";
const PROJECT_KEY: &str = "toonbox:project";

/// How a screenshot was made.
#[derive(Debug, Clone, PartialEq)]
pub struct Shot {
    pub scene: Scene,
    pub camera: Camera,
    pub view: View,
    /// The project folder its assets and shaders came from (none: the built-in project).
    pub project: Option<PathBuf>,
}

/// Encodes `image` as a PNG carrying `shot`.
pub fn encode(image: &image::RgbaImage, shot: &Shot) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, image.width(), image.height());
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let camera = ron::to_string(&shot.camera).map_err(|e| e.to_string())?;
    let mut chunks = vec![
        (SCENE_KEY, shot.scene.to_ron()),
        (CAMERA_KEY, camera),
        (VIEW_KEY, shot.view.name().to_string()),
    ];
    if let Some(p) = &shot.project {
        chunks.push((PROJECT_KEY, p.display().to_string()));
    }
    for (key, text) in chunks {
        encoder
            .add_itxt_chunk(key.to_string(), text)
            .map_err(|e| e.to_string())?;
    }
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer
        .write_image_data(image.as_raw())
        .map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(bytes)
}

/// Writes a screenshot atomically (a temp file renamed into place), never over an existing file
/// unless `overwrite`.
pub fn save(
    path: &Path,
    image: &image::RgbaImage,
    shot: &Shot,
    overwrite: bool,
) -> Result<(), String> {
    if path.exists() && !overwrite {
        return Err(format!("{}: already exists", path.display()));
    }
    let bytes = encode(image, shot)?;
    crate::scene::project::write_atomically(path, &bytes)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads what a toonbox screenshot says about how it was made.
pub fn read(path: &Path) -> Result<(Shot, (u32, u32)), String> {
    let shown = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| format!("{shown}: {e}"))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_ignore_text_chunk(false);
    let reader = decoder
        .read_info()
        .map_err(|e| format!("{shown}: not a readable PNG: {e}"))?;
    let info = reader.info();
    let text = |key: &str| -> Option<String> {
        info.utf8_text
            .iter()
            .find(|c| c.keyword == key)
            .and_then(|c| {
                let mut c = c.clone();
                c.decompress_text().ok()?;
                c.get_text().ok()
            })
    };
    let missing =
        |what: &str| format!("{shown}: not a toonbox screenshot (no {what} in its metadata)");
    let scene_text = text(SCENE_KEY).ok_or_else(|| missing("scene"))?;
    let scene = Scene::parse(&scene_text, &format!("{shown} (embedded scene)"))
        .map_err(|e| e.to_string())?;
    let camera: Camera = ron::from_str(&text(CAMERA_KEY).ok_or_else(|| missing("camera"))?)
        .map_err(|e| format!("{shown}: embedded camera: {e}"))?;
    let view: View = text(VIEW_KEY).ok_or_else(|| missing("view"))?.parse()?;
    let project = text(PROJECT_KEY).map(PathBuf::from);
    Ok((
        Shot {
            scene,
            camera,
            view,
            project,
        },
        (info.width, info.height),
    ))
}
