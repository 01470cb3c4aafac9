//! The open scene, between the hosts (editor, CLI, bench, tests) and the renderer.
//!
//! A `Document` owns the project and its shader library, the scene with its loaded assets, the
//! optional file watcher, the file state (dirty, autosave, the restore offer) and one problem
//! store. Hosts open scenes with `Document::open`, edit them with `edit` / `edit_chain`, and each
//! frame hand what `poll` returns to `Renderer::apply` with `inputs()`.
//!
//! `poll` drains the watcher, re-reads each changed path (retrying briefly while an editor's save
//! has it missing) and drops the event when the content hash is unchanged: the one change check. A
//! changed scene file is re-parsed (a parse error keeps the last good scene and is a problem of the
//! file); a changed scene or asset reloads the assets. Shader files are passed on: the renderer
//! knows which passes they make. Nothing here touches the clock: a reload never moves time.

mod autosave;
mod history;
mod model_scene;
mod models;
mod problems;
mod project_writes;
pub mod scaffold;
mod source;
pub mod watcher;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use thiserror::Error;

pub use autosave::autosave_path;
pub use problems::Problems;
pub use source::{SceneSource, framing_camera};

use crate::changes::{Changes, Inputs, Source};
use crate::diagnostic::{Diagnostic, Severity};
use crate::param::ParamValue;
use crate::project::Project;
use crate::scene::assets::{self, SceneAssets};
use crate::scene::{PostPass, Scene, SceneError};
use crate::shader::Library;
use watcher::Watcher;

/// Why a scene could not be opened.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum OpenError {
    /// The scene file: unreadable, or not a valid scene (the message names file, line, column).
    #[error("{0}")]
    Scene(String),
    /// The OBJ of `--mesh`.
    #[error("{0}")]
    Mesh(String),
    /// The file watcher could not start.
    #[error("live reload is off: {0}")]
    Watch(String),
}

/// A scene that will not open is the user's to fix (exit 1).
impl From<OpenError> for crate::error::HostError {
    fn from(e: OpenError) -> Self {
        crate::error::HostError::user(e)
    }
}

/// One edit of the post chain, as the editor's node list asks for it.
#[derive(Debug, Clone, PartialEq)]
pub enum ChainEdit {
    /// A parameter value of node `node` (by field name).
    SetParam {
        node: usize,
        name: String,
        value: ParamValue,
    },
    Toggle(usize),
    /// Moves node `from` to index `to`.
    Move {
        from: usize,
        to: usize,
    },
    Remove(usize),
    /// Appends a pass running this shader.
    Add(String),
}

/// The scene file a document was opened from.
struct SceneFile {
    /// Canonical.
    path: PathBuf,
    /// Project-relative (what watcher events name).
    relative: String,
}

pub struct Document {
    library: Library,
    scene: Scene,
    assets: SceneAssets,
    file: Option<SceneFile>,
    watcher: Option<Watcher>,
    /// Content hashes of the files seen changing, by project-relative path.
    hashes: HashMap<String, u64>,
    /// Edits made since the last `poll`.
    pending: Changes,
    dirty: bool,
    last_autosave: Instant,
    restore_offer: Option<Scene>,
    /// Undo and redo of the edits (`history.rs`).
    history: history::History,
    /// Every current problem, by where it comes from.
    pub problems: Problems,
    /// The cameras of the model this document was opened from that the import skipped
    /// (orthographic ones): what `--camera NAME` says when it names one.
    skipped_cameras: Vec<String>,
}

/// Reads a file that an editor may be in the middle of replacing: retries briefly while missing.
fn read_settled(path: &Path) -> Option<Vec<u8>> {
    let deadline = Instant::now() + Duration::from_millis(150);
    let kind = crate::files::FileKind::of(&path.to_string_lossy());
    loop {
        match crate::files::read(path, kind) {
            Ok(bytes) => return Some(bytes),
            Err(_) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(10)),
            Err(_) => return None,
        }
    }
}

