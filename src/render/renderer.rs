//! `Renderer`: one frame of the scene — cull, scene pass, sky, overlays, post chain — into
//! offscreen targets that the editor shows, the CLI writes to PNG and the benchmark times. What
//! changes between frames comes in through `apply` (see `reload.rs`): the renderer decides what
//! to rebuild.

use std::collections::BTreeMap;

use thiserror::Error;

use super::context::Gpu;
use super::cull::Frustum;
use super::debug_pass::DebugPass;
use super::gpu_scene::GpuScene;
use super::hull_pass::HullPass;
use super::pass::{Frame, Pass};
use super::post_chain::{Output, PostChain};
use super::probe::{ProbeBuffers, TraceCopies};
use super::reload::Compiler;
use super::scene_pass::ScenePass;
use super::shadow_pass::ShadowPass;
use super::silhouette_pass::SilhouettePass;
use super::sky_pass::SkyPass;
use super::targets::Targets;
use super::timestamps::{GpuTimer, Span};
use super::uniforms::{FrameUniforms, LightsUniform};
use super::view::{Background, RenderSettings, View};
use crate::changes::{Inputs, Source};
use crate::diagnostic::{Diagnostic, Severity};
use crate::scene::{Camera, srgb_to_linear};
use crate::shader::passes::{PassId, Stage};
use crate::shader::{Compiled, Library};

#[derive(Debug, Error)]
pub enum RenderError {
    #[error("reading the frame back failed: {0}")]
    Readback(String),
}

/// Why a pass could not be built.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum PassError {
    /// wgpu refused a shader that naga validated (its message).
    #[error("the GPU refused the shader: {0}")]
    Refused(String),
    /// The adapter lacks what the pass needs (compute, vertex storage buffers).
    #[error("{0}")]
    Unsupported(String),
}

/// Milliseconds per stage of a profiled frame (see `Renderer::render_timed`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StageTimes {
    /// The shadow maps (0 in frames that kept the last ones).
    pub shadows: f32,
    pub scene: f32,
    /// The inverted hulls.
    pub outlines: f32,
    pub sky: f32,
    /// Silhouettes and debug overlays.
    pub overlays: f32,
    /// Each post pass alone (0 when disabled), then ("chain", the whole chain).
    pub post: Vec<(String, f32)>,
}

/// What a frame is made of besides the scene: when the next frame's is the same and nothing is
/// stale, the last frame is still in the targets and nothing needs to run.
#[derive(Debug, Clone, PartialEq)]
struct FrameKey {
    camera: Camera,
    time_bits: u32,
    settings: RenderSettings,
    /// The targets' generation (their size and identity).
    targets: u64,
    solo: Option<usize>,
}

/// Everything a frame of `camera` is made of: equal inputs, equal frames (see `frame_inputs`).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameInputs(FrameKey, u64);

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

/// What the last frame drew.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameStats {
    pub drawn: usize,
    pub culled: usize,
}

