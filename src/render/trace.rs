//! The debugger on the renderer: draws the frame as the editor shows it (the final view), then
//! traces one pass of it at a pixel (`crate::debug`): a post node over the chain's own outputs
//! (`post_chain/trace.rs`), the scene pass over the object the frame kept there
//! (`scene_pass/trace.rs`). The frame drawn is the frame without the debugger: the instrumented
//! pipelines write no colour. What both share is in `trace_buffers.rs`.

use super::renderer::Renderer;
use super::trace_buffers::{TraceBuffers, read_texel};
use super::view::View;
use crate::debug::{self, Trace};
use crate::scene::Camera;
use crate::shader::Library;

/// Which pass of the frame to trace.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TracedPass {
    /// The scene pass: the toon shader's fragment of the object the frame shows at the pixel.
    Scene,
    /// The sky, where no object is.
    Sky,
    /// The inverted hull the frame shows at the pixel (an outline).
    Hull,
    /// A node of the post chain, by its index in the chain.
    Post(usize),
}

impl Renderer {
    /// Draws the final view from `camera` and traces `pass` at `pixel` (from the top left).
    /// `library` reads the pass's imports (to place their lines).
    pub fn trace(
        &mut self,
        camera: &Camera,
        library: &Library,
        pass: &TracedPass,
        pixel: [u32; 2],
    ) -> Result<Trace, String> {
        let (w, h) = (self.targets.width, self.targets.height);
        if pixel[0] >= w || pixel[1] >= h {
            return Err(format!(
                "pixel {},{} is outside the {w}x{h} frame",
                pixel[0], pixel[1]
            ));
        }
        let (view, solo) = (self.settings.view, self.solo.take());
        self.settings.view = View::Final;
        self.render(camera);
        self.gpu.wait();
        // A pass whose shader does not compile: its diagnostic (a post pass without a build
        // drew nothing; one with a last good build, and the scene pass, trace what draws).
        let failing = |path: &str| {
            (self.problems().into_iter())
                .filter(|(source, _)| *source == crate::changes::Source::File(path.into()))
                .flat_map(|(_, found)| found)
                .find(|d| d.severity == crate::diagnostic::Severity::Error)
                .map(|d| format!("{}: {}", d.location(), d.message))
        };
        if let TracedPass::Post(node) = pass
            && let Some(entry) = self.post.nodes().get(*node)
            && !self.post.runnable(false).contains(node)
            && let Some(error) = failing(&entry.shader)
        {
            return Err(format!(
                "{} does not compile, so it drew nothing: {error}",
                entry.shader
            ));
        }
        let traced = match pass {
            TracedPass::Post(node) => {
                let buffers = self
                    .trace_buffers
                    .get_or_insert_with(|| TraceBuffers::new(&self.gpu));
                let drawing = super::pass::Drawing {
                    gpu: &self.gpu,
                    targets: &self.targets,
                    scene: &self.scene,
                };
                self.post.trace(drawing, buffers, library, *node, pixel)
            }
            TracedPass::Scene => self.trace_scene(camera, library, pixel),
            TracedPass::Sky => self.trace_sky(library, pixel),
            TracedPass::Hull => self.trace_hull(camera, pixel),
        };
        self.settings.view = view;
        self.solo = solo;
        traced
    }

    /// The scene pass at `pixel`: the scene pass alone into the inspector's targets (its depth
    /// says which fragment the frame kept, its colour what the pass wrote), then the instrumented
    /// draw of that fragment.
    fn trace_scene(
        &mut self,
        camera: &Camera,
        library: &Library,
        pixel: [u32; 2],
    ) -> Result<Trace, String> {
        let path = crate::shader::passes::PassId::Scene.shader();
        let id = read_texel(&self.gpu, &self.targets.id, pixel)?[0];
        if id == 0.0 {
            return Err(format!(
                "the scene pass drew nothing at {},{}: the sky is there",
                pixel[0], pixel[1]
            ));
        }
        let (w, h) = (self.targets.width, self.targets.height);
        if (self.probe_targets.as_ref()).is_none_or(|t| (t.width, t.height) != (w, h)) {
            self.probe_targets = Some(super::targets::Targets::new(&self.gpu, w, h));
        }
        let object = id as usize - 1;
        let shadows = self.shadows_on();
        let variant = self.scene.variant(object, shadows);
        // Every variant the scene draws, at the first trace: a click on another object builds
        // nothing.
        let variants: std::collections::BTreeSet<_> = (0..self.scene.objects.len())
            .map(|i| self.scene.variant(i, shadows))
            .collect();
        let buffers = (self.trace_buffers).get_or_insert_with(|| TraceBuffers::new(&self.gpu));
        for v in variants {
            (self.scene_pass).ensure_traced(&self.gpu, buffers, library, v)?;
        }
        let (visible, _) = self.prepare(camera);
        let draw = super::scene_pass::Draw {
            clear: self.clear_color(),
            depth_only: false,
            shadows,
        };
        let (Some(targets), Some(buffers)) = (&self.probe_targets, &mut self.trace_buffers) else {
            unreachable!("made above")
        };
        let gpu = &self.gpu;
        let mut encoder = (gpu.device).create_command_encoder(&Default::default());
        (self.scene_pass).record_objects(&mut encoder, targets, &self.scene, &visible, draw);
        gpu.queue.submit([encoder.finish()]);
        let rendered = read_texel(gpu, &targets.color, pixel)?;
        let Some((instrumented, _)) = self.scene_pass.traced(variant) else {
            return Err("the trace pipeline was not built".into());
        };
        buffers.reset(gpu, pixel);
        let depth = Some((&targets.depth_view, targets.generation));
        let group = buffers.group(gpu, instrumented.binding.binding, depth);
        let mut encoder = (gpu.device).create_command_encoder(&Default::default());
        let at = (&mut encoder, targets, &self.scene);
        (self.scene_pass).record_trace(at, (object, variant), &group, (pixel[0], pixel[1]));
        let words = buffers.read(gpu, encoder)?;
        let Some((instrumented, map)) = self.scene_pass.traced(variant) else {
            return Err("the trace pipeline was not built".into());
        };
        let mut trace = debug::decode(instrumented, map, &words, path, pixel);
        if trace.steps.is_empty() {
            return Err(format!(
                "{path}: no fragment at {},{} had the depth the frame kept there",
                pixel[0], pixel[1]
            ));
        }
        trace.rendered = Some(rendered);
        Ok(trace)
    }

