//! The renderer's half of live reload: `Renderer::apply` takes what changed since the last frame
//! and rebuilds exactly what depends on it, the way re_renderer's `begin_frame` owns its reloads.
//!
//! | what changed                      | what `apply` does                                        |
//! |-----------------------------------|----------------------------------------------------------|
//! | a shader file                     | recompiles each pass made of it (itself or an import), and each pass whose last build failed |
//! | the scene, assets, objects        | rebuilds the scene's GPU side (shaders are kept)         |
//! | ramp stops                        | rewrites the ramp atlas                                  |
//! | the chain's order or entries      | re-runs the entries (pipelines are cached by shader); the frame re-runs the chain from the first changed node |
//! | a parameter value                 | one `write_buffer` on that node's parameter buffer       |
//!
//! Compiles run on worker threads (under `compile::COMPILE_BUDGET`). With a wake callback
//! (`set_wake`, the editor), `apply` waits a few milliseconds for them and otherwise installs the
//! result on a later call, so a slow shader never freezes the window; without one (the CLI, tests),
//! `apply` waits for each compile. A failed build keeps the last good pipeline drawing and is kept
//! as a problem of the pass until a build succeeds.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use super::renderer::{Renderer, refused};
use crate::changes::{Changes, Inputs, Source};
use crate::diagnostic::Diagnostic;
use crate::shader::passes::{PassId, Role, role_of};
use crate::shader::{Compiled, Library};

/// How long `apply` waits for a compile before leaving it to a later call (with a wake callback).
pub const COMPILE_WAIT: Duration = Duration::from_millis(40);

/// A pass whose shader can change: a fixed pass or a post pass (by its shader file).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub enum PassKey {
    Fixed(PassId),
    Post(String),
}

impl PassKey {
    pub fn shader(&self) -> &str {
        match self {
            PassKey::Fixed(id) => id.shader(),
            PassKey::Post(path) => path,
        }
    }
}

/// What one `apply` did.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Applied {
    /// Pass shaders rebuilt and swapped in.
    pub rebuilt: Vec<String>,
    /// The scene's GPU side was rebuilt.
    pub scene: bool,
    /// Compiles still running (a later `apply` installs them).
    pub pending: usize,
    /// Every problem of the renderer after this call, by source (`Renderer::problems`): what the
    /// host puts in the document's store.
    pub problems: BTreeMap<Source, Vec<Diagnostic>>,
}

type PendingCompile = Receiver<Result<Compiled, Vec<Diagnostic>>>;

/// Compiles in flight and the passes whose last build failed.
#[derive(Default)]
pub(crate) struct Compiler {
    wake: Option<Arc<dyn Fn() + Send + Sync>>,
    pending: BTreeMap<PassKey, PendingCompile>,
    /// By shader file: the diagnostics of the last failed compile or build.
    failures: BTreeMap<String, Vec<Diagnostic>>,
    /// How many compiles were started (what tests count).
    started: usize,
}

impl Compiler {
    pub(crate) fn failed(&mut self, path: &str, found: Vec<Diagnostic>) {
        self.failures.insert(path.to_string(), found);
    }

    pub(crate) fn succeeded(&mut self, path: &str) {
        self.failures.remove(path);
    }

    /// Keeps the failures of the shader files `keep` accepts.
    pub(crate) fn retain(&mut self, keep: impl Fn(&str) -> bool) {
        self.failures.retain(|path, _| keep(path));
    }

    pub(crate) fn failures(&self) -> &BTreeMap<String, Vec<Diagnostic>> {
        &self.failures
    }

    fn is_failing(&self, path: &str) -> bool {
        self.failures
            .get(path)
            .is_some_and(|f| f.iter().any(Diagnostic::is_error))
    }

    /// Starts compiling `key` on a worker; a compile of it already running is superseded.
    fn start(&mut self, key: PassKey, library: &Library) {
        let Some(contract) = role_of(key.shader()).and_then(Role::contract) else {
            return;
        };
        let (tx, rx) = std::sync::mpsc::channel();
        let (library, path, wake) = (library.clone(), key.shader().to_string(), self.wake.clone());
        let started = std::thread::Builder::new()
            .name("toonbox-compile".into())
            .spawn(move || {
                let _ = tx.send(crate::shader::compile(&library, &path, Some(contract)));
                if let Some(wake) = wake {
                    wake();
                }
            });
        if started.is_ok() {
            self.started += 1;
            self.pending.insert(key, rx);
        }
    }

