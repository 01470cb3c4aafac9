//! The editor window (eframe, wgpu renderer): the scene's frame in the central viewport with an
//! orbit / pan / zoom camera; the post chain as a node list with reflected parameters; a view
//! selector; play/pause/step of scene time; live reload of the scene's project (the watcher wakes
//! the UI) with an error overlay over the last good frame. The editor owns no GPU objects beyond
//! what showing the frame needs (`viewport`).

mod chain_panel;
pub mod code_editor;
pub mod dialogs;
mod orbit;
mod overlay;
pub mod ramp_panel;
mod scene_panel;
mod viewport;

use std::path::{Path, PathBuf};

use eframe::egui;
use eframe::egui_wgpu;

use crate::cli::{CliError, LoadedScene, SceneSource};
use crate::diagnostic::Diagnostic;
use crate::live::Live;
use crate::render::clock::Clock;
use crate::render::{FrameStats, Gpu, Renderer, View};
use crate::scene::Scene;
use crate::shader::Library;
use orbit::Orbit;
use viewport::Viewport;

/// Where the window's GPU error list ends up, so `run` can report it after the window closes.
type GpuErrors =
    std::sync::Arc<std::sync::Mutex<Option<std::sync::Arc<std::sync::Mutex<Vec<String>>>>>>;

pub struct ToonApp {
    pub renderer: Renderer,
    orbit: Orbit,
    viewport: Viewport,
    frames: u64,
    exit_after_frames: Option<u64>,
    /// Problems found when the scene was loaded (the built-in scene, which is not watched).
    warnings: Vec<Diagnostic>,
    /// The watched project, when a scene file was opened; it then owns the scene.
    live: Option<Live>,
    /// The scene when there is no live project (the built-in one), and its loaded assets.
    scene: Scene,
    assets: crate::scene::assets::SceneAssets,
    library: Library,
    pub clock: Clock,
    stats: FrameStats,
    /// The post pass shown alone, if any.
    solo: Option<usize>,
    /// Screenshot size: none = the viewport's.
    shot_size: Option<(u32, u32)>,
    /// The last screenshot written, or why it failed.
    pub last_shot: Option<Result<PathBuf, String>>,
    /// The scene file being edited (none: the built-in scene, which is never written).
    scene_file: Option<PathBuf>,
    /// Edits not yet saved to the scene file.
    pub dirty: bool,
    last_autosave: std::time::Instant,
    /// An autosave newer than the scene file, found at start: offered for restoring.
    pub restore_offer: Option<Scene>,
    /// The window was asked to close with unsaved edits.
    confirm_close: bool,
    /// The last save, or why it failed.
    pub last_save: Option<Result<(), String>>,
    pub ramps: ramp_panel::RampEditor,
    pub code: code_editor::CodeEditor,
    /// Milliseconds of the last frames (for the stats plot).
    frame_ms: std::collections::VecDeque<f32>,
    last_frame: std::time::Instant,
    /// When measuring the editor's overhead: (frame interval ms, renderer ms incl. GPU wait).
    pub timings: Option<Vec<(f32, f32)>>,
    /// Profile mode: every stage timed on its own.
    pub profile: bool,
    stage_history: std::collections::VecDeque<crate::render::StageTimes>,
    /// Where file dialogs come from (native; tests put in `dialogs::NoDialogs`).
    pub dialogs: Box<dyn dialogs::FileDialogs>,
    /// Recently opened scene files, newest first (remembered between runs).
    pub recent: Vec<PathBuf>,
    ctx: egui::Context,
    /// Image-sequence export settings and the run in progress.
    pub sequence: SequenceSettings,
    pub sequence_run: Option<SequenceRun>,
}

/// What an image sequence renders: `frames` frames, `fps` apart in scene time.
#[derive(Debug, Clone)]
pub struct SequenceSettings {
    pub frames: u32,
    pub fps: f32,
}

/// A sequence being written, one frame per editor frame (so the window stays responsive).
#[derive(Debug, Clone)]
pub struct SequenceRun {
    pub dir: PathBuf,
    pub next: u32,
    pub total: u32,
    pub start_time: f32,
    pub dt: f32,
    pub size: (u32, u32),
    pub error: Option<String>,
}

/// The camera the editor saves its viewport as (and starts from, when a scene has one).
const EDITOR_CAMERA: &str = "editor";

/// The storage key of the recent-files list.
const RECENT_KEY: &str = "toonbox-recent-files";

