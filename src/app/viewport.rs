//! The central viewport: the renderer's frame at the panel's pixel size (so resizing never stretches
//! it), re-encoded for egui by the present pass and shown as a native egui texture, with the error
//! overlay on top; and the editor's frame timing (`TOONBOX_FRAME_TIMES`).

use std::time::Instant;

use eframe::egui;

use super::actions::Action;
use super::{ToonApp, overlay};

use crate::render::Renderer;
use crate::render::present_pass::PresentPass;

/// What egui shows: a linear 8-bit texture holding sRGB-encoded values.
const UI_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

pub struct Viewport {
    present: PresentPass,
    /// The frame re-encoded for egui, its view and egui id.
    shown: Option<(wgpu::Texture, wgpu::TextureView, egui::TextureId)>,
    /// The renderer's frame id when its frame was last copied: a repaint that changed nothing
    /// copies nothing.
    copied: Option<u64>,
    staging: Option<(wgpu::Texture, wgpu::TextureView)>,
}

impl Viewport {
    pub fn new(device: &wgpu::Device) -> Viewport {
        Viewport {
            present: PresentPass::new(device, UI_FORMAT, true),
            shown: None,
            copied: None,
            staging: None,
        }
    }

    /// Copies the renderer's last frame into egui's texture; returns its id.
    pub fn texture(
        &mut self,
        rs: &eframe::egui_wgpu::RenderState,
        renderer: &Renderer,
        upsampled: bool,
    ) -> egui::TextureId {
        // Pixel for pixel at full resolution; smoothed when a smaller frame is stretched.
        let filter = if upsampled {
            wgpu::FilterMode::Linear
        } else {
            wgpu::FilterMode::Nearest
        };
        let targets = &renderer.targets;
        let stale = self
            .shown
            .as_ref()
            .is_none_or(|(t, _, _)| (t.width(), t.height()) != (targets.width, targets.height));
        if stale {
            let texture = rs.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("Viewport::shown"),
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
                    egui_renderer
                        .update_egui_texture_from_wgpu_texture(&rs.device, &view, filter, id);
                    id
                }
                None => egui_renderer.register_native_texture(&rs.device, &view, filter),
            };
            self.shown = Some((texture, view, id));
            self.copied = None;
        }
        let Some((_, view, id)) = self.shown.as_ref() else {
            unreachable!("set above")
        };
        if self.copied == Some(renderer.frame_id) {
            return *id;
        }
        self.copied = Some(renderer.frame_id);
        let mut encoder = rs
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("Viewport::present"),
            });
        // The present pass samples a copy, never the renderer's own outputs: on wgpu's GL backend,
        // sampling the chain's last output here made a later frame that re-ran the chain from a
        // middle node show the chain as before (3 of 12 runs of the editor's reorder test).
        let out = renderer.output_texture();
        let staging_stale = self
            .staging
            .as_ref()
            .is_none_or(|(t, _)| (t.width(), t.height()) != (out.width(), out.height()));
        if staging_stale {
            let t = rs.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("Viewport::staging"),
                size: out.size(),
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: out.format(),
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            let v = t.create_view(&Default::default());
            self.staging = Some((t, v));
        }
        let Some((staging, staging_view)) = self.staging.as_ref() else {
            unreachable!("set above")
        };
        encoder.copy_texture_to_texture(out.as_image_copy(), staging.as_image_copy(), out.size());
        self.present
            .record(&rs.device, &mut encoder, staging_view, view);
        rs.queue.submit([encoder.finish()]);
        *id
    }
}