pub struct Renderer {
    pub gpu: Gpu,
    pub targets: Targets,
    pub settings: RenderSettings,
    /// Scene time in seconds, as the host's `Clock` says (reloads never touch it).
    pub time: f32,
    /// Show only this post pass's output (on the scene colour) in the final view.
    pub solo: Option<usize>,
    pub(crate) scene_pass: ScenePass,
    /// Draws the lights' shadow maps (none if the GPU refused its pipeline: no cast shadows).
    shadow_pass: Option<ShadowPass>,
    /// Draws inverted-hull outlines (none if the GPU refused its pipelines: no hulls).
    hull_pass: Option<HullPass>,
    /// The scene's shadow maps hold this scene's lights and objects (drawn since the last build).
    shadow_maps_drawn: bool,
    pub(crate) sky_pass: SkyPass,
    pub(crate) scene: GpuScene,
    /// The pixel inspector's buffers and its own targets (made on the first probe).
    pub(crate) probe: Option<ProbeBuffers>,
    pub(crate) probe_targets: Option<Targets>,
    /// The shaders of the fixed passes now drawing.
    pub(crate) shaders: BTreeMap<PassId, Compiled>,
    pub post: PostChain,
    /// Compiles running on workers, and the passes whose last build failed.
    pub(crate) compiler: Compiler,
    /// Problems of the scene's contents (too many lights) and of the device (limits, passes
    /// the adapter cannot run).
    scene_problems: Vec<Diagnostic>,
    gpu_problems: Vec<Diagnostic>,
    /// Strokes from the geometry's edges (none if the adapter cannot run the compute pass).
    silhouettes: Option<SilhouettePass>,
    /// Wireframe and normal-line overlays (none if the adapter lacks vertex storage buffers).
    debug: Option<DebugPass>,
    /// Where the last frame's result is.
    output: Output,
    /// What the last submitted frame was made of, and what it drew.
    last: Option<(FrameKey, FrameStats)>,
    pub(crate) stale: Stale,
    /// GPU submissions so far (a frame where nothing changed makes none).
    pub submissions: u64,
    /// How many times the scene's GPU side (meshes, materials, bind groups) was rebuilt after
    /// `new` (a ramp stroke or a parameter edit rebuilds none).
    pub scene_builds: u64,
    /// Different for every frame any renderer submitted (what the editor's copy of the frame
    /// compares, so a repaint that changed nothing copies nothing).
    pub frame_id: u64,
    /// How many times `apply` changed what frames are made of (with `frame_inputs`, what tells a
    /// host that a frame it measured is out of date, whatever the renderer drew in between).
    pub edits: u64,
    /// Write GPU timestamps around each stage and post pass (where the adapter has them; see
    /// `gpu_times`).
    pub timing: bool,
    timer: Option<GpuTimer>,
}

/// The stages before the post chain whose results the inspector traces, in frame order.
pub(crate) const TRACED_STAGES: [Stage; 4] =
    [Stage::Scene, Stage::Outline, Stage::Sky, Stage::Overlay];

/// The last frame id given out.
static FRAME_IDS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

fn next_frame_id() -> u64 {
    FRAME_IDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1
}

/// A pass's shader from the project; if it fails, the built-in one and the project's diagnostics.
fn initial_shader(library: &Library, id: PassId, diagnostics: &mut Vec<Diagnostic>) -> Compiled {
    match crate::shader::compile(library, id.shader(), id.pass().contract) {
        Ok(c) => c,
        Err(found) => {
            diagnostics.extend(
                found
                    .into_iter()
                    .map(|d| d.with_note("using the built-in shader until this is fixed")),
            );
            builtin_shader(id)
        }
    }
}

fn builtin_shader(id: PassId) -> Compiled {
    crate::shader::builtin(id.shader(), id.pass().contract)
}

/// A diagnostic for a pass the GPU refused.
pub(crate) fn refused(path: &str, e: &PassError, notes: Vec<String>) -> Diagnostic {
    Diagnostic::file(path, Severity::Error, e.to_string(), notes)
}

