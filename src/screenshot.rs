//! Screenshots that remember how they were made: the PNG carries the scene (with its post chain),
//! the camera, the view and the project folder as iTXt chunks, so `toonbox render --from-png
//! SHOT.png` renders the same frame again. What a screenshot says is data, never authority: the
//! scene and camera are checked as a scene file's are, entries are size-limited before they are
//! decompressed, and the project folder it names is a hint the user's own folder must match.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::render::View;
use crate::scene::{Camera, Scene};
use crate::shader::Library;

const SCENE_KEY: &str = "toonbox:scene";
const CAMERA_KEY: &str = "toonbox:camera";
const VIEW_KEY: &str = "toonbox:view";
const PROJECT_KEY: &str = "toonbox:project";
const SHADERS_KEY: &str = "toonbox:shaders";

/// How a screenshot was made.
#[derive(Debug, Clone, PartialEq)]
pub struct Shot {
    pub scene: Scene,
    pub camera: Camera,
    pub view: View,
    /// The project folder its assets and shaders came from (none: the built-in project). Only a
    /// hint when read back: it never widens what toonbox may read.
    pub project: Option<PathBuf>,
    /// The content hash of each shader that made it (`shader_hashes`), by path: `render
    /// --from-png` warns when the project's shaders now differ.
    pub shaders: BTreeMap<String, u64>,
}

/// The content hash of every shader a frame of `scene` reads through `library`: the fixed passes',
/// the shared imports (`shaders/common/`) and each post pass's. A shader that cannot be read is
/// left out.
pub fn shader_hashes(library: &Library, scene: &Scene) -> BTreeMap<String, u64> {
    let fixed = (crate::shader::passes::PASSES.iter())
        .filter_map(|p| p.file())
        .map(str::to_string);
    let common = library.list("shaders/common");
    let post = scene.post.iter().map(|p| p.shader.clone());
    (fixed.chain(common).chain(post))
        .filter_map(|path| {
            let text = library.read(&path).ok()?;
            Some((path, crate::files::content_hash(text.as_bytes())))
        })
        .collect()
}

/// The shaders whose content now differs from what made `shot` (or that are gone), by path.
pub fn changed_shaders(shot: &BTreeMap<String, u64>, now: &BTreeMap<String, u64>) -> Vec<String> {
    (shot.iter())
        .filter(|(path, hash)| now.get(*path) != Some(hash))
        .map(|(path, _)| path.clone())
        .collect()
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
    if !shot.shaders.is_empty() {
        let lines: Vec<String> = (shot.shaders.iter())
            .map(|(path, hash)| format!("{hash:016x} {path}"))
            .collect();
        chunks.push((SHADERS_KEY, lines.join("\n")));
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
    crate::files::write_atomically(path, &bytes).map_err(|e| e.to_string())
}

/// The most text one metadata entry may hold once decompressed (a scene is far smaller).
pub const METADATA_LIMIT: usize = 8 * 1024 * 1024;

/// Reads what a toonbox screenshot says about how it was made. Everything in it is checked as a
/// scene file's contents are; its project folder is only a hint (see `cli::render`).
pub fn read(path: &Path) -> Result<(Shot, (u32, u32)), String> {
    let shown = path.display().to_string();
    let bytes =
        crate::files::read(path, crate::files::FileKind::Screenshot).map_err(|e| e.to_string())?;
    parse(&bytes, &shown)
}

/// Parses a screenshot's bytes (`shown` names it in messages).
pub fn parse(bytes: &[u8], shown: &str) -> Result<(Shot, (u32, u32)), String> {
    let mut decoder = png::Decoder::new_with_limits(
        std::io::Cursor::new(bytes),
        png::Limits {
            bytes: 4 * METADATA_LIMIT,
        },
    );
    decoder.set_ignore_text_chunk(false);
    let reader = decoder.read_info().map_err(|e| match e {
        png::DecodingError::LimitsExceeded => format!(
            "{shown}: its metadata is larger than toonbox reads ({} MiB per entry)",
            METADATA_LIMIT / (1024 * 1024)
        ),
        e => format!("{shown}: not a readable PNG: {e}"),
    })?;
    let info = reader.info();
    let text = |key: &str| -> Result<Option<String>, String> {
        let Some(chunk) = info.utf8_text.iter().find(|c| c.keyword == key) else {
            return Ok(None);
        };
        let mut chunk = chunk.clone();
        chunk.decompress_text_with_limit(METADATA_LIMIT).map_err(|_| {
            format!(
                "{shown}: the embedded `{key}` decompresses to more than the {} MiB limit (or its compressed data is damaged)",
                METADATA_LIMIT / (1024 * 1024)
            )
        })?;
        let text = chunk
            .get_text()
            .map_err(|e| format!("{shown}: the embedded `{key}` is not readable text: {e}"))?;
        if text.len() > METADATA_LIMIT {
            return Err(format!(
                "{shown}: the embedded `{key}` is larger than the {} MiB limit",
                METADATA_LIMIT / (1024 * 1024)
            ));
        }
        Ok(Some(text))
    };
    let missing =
        |what: &str| format!("{shown}: not a toonbox screenshot (no {what} in its metadata)");
    let scene_text = text(SCENE_KEY)?.ok_or_else(|| missing("scene"))?;
    let scene = Scene::parse(&scene_text, &format!("{shown} (embedded scene)"))
        .map_err(|e| e.to_string())?;
    let camera_text = text(CAMERA_KEY)?.ok_or_else(|| missing("camera"))?;
    let camera: Camera = ron::from_str(crate::files::strip_bom(&camera_text)).map_err(|e| {
        format!(
            "{shown} (embedded camera):{}:{}: {}",
            e.position.line, e.position.col, e.code
        )
    })?;
    camera
        .check()
        .map_err(|e| format!("{shown} (embedded camera): {e}"))?;
    let view: View = text(VIEW_KEY)?
        .ok_or_else(|| missing("view"))?
        .parse()
        .map_err(|e| format!("{shown} (embedded view): {e}"))?;
    let project = text(PROJECT_KEY)?.map(PathBuf::from);
    // Only ever compared: a line that is not `HASH PATH` is skipped.
    let shaders = (text(SHADERS_KEY)?.unwrap_or_default().lines())
        .filter_map(|line| {
            let (hash, path) = line.split_once(' ')?;
            Some((path.to_string(), u64::from_str_radix(hash, 16).ok()?))
        })
        .collect();
    Ok((
        Shot {
            scene,
            camera,
            view,
            project,
            shaders,
        },
        (info.width, info.height),
    ))
}