/// How often unsaved edits are written to the autosave file.
const AUTOSAVE_EVERY: std::time::Duration = std::time::Duration::from_secs(5);

/// A small fixed window asking the user `message`, with the answers `buttons` adds in a row.
fn question(ctx: &egui::Context, title: &str, message: &str, buttons: impl FnOnce(&mut egui::Ui)) {
    egui::Window::new(title)
        .collapsible(false)
        .resizable(false)
        .show(ctx, |ui| {
            ui.label(message);
            ui.horizontal(buttons);
        });
}

/// The first numbered path `name(n)` (n = 1, 2, …) that does not exist yet, so toonbox never
/// writes over a file the user has.
fn first_free(name: impl Fn(u32) -> PathBuf) -> Option<PathBuf> {
    (1..100_000).map(name).find(|p| !p.exists())
}

/// Where a scene file's autosave lives: `<project>/.toonbox/autosave/<file name>` (never the
/// user's own file).
pub fn autosave_path(scene_file: &Path) -> PathBuf {
    let project = crate::scene::Project::for_file(scene_file);
    let root = project.output_root();
    let name = scene_file
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "scene.ron".into());
    root.join(".toonbox").join("autosave").join(name)
}

impl ToonApp {
    /// Builds the editor on eframe's (or the test harness's) wgpu device. `scene_file`: the file
    /// to watch for live reload.
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        loaded: LoadedScene,
        scene_file: Option<PathBuf>,
    ) -> Result<ToonApp, String> {
        let rs = cc
            .wgpu_render_state
            .as_ref()
            .ok_or("eframe started without its wgpu renderer")?;
        let gpu = Gpu::from_parts(rs.device.clone(), rs.queue.clone(), rs.adapter.get_info());
        log::info!("editor on {} ({:?})", gpu.info.name, gpu.info.backend);
        let library = Library::new(loaded.project.clone());
        let renderer = Renderer::new(&gpu, &loaded.scene, &loaded.assets, &library, 64, 64);
        let camera = loaded
            .scene
            .camera(Some(EDITOR_CAMERA))
            .or(loaded.scene.camera(None))
            .cloned()
            .ok_or("the scene has no camera")?;
        let mut warnings: Vec<Diagnostic> = loaded.assets.warnings.clone();
        let mut live = None;
        if let Some(path) = scene_file.clone() {
            let ctx = cc.egui_ctx.clone();
            match Live::open(&path, loaded.project.allows_outside(), move || {
                ctx.request_repaint()
            }) {
                Ok(mut l) => {
                    l.adopt(&renderer);
                    warnings.clear();
                    live = Some(l);
                }
                Err(e) => warnings.push(Diagnostic::file(
                    &path.display().to_string(),
                    crate::diagnostic::Severity::Warning,
                    format!("live reload is off: {e}"),
                    vec![],
                )),
            }
        }
        if live.is_none() {
            warnings.extend(renderer.diagnostics.iter().cloned());
        }
        let restore_offer = scene_file
            .as_deref()
            .and_then(|f| restorable(f, &loaded.scene));
        let mut recent: Vec<PathBuf> = cc
            .storage
            .and_then(|s| eframe::get_value(s, RECENT_KEY))
            .unwrap_or_default();
        if let Some(f) = scene_file.as_ref().and_then(|f| f.canonicalize().ok()) {
            recent.retain(|r| *r != f);
            recent.insert(0, f);
            recent.truncate(8);
        }
        Ok(ToonApp {
            viewport: Viewport::new(&gpu.device),
            renderer,
            orbit: Orbit::from_camera(&camera),
            frames: 0,
            exit_after_frames: None,
            warnings,
            live,
            scene: loaded.scene,
            assets: loaded.assets,
            library,
            clock: Clock::paused_at(0.0),
            stats: Default::default(),
            solo: None,
            shot_size: None,
            last_shot: None,
            restore_offer,
            scene_file,
            dirty: false,
            last_autosave: std::time::Instant::now(),
            confirm_close: false,
            last_save: None,
            ramps: Default::default(),
            code: Default::default(),
            frame_ms: Default::default(),
            last_frame: std::time::Instant::now(),
            timings: None,
            dialogs: Box::new(dialogs::NativeDialogs),
            recent,
            ctx: cc.egui_ctx.clone(),
            profile: false,
            stage_history: Default::default(),
            sequence: SequenceSettings {
                frames: 48,
                fps: 24.0,
            },
            sequence_run: None,
        })
    }

    /// Close the window after `n` frames (the smoke test's `--exit-after-frames`).
    pub fn exit_after(mut self, n: Option<u64>) -> Self {
        self.exit_after_frames = n;
        self
    }

    /// The scene being edited (the live project's, or the built-in one).
    pub fn scene(&self) -> &Scene {
        self.live.as_ref().map_or(&self.scene, |l| &l.scene)
    }

    fn scene_mut(&mut self) -> &mut Scene {
        match &mut self.live {
            Some(l) => &mut l.scene,
            None => &mut self.scene,
        }
    }

    fn library(&self) -> &Library {
        self.live.as_ref().map_or(&self.library, |l| &l.library)
    }

    /// Renders the current view from the viewport camera and reads it back (for tests and export).
    pub fn frame_image(&mut self) -> Result<image::RgbaImage, String> {
        let camera = self.orbit.camera();
        self.renderer
            .render_rgba(&camera)
            .map_err(|e| e.to_string())
    }

    /// Writes a screenshot of the current view (at `size`, or the viewport's) with the scene, chain,
    /// camera and view embedded, under the project's `screenshots/` (the current folder's for the
    /// built-in scene), never over an existing file.
    pub fn export_screenshot(&mut self, size: Option<(u32, u32)>) -> Result<PathBuf, String> {
        let root = self.library().project().output_root();
        let dir = root.join("screenshots");
        let path = first_free(|n| dir.join(format!("shot-{n:04}.png")))
            .ok_or("no free file name in screenshots/")?;
        self.export_screenshot_to(&path, size)?;
        Ok(path)
    }

    /// Writes a screenshot to `path` (the user chose it, so an existing file is replaced).
    pub fn export_screenshot_to(
        &mut self,
        path: &Path,
        size: Option<(u32, u32)>,
    ) -> Result<(), String> {
        let viewport = (self.renderer.targets.width, self.renderer.targets.height);
        let (width, height) = size.unwrap_or(viewport);
        self.renderer.resize(width, height);
        let image = self.frame_image();
        self.renderer.resize(viewport.0, viewport.1);
        let mut image = image?;
        image.pixels_mut().for_each(|p| p.0[3] = 255);
        let shot = crate::screenshot::Shot {
            scene: self.scene().clone(),
            camera: self.orbit.camera(),
            view: self.renderer.settings.view,
            project: self
                .library()
                .project()
                .root()
                .map(|r| r.canonicalize().unwrap_or_else(|_| r.to_path_buf())),
        };
        crate::screenshot::save(path, &image, &shot, true)
    }

    /// Opens another scene file (its project's shaders and assets, live reload on). Unsaved edits
    /// of the current scene go to its autosave first, so nothing is lost.
    pub fn open_scene(&mut self, path: &Path) -> Result<(), String> {
        if self.dirty {
            self.autosave_now()?;
        }
        let loaded = SceneSource {
            scene: Some(path.to_path_buf()),
            ..Default::default()
        }
        .load()
        .map_err(|e| e.to_string())?;
        let library = Library::new(loaded.project.clone());
        let renderer = Renderer::new(
            &self.renderer.gpu,
            &loaded.scene,
            &loaded.assets,
            &library,
            self.renderer.targets.width,
            self.renderer.targets.height,
        );
        let ctx = self.ctx.clone();
        let mut live = Live::open(path, false, move || ctx.request_repaint())?;
        live.adopt(&renderer);
        let camera = loaded
            .scene
            .camera(None)
            .cloned()
            .ok_or("the scene has no camera")?;
        self.renderer = renderer;
        self.orbit = Orbit::from_camera(&camera);
        self.restore_offer = restorable(path, &loaded.scene);
        self.scene = loaded.scene;
        self.assets = loaded.assets;
        self.library = library;
        self.live = Some(live);
        self.scene_file = Some(path.to_path_buf());
        self.dirty = false;
        self.solo = None;
        self.warnings.clear();
        let canonical = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        self.recent.retain(|r| *r != canonical);
        self.recent.insert(0, canonical);
        self.recent.truncate(8);
        Ok(())
    }

    /// The scene as it would be saved: every edit, and the viewport camera as the camera named
    /// "editor" (the scene's own cameras are left as they are).
    pub fn scene_to_save(&self) -> Scene {
        let mut scene = self.scene().clone();
        let camera = crate::scene::Camera {
            name: EDITOR_CAMERA.into(),
            ..self.orbit.camera()
        };
        match scene.cameras.iter_mut().find(|c| c.name == EDITOR_CAMERA) {
            Some(c) => *c = camera,
            None => scene.cameras.push(camera),
        }
        scene
    }

    /// Writes the scene (with every edit) to its file, atomically; clears the autosave.
    pub fn save(&mut self) -> Result<(), String> {
        let Some(file) = self.scene_file.clone() else {
            return Err(
                "the built-in scene cannot be saved: `toonbox init DIR` makes an editable copy"
                    .into(),
            );
        };
        let text = self.scene_to_save().to_ron();
        crate::files::write_atomically(&file, text.as_bytes()).map_err(|e| e.to_string())?;
        let _ = std::fs::remove_file(autosave_path(&file));
        self.dirty = false;
        Ok(())
    }

    /// Writes unsaved edits to the autosave file (atomically), if there are any.
    pub fn autosave_now(&mut self) -> Result<(), String> {
        self.last_autosave = std::time::Instant::now();
        let (Some(file), true) = (self.scene_file.clone(), self.dirty) else {
            return Ok(());
        };
        let path = autosave_path(&file);
        crate::files::write_atomically(&path, self.scene_to_save().to_ron().as_bytes())
            .map_err(|e| e.to_string())
    }

    /// Replaces the scene with the autosaved one offered at start.
    pub fn restore_autosave(&mut self) {
        if let Some(scene) = self.restore_offer.take() {
            let library = self.library().clone();
            let assets = crate::scene::assets::load(&scene, library.project());
            self.renderer.set_scene(&scene, &assets, &library);
            if let Some(live) = &mut self.live {
                live.assets = assets;
            }
            *self.scene_mut() = scene;
            self.dirty = true;
        }
    }

    fn discard_autosave(&mut self) {
        self.restore_offer = None;
        if let Some(file) = &self.scene_file {
            let _ = std::fs::remove_file(autosave_path(file));
        }
    }

    fn dialogs(&mut self, ui: &mut egui::Ui) {
        if self.restore_offer.is_some() {
            let message =
                "toonbox found unsaved edits from an earlier session that did not close cleanly.";
            question(ui.ctx(), "Restore autosave?", message, |ui| {
                if ui.button("Restore autosave").clicked() {
                    self.restore_autosave();
                }
                if ui.button("Discard autosave").clicked() {
                    self.discard_autosave();
                }
            });
        }
        if ui.ctx().input(|i| i.viewport().close_requested())
            && self.dirty
            && self.scene_file.is_some()
            && !self.confirm_close
        {
            ui.ctx()
                .send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.confirm_close = true;
        }
        if self.confirm_close {
            let message = "The scene has edits that are not saved.";
            question(ui.ctx(), "Unsaved changes", message, |ui| {
                if ui.button("Save and close").clicked() {
                    self.last_save = Some(self.save());
                    if self.last_save == Some(Ok(())) {
                        ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
                    }
                    self.confirm_close = false;
                }
                if ui.button("Close without saving").clicked() {
                    self.dirty = false;
                    self.confirm_close = false;
                    ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
                }
                if ui.button("Cancel").clicked() {
                    self.confirm_close = false;
                }
            });
        }
    }

    /// Opens a project file in the built-in code editor at `line`.
    pub fn open_code(&mut self, path: &str, line: Option<u32>) {
        let root = self.library().project().root().map(Path::to_path_buf);
        self.code.open(root.as_deref(), path, line);
    }

    /// Starts writing an image sequence under the project's `sequences/` (a new numbered folder).
    pub fn start_sequence(&mut self) -> Result<PathBuf, String> {
        let root = self.library().project().output_root();
        let dir = first_free(|n| root.join("sequences").join(format!("seq-{n:04}")))
            .ok_or("no free folder name in sequences/")?;
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let size = self
            .shot_size
            .unwrap_or((self.renderer.targets.width, self.renderer.targets.height));
        self.sequence_run = Some(SequenceRun {
            dir: dir.clone(),
            next: 0,
            total: self.sequence.frames.max(1),
            start_time: self.clock.seconds(),
            dt: 1.0 / self.sequence.fps.max(0.001),
            size,
            error: None,
        });
        Ok(dir)
    }

    /// Writes the next frame of the running sequence (scene time = start + i·dt; the clock itself
    /// does not move). Returns false when the sequence is done, cancelled or failed.
    pub fn sequence_step(&mut self) -> bool {
        let Some(run) = self.sequence_run.clone() else {
            return false;
        };
        if run.next >= run.total || run.error.is_some() {
            return false;
        }
        let viewport = (self.renderer.targets.width, self.renderer.targets.height);
        let time = self.renderer.time;
        self.renderer.resize(run.size.0, run.size.1);
        self.renderer.time = run.start_time + run.dt * run.next as f32;
        let image = self.frame_image();
        self.renderer.time = time;
        self.renderer.resize(viewport.0, viewport.1);
        let path = run.dir.join(format!("frame-{:05}.png", run.next + 1));
        let result = image.and_then(|mut img| {
            img.pixels_mut().for_each(|p| p.0[3] = 255);
            crate::files::write_png_atomically(&path, &img)
        });
        if let Some(r) = &mut self.sequence_run {
            r.next += 1;
            if let Err(e) = result {
                r.error = Some(e);
            }
        }
        self.sequence_run
            .as_ref()
            .is_some_and(|r| r.next < r.total && r.error.is_none())
    }

    fn sequence_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let frames_label = ui.label("frames").id;
            ui.add(egui::DragValue::new(&mut self.sequence.frames).range(1..=100_000))
                .labelled_by(frames_label);
            let fps_label = ui.label("fps").id;
            ui.add(egui::DragValue::new(&mut self.sequence.fps).range(1.0..=240.0))
                .labelled_by(fps_label);
            let running = self
                .sequence_run
                .as_ref()
                .is_some_and(|r| r.next < r.total && r.error.is_none());
            if !running
                && ui.button("Render sequence").clicked()
                && let Err(e) = self.start_sequence()
            {
                self.last_shot = Some(Err(e));
            }
            if running && ui.button("Cancel").clicked() {
                self.sequence_run = None;
            }
            if let Some(run) = &self.sequence_run {
                let progress = run.next as f32 / run.total as f32;
                ui.add(
                    egui::ProgressBar::new(progress)
                        .desired_width(160.0)
                        .text(format!(
                            "{}/{} -> {}",
                            run.next,
                            run.total,
                            run.dir.display()
                        )),
                );
                if let Some(e) = &run.error {
                    ui.colored_label(egui::Color32::from_rgb(240, 120, 80), e);
                }
            }
        });
    }

    /// Every current problem, for the overlay.
    pub fn diagnostics(&self) -> Vec<&Diagnostic> {
        let mut out: Vec<&Diagnostic> = self.warnings.iter().collect();
        if let Some(live) = &self.live {
            out.extend(live.all_diagnostics());
        }
        out
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let playing = !self.clock.is_paused();
            if ui.button(if playing { "Pause" } else { "Play" }).clicked() {
                if playing {
                    self.clock.pause()
                } else {
                    self.clock.play()
                }
            }
            if ui.button("Step").on_hover_text("advance 1/30 s").clicked() {
                self.clock.step(1.0 / 30.0);
            }
            ui.add(
                egui::DragValue::new(&mut self.clock.speed)
                    .speed(0.05)
                    .range(0.0..=8.0)
                    .prefix("speed "),
            );
            ui.label(format!("t = {:.2} s", self.clock.seconds()));
            ui.separator();
            let mut view = self.renderer.settings.view;
            egui::ComboBox::from_label("view")
                .selected_text(view.name())
                .show_ui(ui, |ui| {
                    for v in View::ALL {
                        ui.selectable_value(&mut view, v, v.name());
                    }
                });
            self.renderer.settings.view = view;
            ui.separator();
            let sizes = [
                (None, "viewport size"),
                (Some((1920, 1080)), "1920x1080"),
                (Some((3840, 2160)), "3840x2160 (4K)"),
            ];
            let current = sizes
                .iter()
                .find(|(s, _)| *s == self.shot_size)
                .map_or("viewport size", |(_, n)| n);
            egui::ComboBox::from_label("shot size")
                .selected_text(current)
                .show_ui(ui, |ui| {
                    for (s, name) in sizes {
                        ui.selectable_value(&mut self.shot_size, s, name);
                    }
                });
            if ui
                .button("Open…")
                .on_hover_text("open a scene file")
                .clicked()
                && let Some(path) = self.dialogs.open_scene()
                && let Err(e) = self.open_scene(&path)
            {
                self.last_save = Some(Err(e));
            }
            let mut chosen = None;
            ui.menu_button("Recent", |ui| {
                if self.recent.is_empty() {
                    ui.label("no recent scenes");
                }
                for r in &self.recent {
                    if ui.button(r.display().to_string()).clicked() {
                        chosen = Some(r.clone());
                        ui.close();
                    }
                }
            });
            if let Some(path) = chosen
                && let Err(e) = self.open_scene(&path)
            {
                self.last_save = Some(Err(e));
            }
            if ui
                .button("Export PNG…")
                .on_hover_text("a screenshot, where you choose")
                .clicked()
                && let Some(path) = self.dialogs.save_png("shot.png")
            {
                self.last_shot = Some(
                    self.export_screenshot_to(&path, self.shot_size)
                        .map(|_| path),
                );
            }
            if ui
                .button("Screenshot")
                .on_hover_text(
                    "PNG with the scene embedded; `toonbox render --from-png` reproduces it",
                )
                .clicked()
            {
                self.last_shot = Some(self.export_screenshot(self.shot_size));
            }
            match &self.last_shot {
                Some(Ok(p)) => ui.label(format!("saved {}", p.display())),
                Some(Err(e)) => ui.colored_label(egui::Color32::from_rgb(240, 120, 80), e),
                None => ui.label(""),
            };
            ui.separator();
            ui.label(format!(
                "{} drawn, {} culled",
                self.stats.drawn, self.stats.culled
            ));
            if self.live.is_some() {
                ui.label("· live reload on");
            }
            if self.scene_file.is_some() {
                ui.separator();
                let label = if self.dirty { "Save*" } else { "Save" };
                if ui
                    .button(label)
                    .on_hover_text("write the scene file (Ctrl+S)")
                    .clicked()
                {
                    self.last_save = Some(self.save());
                }
                if let Some(Err(e)) = &self.last_save {
                    ui.colored_label(egui::Color32::from_rgb(240, 120, 80), e);
                }
            }
        });
    }

    fn ramp_panel(&mut self, ui: &mut egui::Ui) {
        // Edited in place: cloning the scene every frame would cost a copy of every object.
        if self
            .ramps
            .show(ui, scene_field(&mut self.live, &mut self.scene))
        {
            let (scene, assets, library) = match &self.live {
                Some(l) => (&l.scene, &l.assets, &l.library),
                None => (&self.scene, &self.assets, &self.library),
            };
            self.renderer.update_ramps(scene, assets, library);
            self.dirty = true;
        }
        if let (Some(root), Some(name)) = (
            self.library().project().root().map(Path::to_path_buf),
            self.ramps.selected.clone(),
        ) && ui
            .button("save ramp as PNG")
            .on_hover_text("assets/ramps/NAME.png; the stops are saved with the scene")
            .clicked()
            && let Some(ramp) = self.scene().ramps.get(&name)
        {
            self.last_save = Some(ramp_panel::save_png(&root, &name, ramp).map(|_| ()));
        }
        // Every 15 frames, the coordinates the frame uses (a small ramp-coords render).
        let never_measured = self
            .ramps
            .histogram
            .iter()
            .all(|b| b.iter().all(|&c| c == 0));
        if self.frames.is_multiple_of(15) || never_measured {
            let (w, h, view) = (
                self.renderer.targets.width,
                self.renderer.targets.height,
                self.renderer.settings.view,
            );
            self.renderer.resize(160, 90);
            self.renderer.settings.view = View::RampCoords;
            if let Ok(image) = self.frame_image() {
                self.ramps.measure(&image);
            }
            self.renderer.settings.view = view;
            self.renderer.resize(w, h);
        }
    }

    fn scene_panel(&mut self, ui: &mut egui::Ui) {
        let scene = scene_field(&mut self.live, &mut self.scene);
        if scene_panel::show(
            ui,
            scene,
            &self.frame_ms,
            self.stats,
            &mut self.profile,
            &self.stage_history,
        ) {
            // Objects, lights and materials changed, not the files: the loaded assets still hold.
            let (scene, assets, library) = match &self.live {
                Some(l) => (&l.scene, &l.assets, &l.library),
                None => (&self.scene, &self.assets, &self.library),
            };
            self.renderer.set_scene(scene, assets, library);
            self.dirty = true;
        }
    }

    fn chain_panel(&mut self, ui: &mut egui::Ui) {
        let library = self.library().clone();
        // Listed only when the "add pass" menu is open (it reads the project folder).
        let available = || library.list("shaders/post");
        let mut entries = self.scene().post.clone();
        let mut solo = self.solo;
        let times = self
            .stage_history
            .back()
            .filter(|_| self.profile)
            .map(|t| t.post.clone());
        let changed = chain_panel::show(
            ui,
            &mut entries,
            &self.renderer.post,
            &available,
            &mut solo,
            times.as_deref(),
        );
        if changed {
            self.dirty = true;
            self.renderer.set_post_entries(&library, &entries);
            self.scene_mut().post = entries;
            self.solo = solo;
            self.renderer.solo = solo;
        }
    }
}

