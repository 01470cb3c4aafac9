//! The editor window (eframe, wgpu renderer): the scene's frame in the central viewport with an
//! orbit / pan / zoom camera; the post chain as a node list with reflected parameters; a view
//! selector; play/pause/step of scene time; live reload of the scene's project (the watcher wakes
//! the UI) with an error overlay over the last good frame.
//!
//! `ToonApp` is a `Document` (the scene and its files), a `Renderer`, the panels and what the
//! whole window needs (the clock, the camera, the frame times). Every panel has one shape
//! (`panel.rs`): a struct owning its state whose `ui` returns `Action`s (`actions.rs`), handled
//! in one place; once per frame, after the panels and right before the viewport renders the one
//! frame, the document's changes go to `Renderer::apply`. The editor owns no GPU objects beyond
//! what showing the frame needs (`viewport`).

mod actions;
mod chain_panel;
pub mod code_editor;
pub mod debugger;
pub mod dialogs;
mod export;
pub mod face_panel;
pub mod frame_panel;
pub mod frame_plot;
pub mod inspector;
pub mod interactive;
mod lines_panel;
mod models;
mod orbit;
mod overlay;
pub mod panel;
mod persisted;
pub mod ramp_panel;
mod scene_panel;
mod status;
mod top_bar;
mod viewport;

use std::path::{Path, PathBuf};
use std::time::Instant;

use eframe::egui;
use eframe::egui_wgpu;

pub use actions::Action;
pub use export::{SequencePanel, SequenceRun, SequenceSettings};
pub use panel::{Editor, FrameTimes, Panel, Panels};
pub use persisted::Persisted;
pub use status::Status;

use crate::clock::Clock;
use crate::diagnostic::Diagnostic;
use crate::document::{Document, SceneSource};
use crate::error::HostError;
use crate::render::{Gpu, Renderer};
use crate::scene::{Camera, Scene};
use orbit::Orbit;
use viewport::Viewport;

/// Where the window's GPU error list ends up, so `run` can report it after the window closes.
type GpuErrors =
    std::sync::Arc<std::sync::Mutex<Option<std::sync::Arc<std::sync::Mutex<Vec<String>>>>>>;

pub struct ToonApp {
    /// The scene being edited, its files and its problems.
    pub doc: Document,
    pub renderer: Renderer,
    /// Every panel, each with its own state (`panel.rs`).
    pub panels: Panels,
    /// Remembered between runs.
    pub persisted: Persisted,
    /// The one status line: what the last file operation came to.
    pub status: Status,
    pub clock: Clock,
    orbit: Orbit,
    viewport: Viewport,
    /// Where the viewport was last drawn, in points (what `bench --editor` drags across).
    pub viewport_rect: egui::Rect,
    /// The frames' draw counts and times.
    pub times: FrameTimes,
    /// Where file dialogs come from (native; tests put in `dialogs::NoDialogs`).
    pub dialogs: Box<dyn dialogs::FileDialogs>,
    /// The window was asked to close with unsaved edits.
    confirm_close: bool,
    frames: u64,
    /// Opened from a model: frame it once the viewport has its size (the model's framing camera
    /// was made for a 16:9 frame).
    frame_on_open: bool,
    exit_after_frames: Option<u64>,
    ctx: egui::Context,
}

/// The camera the editor saves its viewport as (and starts from, when a scene has one).
const EDITOR_CAMERA: &str = "editor";

/// The renderer for `doc`, waking the UI when a compile finishes, with its problems in the
/// document's store.
fn renderer_for(gpu: &Gpu, doc: &mut Document, ctx: &egui::Context, size: (u32, u32)) -> Renderer {
    let mut renderer = Renderer::new(gpu, doc.inputs(), size.0, size.1);
    let ctx = ctx.clone();
    renderer.set_wake(move || ctx.request_repaint());
    doc.problems.set_renderer(renderer.problems());
    renderer
}

/// Watches the document's project when it has a scene file (a failure is a warning: the editor
/// works without live reload).
fn watch(doc: &mut Document, ctx: &egui::Context) {
    if doc.scene_file().is_none() {
        return;
    }
    let ctx = ctx.clone();
    if let Err(e) = doc.watch(move || ctx.request_repaint()) {
        log::warn!("{e}");
    }
}

