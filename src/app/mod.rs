//! The editor window (eframe, wgpu renderer). For now: the scene's frame in the central panel,
//! rendered offscreen at the panel's pixel size (so resizing never stretches it) and shown as a
//! native egui texture, with an orbit / pan / zoom camera; live reload of the scene's project (the
//! watcher wakes the UI), its diagnostics in a bottom panel, and play/pause of scene time. The full
//! editor builds on this.

mod orbit;

use eframe::egui;
use eframe::egui_wgpu;

use crate::cli::{CliError, LoadedScene, SceneSource};
use crate::live::Live;
use crate::render::clock::Clock;
use crate::render::present_pass::PresentPass;
use crate::render::{Gpu, Renderer};
use orbit::Orbit;

/// Where the window's GPU error list ends up, so `run` can report it after the window closes.
type GpuErrors =
    std::sync::Arc<std::sync::Mutex<Option<std::sync::Arc<std::sync::Mutex<Vec<String>>>>>>;

/// What egui shows: a linear 8-bit texture holding sRGB-encoded values.
const UI_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

pub struct ToonApp {
    renderer: Renderer,
    orbit: Orbit,
    present: PresentPass,
    /// The frame re-encoded for egui (`Rgba8Unorm` holding sRGB values), its view and egui id.
    shown: Option<(wgpu::Texture, wgpu::TextureView, egui::TextureId)>,
    frames: u64,
    exit_after_frames: Option<u64>,
    /// Problems found when the scene was loaded (the built-in scene, which is not watched).
    warnings: Vec<String>,
    /// The watched project, when a scene file was opened.
    live: Option<Live>,
    clock: Clock,
    /// What the last frame drew.
    stats: crate::render::FrameStats,
}

impl ToonApp {
    fn new(
        cc: &eframe::CreationContext<'_>,
        loaded: LoadedScene,
        scene_file: Option<std::path::PathBuf>,
        exit_after_frames: Option<u64>,
        errors_out: &GpuErrors,
    ) -> Result<ToonApp, String> {
        let rs = cc
            .wgpu_render_state
            .as_ref()
            .ok_or("eframe started without its wgpu renderer")?;
        let gpu = Gpu::from_parts(rs.device.clone(), rs.queue.clone(), rs.adapter.get_info());
        *errors_out.lock().map_err(|_| "poisoned")? = Some(gpu.errors.clone());
        log::info!("editor on {} ({:?})", gpu.info.name, gpu.info.backend);
        let renderer = Renderer::new(
            &gpu,
            &loaded.scene,
            &loaded.assets,
            &crate::shader::Library::new(loaded.project.clone()),
            64,
            64,
        );
        let camera = loaded
            .scene
            .camera(None)
            .cloned()
            .ok_or("the scene has no camera")?;
        let mut warnings: Vec<String> = loaded
            .assets
            .warnings
            .iter()
            .map(|d| d.rendered.clone())
            .collect();
        let mut live = None;
        if let Some(path) = scene_file {
            let ctx = cc.egui_ctx.clone();
            match Live::open(&path, loaded.project.allows_outside(), move || {
                ctx.request_repaint()
            }) {
                Ok(mut l) => {
                    l.adopt(&renderer);
                    live = Some(l);
                }
                Err(e) => warnings.push(format!("live reload is off: {e}")),
            }
        }
        if live.is_none() {
            warnings.extend(renderer.diagnostics.iter().map(|d| d.rendered.clone()));
        }
        let present = PresentPass::new(&gpu.device, UI_FORMAT, true);
        Ok(ToonApp {
            renderer,
            orbit: Orbit::from_camera(&camera),
            present,
            shown: None,
            frames: 0,
            exit_after_frames,
            warnings,
            live,
            clock: Clock::paused_at(0.0),
            stats: Default::default(),
        })
    }

