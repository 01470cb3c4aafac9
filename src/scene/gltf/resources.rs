//! The bytes behind a glTF document: the GLB container (its header and chunks checked before the
//! `gltf` crate sees them), each buffer (the GLB's binary chunk, a `data:` URI or a file beside the
//! model) and each image (a buffer view, a `data:` URI or a file).

use std::borrow::Cow;

use base64::Engine;

use std::sync::Arc;

use super::GltfError;
use crate::scene::decoded::SceneImages;
use crate::scene::image::Image;

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at + 4)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Checks a GLB's header and chunk table: magic, version 2, a total length that is the file's, a
/// JSON chunk first, every chunk inside the file.
fn check_glb(bytes: &[u8]) -> Result<(), GltfError> {
    let bad = |m: String| GltfError::at("GLB", m);
    let version =
        u32_at(bytes, 4).ok_or_else(|| bad("the file ends inside its 12-byte header".into()))?;
    if version != 2 {
        return Err(bad(format!(
            "version {version}; toonbox reads glTF 2.0 (GLB version 2)"
        )));
    }
    let length = u32_at(bytes, 8)
        .ok_or_else(|| bad("the file ends inside its 12-byte header".into()))?
        as usize;
    if length != bytes.len() {
        return Err(bad(format!(
            "the header says the file is {length} bytes, but it is {} bytes",
            bytes.len()
        )));
    }
    let mut at = 12usize;
    let mut index = 0;
    while at < bytes.len() {
        let (Some(chunk_length), Some(kind)) = (u32_at(bytes, at), u32_at(bytes, at + 4)) else {
            return Err(bad(format!(
                "chunk {index}: the file ends inside its 8-byte header"
            )));
        };
        let end = at
            .checked_add(8)
            .and_then(|s| s.checked_add(chunk_length as usize))
            .filter(|end| *end <= bytes.len())
            .ok_or_else(|| {
                bad(format!(
                    "chunk {index}: its length {chunk_length} runs past the end of the file ({} bytes)",
                    bytes.len()
                ))
            })?;
        if index == 0 && kind != CHUNK_JSON {
            return Err(bad("the first chunk must be the JSON chunk".into()));
        }
        at = end;
        index += 1;
    }
    if index == 0 {
        return Err(bad("the file has no JSON chunk".into()));
    }
    Ok(())
}

/// A GLB file: the 12-byte header, the JSON chunk (padded with spaces) and, if given, the BIN
/// chunk (padded with zeros). What `toonbox bench --load` and the tests write.
pub fn glb(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
    let pad = |bytes: &[u8], with: u8| {
        let mut v = bytes.to_vec();
        v.resize(bytes.len().next_multiple_of(4), with);
        v
    };
    let json = pad(json, b' ');
    let bin = bin.map(|b| pad(b, 0));
    let total = 12 + 8 + json.len() + bin.as_ref().map_or(0, |b| 8 + b.len());
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(GLB_MAGIC);
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(&json);
    if let Some(bin) = bin {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(&bin);
    }
    out
}

/// A parsed, validated document and the GLB's binary chunk (borrowed from the file's bytes).
pub(super) struct Parsed<'a> {
    pub document: gltf::Document,
    pub blob: Option<Cow<'a, [u8]>>,
}

/// Parses and validates the document (JSON or GLB): the JSON is deserialized once, its POSITION
/// references checked, then validated by the `gltf` crate.
pub(super) fn parse(bytes: &[u8]) -> Result<Parsed<'_>, GltfError> {
    let deserialize = |json: &[u8]| -> Result<gltf::json::Root, GltfError> {
        let root: gltf::json::Root = serde_json::from_slice(json).map_err(|e| {
            // A glTF 1.0 file does not fit 2.0's layout: name its version, not the mismatch.
            match super::values::stated_version(json) {
                Some(v) => super::values::check_version(&v)
                    .err()
                    .unwrap_or_else(|| gltf_error(gltf::Error::Deserialize(e))),
                None => gltf_error(gltf::Error::Deserialize(e)),
            }
        })?;
        super::values::check_version(&root.asset.version)?;
        Ok(root)
    };
    let (root, blob) = if bytes.starts_with(GLB_MAGIC) {
        check_glb(bytes)?;
        let glb = gltf::Glb::from_slice(bytes).map_err(gltf_error)?;
        (deserialize(&glb.json)?, glb.bin)
    } else {
        (deserialize(bytes)?, None)
    };
    check_position_references(&root)?;
    let document = gltf::Document::from_json(root).map_err(gltf_error)?;
    Ok(Parsed { document, blob })
}

/// The `gltf` crate's error as toonbox's: validation problems by their JSON path.
fn gltf_error(e: gltf::Error) -> GltfError {
    match e {
        gltf::Error::Validation(problems) => {
            let (path, what) = problems
                .first()
                .map(|(p, e)| (p.to_string(), e.to_string()))
                .unwrap_or_default();
            let more = match problems.len() {
                0 | 1 => String::new(),
                n => format!(" (and {} more problems)", n - 1),
            };
            GltfError::at(path, format!("{what}{more}"))
        }
        gltf::Error::Deserialize(json) => GltfError::at(
            "",
            format!(
                "line {}, column {}: not a valid glTF document: {json}",
                json.line(),
                json.column()
            ),
        ),
        gltf::Error::Binary(binary) => GltfError::at("GLB", binary.to_string()),
        other => GltfError::at("", other.to_string()),
    }
}