/// A scene file's error as a diagnostic (at its line and column when it has them).
pub fn scene_diagnostic(e: &SceneError, text: &str) -> Diagnostic {
    match e {
        SceneError::Syntax {
            path,
            line,
            column,
            message,
        } => Diagnostic::at_line(
            path,
            text,
            *line as u32,
            *column as u32,
            Severity::Error,
            message.clone(),
        ),
        SceneError::Invalid { path, message } => {
            Diagnostic::file(path, Severity::Error, message.clone(), vec![])
        }
    }
}

impl Document {
    /// Opens what `source` names: a scene file (in its project), one model (OBJ, glTF, GLB, VRM), or the built-in scene.
    pub fn open(source: &SceneSource) -> Result<Document, OpenError> {
        source::open(source)
    }

    /// A document of a scene made elsewhere (a screenshot's, a generated one), not backed by a file.
    pub fn new(scene: Scene, project: Project, assets: SceneAssets) -> Document {
        let mut problems = Problems::default();
        problems.set(Source::Assets, assets.warnings.clone());
        Document {
            library: Library::new(project),
            history: history::History::new(&scene),
            scene,
            assets,
            file: None,
            watcher: None,
            hashes: HashMap::new(),
            pending: Changes::default(),
            dirty: false,
            last_autosave: Instant::now(),
            restore_offer: None,
            problems,
            skipped_cameras: Vec::new(),
        }
    }

    /// The names of the cameras the model's import skipped (see `skipped_cameras`).
    pub fn skipped_cameras(&self) -> &[String] {
        &self.skipped_cameras
    }

    /// Makes `path` the scene file this document saves to and watches; offers an autosave newer
    /// than it for restoring; warns about edited shader copies toonbox never reads.
    /// `hash`: the content hash of the scene file as it was read.
    fn set_file(&mut self, path: &Path, hash: u64) -> Result<(), OpenError> {
        let canonical = path
            .canonicalize()
            .map_err(|e| OpenError::Scene(format!("{}: {e}", path.display())))?;
        let relative = self.project().relative(&canonical);
        self.hashes.insert(relative.clone(), hash);
        self.restore_offer = autosave::restorable(&canonical, &self.scene);
        self.file = Some(SceneFile {
            path: canonical,
            relative,
        });
        for d in self.library.unused_shaders() {
            self.problems.set(Source::File(d.path.clone()), vec![d]);
        }
        Ok(())
    }

    /// Watches the project folder (and the scene file's own folder) for changes; `wake` runs when
    /// files change.
    pub fn watch(&mut self, wake: impl Fn() + Send + Sync + 'static) -> Result<(), OpenError> {
        let root = self
            .project()
            .root()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let extra: Vec<PathBuf> = self
            .file
            .as_ref()
            .and_then(|f| f.path.parent())
            .map(|p| vec![p.to_path_buf()])
            .unwrap_or_default();
        self.watcher = Some(Watcher::new(&root, &extra, wake).map_err(OpenError::Watch)?);
        Ok(())
    }

    pub fn is_watched(&self) -> bool {
        self.watcher.is_some()
    }

    /// What a frame is made from.
    pub fn inputs(&self) -> Inputs<'_> {
        Inputs {
            scene: &self.scene,
            assets: &self.assets,
            library: &self.library,
        }
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    pub fn assets(&self) -> &SceneAssets {
        &self.assets
    }

    pub fn library(&self) -> &Library {
        &self.library
    }

    pub fn project(&self) -> &Project {
        self.library.project()
    }

    /// The scene file (canonical), when the document has one.
    pub fn scene_file(&self) -> Option<&Path> {
        self.file.as_ref().map(|f| f.path.as_path())
    }

    /// Edits the scene in place; when `edit` says it changed something, the document is dirty
    /// and the next `poll` reports `what`.
    pub fn edit(&mut self, what: Changes, edit: impl FnOnce(&mut Scene) -> bool) -> bool {
        let changed = edit(&mut self.scene);
        if changed {
            self.history.edited(&what);
            self.changed(what);
        }
        changed
    }

    /// The scene changed by `what` (an edit, an undo): what depends on it follows, and the next
    /// `poll` reports it.
    fn changed(&mut self, what: Changes) {
        if what.assets {
            // The edit names other files (a texture, a mesh): load what it names now.
            self.reload_assets();
        } else if what.ramps {
            // The atlas is baked from the stops: a renderer built later must see the edit too.
            self.assets.bake_ramps(&self.scene);
        }
        self.dirty = true;
        self.pending.merge(what);
    }

