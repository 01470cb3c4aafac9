//! The editor window (eframe, wgpu renderer): the scene's frame in the central viewport with an
//! orbit / pan / zoom camera; the post chain as a node list with reflected parameters; a view
//! selector; play/pause/step of scene time; live reload of the scene's project (the watcher wakes
//! the UI) with an error overlay over the last good frame.
//!
//! `ToonApp` is a `Document` (the scene and its files), a `Renderer`, and the state of the UI.
//! Panels return `Action`s (`actions.rs`) handled in one place; once per frame, right before the
//! viewport draws, the document's changes go to `Renderer::apply`. The editor owns no GPU objects
//! beyond what showing the frame needs (`viewport`).

mod actions;
mod chain_panel;
pub mod code_editor;
pub mod dialogs;
mod export;
pub mod frame_plot;
pub mod inspector;
pub mod interactive;
mod lines_panel;
mod models;
mod orbit;
mod overlay;
mod persisted;
pub mod ramp_panel;
mod scene_panel;
mod status;
mod top_bar;
mod viewport;

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::time::Instant;

use eframe::egui;
use eframe::egui_wgpu;

pub use actions::Action;
pub use export::{SequenceRun, SequenceSettings};
pub use persisted::Persisted;
pub use status::Status;

use crate::changes::Changes;
use crate::clock::Clock;
use crate::diagnostic::Diagnostic;
use crate::document::{Document, SceneSource};
use crate::error::HostError;
use crate::render::{FrameStats, Gpu, Renderer, StageTimes};
use crate::scene::{Camera, Scene};
use crate::shader::passes::{IMPORT_DIR, POST_DIR};
use orbit::Orbit;
use viewport::Viewport;

/// Where the window's GPU error list ends up, so `run` can report it after the window closes.
type GpuErrors =
    std::sync::Arc<std::sync::Mutex<Option<std::sync::Arc<std::sync::Mutex<Vec<String>>>>>>;

pub struct ToonApp {
    /// The scene being edited, its files and its problems.
    pub doc: Document,
    pub renderer: Renderer,
    /// Remembered between runs.
    pub persisted: Persisted,
    /// The one status line: what the last file operation came to.
    pub status: Status,
    pub clock: Clock,
    orbit: Orbit,
    /// The object the Objects panel and "Frame selected" (F) act on.
    pub selected_object: Option<usize>,
    viewport: Viewport,
    /// The post pass shown alone, if any.
    solo: Option<usize>,
    /// Screenshot size: none = the viewport's.
    shot_size: Option<(u32, u32)>,
    /// The window was asked to close with unsaved edits.
    confirm_close: bool,
    pub ramps: ramp_panel::RampEditor,
    /// Pinned probes and their breakdowns, the band mask.
    pub inspector: inspector::Inspector,
    pub code: code_editor::CodeEditor,
    /// Image-sequence export settings and the run in progress.
    pub sequence: SequenceSettings,
    pub sequence_run: Option<SequenceRun>,
    /// Where file dialogs come from (native; tests put in `dialogs::NoDialogs`).
    pub dialogs: Box<dyn dialogs::FileDialogs>,
    /// Profile mode: every stage timed on its own.
    pub profile: bool,
    /// Lower resolution while interacting with a slow frame.
    pub interactive: interactive::InteractiveScale,
    /// Where the viewport was last drawn, in points (what `bench --editor` drags across).
    pub viewport_rect: egui::Rect,
    /// When measuring the editor's overhead: (frame interval ms, renderer ms incl. GPU wait).
    pub timings: Option<Vec<(f32, f32)>>,
    stats: FrameStats,
    /// Milliseconds of the last frames (for the stats plot), and the stage times in profile mode.
    frame_ms: VecDeque<f32>,
    stage_history: VecDeque<StageTimes>,
    /// The rendered frames' times, for the frame panel's plot.
    pub frame_plot: frame_plot::FrameHistory,
    last_frame: Instant,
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
            persisted,
            status: Status::Idle,
            clock: Clock::paused_at(0.0),
            orbit: Orbit::from_camera(&camera),
            selected_object: None,
            solo: None,
            shot_size: None,
            confirm_close: false,
            ramps: Default::default(),
            inspector: Default::default(),
            code: Default::default(),
            sequence: Default::default(),
            sequence_run: None,
            dialogs: Box::new(dialogs::NativeDialogs),
            profile: false,
            interactive: Default::default(),
            viewport_rect: egui::Rect::NOTHING,
            timings: None,
            stats: Default::default(),
            frame_ms: Default::default(),
            stage_history: Default::default(),
            frame_plot: frame_plot::FrameHistory::new(Instant::now()),
            last_frame: Instant::now(),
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
        self.selected_object = None;
        self.frame_on_open = self.doc.scene_file().is_none();
        self.solo = None;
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
        self.code.open(root.as_deref(), path, line);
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