/// The silhouette pass for a scene; if the adapter cannot build it, a warning and none.
fn build_silhouettes(
    gpu: &Gpu,
    gpu_scene: &GpuScene,
    inputs: Inputs,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<SilhouettePass> {
    let meshes: Vec<&crate::scene::mesh::MeshData> = inputs.assets.meshes.values().collect();
    let settings = inputs.scene.silhouettes.clone();
    let texture = (settings.texture.as_ref()).and_then(|p| inputs.assets.images.get(p));
    match SilhouettePass::new(gpu, gpu_scene, &meshes, settings.clone(), texture) {
        Ok(pass) => Some(pass),
        Err(e) => {
            diagnostics.push(Diagnostic::file(
                PassId::SilhouetteExtract.shader(),
                Severity::Warning,
                format!("silhouette strokes are unavailable on this adapter: {e}"),
                vec![],
            ));
            None
        }
    }
}

fn build_debug(
    gpu: &Gpu,
    scene_pass: &ScenePass,
    gpu_scene: &GpuScene,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<DebugPass> {
    DebugPass::new(gpu, scene_pass, gpu_scene)
        .map_err(|e| {
            diagnostics.push(Diagnostic::file(
                PassId::Wireframe.shader(),
                Severity::Warning,
                format!("the wireframe and normal-line views are unavailable on this adapter: {e}"),
                vec![],
            ));
        })
        .ok()
}

impl Renderer {
    /// Builds every pass for `inputs` at `width`×`height`. A project shader that fails falls back
    /// to the built-in one, with its diagnostics in `problems()`.
    pub fn new(gpu: &Gpu, inputs: Inputs, width: u32, height: u32) -> Renderer {
        let mut failed = Vec::new();
        let toon = initial_shader(inputs.library, PassId::Scene, &mut failed);
        let sky = initial_shader(inputs.library, PassId::Sky, &mut failed);
        // A project shader that validated but that wgpu refused: fall back to the built-in one.
        let note = || vec!["using the built-in shader".into()];
        let (scene_pass, toon) = match ScenePass::new(gpu, &toon) {
            Ok(pass) => (pass, toon),
            Err(e) => {
                failed.push(refused(PassId::Scene.shader(), &e, note()));
                let fallback = builtin_shader(PassId::Scene);
                let pass = ScenePass::new(gpu, &fallback)
                    .unwrap_or_else(|e| panic!("the built-in scene pass is tested to build: {e}"));
                (pass, fallback)
            }
        };
        let gpu_scene = GpuScene::new(gpu, &scene_pass, inputs.scene, inputs.assets);
        let mut gpu_problems = Vec::new();
        let mut scene_pass = scene_pass;
        if let Err(e) = scene_pass.ensure(gpu, &gpu_scene.variants()) {
            gpu_problems.push(refused(PassId::Scene.shader(), &e, vec![]));
        }
        let shadow_pass = ShadowPass::new(gpu, &scene_pass.object_layout)
            .map_err(|e| {
                gpu_problems.push(Diagnostic::file(
                    PassId::Shadow.shader(),
                    Severity::Warning,
                    format!("cast shadows are unavailable on this adapter: {e}"),
                    vec![],
                ))
            })
            .ok();
        let hull_pass = HullPass::new(gpu, &scene_pass)
            .map_err(|e| {
                gpu_problems.push(Diagnostic::file(
                    PassId::Hull.shader(),
                    Severity::Warning,
                    format!("inverted-hull outlines are unavailable on this adapter: {e}"),
                    vec![],
                ))
            })
            .ok();
        let silhouettes = build_silhouettes(gpu, &gpu_scene, inputs, &mut gpu_problems);
        let debug = build_debug(gpu, &scene_pass, &gpu_scene, &mut gpu_problems);
        let sky_faces = inputs.assets.sky.as_ref();
        let (sky_pass, sky) = match SkyPass::new(gpu, &sky, &gpu_scene, sky_faces) {
            Ok(pass) => (pass, sky),
            Err(e) => {
                failed.push(refused(PassId::Sky.shader(), &e, note()));
                let fallback = builtin_shader(PassId::Sky);
                let pass = SkyPass::new(gpu, &fallback, &gpu_scene, sky_faces)
                    .unwrap_or_else(|e| panic!("the built-in sky pass is tested to build: {e}"));
                (pass, fallback)
            }
        };
        let mut compiler = Compiler::default();
        for d in failed {
            compiler.failed(&d.path.clone(), vec![d]);
        }
        let mut renderer = Renderer {
            gpu: gpu.clone(),
            targets: Targets::new(gpu, width, height),
            settings: RenderSettings::default(),
            time: 0.0,
            solo: None,
            scene_pass,
            shadow_pass,
            hull_pass,
            shadow_maps_drawn: false,
            sky_pass,
            scene: gpu_scene,
            probe: None,
            probe_targets: None,
            edits: 0,
            shaders: [(PassId::Scene, toon), (PassId::Sky, sky)].into(),
            post: PostChain::new(gpu),
            compiler,
            scene_problems: LightsUniform::overflow_warnings(inputs.scene)
                .into_iter()
                .map(|w| Diagnostic::file("scene", Severity::Warning, w, vec![]))
                .collect(),
            gpu_problems,
            silhouettes,
            debug,
            output: Output::Scene,
            last: None,
            stale: Stale::default(),
            submissions: 0,
            scene_builds: 0,
            frame_id: 0,
            timing: false,
            timer: GpuTimer::new(gpu),
        };
        renderer.set_post_entries(inputs.library, &inputs.scene.post);
        renderer.gpu_problems.extend(renderer.limit_warnings());
        renderer
    }

    /// Every current problem of the renderer, by where it comes from: a pass's compile or build
    /// (keyed by its shader file, so fixing an import clears it), the post chain's parameter
    /// warnings, the scene's contents, the device.
    pub fn problems(&self) -> BTreeMap<Source, Vec<Diagnostic>> {
        let mut out: BTreeMap<Source, Vec<Diagnostic>> = BTreeMap::new();
        for (path, found) in self.compiler.failures() {
            out.entry(Source::File(path.clone()))
                .or_default()
                .extend(found.iter().cloned());
        }
        for node in self.post.nodes() {
            if !node.diagnostics.is_empty() {
                out.entry(Source::File(node.shader.clone()))
                    .or_default()
                    .extend(node.diagnostics.iter().cloned());
            }
        }
        for (source, list) in [
            (Source::Scene, &self.scene_problems),
            (Source::Gpu, &self.gpu_problems),
        ] {
            if !list.is_empty() {
                out.insert(source, list.clone());
            }
        }
        out
    }

    /// Every current problem, in source order (what the CLI prints after building).
    pub fn diagnostics(&self) -> Vec<Diagnostic> {
        self.problems().into_values().flatten().collect()
    }

    /// What the device's limits changed in the current scene (textures and sky faces downscaled,
    /// ramps beyond the atlas).
    pub fn limit_warnings(&self) -> Vec<Diagnostic> {
        self.scene
            .warnings
            .iter()
            .chain(&self.sky_pass.warnings)
            .cloned()
            .collect()
    }

    /// Rebuilds everything scene-derived (after the scene file or an asset changed), keeping the
    /// shaders.
    pub(crate) fn set_scene(&mut self, inputs: Inputs) {
        self.scene_builds += 1;
        self.scene = GpuScene::new(&self.gpu, &self.scene_pass, inputs.scene, inputs.assets);
        self.shadow_maps_drawn = false;
        let mut gpu_problems = Vec::new();
        if let Err(e) = self.scene_pass.ensure(&self.gpu, &self.scene.variants()) {
            gpu_problems.push(refused(PassId::Scene.shader(), &e, vec![]));
        }
        self.silhouettes = build_silhouettes(&self.gpu, &self.scene, inputs, &mut gpu_problems);
        self.debug = build_debug(&self.gpu, &self.scene_pass, &self.scene, &mut gpu_problems);
        self.set_post_entries(inputs.library, &inputs.scene.post);
        match SkyPass::new(
            &self.gpu,
            &self.shaders[&PassId::Sky],
            &self.scene,
            inputs.assets.sky.as_ref(),
        ) {
            Ok(pass) => self.sky_pass = pass,
            Err(e) => gpu_problems.push(refused(PassId::Sky.shader(), &e, vec![])),
        }
        gpu_problems.extend(self.limit_warnings());
        self.gpu_problems = gpu_problems;
        self.scene_problems = LightsUniform::overflow_warnings(inputs.scene)
            .into_iter()
            .map(|w| Diagnostic::file("scene", Severity::Warning, w, vec![]))
            .collect();
    }

    /// Re-bakes the ramps after their stops changed (live ramp painting); rebuilds the scene when
    /// the set of ramps itself changed.
    pub(crate) fn update_ramps(&mut self, inputs: Inputs) {
        if !self
            .scene
            .update_ramps(&self.gpu, inputs.scene, inputs.assets)
        {
            self.set_scene(inputs);
        }
    }

    /// Makes the chain run `entries` (order, enabled flags, parameter values): compiles only
    /// shaders not seen before; a shader that fails is recorded like a failed reload.
    pub(crate) fn set_post_entries(
        &mut self,
        library: &Library,
        entries: &[crate::scene::PostPass],
    ) {
        for (path, result) in self.post.set_entries(&self.gpu, library, entries) {
            match result {
                Ok(()) => self.compiler.succeeded(&path),
                Err(found) => self.compiler.failed(&path, found),
            }
        }
        // A pass taken out of the chain takes its problems with it.
        self.compiler.retain(|path| {
            PassId::ALL.iter().any(|id| id.shader() == path)
                || entries.iter().any(|e| e.shader == path)
        });
    }

    pub fn resize(&mut self, width: u32, height: u32) {
        if (width.max(1), height.max(1)) != (self.targets.width, self.targets.height) {
            self.targets = Targets::new(&self.gpu, width, height);
        }
    }

    pub fn triangles(&self) -> u64 {
        self.scene.triangles
    }

    /// Stage 1, on the CPU: which objects the camera can see, and the frame uniform upload.
    pub fn prepare(&self, camera: &Camera) -> (Vec<bool>, FrameStats) {
        let aspect = self.targets.width as f32 / self.targets.height as f32;
        let (view, proj) = (camera.view(), camera.projection(aspect));
        let mut frame = FrameUniforms::new(view, proj, camera.eye, camera.near, camera.far);
        let s = &self.scene;
        frame.mode = [
            self.settings.view.shader_mode(),
            self.settings.normal_maps as u32,
            s.attenuation_row,
            s.ramp_rows,
        ];
        let shadows = self.shadows_on();
        frame.counts = [
            s.light_counts[0],
            s.light_counts[1],
            s.light_counts[2],
            shadows as u32,
        ];
        frame.depth_range[2] = self.time;
        let (w, h) = (self.targets.width as f32, self.targets.height as f32);
        frame.viewport = [w, h, 1.0 / w, 1.0 / h];
        self.gpu
            .queue
            .write_buffer(&s.frame_buffer, 0, bytemuck::bytes_of(&frame));
        let frustum = Frustum::from_view_proj(proj * view);
        let visible: Vec<bool> = s
            .objects
            .iter()
            .map(|o| !o.hidden && frustum.intersects_aabb(o.world_min, o.world_max))
            .collect();
        let drawn = visible.iter().filter(|v| **v).count();
        let culled = visible.len() - drawn;
        (visible, FrameStats { drawn, culled })
    }

    pub(crate) fn clear_color(&self) -> wgpu::Color {
        match self.settings.effective_background() {
            Background::Transparent => wgpu::Color::TRANSPARENT,
            Background::Color(c) => {
                let l = srgb_to_linear(c);
                wgpu::Color {
                    r: l[0] as f64,
                    g: l[1] as f64,
                    b: l[2] as f64,
                    a: 1.0,
                }
            }
            Background::Sky => wgpu::Color::BLACK,
        }
    }

    /// What the passes record against, for `visible` objects seen from `eye`.
    pub(crate) fn frame<'a>(&'a self, visible: &'a [bool], eye: glam::Vec3) -> Frame<'a> {
        Frame {
            gpu: &self.gpu,
            targets: &self.targets,
            scene: &self.scene,
            visible,
            eye,
            view: self.settings.view,
            background: self.settings.effective_background(),
            clear: self.clear_color(),
            shadow_maps_due: self.shadow_maps_due(),
            shadows: self.shadows_on(),
        }
    }

    /// Objects are shaded with cast shadows.
    pub(crate) fn shadows_on(&self) -> bool {
        self.settings.shadows && self.shadow_pass.is_some()
    }

    /// Shadows are on and the maps do not hold the current scene yet.
    fn shadow_maps_due(&self) -> bool {
        self.settings.shadows && !self.shadow_maps_drawn && self.scene.shadow_maps.any()
    }

    /// Every pass before the post chain, in frame order (the registry's stages).
    fn passes(&self) -> impl Iterator<Item = &dyn Pass> {
        let shadows = self.shadow_pass.as_ref().map(|p| p as &dyn Pass);
        let scene: &dyn Pass = &self.scene_pass;
        let hull = self.hull_pass.as_ref().map(|p| p as &dyn Pass);
        let sky: &dyn Pass = &self.sky_pass;
        let silhouettes = self.silhouettes.as_ref().map(|p| p as &dyn Pass);
        let debug = self.debug.as_ref().map(|p| p as &dyn Pass);
        [shadows, Some(scene), hull, Some(sky), silhouettes, debug]
            .into_iter()
            .flatten()
    }

    /// Records the passes of `stage` that want to draw in this frame.
    pub fn record_stage(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        stage: Stage,
        visible: &[bool],
        eye: glam::Vec3,
    ) {
        let frame = self.frame(visible, eye);
        for pass in self.passes().filter(|p| p.stage() == stage) {
            if pass.wanted(&frame) {
                pass.record(encoder, &frame);
            }
        }
    }

    /// When timing: the timestamp the frame's first span starts from.
    fn start_timing(&mut self, encoder: &mut wgpu::CommandEncoder) {
        if let Some(timer) = self.timer.as_mut().filter(|_| self.timing) {
            timer.start(encoder);
        }
    }

    /// Records `stage` and, when timing, the timestamp that ends it.
    fn record_timed_stage(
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

    /// The scene pass (or, for the benchmark's floor, the same geometry depth-only).
    pub fn record_scene(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        visible: &[bool],
        depth_only: bool,
    ) {
        let (clear, shadows) = (self.clear_color(), self.shadows_on());
        let (targets, scene) = (&self.targets, &self.scene);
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

    /// Stage 4: the post chain (the final view), or the edge passes alone (the edges view).
    pub fn record_post(&mut self, encoder: &mut wgpu::CommandEncoder) {
        self.record_post_from(encoder, 0);
    }

    /// The post chain from node `from` on, over the outputs the last frame left before it.
    fn record_post_from(&mut self, encoder: &mut wgpu::CommandEncoder, from: usize) {
        let (gpu, targets, frame) = (&self.gpu, &self.targets, &self.scene);
        let timer = self.timer.as_mut().filter(|_| self.timing);
        self.output = match (self.settings.view, self.solo) {
            (View::Final, Some(i)) => self.post.record_solo(gpu, encoder, targets, frame, i),
            (View::Final, None) => self
                .post
                .record_from(gpu, encoder, targets, frame, false, from, timer),
            // The edges view: the passes that read the scene's geometry, on white.
            (View::Edges, _) => self
                .post
                .record_from(gpu, encoder, targets, frame, true, from, timer),
            (View::Jfa, _) => self.post.record_flood_view(gpu, encoder, targets, frame),
            _ => Output::Scene,
        };
    }

    /// The texture holding the last frame's result (after the post chain, when it ran).
    pub fn output_texture(&self) -> &wgpu::Texture {
        self.post.output_texture(self.output, &self.targets)
    }

    pub fn output_view(&self) -> &wgpu::TextureView {
        self.post.output_view(self.output, &self.targets)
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
            let (post, targets, frame) = (&mut self.post, &self.targets, &self.scene);
            let pass_ms = if enabled {
                ms("Renderer::post_pass", &mut |e| {
                    post.record_one(&gpu, e, targets, frame, i)
                })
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

    fn frame_key(&self, camera: &Camera) -> FrameKey {
        FrameKey {
            camera: camera.clone(),
            time_bits: self.time.to_bits(),
            settings: self.settings,
            targets: self.targets.generation,
            solo: self.solo,
        }
    }

    fn render_full(
        &mut self,
        camera: &Camera,
        key: FrameKey,
        trace: Option<&TraceCopies>,
    ) -> FrameStats {
        let (visible, stats) = self.prepare(camera);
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

    fn encoder(&self, label: &str) -> wgpu::CommandEncoder {
        (self.gpu.device)
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) })
    }

    /// Submits a frame's work: the targets now show everything applied so far.
    fn submit(&mut self, mut encoder: wgpu::CommandEncoder) {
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
