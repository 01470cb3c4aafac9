//! The frame cache and submission (`impl Renderer`): what a frame is made of (`FrameKey`), what
//! the last one no longer shows (`Stale`), and `render`, which submits only what changed since the
//! last frame — nothing, the post chain from the first edited node, or everything — so that an
//! incremental frame is byte-identical to one rendered from scratch. Readback of the result too.

use super::post_chain::Output;
use super::probe::TraceCopies;
use super::renderer::{FrameStats, RenderError, Renderer, TRACED_STAGES, next_frame_id};
use super::view::{RenderSettings, View};
use crate::scene::Camera;
use crate::shader::passes::Stage;

/// What a frame is made of besides the scene: when the next frame's is the same and nothing is
/// stale, the last frame is still in the targets and nothing needs to run.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct FrameKey {
    camera: Camera,
    time_bits: u32,
    settings: RenderSettings,
    /// The targets' generation (their size and identity).
    targets: u64,
    solo: Option<usize>,
}

/// Everything a frame of `camera` is made of: equal inputs, equal frames (see `frame_inputs`).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameInputs(pub(super) FrameKey, pub(super) u64);

/// What the last frame's outputs no longer show (set by `apply`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Stale {
    /// The scene pass and everything after it.
    pub scene: bool,
    /// The post chain from this node on.
    pub post_from: Option<usize>,
}

impl Stale {
    pub(crate) fn post_from(&mut self, node: usize) {
        self.post_from = Some(self.post_from.map_or(node, |n| n.min(node)));
    }
}

impl Renderer {
    /// Stage 4: the post chain (the final view), or the edge passes alone (the edges view).
    pub fn record_post(&mut self, encoder: &mut wgpu::CommandEncoder) {
        self.record_post_from(encoder, 0);
    }

    /// The post chain from node `from` on, over the outputs the last frame left before it (the
    /// chain reads no camera: it is recorded with no objects visible).
    pub(super) fn record_post_from(&mut self, encoder: &mut wgpu::CommandEncoder, from: usize) {
        self.record_stage_from(encoder, Stage::Post, &[], glam::Vec3::ZERO, from);
    }

    /// The texture holding the last frame's result (after the post chain, when it ran).
    pub fn output_texture(&self) -> &wgpu::Texture {
        self.post.output_texture(self.post.output(), &self.targets)
    }

    pub fn output_view(&self) -> &wgpu::TextureView {
        self.post.output_view(self.post.output(), &self.targets)
    }

    /// Renders one frame into `targets` and submits it: only what changed since the last frame
    /// (nothing at all when nothing did; the post chain from the first edited node when only
    /// parameters did). The result is the same, byte for byte, as a frame rendered from scratch.
    pub fn render(&mut self, camera: &Camera) -> FrameStats {
        let key = self.frame_key(camera);
        // The same frame but for the post chain (its parameters, entries or solo): run just that.
        let reusable = self.last.as_ref().filter(|_| !self.stale.scene);
        let reused = reusable.and_then(|(last, stats)| {
            let solo_changed = last.solo != key.solo;
            let same = FrameKey {
                solo: key.solo,
                ..last.clone()
            };
            (same == key).then_some((*stats, solo_changed))
        });
        if let Some((stats, solo_changed)) = reused {
            let post_from = if solo_changed {
                Some(0)
            } else {
                self.stale.post_from
            };
            match post_from {
                None => return stats,
                Some(from) if self.settings.view == View::Final => {
                    let mut encoder = self.encoder("Renderer::render_post");
                    self.start_timing(&mut encoder);
                    self.record_post_from(&mut encoder, from);
                    self.submit(encoder);
                    self.last = Some((key, stats));
                    return stats;
                }
                Some(_) => {}
            }
        }
        self.render_full(camera, key, None)
    }

    /// Renders `camera` from scratch, as `render` does when anything before the post chain
    /// changed; the same frame, copying the colour at the inspector's pixels after every stage and
    /// post pass (`trace`).
    pub(crate) fn render_traced(&mut self, camera: &Camera, trace: &TraceCopies) -> FrameStats {
        let key = self.frame_key(camera);
        self.render_full(camera, key, Some(trace))
    }

