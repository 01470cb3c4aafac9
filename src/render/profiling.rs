//! Profiling (`impl Renderer`): GPU timestamps around each stage and post pass, the timed frame
//! `toonbox bench` measures (`render_timed`), and the single stages it records on their own to
//! measure floors (`record_scene`, `record_hulls`, …).

use super::pass::Drawing;
use super::renderer::{FrameStats, Renderer, next_frame_id};
use super::timestamps::{GpuTimer, Span, StageTimes};
use crate::scene::Camera;
use crate::shader::passes::Stage;

impl Renderer {
    /// When timing: the timestamp the frame's first span starts from.
    pub(super) fn start_timing(&mut self, encoder: &mut wgpu::CommandEncoder) {
        if let Some(timer) = self.timer.as_mut().filter(|_| self.timing) {
            timer.start(encoder);
        }
    }

    /// Records `stage` and, when timing, the timestamp that ends it.
    pub(super) fn record_timed_stage(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        stage: Stage,
        visible: &[bool],
        eye: glam::Vec3,
    ) {
        self.record_stage(encoder, stage, visible, eye);
        if let Some(timer) = self.timer.as_mut().filter(|_| self.timing) {
            timer.mark(encoder, Span::Stage(stage));
        }
    }

    /// Whether this renderer's adapter writes GPU timestamps (else the profile mode's fallback,
    /// `render_timed`, is the way to time passes).
    pub fn has_timestamps(&self) -> bool {
        self.timer.is_some()
    }

    /// The GPU timestamps read back since the last call, if any arrived (a frame or two late; never
    /// waits): per stage, per post node (named, 0 for nodes that did not run), then ("chain", the
    /// sum). Stages the new frames did not run keep their last times.
    pub fn new_gpu_times(&mut self) -> Option<StageTimes> {
        let timer = self.timer.as_mut()?;
        let seen = timer.results;
        let measured = timer.poll(&self.gpu)?.clone();
        if timer.results == seen {
            return None;
        }
        let mut times = StageTimes {
            post: Vec::new(),
            ..measured.clone()
        };
        let mut chain = 0.0;
        for (i, node) in self.post.nodes().iter().enumerate() {
            let ms = measured.post.get(i).map_or(0.0, |p| p.1) * node.enabled as u8 as f32;
            chain += ms;
            times.post.push((node.shader.clone(), ms));
        }
        times.post.push(("chain".into(), chain));
        Some(times)
    }

    /// Timestamps of a submitted frame are still on their way back (a host shows them on a later
    /// frame: it should come back for them).
    pub fn gpu_times_pending(&self) -> bool {
        self.timer.as_ref().is_some_and(GpuTimer::pending)
    }

    /// GPU objects created on this renderer's device so far.
    pub fn created(&self) -> super::context::Created {
        self.gpu.created()
    }

    /// The GPU memory this renderer holds now, by kind (see `memory.rs`).
    pub fn memory(&self) -> super::memory::MemoryUse {
        use super::memory::{MemoryKind, MemoryUse};
        let mut m = MemoryUse::default();
        self.targets.memory(&mut m, MemoryKind::Targets);
        self.scene.memory(&mut m);
        self.sky_pass.memory(&mut m);
        self.post.memory(&mut m);
        if let Some(t) = &self.probe_targets {
            t.memory(&mut m, MemoryKind::Probe);
        }
        if let Some(p) = &self.probe {
            p.memory(&mut m);
        }
        if let Some(s) = &self.silhouettes {
            s.memory(&mut m);
        }
        if let Some(d) = &self.debug {
            d.memory(&mut m);
        }
        m
    }

    /// The scene pass (or, for the benchmark's floor, the same geometry depth-only).
    pub fn record_scene(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        visible: &[bool],
        depth_only: bool,
    ) {
        let (clear, shadows) = (self.clear_color(), self.shadows_on());
        let (targets, scene) = (&self.targets, &self.scene);
        (self.scene_pass).ensure_drawn(&self.gpu, scene, visible, shadows);
        let draw = super::scene_pass::Draw {
            clear,
            depth_only,
            shadows,
        };
        (self.scene_pass).record_objects(encoder, targets, scene, visible, draw);
    }