impl ToonApp {
    /// Builds the editor on eframe's (or the test harness's) wgpu device; a document with a scene
    /// file is watched for live reload.
    pub fn new(cc: &eframe::CreationContext<'_>, mut doc: Document) -> Result<ToonApp, String> {
        let doc_from_model = doc.scene_file().is_none() && doc.project().root().is_some();
        let rs = cc
            .wgpu_render_state
            .as_ref()
            .ok_or("eframe started without its wgpu renderer")?;
        let gpu = Gpu::from_parts(rs.device.clone(), rs.queue.clone(), rs.adapter.get_info());
        log::info!("editor on {} ({:?})", gpu.info.name, gpu.info.backend);
        let camera = start_camera(doc.scene())?;
        watch(&mut doc, &cc.egui_ctx);
        let renderer = renderer_for(&gpu, &mut doc, &cc.egui_ctx, (64, 64));
        let mut persisted = Persisted::load(cc.storage);
        if let Some(f) = doc.scene_file() {
            persisted.opened(f);
        }
        Ok(ToonApp {
            viewport: Viewport::new(&gpu.device),
            doc,
            renderer,
            panels: Panels::default(),
            persisted,
            status: Status::Idle,
            clock: Clock::paused_at(0.0),
            orbit: Orbit::from_camera(&camera),
            viewport_rect: egui::Rect::NOTHING,
            times: FrameTimes::new(Instant::now()),
            dialogs: Box::new(dialogs::NativeDialogs),
            confirm_close: false,
            frames: 0,
            frame_on_open: doc_from_model,
            exit_after_frames: None,
            ctx: cc.egui_ctx.clone(),
        })
    }

    /// Close the window after `n` frames (the smoke test's `--exit-after-frames`).
    pub fn exit_after(mut self, n: Option<u64>) -> Self {
        self.exit_after_frames = n;
        self
    }

    /// The scene being edited.
    pub fn scene(&self) -> &Scene {
        self.doc.scene()
    }

    /// The viewport's camera now.
    pub fn camera(&self) -> Camera {
        self.orbit.camera()
    }

    /// The viewport camera, as the camera the editor saves.
    pub fn editor_camera(&self) -> Camera {
        Camera {
            name: EDITOR_CAMERA.into(),
            ..self.orbit.camera()
        }
    }

    /// Opens another scene file (its project's shaders and assets, live reload on). Unsaved edits
    /// of the current scene go to its autosave first, so nothing is lost.
    pub fn open_scene(&mut self, path: &Path) -> Result<(), String> {
        if self.doc.is_dirty() {
            self.autosave_now()?;
        }
        let mut doc = Document::open(&SceneSource {
            scene: Some(path.to_path_buf()),
            ..Default::default()
        })
        .map_err(|e| e.to_string())?;
        let camera = start_camera(doc.scene())?;
        watch(&mut doc, &self.ctx);
        let size = (self.renderer.targets.width, self.renderer.targets.height);
        self.renderer = renderer_for(&self.renderer.gpu.clone(), &mut doc, &self.ctx, size);
        self.doc = doc;
        self.orbit = Orbit::from_camera(&camera);
        self.panels.scene.selected = None;
        self.frame_on_open = self.doc.scene_file().is_none();
        self.persisted.opened(path);
        Ok(())
    }

    /// Writes the scene (with every edit, and the viewport as the camera "editor") to its file.
    pub fn save(&mut self) -> Result<PathBuf, String> {
        let camera = self.editor_camera();
        self.doc.save(Some(&camera))
    }

    /// Writes unsaved edits to the autosave file, if there are any.
    pub fn autosave_now(&mut self) -> Result<(), String> {
        let camera = self.editor_camera();
        self.doc.autosave(Some(&camera))
    }

    /// Opens a project file in the built-in code editor at `line`.
    pub fn open_code(&mut self, path: &str, line: Option<u32>) {
        let root = self.doc.project().root().map(Path::to_path_buf);
        self.panels.code.open(root.as_deref(), path, line);
    }

    /// Every current problem, for the overlay.
    pub fn diagnostics(&self) -> Vec<&Diagnostic> {
        self.doc.problems.all()
    }

    /// Hands the document's changes to the renderer (and, when it compiled something, its
    /// problems back to the document).
    fn sync(&mut self) {
        let changes = self.doc.poll();
        if changes.any() || self.renderer.compiles_pending() > 0 {
            let applied = self.renderer.apply(&changes, self.doc.inputs());
            self.doc.problems.set_renderer(applied.problems);
        }
    }
}

/// The camera the editor starts from: the scene's "editor" camera, else its first.
fn start_camera(scene: &Scene) -> Result<Camera, String> {
    scene
        .camera(Some(EDITOR_CAMERA))
        .or(scene.camera(None))
        .cloned()
        .ok_or_else(|| "the scene has no camera".to_string())
}

impl eframe::App for ToonApp {
    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.persisted.store(storage);
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.times.plot.begin(Instant::now());
        let submitted = self.renderer.submissions;
        self.renderer.time = self.clock.tick();
        let mut actions = self.shortcuts(&ui.ctx().clone());
        if self.doc.autosave_due()
            && let Err(e) = self.autosave_now()
        {
            log::warn!("autosave: {e}");
        }
        actions.extend(self.questions(ui));
        if self.sequence_step() {
            ui.ctx().request_repaint();
        }
        self.times.record_interval(Instant::now());
        actions.extend(self.panels_ui(ui));
        self.handle(std::mem::take(&mut actions));
        self.sync();
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| actions.extend(self.viewport_panel(ui, frame)));
        if std::mem::take(&mut self.frame_on_open) {
            actions.push(Action::FrameSelected);
        }
        self.handle(actions);
        // A drag or a brush stroke is one undo step: the step ends once no button is held.
        if !ui.ctx().input(|i| i.pointer.any_down()) {
            self.doc.close_step();
        }
        (self.times.plot).end(Instant::now(), self.renderer.submissions != submitted);
        self.frames += 1;
        let exiting = self.exit_after_frames.is_some_and(|n| self.frames >= n);
        if exiting {
            if let Some(report) =
                (self.times.overhead.take()).and_then(|t| viewport::overhead_report(&t))
            {
                println!("{report}");
            }
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        } else if self.exit_after_frames.is_some() || !self.clock.is_paused() {
            ui.ctx().request_repaint();
        }
    }
}

