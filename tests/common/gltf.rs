//! Test helpers for glTF: pack a `.gltf` whose buffer is a data URI into a GLB (the buffer
//! becomes the binary chunk), and build GLB files from JSON and bytes.

use base64::Engine;
use serde_json::Value;

/// A GLB of `json` and `bin` (the library's writer).
pub fn glb(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
    toonbox::scene::gltf::glb(json, bin)
}

/// The same model as a GLB: buffer 0's data URI moves into the binary chunk.
pub fn to_glb(gltf_json: &str) -> Vec<u8> {
    let mut doc: Value = serde_json::from_str(gltf_json).expect("glTF JSON");
    let uri = doc["buffers"][0]["uri"]
        .as_str()
        .expect("a data URI")
        .to_string();
    let payload = uri.split_once(',').expect("data URI").1;
    let bin = base64::engine::general_purpose::STANDARD
        .decode(payload)
        .expect("base64");
    doc["buffers"][0]
        .as_object_mut()
        .expect("buffer")
        .remove("uri");
    let json = serde_json::to_vec(&doc).expect("JSON");
    glb(&json, Some(&bin))
}

/// Parses `text` as JSON, lets `edit` change it, and writes it back.
pub fn edited(text: &str, edit: impl FnOnce(&mut Value)) -> String {
    let mut doc: Value = serde_json::from_str(text).expect("glTF JSON");
    edit(&mut doc);
    serde_json::to_string_pretty(&doc).expect("JSON")
}

/// `doc` as a GLB: its buffer 0's data URI, if it still has one, as the binary chunk; else the JSON
/// alone.
pub fn to_glb_if_possible(doc: &Value) -> Vec<u8> {
    let mut doc = doc.clone();
    let bin = (doc.pointer("/buffers/0/uri").and_then(Value::as_str))
        .and_then(|uri| uri.split_once(','))
        .and_then(|(_, payload)| {
            base64::engine::general_purpose::STANDARD
                .decode(payload)
                .ok()
        });
    if bin.is_some()
        && let Some(buffer) = doc.pointer_mut("/buffers/0").and_then(Value::as_object_mut)
    {
        buffer.remove("uri");
    }
    glb(
        &serde_json::to_vec(&doc).unwrap_or_default(),
        bin.as_deref(),
    )
}