impl ToonApp {
    /// The frame, rendered at the panel's pixel size, with the error overlay on top.
    pub(super) fn viewport_panel(
        &mut self,
        ui: &mut egui::Ui,
        frame: &mut eframe::Frame,
    ) -> Vec<Action> {
        let size = ui.available_size();
        let ppp = ui.ctx().pixels_per_point();
        let pixels = (
            (size.x * ppp).round().max(1.0) as u32,
            (size.y * ppp).round().max(1.0) as u32,
        );
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "viewport"));
        self.viewport_rect = rect;
        self.orbit.handle(ui, &response);
        self.panels.inspector.handle(ui, &response, rect);
        // The camera moving or any widget dragging (sliders, the ramp brush).
        let interacting = response.dragged() || ui.ctx().dragged_id().is_some();
        let was_scaled = self.panels.frame.interactive.scale > 1;
        let scale = self.panels.frame.interactive.choose(interacting);
        self.renderer
            .resize(pixels.0.div_ceil(scale), pixels.1.div_ceil(scale));
        let camera = self.orbit.camera();
        // The band mask renders a frame of its own: before the frame shown.
        let band = self.panels.ramps.hovered_band.as_ref();
        let scene = self.doc.scene();
        (self.panels.inspector).update_mask(&mut self.renderer, &camera, scene, band, ui.ctx());
        if self.times.overhead.is_some() {
            // Measuring: let the GPU finish what was submitted before (the last frame's copy for
            // egui), so the renderer's share below is its own work only.
            self.renderer.gpu.wait();
        }
        let started = Instant::now();
        let submitted_before = self.renderer.submissions;
        // Profiling: GPU timestamps read back a frame or two late where the adapter has them;
        // elsewhere each stage is submitted and waited for alone.
        let timing = self.panels.frame.profile && self.renderer.has_timestamps();
        if timing && !self.renderer.timing {
            // Turning profiling on measures the whole frame once, even if nothing changes.
            self.renderer.invalidate();
        }
        self.renderer.timing = timing;
        // Pinned probes follow the frame. A probe renders the frame itself, traced: when one is
        // due it is this frame, and the render below has nothing left to do.
        let scene = self.doc.scene();
        (self.panels.inspector).update(&mut self.renderer, &camera, scene, ui.ctx());
        // The debugger (when open) follows its probe and the frame the same way.
        let size = (self.renderer.targets.width, self.renderer.targets.height);
        let debugger = &mut self.panels.debugger;
        if let Some((_, pin)) = &debugger.target {
            let pixel = self.panels.inspector.pin_pixel(*pin, size);
            let file = debugger.file(&self.renderer);
            let failing = (self.doc.problems.all().into_iter())
                .find(|d| {
                    Some(&d.path) == file.as_ref()
                        && d.severity == crate::diagnostic::Severity::Error
                })
                .map(|d| format!("{}: {}", d.location(), d.message));
            let at = (&camera, self.doc.library());
            debugger.update(&mut self.renderer, at, pixel, failing, ui.ctx());
        }
        let measured = if self.panels.frame.profile && !self.renderer.has_timestamps() {
            let (stats, times) = self.renderer.render_timed(&camera);
            self.times.stats = stats;
            Some(times)
        } else {
            self.times.stats = self.renderer.render(&camera);
            let times = self
                .renderer
                .new_gpu_times()
                .filter(|_| self.panels.frame.profile);
            if self.renderer.gpu_times_pending() {
                // Come back for the timestamps on their way.
                ui.ctx()
                    .request_repaint_after(std::time::Duration::from_millis(10));
            }
            times
        };
        // The ramp painter's histogram, when it asked: the coordinates this frame uses.
        if std::mem::take(&mut self.panels.ramps.measure_due) {
            let time = self.renderer.time;
            let view = crate::render::View::RampCoords;
            if let Ok(image) = self.renderer.render_image(&camera, (160, 90), view, time) {
                self.panels.ramps.measure(&image);
            }
        }
        if let Some(times) = measured {
            self.times.record_stages(times);
        }
        // A full-resolution frame during (or just after) an interaction: what it costs decides the
        // scale of the next interactive frames.
        if scale == 1
            && (interacting || was_scaled)
            && self.renderer.submissions != submitted_before
        {
            self.renderer.gpu.wait();
            (self.panels.frame.interactive).measured_full(started.elapsed().as_secs_f32() * 1000.0);
        }
        if let Some(t) = &mut self.times.overhead {
            // Measuring: wait for the GPU so the renderer's share is its real cost.
            self.renderer.gpu.wait();
            let interval = self.times.intervals.back().copied().unwrap_or(0.0);
            t.push((interval, started.elapsed().as_secs_f32() * 1000.0));
        }
        if let Some(rs) = frame.wgpu_render_state() {
            let id = self.viewport.texture(rs, &self.renderer, scale > 1);
            let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
            ui.painter().image(id, rect, uv, egui::Color32::WHITE);
        }
        self.panels.inspector.paint(ui, rect);
        // A file that just broke shows after `SETTLE` (unless the rest of its save fixes it).
        let (shown, wait) = self.doc.problems.settled(Instant::now());
        if let Some(wait) = wait {
            ui.ctx().request_repaint_after(wait);
        }
        match overlay::show(ui, rect, &shown) {
            Some((path, line)) => vec![Action::OpenCode {
                path,
                line: Some(line),
            }],
            None => vec![],
        }
    }
}

/// The editor's overhead: median frame interval minus median renderer time (the first 5 frames,
/// start-up, are skipped).
pub(super) fn overhead_report(timings: &[(f32, f32)]) -> Option<String> {
    let steady = timings.get(5..).filter(|t| !t.is_empty())?;
    let median = |mut v: Vec<f32>| {
        v.sort_by(f32::total_cmp);
        v[v.len() / 2]
    };
    let frame = median(steady.iter().map(|t| t.0).collect());
    let render = median(steady.iter().map(|t| t.1).collect());
    let overhead = frame - render;
    Some(format!(
        "editor frames: {} measured; median frame {frame:.1} ms, renderer {render:.1} ms, editor beyond the renderer {overhead:.1} ms (compare with the floor, `cargo run --release --example editor_floor`; goal <= 1.5x)",
        steady.len(),
    ))
}
