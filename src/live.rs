//! Live reload: a project on disk, watched, feeding a `Renderer`.
//!
//! `Live::update` runs once per frame. It drains the watcher, re-reads each changed path (retrying
//! briefly while an editor's save has it missing), and drops the event when the content hash is
//! unchanged. A changed shader recompiles every pass that uses it (directly or through imports),
//! off the UI thread: each compile runs on a worker (under `compile::COMPILE_BUDGET`), `update`
//! waits a few milliseconds for it and otherwise picks the result up on a later frame (the worker
//! wakes the UI when it is done), so a slow shader never freezes the editor;
//! a changed scene file is re-parsed; a changed asset reloads the scene's assets. Whatever fails
//! keeps the last good state drawing and is published in `diagnostics` until it is fixed. Nothing
//! here touches the clock: a reload never moves time.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::diagnostic::{Diagnostic, Severity};
use crate::render::Renderer;
use crate::scene::assets::{self, SceneAssets};
use crate::scene::{Project, Scene, SceneError};
use crate::shader::watcher::Watcher;
use crate::shader::{Compiled, Library};

/// What one `update` did.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Reloaded {
    /// Pass shaders rebuilt and swapped in.
    pub shaders: Vec<String>,
    pub scene: bool,
    /// Paths whose events were dropped because their content had not changed.
    pub unchanged: Vec<String>,
}

impl Reloaded {
    pub fn anything(&self) -> bool {
        !self.shaders.is_empty() || self.scene
    }
}

/// A compile running on a worker thread.
type PendingCompile = std::sync::mpsc::Receiver<Result<Compiled, Vec<Diagnostic>>>;

/// How long `update` waits for a compile before leaving it to a later frame.
const COMPILE_WAIT: Duration = Duration::from_millis(40);

pub struct Live {
    pub library: Library,
    watcher: Watcher,
    wake: Arc<dyn Fn() + Send + Sync>,
    /// Passes being compiled, by path.
    compiling: BTreeMap<String, PendingCompile>,
    /// The scene file, project-relative.
    scene_path: String,
    scene_file: PathBuf,
    pub scene: Scene,
    pub assets: SceneAssets,
    hashes: HashMap<String, u64>,
    /// Current problems by the file they concern (empty when all is well).
    pub diagnostics: BTreeMap<String, Vec<Diagnostic>>,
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

impl Live {
    /// Opens a scene file on disk and watches its project. `wake` runs when files change.
    pub fn open(
        scene_file: &Path,
        allow_outside: bool,
        wake: impl Fn() + Send + Sync + 'static,
    ) -> Result<Live, String> {
        let wake: Arc<dyn Fn() + Send + Sync> = Arc::new(wake);
        let project = Project::for_file(scene_file).allow_outside(allow_outside);
        let root = project.root().map(Path::to_path_buf).unwrap_or_default();
        let scene_file = scene_file
            .canonicalize()
            .map_err(|e| format!("{}: {e}", scene_file.display()))?;
        let scene_path = scene_file
            .strip_prefix(&root)
            .unwrap_or(&scene_file)
            .to_string_lossy()
            .replace('\\', "/");
        let scene = Scene::load(&scene_file).map_err(|e| e.to_string())?;
        let assets = assets::load(&scene, &project);
        let extra = scene_file
            .parent()
            .map(|p| vec![p.to_path_buf()])
            .unwrap_or_default();
        let woken = wake.clone();
        let watcher = Watcher::new(&root, &extra, move || woken())?;
        let library = Library::new(project);
        let mut diagnostics: BTreeMap<String, Vec<Diagnostic>> = BTreeMap::new();
        for d in library.unused_shaders() {
            diagnostics.entry(d.path.clone()).or_default().push(d);
        }
        Ok(Live {
            library,
            watcher,
            wake,
            compiling: BTreeMap::new(),
            scene_path,
            scene_file,
            scene,
            assets,
            hashes: HashMap::new(),
            diagnostics,
        })
    }

    pub fn project(&self) -> &Project {
        self.library.project()
    }

    /// Every current diagnostic, files in order.
    pub fn all_diagnostics(&self) -> Vec<&Diagnostic> {
        self.diagnostics.values().flatten().collect()
    }

    /// Records what `renderer` found at start-up (a project shader that failed to build).
    pub fn adopt(&mut self, renderer: &Renderer) {
        for d in &renderer.diagnostics {
            self.diagnostics
                .entry(d.path.clone())
                .or_default()
                .push(d.clone());
        }
    }