/// The scene being edited, borrowed from its owner (the live project, or the editor itself) without
/// borrowing the rest of the editor.
fn scene_field<'a>(live: &'a mut Option<Live>, scene: &'a mut Scene) -> &'a mut Scene {
    match live {
        Some(l) => &mut l.scene,
        None => scene,
    }
}

/// The editor's overhead: median frame interval minus median renderer time (the first 5 frames,
/// start-up, are skipped).
fn overhead_report(timings: &[(f32, f32)]) -> Option<String> {
    let steady = timings.get(5..).filter(|t| !t.is_empty())?;
    let median = |mut v: Vec<f32>| {
        v.sort_by(f32::total_cmp);
        v[v.len() / 2]
    };
    let frame = median(steady.iter().map(|t| t.0).collect());
    let render = median(steady.iter().map(|t| t.1).collect());
    let overhead = frame - render;
    Some(format!(
        "editor frames: {} measured; median frame {frame:.1} ms, renderer {render:.1} ms, editor overhead {overhead:.1} ms ({:.0}% of the renderer; goal <= 10%)",
        steady.len(),
        100.0 * overhead / render.max(1e-3)
    ))
}

/// The autosaved scene for `scene_file`, if one exists, parses, and differs from `current`.
fn restorable(scene_file: &Path, current: &Scene) -> Option<Scene> {
    let text =
        crate::files::read_text(&autosave_path(scene_file), crate::files::FileKind::Scene).ok()?;
    let scene = Scene::parse(&text, "autosave").ok()?;
    (scene != *current).then_some(scene)
}

