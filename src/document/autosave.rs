//! The document's file state: saving the scene (atomically), autosaving unsaved edits beside the
//! project (never over the user's file), and offering an autosave newer than the file for restoring.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::Document;
use crate::project::Project;
use crate::scene::{Camera, Scene};

/// How often unsaved edits are written to the autosave file.
pub const AUTOSAVE_EVERY: Duration = Duration::from_secs(5);

/// Where a scene file's autosave lives: `<project>/.toonbox/autosave/<file name>` (never the
/// user's own file).
pub fn autosave_path(scene_file: &Path) -> PathBuf {
    let project = Project::for_file(scene_file);
    let name = scene_file
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "scene.ron".into());
    project
        .output_root()
        .join(".toonbox")
        .join("autosave")
        .join(name)
}

/// The autosaved scene for `scene_file`, if one exists, parses, and differs from `current`.
pub(super) fn restorable(scene_file: &Path, current: &Scene) -> Option<Scene> {
    let text =
        crate::files::read_text(&autosave_path(scene_file), crate::files::FileKind::Scene).ok()?;
    let scene = Scene::parse(&text, "autosave").ok()?;
    (scene != *current).then_some(scene)
}

impl Document {
    /// Edits not yet saved to the scene file.
    pub fn is_dirty(&self) -> bool {
        self.dirty
    }

    /// Forgets the unsaved edits' dirtiness (closing without saving).
    pub fn mark_clean(&mut self) {
        self.dirty = false;
    }

    /// The scene as it would be saved: every edit and, when given, `camera` stored as a camera of
    /// its own name (replacing one of that name; the scene's other cameras are left as they are).
    pub fn to_save(&self, camera: Option<&Camera>) -> Scene {
        let mut scene = self.scene.clone();
        if let Some(camera) = camera {
            match scene.cameras.iter_mut().find(|c| c.name == camera.name) {
                Some(c) => *c = camera.clone(),
                None => scene.cameras.push(camera.clone()),
            }
        }
        scene
    }

    /// Writes the scene (with every edit, and `camera`) to its file, atomically; clears the
    /// autosave.
    pub fn save(&mut self, camera: Option<&Camera>) -> Result<PathBuf, String> {
        let Some(file) = self.scene_file().map(Path::to_path_buf) else {
            return Err(
                "the built-in scene cannot be saved: `toonbox init DIR` makes an editable copy"
                    .into(),
            );
        };
        let text = self.to_save(camera).to_ron();
        crate::files::write_atomically(&file, text.as_bytes()).map_err(|e| e.to_string())?;
        let _ = std::fs::remove_file(autosave_path(&file));
        // The watcher will report this write: it is the document's own, not a change from
        // outside (which would re-read the scene and start the undo history again).
        if let Some(f) = &self.file {
            let hash = crate::files::content_hash(text.as_bytes());
            self.hashes.insert(f.relative.clone(), hash);
        }
        self.dirty = false;
        Ok(file)
    }

    /// Whether unsaved edits are waiting longer than `AUTOSAVE_EVERY`.
    pub fn autosave_due(&self) -> bool {
        self.dirty && self.last_autosave.elapsed() >= AUTOSAVE_EVERY
    }

    /// Writes unsaved edits to the autosave file (atomically), if there are any.
    pub fn autosave(&mut self, camera: Option<&Camera>) -> Result<(), String> {
        self.last_autosave = Instant::now();
        let (Some(file), true) = (self.scene_file(), self.dirty) else {
            return Ok(());
        };
        let path = autosave_path(file);
        crate::files::write_atomically(&path, self.to_save(camera).to_ron().as_bytes())
            .map_err(|e| e.to_string())
    }

    /// The autosave found at opening, newer than the scene file and different from it.
    pub fn restore_offer(&self) -> Option<&Scene> {
        self.restore_offer.as_ref()
    }

    /// Replaces the scene with the autosaved one offered at opening.
    pub fn restore(&mut self) {
        if let Some(scene) = self.restore_offer.take() {
            self.replace_scene(scene);
        }
    }

    /// Declines the offer and deletes the autosave.
    pub fn discard_restore(&mut self) {
        self.restore_offer = None;
        if let Some(file) = self.scene_file() {
            let _ = std::fs::remove_file(autosave_path(file));
        }
    }
}