    fn ramp_panel(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        let ramps = &mut self.ramps;
        let what = Changes {
            ramps: true,
            ..Default::default()
        };
        // Edited in place: cloning the scene every frame would cost a copy of every object.
        let baked = self.doc.assets().baked_ramps();
        let shown = ramps.selected.clone().unwrap_or_default();
        ramps.markers = self.inspector.markers(&shown);
        self.doc.edit(what, |scene| ramps.show(ui, scene, &baked));
        if let (Some(_), Some(name)) = (self.doc.project().root(), self.ramps.selected.clone())
            && ui
                .button("save ramp as PNG")
                .on_hover_text("assets/ramps/NAME.png; the stops are saved with the scene")
                .clicked()
        {
            actions.push(Action::SaveRamp(name));
        }
        // Every 15 frames, the coordinates the frame uses: measured where the frame renders
        // (`viewport`), after the panels, not in the middle of laying them out.
        let never_measured = self
            .ramps
            .histogram
            .iter()
            .all(|b| b.iter().all(|&c| c == 0));
        self.ramps.measure_due |= self.frames.is_multiple_of(15) || never_measured;
        actions
    }

    fn scene_panel(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut requests = Vec::new();
        let can_add_models = self.doc.can_add_models();
        let from_model = self.doc.scene_file().is_none() && self.doc.project().root().is_some();
        // Objects, lights and materials changed, not the files: the loaded assets still hold.
        let what = Changes {
            objects: true,
            ..Default::default()
        };
        let frame = scene_panel::FramePanel {
            plot: &self.frame_plot,
            stats: self.stats,
            profile: &mut self.profile,
            timestamps: self.renderer.has_timestamps(),
            stages: &self.stage_history,
            interactive: &mut self.interactive,
            shadows: &mut self.renderer.settings.shadows,
            objects: scene_panel::ObjectsPanel {
                selected: &mut self.selected_object,
                requests: &mut requests,
                can_add_models,
                from_model,
            },
        };
        self.doc
            .edit(what, |scene| scene_panel::show(ui, scene, frame));
        requests
    }

    fn chain_panel(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let library = self.doc.library().clone();
        // Listed only when the "add pass" menu is open (it reads the project folder).
        let available = || library.list(POST_DIR);
        let last = self.stage_history.back().filter(|_| self.profile);
        let times = last.map(|t| t.post.clone());
        let hull_ms = last.map(|t| t.outlines);
        chain_panel::show(
            ui,
            &self.doc.scene().post,
            &self.renderer.post,
            &self.doc.problems,
            &available,
            self.solo,
            times.as_deref(),
            hull_ms,
        )
    }

    fn code_panel(&mut self, ui: &mut egui::Ui) {
        let root = self.doc.project().root().map(Path::to_path_buf);
        let library = self.doc.library().clone();
        // Listed only while the file menu is open (it reads the project folder).
        let files = || {
            ["shaders/scene", POST_DIR, IMPORT_DIR, "shaders/debug"]
                .iter()
                .flat_map(|dir| library.list(dir))
                .collect::<Vec<_>>()
        };
        let diagnostics: Vec<Diagnostic> = self.diagnostics().into_iter().cloned().collect();
        let refs: Vec<&Diagnostic> = diagnostics.iter().collect();
        self.code.show(ui, root.as_deref(), &files, &refs);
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
        self.frame_plot.begin(Instant::now());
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
        egui::Panel::top("top_bar").show(ui, |ui| {
            actions.extend(self.top_bar(ui));
            actions.extend(self.sequence_ui(ui));
        });
        self.record_frame_interval();
        // Set again while the pointer is on the ramp painter's strip.
        self.ramps.hovered_band = None;
        egui::Panel::left("scene")
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    actions.extend(self.scene_panel(ui));
                    egui::CollapsingHeader::new("Ramp painter")
                        .show(ui, |ui| actions.extend(self.ramp_panel(ui)));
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
                            // Wider breakdowns scroll: the panel (and so the viewport) keeps its
                            // size as the numbers change.
                            egui::ScrollArea::horizontal()
                                .id_salt("inspector")
                                .show(ui, |ui| self.inspector.show(ui));
                        });
                    actions.extend(self.chain_panel(ui));
                });
            });
        egui::Panel::bottom("code")
            .resizable(true)
            .default_size(220.0)
            .show(ui, |ui| self.code_panel(ui));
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
        (self.frame_plot).end(Instant::now(), self.renderer.submissions != submitted);
        self.frames += 1;
        let exiting = self.exit_after_frames.is_some_and(|n| self.frames >= n);
        if exiting {
            if let Some(report) = self
                .timings
                .take()
                .and_then(|t| viewport::overhead_report(&t))
            {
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
                app.timings = Some(Vec::new());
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