    /// The compiles that finished, waiting at most `COMPILE_WAIT` in all with a wake callback,
    /// for each one without.
    fn finished(&mut self) -> Vec<(PassKey, Result<Compiled, Vec<Diagnostic>>)> {
        let deadline = Instant::now() + COMPILE_WAIT;
        let keys: Vec<PassKey> = self.pending.keys().cloned().collect();
        let mut done = Vec::new();
        for key in keys {
            let Some(rx) = self.pending.get(&key) else {
                continue;
            };
            let result = if self.wake.is_some() {
                rx.recv_timeout(deadline.saturating_duration_since(Instant::now()))
            } else {
                rx.recv().map_err(|_| RecvTimeoutError::Disconnected)
            };
            match result {
                Ok(result) => {
                    self.pending.remove(&key);
                    done.push((key, result));
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => {
                    self.pending.remove(&key);
                }
            }
        }
        done
    }
}

impl Renderer {
    /// Runs `wake` whenever a compile finishes on a worker; `apply` then no longer waits for
    /// compiles (the editor: the next frame picks the result up).
    pub fn set_wake(&mut self, wake: impl Fn() + Send + Sync + 'static) {
        self.compiler.wake = Some(Arc::new(wake));
    }

    /// How many shader compiles `apply` started so far.
    pub fn compiles_started(&self) -> usize {
        self.compiler.started
    }

    /// Compiles still running.
    pub fn compiles_pending(&self) -> usize {
        self.compiler.pending.len()
    }

    /// For each pass whose shader can change: the files it is made of (itself and its imports).
    pub fn shader_inputs(&self) -> BTreeMap<PassKey, Vec<String>> {
        let mut inputs: BTreeMap<PassKey, Vec<String>> = self
            .post
            .inputs()
            .into_iter()
            .map(|(path, files)| (PassKey::Post(path), files))
            .collect();
        for (id, compiled) in &self.shaders {
            let files = std::iter::once(id.shader().to_string())
                .chain(compiled.imports.iter().cloned())
                .collect();
            inputs.insert(PassKey::Fixed(*id), files);
        }
        inputs
    }

    /// Applies `changes` (of the document that `inputs` borrows from): rebuilds exactly what
    /// depends on them, and returns what it rebuilt and the renderer's problems.
    pub fn apply(&mut self, changes: &Changes, inputs: Inputs) -> Applied {
        let applied = self.apply_changes(changes, inputs);
        if changes.any() || !applied.rebuilt.is_empty() {
            self.edits += 1;
        }
        applied
    }

    fn apply_changes(&mut self, changes: &Changes, inputs: Inputs) -> Applied {
        let mut applied = Applied::default();
        if changes.shaders() {
            for (key, files) in self.shader_inputs() {
                let uses_changed = files.iter().any(|f| changes.files.contains(f));
                // A failing pass's inputs are unknown until it compiles: any shader edit retries it.
                if uses_changed || self.compiler.is_failing(key.shader()) {
                    self.compiler.start(key, inputs.library);
                }
            }
        }
        for (key, result) in self.compiler.finished() {
            let path = key.shader().to_string();
            match result.and_then(|compiled| self.install(&key, compiled)) {
                Ok(()) => {
                    self.compiler.succeeded(&path);
                    applied.rebuilt.push(path);
                }
                Err(found) => self.compiler.failed(&path, found),
            }
        }
        applied.pending = self.compiler.pending.len();
        if changes.scene || changes.assets || changes.objects {
            self.set_scene(inputs);
            self.stale.scene = true;
            applied.scene = true;
            applied.problems = self.problems();
            return applied;
        }
        if changes.ramps {
            self.update_ramps(inputs);
            self.stale.scene = true;
        }
        if let Some(first) = changes.chain {
            self.set_post_entries(inputs.library, &inputs.scene.post);
            // The chain from the first changed node, over the outputs before it; not the scene.
            self.stale.post_from(first);
        } else {
            for (node, name) in &changes.params {
                if let Some(value) = inputs
                    .scene
                    .post
                    .get(*node)
                    .and_then(|entry| entry.params.get(name))
                {
                    self.post.set_param(&self.gpu, *node, name, value.clone());
                    self.stale.post_from(*node);
                }
            }
        }
        applied.problems = self.problems();
        applied
    }

    /// Builds the pipelines of a pass shader compiled on a worker and swaps them in; the last good
    /// pipeline keeps drawing when they fail. What the frame must redraw: a post shader, the chain
    /// from the first node that uses it (its nodes' values merged again, the others untouched); a
    /// scene-side shader, the scene pass onward.
    fn install(&mut self, key: &PassKey, compiled: Compiled) -> Result<(), Vec<Diagnostic>> {
        match key {
            PassKey::Post(path) => {
                self.post.install(&self.gpu, path, compiled)?;
                if let Some(first) = self.post.remerge(&self.gpu, path) {
                    self.stale.post_from(first);
                }
                Ok(())
            }
            PassKey::Fixed(id) => {
                let gpu = self.gpu.clone();
                let Some(pass) = self.pass_mut(*id).filter(|_| id.pass().editable) else {
                    return Ok(());
                };
                (pass.rebuild(&gpu, &compiled))
                    .map_err(|e| vec![refused(id.shader(), &e, vec![])])?;
                self.shaders.insert(*id, compiled);
                self.stale.scene = true;
                Ok(())
            }
        }
    }
}