    /// The sky at `pixel`, over the frame just drawn.
    fn trace_sky(&mut self, library: &Library, pixel: [u32; 2]) -> Result<Trace, String> {
        let path = crate::shader::passes::PassId::Sky.shader();
        let background = self.settings.effective_background();
        if !self.sky_pass.draws(background) {
            return Err(format!(
                "the sky is not drawn: the background is {background:?}, or the scene has no sky"
            ));
        }
        let id = read_texel(&self.gpu, &self.targets.id, pixel)?[0];
        if id != 0.0 {
            return Err(format!(
                "the sky drew nothing at {},{}: an object (id {id}) is there",
                pixel[0], pixel[1]
            ));
        }
        let Some(shader) = self.shaders.get(&crate::shader::passes::PassId::Sky) else {
            return Err(format!("{path} has no working build"));
        };
        let buffers = (self.trace_buffers).get_or_insert_with(|| TraceBuffers::new(&self.gpu));
        (self.sky_pass).ensure_traced(&self.gpu, buffers, library, shader)?;
        let Some((instrumented, _)) = self.sky_pass.traced() else {
            return Err("the trace pipeline was not built".into());
        };
        let gpu = &self.gpu;
        buffers.reset(gpu, pixel);
        let group = buffers.group(gpu, instrumented.binding.binding, None);
        let mut encoder = (gpu.device).create_command_encoder(&Default::default());
        let at = (pixel[0], pixel[1]);
        (self.sky_pass).record_trace(&mut encoder, &self.targets.color_view, &group, at);
        let words = buffers.read(gpu, encoder)?;
        let Some((instrumented, map)) = self.sky_pass.traced() else {
            return Err("the trace pipeline was not built".into());
        };
        let mut trace = debug::decode(instrumented, map, &words, path, pixel);
        trace.rendered = Some(read_texel(gpu, &self.targets.color, pixel)?);
        Ok(trace)
    }

    /// The inverted hull at `pixel`: every outlined object's hull, of which only the fragment at
    /// the depth the frame kept records.
    fn trace_hull(&mut self, camera: &Camera, pixel: [u32; 2]) -> Result<Trace, String> {
        let path = crate::shader::passes::PassId::Hull.shader();
        let buffers = (self.trace_buffers).get_or_insert_with(|| TraceBuffers::new(&self.gpu));
        let Some(hulls) = self.hull_pass.as_mut() else {
            return Err("the inverted hulls are off on this adapter".into());
        };
        hulls.ensure_traced(&self.gpu, buffers, &self.layouts)?;
        let (visible, _) = self.prepare(camera);
        let (Some(hulls), Some(buffers)) = (&self.hull_pass, &mut self.trace_buffers) else {
            unreachable!("made above")
        };
        let Some((instrumented, _)) = hulls.traced() else {
            return Err("the trace pipeline was not built".into());
        };
        let gpu = &self.gpu;
        buffers.reset(gpu, pixel);
        let depth = Some((&self.targets.depth_view, self.targets.generation));
        let group = buffers.group(gpu, instrumented.binding.binding, depth);
        let mut encoder = (gpu.device).create_command_encoder(&Default::default());
        let at = (&mut encoder, &self.targets, &self.scene, visible.as_slice());
        hulls.record_trace(at, &group, (pixel[0], pixel[1]));
        let words = buffers.read(gpu, encoder)?;
        let Some((instrumented, map)) = hulls.traced() else {
            return Err("the trace pipeline was not built".into());
        };
        let mut trace = debug::decode(instrumented, map, &words, path, pixel);
        if trace.steps.is_empty() {
            return Err(format!(
                "no inverted hull is what the frame shows at {},{} (an outline is drawn where an \
                 outlined object's pushed-out back faces show past it)",
                pixel[0], pixel[1]
            ));
        }
        trace.rendered = Some(read_texel(gpu, &self.targets.color, pixel)?);
        Ok(trace)
    }
}