impl eframe::App for ToonApp {
    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, RECENT_KEY, &self.recent);
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        if let Some(live) = &mut self.live {
            live.update(&mut self.renderer);
        }
        self.renderer.time = self.clock.tick();
        if ui.ctx().input_mut(|i| {
            i.consume_shortcut(&egui::KeyboardShortcut::new(
                egui::Modifiers::COMMAND,
                egui::Key::S,
            ))
        }) {
            // Ctrl+S saves the open shader when it has edits, the scene otherwise.
            if self.code.is_dirty() {
                let root = self.library().project().root().map(Path::to_path_buf);
                self.code.status = Some(
                    self.code
                        .save(root.as_deref())
                        .map_or_else(|e| e, |p| format!("saved {}", p.display())),
                );
            } else {
                self.last_save = Some(self.save());
            }
        }
        if self.dirty
            && self.last_autosave.elapsed() >= AUTOSAVE_EVERY
            && let Err(e) = self.autosave_now()
        {
            log::warn!("autosave: {e}");
        }
        self.dialogs(ui);
        if self.sequence_step() {
            ui.ctx().request_repaint();
        }
        // Shortcuts: space plays or pauses, F12 takes a screenshot.
        if ui.ctx().input(|i| i.key_pressed(egui::Key::Space))
            && !ui.ctx().egui_wants_keyboard_input()
        {
            if self.clock.is_paused() {
                self.clock.play()
            } else {
                self.clock.pause()
            }
        }
        if ui.ctx().input(|i| i.key_pressed(egui::Key::F12)) {
            self.last_shot = Some(self.export_screenshot(self.shot_size));
        }
        egui::Panel::top("top_bar").show(ui, |ui| {
            self.top_bar(ui);
            self.sequence_ui(ui);
        });
        let now = std::time::Instant::now();
        self.frame_ms
            .push_back(now.duration_since(self.last_frame).as_secs_f32() * 1000.0);
        self.last_frame = now;
        if self.frame_ms.len() > 120 {
            self.frame_ms.pop_front();
        }
        egui::Panel::left("scene")
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.scene_panel(ui);
                    egui::CollapsingHeader::new("Ramp painter").show(ui, |ui| self.ramp_panel(ui));
                });
            });
        egui::Panel::right("chain")
            .resizable(true)
            .default_size(280.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.chain_panel(ui));
            });
        egui::Panel::bottom("code")
            .resizable(true)
            .default_size(220.0)
            .show(ui, |ui| {
                let root = self.library().project().root().map(Path::to_path_buf);
                let library = self.library().clone();
                // Listed only while the file menu is open (it reads the project folder).
                let files = || {
                    [
                        "shaders/scene",
                        "shaders/post",
                        "shaders/common",
                        "shaders/debug",
                    ]
                    .iter()
                    .flat_map(|dir| library.list(dir))
                    .collect::<Vec<_>>()
                };
                let diagnostics: Vec<Diagnostic> =
                    self.diagnostics().into_iter().cloned().collect();
                let refs: Vec<&Diagnostic> = diagnostics.iter().collect();
                self.code.show(ui, root.as_deref(), &files, &refs);
            });
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| {
                let size = ui.available_size();
                let ppp = ui.ctx().pixels_per_point();
                let pixels = (
                    (size.x * ppp).round().max(1.0) as u32,
                    (size.y * ppp).round().max(1.0) as u32,
                );
                let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
                self.orbit.handle(ui, &response);
                self.renderer.resize(pixels.0, pixels.1);
                let camera = self.orbit.camera();
                let started = std::time::Instant::now();
                if self.profile {
                    let (stats, times) = self.renderer.render_timed(&camera);
                    self.stats = stats;
                    self.stage_history.push_back(times);
                    if self.stage_history.len() > 120 {
                        self.stage_history.pop_front();
                    }
                } else {
                    self.stats = self.renderer.render(&camera);
                }
                if let Some(t) = &mut self.timings {
                    // Measuring: wait for the GPU so the renderer's share is its real cost.
                    self.renderer.gpu.wait();
                    let interval = self.frame_ms.back().copied().unwrap_or(0.0);
                    t.push((interval, started.elapsed().as_secs_f32() * 1000.0));
                }
                if let Some(rs) = frame.wgpu_render_state() {
                    let id = self.viewport.texture(rs, &self.renderer);
                    let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
                    ui.painter().image(id, rect, uv, egui::Color32::WHITE);
                }
                if let Some((path, line)) = overlay::show(ui, rect, &self.diagnostics()) {
                    self.open_code(&path, Some(line));
                }
            });
        self.frames += 1;
        let exiting = self.exit_after_frames.is_some_and(|n| self.frames >= n);
        if exiting {
            if let Some(report) = self.timings.take().and_then(|t| overhead_report(&t)) {
                println!("{report}");
            }
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        } else if self.exit_after_frames.is_some() || !self.clock.is_paused() {
            ui.ctx().request_repaint();
        }
    }
}

