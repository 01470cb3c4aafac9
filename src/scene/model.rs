//! The model formats toonbox opens on their own (`toonbox FILE`, `render --mesh FILE`, a file dropped
//! on the window, "Add model…"): OBJ, glTF 2.0 (`.gltf`, `.glb`) and VRM (a GLB with MToon
//! materials). One place decides a file's format by its extension, so every entry point accepts the
//! same files and refuses the rest with the same message.

use std::path::Path;

/// A model file's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelFormat {
    Obj,
    /// glTF 2.0: JSON (`.gltf`) or binary (`.glb`).
    Gltf,
    /// VRM 0.x or 1.0: a GLB whose materials may be MToon.
    Vrm,
}

/// What the refusal of another extension names.
pub const MODEL_FORMATS: &str = "OBJ (.obj), glTF 2.0 (.gltf, .glb) or VRM (.vrm)";

impl ModelFormat {
    /// The format of `path` by its extension, or none.
    pub fn of(path: &Path) -> Option<ModelFormat> {
        let ext = path.extension()?.to_string_lossy().to_ascii_lowercase();
        match ext.as_str() {
            "obj" => Some(ModelFormat::Obj),
            "gltf" | "glb" => Some(ModelFormat::Gltf),
            "vrm" => Some(ModelFormat::Vrm),
            _ => None,
        }
    }

    /// Whether `path` names a model rather than a scene file.
    pub fn is_model(path: &Path) -> bool {
        ModelFormat::of(path).is_some()
    }
}

/// The message for a file that is neither a scene nor a model.
pub fn unknown_format(path: &Path) -> String {
    format!(
        "{}: not a model toonbox reads: expected {MODEL_FORMATS}, or a scene file (.ron)",
        path.display()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_extension_whatever_the_case() {
        assert_eq!(
            ModelFormat::of(Path::new("a/b.OBJ")),
            Some(ModelFormat::Obj)
        );
        assert_eq!(ModelFormat::of(Path::new("x.glb")), Some(ModelFormat::Gltf));
        assert_eq!(
            ModelFormat::of(Path::new("x.gltf")),
            Some(ModelFormat::Gltf)
        );
        assert_eq!(
            ModelFormat::of(Path::new("avatar.vrm")),
            Some(ModelFormat::Vrm)
        );
        assert_eq!(ModelFormat::of(Path::new("scene.ron")), None);
        assert_eq!(ModelFormat::of(Path::new("noext")), None);
        assert!(unknown_format(Path::new("m.fbx")).contains("glTF 2.0"));
    }
}