    /// Starts compiling `pass` on a worker; a compile of it already running is superseded.
    fn start_compile(&mut self, pass: &str) {
        let Some(contract) = Renderer::contract_of(pass) else {
            return;
        };
        let (tx, rx) = std::sync::mpsc::channel();
        let (library, path, wake) = (self.library.clone(), pass.to_string(), self.wake.clone());
        let started = std::thread::Builder::new()
            .name("toonbox-live-compile".into())
            .spawn(move || {
                let _ = tx.send(crate::shader::compile(&library, &path, Some(contract)));
                wake();
            });
        if started.is_ok() {
            self.compiling.insert(pass.to_string(), rx);
        }
    }

    /// Installs the compiles that have finished (waiting at most `COMPILE_WAIT` in all).
    fn finish_compiles(&mut self, renderer: &mut Renderer, done: &mut Reloaded) {
        let deadline = Instant::now() + COMPILE_WAIT;
        let passes: Vec<String> = self.compiling.keys().cloned().collect();
        for pass in passes {
            let Some(rx) = self.compiling.get(&pass) else {
                continue;
            };
            let result = match rx.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
                Ok(result) => result,
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => continue,
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                    self.compiling.remove(&pass);
                    continue;
                }
            };
            self.compiling.remove(&pass);
            match result
                .and_then(|compiled| renderer.install_shader(&self.library, &pass, compiled))
            {
                Ok(rebuilt) => {
                    self.diagnostics.remove(&pass);
                    if rebuilt {
                        done.shaders.push(pass.to_string());
                    }
                }
                Err(found) => {
                    // Keyed by the pass, so fixing an imported file clears it too.
                    self.diagnostics.insert(pass.to_string(), found);
                }
            }
        }
    }

    /// Applies every change since the last call to `renderer`.
    pub fn update(&mut self, renderer: &mut Renderer) -> Reloaded {
        let mut done = Reloaded::default();
        let root = self
            .project()
            .root()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let mut changed = BTreeSet::new();
        for path in self.watcher.drain() {
            let bytes = read_settled(&root.join(&path));
            let hash = bytes.as_deref().map_or(0, crate::files::content_hash);
            if self.hashes.get(&path) == Some(&hash) {
                done.unchanged.push(path);
                continue;
            }
            self.hashes.insert(path.clone(), hash);
            changed.insert(path);
        }
        // Shaders: each pass whose inputs changed, or that is currently failing (its new inputs
        // are unknown until it compiles), starts compiling on a worker.
        if !changed.is_empty() {
            let inputs = renderer.shader_inputs();
            for (pass, files) in &inputs {
                let uses_changed = files.iter().any(|f| changed.contains(f));
                let failing = self.diagnostics.contains_key(pass)
                    && changed.iter().any(|c| c.starts_with("shaders/"));
                if uses_changed || failing {
                    self.start_compile(pass);
                }
            }
        }
        self.finish_compiles(renderer, &mut done);
        if changed.is_empty() {
            return done;
        }
        // The scene file and the assets it uses.
        let scene_changed = changed.contains(&self.scene_path);
        let assets_changed = changed.iter().any(|c| c.starts_with("assets/"));
        if scene_changed {
            let read = crate::files::read_text(&self.scene_file, crate::files::FileKind::Scene);
            let parsed = read.map_err(|e| SceneError::Invalid {
                path: self.scene_path.clone(),
                message: e.to_string(),
            });
            let text = parsed.as_deref().unwrap_or_default().to_string();
            match parsed.and_then(|text| Scene::parse(&text, &self.scene_path)) {
                Ok(scene) => {
                    self.scene = scene;
                    self.diagnostics.remove(&self.scene_path);
                }
                Err(e) => {
                    self.diagnostics
                        .insert(self.scene_path.clone(), vec![scene_diagnostic(&e, &text)]);
                    return done;
                }
            }
        }
        if scene_changed || assets_changed {
            self.assets = assets::load(&self.scene, self.library.project());
            renderer.set_scene(&self.scene, &self.assets, &self.library);
            let mut warnings = self.assets.warnings.clone();
            warnings.extend(renderer.limit_warnings());
            if warnings.is_empty() {
                self.diagnostics.remove("assets");
            } else {
                self.diagnostics.insert("assets".into(), warnings);
            }
            done.scene = true;
        }
        done
    }
}