/// eframe asks a GL adapter for WebGL2's limits, which have no compute and no storage buffers:
/// ask for what the adapter offers instead, so the silhouette and debug passes run in the window too.
pub fn wgpu_options() -> egui_wgpu::WgpuConfiguration {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.device_descriptor = std::sync::Arc::new(|adapter| wgpu::DeviceDescriptor {
        label: Some("toonbox editor device"),
        required_limits: adapter.limits(),
        ..Default::default()
    });
    egui_wgpu::WgpuConfiguration {
        wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(setup),
        ..Default::default()
    }
}

/// The wgpu setup the editor asks for (also what its tests use).
pub fn wgpu_setup() -> egui_wgpu::WgpuSetup {
    wgpu_options().wgpu_setup
}

/// Opens the editor window on `source` (blocks until it closes).
pub fn run(source: SceneSource, exit_after_frames: Option<u64>) -> Result<(), CliError> {
    let loaded = source.load()?;
    let scene_file = source.scene.clone();
    let errors: GpuErrors = Default::default();
    let errors_out = errors.clone();
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1400.0, 860.0])
            .with_title("toonbox"),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: wgpu_options(),
        ..Default::default()
    };
    let mut loaded = Some(loaded);
    eframe::run_native(
        "toonbox",
        options,
        Box::new(move |cc| {
            let loaded = loaded.take().ok_or("the editor was started twice")?;
            let mut app =
                ToonApp::new(cc, loaded, scene_file.clone())?.exit_after(exit_after_frames);
            if std::env::var_os("TOONBOX_FRAME_TIMES").is_some() {
                app.timings = Some(Vec::new());
            }
            *errors_out.lock().map_err(|_| "poisoned")? = Some(app.renderer.gpu.errors.clone());
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| CliError::NoGpu(format!("the editor window could not start: {e}")))?;
    // A GPU error while the window ran (caught by the handler, so nothing crashed) still means
    // something was drawn wrong: say so, and fail the smoke test.
    let list = errors
        .lock()
        .ok()
        .and_then(|e| e.clone())
        .and_then(|e| e.lock().ok().map(|l| l.clone()))
        .unwrap_or_default();
    match crate::render::context::summarize_errors(&list) {
        Some(summary) => Err(CliError::User(format!("while the window ran, {summary}"))),
        None => Ok(()),
    }
}