impl ToonApp {
    /// Lays out every panel around the viewport; what they ask for comes back.
    fn panels_ui(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        let panels = &mut self.panels;
        // The pixel inspector's probes on the ramp shown, as markers on the painter's strip; set
        // again while the pointer is on the strip.
        let shown = panels.ramps.selected.clone().unwrap_or_default();
        panels.ramps.markers = panels.inspector.markers(&shown);
        panels.ramps.hovered_band = None;
        let mut editor = Editor {
            doc: &mut self.doc,
            renderer: &self.renderer,
            clock: &self.clock,
            times: &self.times,
            persisted: &self.persisted,
            status: &self.status,
            frames: self.frames,
            profiling: panels.frame.profile,
        };
        egui::Panel::top("top_bar").show(ui, |ui| {
            actions.extend(panels.top.ui(ui, &mut editor));
            actions.extend(panels.sequence.ui(ui, &mut editor));
        });
        egui::Panel::left("scene")
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    actions.extend(panels.frame.ui(ui, &mut editor));
                    actions.extend(panels.scene.ui(ui, &mut editor));
                    egui::CollapsingHeader::new("Ramp painter")
                        .show(ui, |ui| actions.extend(panels.ramps.ui(ui, &mut editor)));
                    egui::CollapsingHeader::new("Face shadow baker")
                        .show(ui, |ui| actions.extend(panels.face.ui(ui, &mut editor)));
                });
            });
        egui::Panel::right("chain")
            .resizable(true)
            .default_size(280.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    egui::CollapsingHeader::new("Pixel inspector")
                        .default_open(true)
                        .show(ui, |ui| {
                            actions.extend(panels.inspector.ui(ui, &mut editor))
                        });
                    actions.extend(panels.chain.ui(ui, &mut editor));
                });
            });
        egui::Panel::bottom("code")
            .resizable(true)
            .default_size(220.0)
            .show(ui, |ui| {
                if panels.debugger.target.is_some() {
                    egui::CollapsingHeader::new("Debugger")
                        .default_open(true)
                        .show(ui, |ui| actions.extend(panels.debugger.ui(ui, &mut editor)));
                }
                // The trace's values after the lines of the file open, if it is the pass's.
                panels.code.annotations = (panels.code.path.as_deref())
                    .and_then(|path| panels.debugger.annotations(path));
                actions.extend(panels.code.ui(ui, &mut editor))
            });
        actions
    }
}

/// eframe asks a GL adapter for WebGL2's limits, which have no compute and no storage buffers:
/// ask for what the adapter offers instead, so the silhouette and debug passes run in the window too.
pub fn wgpu_options() -> egui_wgpu::WgpuConfiguration {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.device_descriptor = std::sync::Arc::new(|adapter| wgpu::DeviceDescriptor {
        label: Some("toonbox editor device"),
        required_limits: adapter.limits(),
        required_features: adapter.features() & crate::render::context::TIMESTAMP_FEATURES,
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
pub fn run(source: SceneSource, exit_after_frames: Option<u64>) -> Result<(), HostError> {
    let doc = Document::open(&source)?;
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
    let mut doc = Some(doc);
    eframe::run_native(
        "toonbox",
        options,
        Box::new(move |cc| {
            let doc = doc.take().ok_or("the editor was started twice")?;
            let mut app = ToonApp::new(cc, doc)?.exit_after(exit_after_frames);
            if std::env::var_os("TOONBOX_FRAME_TIMES").is_some() {
                app.times.overhead = Some(Vec::new());
            }
            *errors_out.lock().map_err(|_| "poisoned")? = Some(app.renderer.gpu.errors.clone());
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| HostError::NoGpu(format!("the editor window could not start: {e}")))?;
    // A GPU error while the window ran (caught by the handler, so nothing crashed) still means
    // something was drawn wrong: say so, and fail the smoke test.
    let list = errors
        .lock()
        .ok()
        .and_then(|e| e.clone())
        .and_then(|e| e.lock().ok().map(|l| l.clone()))
        .unwrap_or_default();
    match crate::render::context::summarize_errors(&list) {
        Some(summary) => Err(HostError::User(format!("while the window ran, {summary}"))),
        None => Ok(()),
    }
}