    /// Applies one edit of the post chain; false when it named no node.
    pub fn edit_chain(&mut self, edit: ChainEdit) -> bool {
        let post = &mut self.scene.post;
        let what = match edit {
            ChainEdit::SetParam { node, name, value } => {
                let Some(entry) = post.get_mut(node) else {
                    return false;
                };
                entry.params.insert(name.clone(), value);
                Changes {
                    params: vec![(node, name)],
                    ..Default::default()
                }
            }
            ChainEdit::Toggle(node) => {
                let Some(entry) = post.get_mut(node) else {
                    return false;
                };
                entry.enabled = !entry.enabled;
                chain_changed(node)
            }
            ChainEdit::Move { from, to } => {
                if from >= post.len() || to >= post.len() {
                    return false;
                }
                let entry = post.remove(from);
                post.insert(to, entry);
                chain_changed(from.min(to))
            }
            ChainEdit::Remove(node) => {
                if node >= post.len() {
                    return false;
                }
                post.remove(node);
                chain_changed(node)
            }
            ChainEdit::Add(shader) => {
                post.push(PostPass {
                    shader,
                    enabled: true,
                    params: Default::default(),
                });
                chain_changed(post.len() - 1)
            }
        };
        self.history.edited(&what);
        self.changed(what);
        true
    }

    /// Replaces the whole scene (a restored autosave); its assets are reloaded.
    pub fn replace_scene(&mut self, scene: Scene) {
        self.scene = scene;
        self.restart_history();
        self.reload_assets();
        self.dirty = true;
        self.pending.scene = true;
    }

    fn reload_assets(&mut self) {
        self.assets = assets::load(&self.scene, self.library.project());
        self.problems
            .set(Source::Assets, self.assets.warnings.clone());
    }

    /// Everything that changed since the last call: the edits made through `edit`, and the files
    /// changed on disk (when watched), with the scene re-parsed and the assets reloaded as needed.
    pub fn poll(&mut self) -> Changes {
        let mut changes = std::mem::take(&mut self.pending);
        let Some(watcher) = &self.watcher else {
            return changes;
        };
        let root = self
            .project()
            .root()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        for path in watcher.drain() {
            let bytes = read_settled(&root.join(&path));
            let hash = bytes.as_deref().map_or(0, crate::files::content_hash);
            // Compared with what was last seen changing, else with what was read at opening.
            let previous = (self.hashes.get(&path).copied())
                .or_else(|| self.library.project().read_hash(&path));
            if previous == Some(hash) {
                changes.unchanged.push(path);
                continue;
            }
            self.hashes.insert(path.clone(), hash);
            changes.files.insert(path);
        }
        if changes.files.is_empty() {
            return changes;
        }
        let scene_changed = self
            .file
            .as_ref()
            .is_some_and(|f| changes.files.contains(&f.relative));
        if scene_changed && !self.reparse() {
            return changes;
        }
        changes.scene |= scene_changed;
        if scene_changed || changes.files.iter().any(|c| c.starts_with("assets/")) {
            self.reload_assets();
            changes.assets = true;
        }
        changes
    }

    /// Re-reads the scene file; false (and a problem of the file) when it does not parse.
    fn reparse(&mut self) -> bool {
        let Some(file) = &self.file else {
            return false;
        };
        let source = Source::File(file.relative.clone());
        let read = crate::files::read_text(&file.path, crate::files::FileKind::Scene);
        let parsed = read.map_err(|e| SceneError::Invalid {
            path: file.relative.clone(),
            message: e.to_string(),
        });
        let text = parsed.as_deref().unwrap_or_default().to_string();
        match parsed.and_then(|text| Scene::parse(&text, &file.relative)) {
            Ok(scene) => {
                self.scene = scene;
                self.restart_history();
                self.problems.set(source, vec![]);
                true
            }
            Err(e) => {
                self.problems.set(source, vec![scene_diagnostic(&e, &text)]);
                false
            }
        }
    }
}

/// The chain changed from node `from` on.
fn chain_changed(from: usize) -> Changes {
    Changes {
        chain: Some(from),
        ..Default::default()
    }
}