    /// Renders at `size` pixels and makes sure egui's texture id points at the current frame.
    fn render_viewport(
        &mut self,
        frame: &eframe::Frame,
        size: (u32, u32),
    ) -> Option<egui::TextureId> {
        let rs = frame.wgpu_render_state()?;
        self.renderer.resize(size.0, size.1);
        let camera = self.orbit.camera();
        self.stats = self.renderer.render(&camera);
        let targets = &self.renderer.targets;
        let stale = self
            .shown
            .as_ref()
            .is_none_or(|(t, _, _)| (t.width(), t.height()) != (targets.width, targets.height));
        if stale {
            let texture = rs.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("ToonApp::shown"),
                size: wgpu::Extent3d {
                    width: targets.width,
                    height: targets.height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: UI_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let view = texture.create_view(&Default::default());
            let mut egui_renderer = rs.renderer.write();
            let id = match self.shown.take() {
                Some((_, _, id)) => {
                    egui_renderer.update_egui_texture_from_wgpu_texture(
                        &rs.device,
                        &view,
                        wgpu::FilterMode::Nearest,
                        id,
                    );
                    id
                }
                None => egui_renderer.register_native_texture(
                    &rs.device,
                    &view,
                    wgpu::FilterMode::Nearest,
                ),
            };
            self.shown = Some((texture, view, id));
        }
        let (_, view, id) = self.shown.as_ref()?;
        let mut encoder = rs
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("ToonApp::present"),
            });
        self.present
            .record(&rs.device, &mut encoder, self.renderer.output_view(), view);
        rs.queue.submit([encoder.finish()]);
        Some(*id)
    }
}

impl eframe::App for ToonApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        if let Some(live) = &mut self.live {
            live.update(&mut self.renderer);
        }
        self.renderer.time = self.clock.tick();
        egui::Panel::top("time").show(ui, |ui| {
            ui.horizontal(|ui| {
                let playing = !self.clock.is_paused();
                if ui.button(if playing { "Pause" } else { "Play" }).clicked() {
                    if playing {
                        self.clock.pause()
                    } else {
                        self.clock.play()
                    }
                }
                ui.label(format!("t = {:.2} s", self.clock.seconds()));
                ui.label(format!(
                    "· {} drawn, {} culled",
                    self.stats.drawn, self.stats.culled
                ));
                if self.live.is_some() {
                    ui.label("· live reload on");
                }
            });
        });
        let mut problems: Vec<String> = self.warnings.clone();
        if let Some(live) = &self.live {
            problems.extend(live.all_diagnostics().iter().map(|d| d.rendered.clone()));
        }
        if !problems.is_empty() {
            egui::Panel::bottom("problems").show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .max_height(200.0)
                    .show(ui, |ui| {
                        for p in &problems {
                            ui.label(
                                egui::RichText::new(p)
                                    .monospace()
                                    .color(egui::Color32::from_rgb(240, 170, 80)),
                            );
                        }
                    });
            });
        }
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
                if let Some(id) = self.render_viewport(frame, pixels) {
                    let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
                    ui.painter().image(id, rect, uv, egui::Color32::WHITE);
                }
            });
        self.frames += 1;
        let exiting = self.exit_after_frames.is_some_and(|n| self.frames >= n);
        if exiting {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        } else if self.exit_after_frames.is_some() || !self.clock.is_paused() {
            ui.ctx().request_repaint();
        }
    }
}

/// eframe asks a GL adapter for WebGL2's limits, which have no compute and no storage buffers:
/// ask for what the adapter offers instead, so the silhouette and debug passes run in the window too.
fn wgpu_options() -> egui_wgpu::WgpuConfiguration {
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

/// Opens the editor window on `source` (blocks until it closes).
pub fn run(source: SceneSource, exit_after_frames: Option<u64>) -> Result<(), CliError> {
    let loaded = source.load()?;
    let scene_file = source.scene.clone();
    let errors: GpuErrors = Default::default();
    let errors_out = errors.clone();
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1024.0, 640.0])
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
            Ok(Box::new(ToonApp::new(
                cc,
                loaded,
                scene_file.clone(),
                exit_after_frames,
                &errors_out,
            )?))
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
    match list.first() {
        Some(first) => Err(CliError::User(format!(
            "the GPU reported {} error(s) while the window ran; the first: {}",
            list.len(),
            first.lines().collect::<Vec<_>>().join(" ")
        ))),
        None => Ok(()),
    }
}