    /// The inverted hulls alone, over the last frame (for the benchmark).
    pub fn record_hulls(&self, encoder: &mut wgpu::CommandEncoder, visible: &[bool]) {
        if let Some(pass) = &self.hull_pass {
            pass.record_hulls(encoder, &self.targets, &self.scene, visible, false);
        }
    }

    /// The shadow maps alone (for the benchmark; nothing when no light casts shadows).
    pub fn record_shadow_maps(&self, encoder: &mut wgpu::CommandEncoder) {
        if let Some(pass) = &self.shadow_pass {
            pass.record_maps(&self.gpu, encoder, &self.scene);
        }
    }

    /// Draws the shadow maps again in the next full frame (what a light or object edit costs; the
    /// benchmark times it).
    pub fn invalidate_shadow_maps(&mut self) {
        self.shadow_maps_drawn = false;
    }

    /// The silhouette strokes alone, whatever the view (for the benchmark).
    pub fn record_silhouettes(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        visible: &[bool],
        eye: glam::Vec3,
    ) {
        if let Some(pass) = &self.silhouettes {
            pass.record_strokes(&self.gpu, encoder, &self.targets, visible, eye);
        }
    }

    /// Renders one frame with each stage submitted and waited for on its own, timing each (the
    /// editor's profile mode: slower, but it says where the milliseconds go). Post passes are timed
    /// one by one, so the chain's result is the same as `render`'s.
    pub fn render_timed(&mut self, camera: &Camera) -> (FrameStats, StageTimes) {
        let (visible, stats) = self.prepare(camera);
        let gpu = self.gpu.clone();
        let ms = |label, record: &mut dyn FnMut(&mut wgpu::CommandEncoder)| {
            gpu.submit_timed(label, record) as f32
        };
        // The maps are drawn in every profiled frame, so the profile shows what they cost.
        self.shadow_maps_drawn = false;
        let shadow_ms = if self.shadow_maps_due() {
            ms("Renderer::shadows", &mut |e| {
                self.record_stage(e, Stage::Shadow, &visible, camera.eye)
            })
        } else {
            0.0
        };
        self.shadow_maps_drawn = true;
        let mut times = StageTimes {
            shadows: shadow_ms,
            scene: ms("Renderer::scene", &mut |e| {
                self.record_stage(e, Stage::Scene, &visible, camera.eye)
            }),
            outlines: ms("Renderer::outlines", &mut |e| {
                self.record_stage(e, Stage::Outline, &visible, camera.eye)
            }),
            sky: ms("Renderer::sky", &mut |e| {
                self.record_stage(e, Stage::Sky, &visible, camera.eye)
            }),
            overlays: ms("Renderer::overlays", &mut |e| {
                self.record_stage(e, Stage::Overlay, &visible, camera.eye)
            }),
            post: Vec::new(),
        };
        // Each enabled pass alone, for the node list; then the whole chain last, so its result is
        // the frame shown (timing a pass alone overwrites a ping-pong target).
        for i in 0..self.post.nodes().len() {
            let name = self.post.nodes()[i].shader.clone();
            let enabled = self.post.nodes()[i].enabled;
            let post = &mut self.post;
            let at = Drawing {
                gpu: &gpu,
                targets: &self.targets,
                scene: &self.scene,
            };
            let pass_ms = if enabled {
                ms("Renderer::post_pass", &mut |e| post.record_one(e, at, i))
            } else {
                0.0
            };
            times.post.push((name, pass_ms));
        }
        let chain_ms = ms("Renderer::post", &mut |e| self.record_post(e));
        times.post.push(("chain".into(), chain_ms));
        // The stages were submitted one by one: the next frame starts from scratch.
        self.invalidate();
        self.submissions += 1;
        self.frame_id = next_frame_id();
        (stats, times)
    }
}