/// gltf-json 1.4's validation indexes the accessors by each primitive's POSITION before it checks
/// that the index exists (a panic on a dangling one): those references are checked here first.
fn check_position_references(root: &gltf::json::Root) -> Result<(), GltfError> {
    use gltf::json::validation::Checked;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive
                .attributes
                .get(&Checked::Valid(gltf::json::mesh::Semantic::Positions));
            if let Some(index) = position.filter(|i| i.value() >= root.accessors.len()) {
                return Err(GltfError::at(
                    format!("meshes[{m}].primitives[{p}].attributes.POSITION"),
                    format!(
                        "accessor {} does not exist (the file has {})",
                        index.value(),
                        root.accessors.len()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The bytes of a `data:` URI, or none when `uri` is not one.
fn data_uri(uri: &str) -> Option<Result<Vec<u8>, String>> {
    let rest = uri.strip_prefix("data:")?;
    let Some((header, payload)) = rest.split_once(',') else {
        return Some(Err("a data: URI without a comma".into()));
    };
    if !header.ends_with(";base64") {
        return Some(Err("a data: URI that is not base64".into()));
    }
    Some(
        base64::engine::general_purpose::STANDARD
            .decode(payload.trim())
            .map_err(|e| format!("not valid base64: {e}")),
    )
}

/// A relative URI as a file name (percent-decoded); absolute URLs are refused.
fn file_of(uri: &str) -> Result<String, String> {
    if uri.contains("://") {
        return Err(format!(
            "`{uri}` is a URL; toonbox reads files beside the model only"
        ));
    }
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex =
                std::str::from_utf8(bytes.get(i + 1..i + 3).unwrap_or_default()).unwrap_or("");
            match u8::from_str_radix(hex, 16) {
                Ok(b) if hex.len() == 2 => {
                    out.push(b);
                    i += 3;
                    continue;
                }
                _ => return Err(format!("`{uri}` has a bad %-escape")),
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8(out).map_err(|_| format!("`{uri}` is not UTF-8 once decoded"))
}

/// The file a URI names beside the model, or none for a `data:` URI.
pub(super) fn beside(uri: &str) -> Result<Option<String>, String> {
    if uri.starts_with("data:") {
        return Ok(None);
    }
    file_of(uri).map(Some)
}

/// Every buffer's bytes, each at least as long as its `byteLength` (the GLB's binary chunk borrowed,
/// not copied).
pub(super) fn buffers<'a>(
    document: &gltf::Document,
    blob: Option<&'a [u8]>,
    read_beside: &dyn Fn(&str) -> Result<Vec<u8>, String>,
) -> Result<Vec<Cow<'a, [u8]>>, GltfError> {
    let mut out = Vec::new();
    for buffer in document.buffers() {
        let path = format!("buffers[{}]", buffer.index());
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => Cow::Borrowed(blob.ok_or_else(|| {
                GltfError::at(
                    &path,
                    "refers to the GLB's binary chunk, which the file lacks",
                )
            })?),
            gltf::buffer::Source::Uri(uri) => Cow::Owned(match data_uri(uri) {
                Some(decoded) => decoded.map_err(|e| GltfError::at(format!("{path}.uri"), e))?,
                None => {
                    let file = file_of(uri).map_err(|e| GltfError::at(format!("{path}.uri"), e))?;
                    read_beside(&file).map_err(|e| GltfError::at(format!("{path}.uri"), e))?
                }
            }),
        };
        if data.len() < buffer.length() {
            return Err(GltfError::at(
                path,
                format!(
                    "byteLength is {} but the data holds {} bytes",
                    buffer.length(),
                    data.len()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// Image `index`, decoded (once per content, within the scene's budget: `decoded`).
pub(super) fn image(
    document: &gltf::Document,
    buffers: &[Cow<[u8]>],
    read_beside: &dyn Fn(&str) -> Result<Vec<u8>, String>,
    index: usize,
    decoded: &mut SceneImages,
) -> Result<Arc<Image>, GltfError> {
    let path = format!("images[{index}]");
    let image = document
        .images()
        .nth(index)
        .ok_or_else(|| GltfError::at(&path, "no such image"))?;
    let (bytes, name) = match image.source() {
        gltf::image::Source::View { view, mime_type } => {
            let data = buffers
                .get(view.buffer().index())
                .and_then(|b| b.get(view.offset()..view.offset().checked_add(view.length())?))
                .ok_or_else(|| {
                    GltfError::at(
                        format!("{path}.bufferView"),
                        "the buffer view runs past its buffer",
                    )
                })?;
            let ext = mime_type.rsplit('/').next().unwrap_or("png");
            (data.to_vec(), format!("image.{ext}"))
        }
        gltf::image::Source::Uri { uri, .. } => match data_uri(uri) {
            Some(decoded) => {
                let ext = uri
                    .strip_prefix("data:image/")
                    .and_then(|r| r.split(';').next())
                    .unwrap_or("png");
                let bytes = decoded.map_err(|e| GltfError::at(format!("{path}.uri"), e))?;
                (bytes, format!("image.{ext}"))
            }
            None => {
                let file = file_of(uri).map_err(|e| GltfError::at(format!("{path}.uri"), e))?;
                let bytes =
                    read_beside(&file).map_err(|e| GltfError::at(format!("{path}.uri"), e))?;
                (bytes, file)
            }
        },
    };
    decoded
        .decode(&bytes, &name)
        .map_err(|e| GltfError::at(path, format!("not a readable image: {e}")))
}
