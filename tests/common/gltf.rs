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