    /// What a frame of `camera` would be made of now: the host's key for what it measured of a
    /// frame (probes, masks), which stays valid while this does.
    pub fn frame_inputs(&self, camera: &Camera) -> FrameInputs {
        FrameInputs(self.frame_key(camera), self.edits)
    }

    pub(super) fn frame_key(&self, camera: &Camera) -> FrameKey {
        FrameKey {
            camera: camera.clone(),
            time_bits: self.time.to_bits(),
            settings: self.settings,
            targets: self.targets.generation,
            solo: self.solo,
        }
    }

    pub(super) fn render_full(
        &mut self,
        camera: &Camera,
        key: FrameKey,
        trace: Option<&TraceCopies>,
    ) -> FrameStats {
        let (visible, stats) = self.prepare(camera);
        self.scene_frames += 1;
        let mut encoder = self.encoder("Renderer::render");
        self.start_timing(&mut encoder);
        if self.shadow_maps_due() {
            self.record_timed_stage(&mut encoder, Stage::Shadow, &visible, camera.eye);
            self.shadow_maps_drawn = true;
        }
        for (step, stage) in TRACED_STAGES.into_iter().enumerate() {
            self.record_timed_stage(&mut encoder, stage, &visible, camera.eye);
            if let Some(trace) = trace {
                trace.copy(&mut encoder, &self.targets.color, step);
            }
        }
        self.record_post(&mut encoder);
        if let Some(trace) = trace {
            let ran = match (self.settings.view, self.solo) {
                (View::Final, None) => self.post.runnable(false).len(),
                _ => 0,
            };
            for position in 0..ran {
                let output = self
                    .post
                    .output_texture(Output::Ping(position), &self.targets);
                trace.copy(&mut encoder, output, TRACED_STAGES.len() + position);
            }
            trace.copy(&mut encoder, self.output_texture(), trace.final_step());
        }
        self.submit(encoder);
        self.last = Some((key, stats));
        stats
    }

    pub(super) fn encoder(&self, label: &str) -> wgpu::CommandEncoder {
        (self.gpu.device)
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) })
    }

    /// Submits a frame's work: the targets now show everything applied so far.
    pub(super) fn submit(&mut self, mut encoder: wgpu::CommandEncoder) {
        let timed = self.timer.as_mut().and_then(|t| t.resolve(&mut encoder));
        self.gpu.queue.submit([encoder.finish()]);
        if let Some(timer) = &mut self.timer {
            timer.submitted(timed);
        }
        self.submissions += 1;
        self.frame_id = next_frame_id();
        self.stale = Stale::default();
    }

    /// Forgets the last frame, so the next one renders from scratch (after recording stages
    /// directly, as the benchmark does).
    pub fn invalidate(&mut self) {
        self.last = None;
    }

    /// Renders `camera` at `size` in `view` at scene time `time` and reads it back; the renderer's
    /// own size, view and time are as they were afterwards (screenshots, sequences, measurements).
    pub fn render_image(
        &mut self,
        camera: &Camera,
        size: (u32, u32),
        view: View,
        time: f32,
    ) -> Result<image::RgbaImage, RenderError> {
        let kept = (
            self.targets.width,
            self.targets.height,
            self.settings.view,
            self.time,
        );
        self.resize(size.0, size.1);
        self.settings.view = view;
        self.time = time;
        let image = self.render_rgba(camera);
        self.settings.view = kept.2;
        self.time = kept.3;
        self.resize(kept.0, kept.1);
        image
    }

    /// Renders one frame and reads it back as tightly packed sRGB RGBA8 rows.
    pub fn render_rgba(&mut self, camera: &Camera) -> Result<image::RgbaImage, RenderError> {
        self.render(camera);
        let rgba = super::readback::read_rgba8(&self.gpu, self.output_texture())
            .map_err(RenderError::Readback)?;
        image::RgbaImage::from_raw(self.targets.width, self.targets.height, rgba)
            .ok_or_else(|| RenderError::Readback("the readback has the wrong size".into()))
    }
}
