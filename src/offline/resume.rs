//! `--resume`: a frame is rendered again unless its file exists, decodes completely and was made
//! from the same inputs. Every PNG and EXR a render writes carries a stamp of those inputs (a PNG
//! text chunk, an EXR header attribute, both named `toonbox:inputs`): the content hash of every file the render read (the scene, its assets, the
//! shaders) and the options that shape the image (size, camera, views, time step, turntable,
//! supersampling, depth, settings). A truncated frame, or one from another scene or shader, has no
//! matching stamp and is made again, so a task a farm manager re-runs is safe to run twice.

use std::path::Path;

/// The PNG text chunk's keyword.
pub const KEY: &str = "toonbox:inputs";

/// The stamp of `plan`'s inputs: every file its project read so far (call it once the renderer
/// is built, when the shaders are read), by path and content hash, and the options.
pub fn stamp(plan: &super::Plan) -> String {
    let project = plan.doc.project();
    let mut files: Vec<(String, u64)> = (project.files_read().into_iter())
        .map(|full| {
            let relative = project.relative(&full);
            let hash = project.read_hash(&relative).unwrap_or(0);
            (relative, hash)
        })
        .collect();
    files.sort();
    let options = format!(
        "{:?} {:?} {:?} {:?} {} {} {} {} {} {} {:?}",
        files,
        plan.camera,
        plan.settings,
        plan.views,
        plan.size.0,
        plan.size.1,
        plan.fps,
        plan.orbit_deg,
        plan.orbit_period(),
        plan.ssaa,
        (plan.depth16, plan.linear)
    );
    format!(
        "{} {:016x}",
        env!("CARGO_PKG_VERSION"),
        crate::files::content_hash(options.as_bytes())
    )
}

/// Whether `path` holds a complete PNG or EXR carrying `stamp`.
pub fn done(path: &Path, stamp: &str) -> bool {
    let exr_magic = [0x76, 0x2f, 0x31, 0x01];
    let mut magic = [0u8; 4];
    let opened = std::fs::File::open(path);
    if opened.is_ok_and(|mut f| std::io::Read::read_exact(&mut f, &mut magic).is_ok())
        && magic == exr_magic
    {
        return exr_done(path, stamp);
    }
    png_done(path, stamp)
}

/// Whether the EXR at `path` carries `stamp` and decodes to its last pixel.
fn exr_done(path: &Path, stamp: &str) -> bool {
    let Ok(meta) = exr::meta::MetaData::read_from_file(path, false) else {
        return false;
    };
    let stamped = (meta.headers.first()).is_some_and(|h| {
        let key = exr::prelude::Text::new_or_none(KEY);
        let value = key.and_then(|k| h.own_attributes.other.get(&k).cloned());
        matches!(value, Some(exr::meta::attribute::AttributeValue::Text(t)) if t.to_string() == stamp)
    });
    stamped && image::open(path).is_ok()
}

/// Whether the PNG at `path` carries `stamp` and decodes to its last row.
fn png_done(path: &Path, stamp: &str) -> bool {
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    let decoder = png::Decoder::new(std::io::BufReader::new(file));
    let Ok(mut reader) = decoder.read_info() else {
        return false;
    };
    let stamped = (reader.info().uncompressed_latin1_text.iter())
        .any(|t| t.keyword == KEY && t.text == stamp);
    if !stamped {
        return false;
    }
    // Every row, to the end: a frame cut short by a killed process does not count.
    let Some(size) = reader.output_buffer_size() else {
        return false;
    };
    let mut buffer = vec![0; size];
    reader.next_frame(&mut buffer).is_ok() && reader.finish().is_ok()
}
