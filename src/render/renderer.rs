//! `Renderer`: one frame of the scene — cull, scene pass, sky, overlays, post chain — into
//! offscreen targets that the editor shows, the CLI writes to PNG and the benchmark times. What
//! changes between frames comes in through `apply` (see `reload.rs`): the renderer decides what
//! to rebuild.

use std::collections::BTreeMap;

use thiserror::Error;

use super::context::Gpu;
use super::cull::Frustum;
use super::debug_pass::DebugPass;
use super::frame::{FrameKey, Stale};
use super::frame_passes::FramePasses;
use super::gpu_scene::GpuScene;
use super::hair_shadow_pass::HairShadowPass;
use super::hull_pass::HullPass;
use super::light_gizmo_pass::LightGizmoPass;
use super::pass::{Drawing, Frame, Pass, PassError};
use super::post_chain::PostChain;
use super::probe::ProbeBuffers;
use super::reload::Compiler;
use super::scene_layouts::SceneLayouts;
use super::scene_pass::ScenePass;
use super::shadow_pass::ShadowPass;
use super::silhouette_pass::SilhouettePass;
use super::sky_pass::SkyPass;
use super::targets::Targets;
use super::timestamps::GpuTimer;
use super::uniforms::{FrameUniforms, LightsUniform};
use super::view::{Background, RenderSettings};
use crate::changes::{Inputs, Source};
use crate::diagnostic::{Diagnostic, Severity};
use crate::scene::{Camera, srgb_to_linear};
use crate::shader::passes::{PASSES, PassId, Stage};
use crate::shader::{Compiled, Library};

#[derive(Debug, Error)]
pub enum RenderError {
    #[error("reading the frame back failed: {0}")]
    Readback(String),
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
    pub(super) shadow_pass: Option<ShadowPass>,
    /// Draws inverted-hull outlines (none if the GPU refused its pipelines: no hulls).
    pub(super) hull_pass: Option<HullPass>,
    /// The scene's shadow maps hold this scene's lights and objects (drawn since the last build).
    pub(super) shadow_maps_drawn: bool,
    pub(crate) sky_pass: SkyPass,
    pub(crate) scene: GpuScene,
    /// The scene contract's bind group layouts, built once (`scene_layouts.rs`).
    pub(super) layouts: SceneLayouts,
    /// The pixel inspector's buffers and its own targets (made on the first probe).
    pub(crate) probe: Option<ProbeBuffers>,
    pub(crate) probe_targets: Option<Targets>,
    /// The debugger's trace buffer (made on the first trace).
    pub(crate) trace_buffers: Option<super::trace_buffers::TraceBuffers>,
    /// The shaders of the fixed passes now drawing.
    pub(crate) shaders: BTreeMap<PassId, Compiled>,
    pub post: PostChain,
    /// Compiles running on workers, and the passes whose last build failed.
    pub(crate) compiler: Compiler,
    /// Problems of the scene's contents (too many lights) and of the device (limits, passes
    /// the adapter cannot run).
    pub(super) scene_problems: Vec<Diagnostic>,
    pub(super) gpu_problems: Vec<Diagnostic>,
    /// The passes the adapter cannot run, whatever the scene (part of `gpu_problems`).
    pub(super) device_problems: Vec<Diagnostic>,
    /// Strokes from the geometry's edges (none if the adapter cannot run the compute pass).
    pub(super) silhouettes: Option<SilhouettePass>,
    /// Wireframe and normal-line overlays (none if the adapter lacks vertex storage buffers).
    pub(super) debug: Option<DebugPass>,
    /// Markers where the lights are (none if the GPU refused its pipeline: no gizmos).
    pub(super) light_gizmos: Option<LightGizmoPass>,
    /// The hair shadow on faces (none if the GPU refused its pipeline).
    pub(super) hair_shadow: Option<HairShadowPass>,
    /// What the last submitted frame was made of, and what it drew.
    pub(super) last: Option<(FrameKey, FrameStats)>,
    pub(crate) stale: Stale,
    /// GPU submissions so far (a frame where nothing changed makes none).
    pub submissions: u64,
    /// Frames whose scene pass (and every stage before the chain) was drawn: an edit that needs
    /// only the chain draws none.
    pub scene_frames: u64,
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
    pub(super) timer: Option<GpuTimer>,
}

/// The stages before the post chain whose results the inspector traces, in frame order.
pub(crate) const TRACED_STAGES: [Stage; 4] =
    [Stage::Scene, Stage::Outline, Stage::Sky, Stage::Overlay];

/// The last frame id given out.
static FRAME_IDS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

pub(super) fn next_frame_id() -> u64 {
    FRAME_IDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1
}

/// A pass the adapter may be unable to run: none then, and a warning in `problems` saying what is
/// unavailable and why.
fn optional<P>(
    built: Result<P, PassError>,
    id: PassId,
    what: &str,
    problems: &mut Vec<Diagnostic>,
) -> Option<P> {
    built
        .map_err(|e| {
            problems.push(Diagnostic::file(
                id.shader(),
                Severity::Warning,
                format!("{what} are unavailable on this adapter: {e}"),
                vec![],
            ))
        })
        .ok()
}

/// A pass's shader from the project; if it fails, the built-in one and the project's diagnostics.
pub(super) fn initial_shader(
    library: &Library,
    id: PassId,
    diagnostics: &mut Vec<Diagnostic>,
) -> Compiled {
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

pub(super) fn builtin_shader(id: PassId) -> Compiled {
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
    let texture = (settings.texture.as_ref())
        .and_then(|p| inputs.assets.images.get(p))
        .map(|image| &**image);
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
    layouts: &SceneLayouts,
    gpu_scene: &GpuScene,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<DebugPass> {
    DebugPass::new(gpu, layouts, gpu_scene)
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

/// Everything built from the scene — its GPU side and the passes made for it — and their
/// problems: what `Renderer::new` builds and `set_scene` rebuilds, in one place.
struct SceneSide {
    scene: GpuScene,
    silhouettes: Option<SilhouettePass>,
    debug: Option<DebugPass>,
    sky: Result<SkyPass, PassError>,
    gpu_problems: Vec<Diagnostic>,
    scene_problems: Vec<Diagnostic>,
}

impl SceneSide {
    /// Builds the scene's GPU side, the scene pass's variants it needs, its silhouettes, debug
    /// overlays and sky (with `sky`, the sky shader now drawing).
    fn build(
        gpu: &Gpu,
        layouts: &SceneLayouts,
        scene_pass: &mut ScenePass,
        sky: &Compiled,
        inputs: Inputs,
    ) -> SceneSide {
        let scene = GpuScene::new(gpu, layouts, inputs.scene, inputs.assets);
        let mut gpu_problems = Vec::new();
        if let Err(e) = scene_pass.ensure(gpu, &scene.variants()) {
            gpu_problems.push(refused(PassId::Scene.shader(), &e, vec![]));
        }
        let silhouettes = build_silhouettes(gpu, &scene, inputs, &mut gpu_problems);
        let debug = build_debug(gpu, layouts, &scene, &mut gpu_problems);
        let sky = SkyPass::new(gpu, sky, &scene, inputs.assets.sky.as_ref());
        let scene_problems = LightsUniform::overflow_warnings(inputs.scene)
            .into_iter()
            .map(|w| Diagnostic::file("scene", Severity::Warning, w, vec![]))
            .collect();
        SceneSide {
            scene,
            silhouettes,
            debug,
            sky,
            gpu_problems,
            scene_problems,
        }
    }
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
        let layouts = SceneLayouts::new(gpu);
        let (scene_pass, toon) = match ScenePass::new(gpu, &layouts, &toon) {
            Ok(pass) => (pass, toon),
            Err(e) => {
                failed.push(refused(PassId::Scene.shader(), &e, note()));
                let fallback = builtin_shader(PassId::Scene);
                let pass = ScenePass::new(gpu, &layouts, &fallback)
                    .unwrap_or_else(|e| panic!("the built-in scene pass is tested to build: {e}"));
                (pass, fallback)
            }
        };
        let mut scene_pass = scene_pass;
        // What the adapter cannot run, whatever the scene.
        let mut device_problems = Vec::new();
        let problems = &mut device_problems;
        let shadow_pass = ShadowPass::new(gpu, &layouts.object);
        let shadow_pass = optional(shadow_pass, PassId::Shadow, "cast shadows", problems);
        let hull_pass = HullPass::new(gpu, &layouts);
        let hull_pass = optional(hull_pass, PassId::Hull, "inverted-hull outlines", problems);
        let light_gizmos = LightGizmoPass::new(gpu, &layouts);
        let light_gizmos = optional(light_gizmos, PassId::LightGizmos, "light gizmos", problems);
        let hair_shadow = HairShadowPass::new(gpu, &layouts);
        let hair_shadow = optional(hair_shadow, PassId::HairShadow, "hair shadows", problems);
        let side = SceneSide::build(gpu, &layouts, &mut scene_pass, &sky, inputs);
        let (sky_pass, sky) = match side.sky {
            Ok(pass) => (pass, sky),
            Err(e) => {
                failed.push(refused(PassId::Sky.shader(), &e, note()));
                let fallback = builtin_shader(PassId::Sky);
                let faces = inputs.assets.sky.as_ref();
                let pass = SkyPass::new(gpu, &fallback, &side.scene, faces)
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
            light_gizmos,
            hair_shadow,
            shadow_maps_drawn: false,
            sky_pass,
            scene: side.scene,
            layouts,
            probe: None,
            probe_targets: None,
            trace_buffers: None,
            edits: 0,
            shaders: [(PassId::Scene, toon), (PassId::Sky, sky)].into(),
            post: PostChain::new(gpu),
            compiler,
            scene_problems: side.scene_problems,
            gpu_problems: [device_problems.clone(), side.gpu_problems].concat(),
            device_problems,
            silhouettes: side.silhouettes,
            debug: side.debug,
            last: None,
            stale: Stale::default(),
            submissions: 0,
            scene_frames: 0,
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
        if let Some(e) = self.scene_pass.refused_late() {
            let found = refused(PassId::Scene.shader(), e, vec![]);
            out.entry(Source::Gpu).or_default().push(found);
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
        let sky = &self.shaders[&PassId::Sky];
        let side = SceneSide::build(&self.gpu, &self.layouts, &mut self.scene_pass, sky, inputs);
        self.scene = side.scene;
        self.shadow_maps_drawn = false;
        self.silhouettes = side.silhouettes;
        self.debug = side.debug;
        let mut gpu_problems = [self.device_problems.clone(), side.gpu_problems].concat();
        match side.sky {
            Ok(pass) => self.sky_pass = pass,
            Err(e) => gpu_problems.push(refused(PassId::Sky.shader(), &e, vec![])),
        }
        self.set_post_entries(inputs.library, &inputs.scene.post);
        gpu_problems.extend(self.limit_warnings());
        self.gpu_problems = gpu_problems;
        self.scene_problems = side.scene_problems;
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
            PassId::ALL.iter().any(|id| id.pass().file() == Some(path))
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

    /// Objects are shaded with cast shadows.
    pub(crate) fn shadows_on(&self) -> bool {
        self.settings.shadows && self.shadow_pass.is_some()
    }

    /// Shadows are on and the maps do not hold the current scene yet.
    pub(super) fn shadow_maps_due(&self) -> bool {
        self.settings.shadows && !self.shadow_maps_drawn && self.scene.shadow_maps.any()
    }

    /// The renderer borrowed in two: what passes draw with (device, targets, scene, the timer when
    /// profiling) and the passes themselves, so that a pass can record, and change itself, while
    /// the frame it records is read.
    fn split(&mut self) -> (Drawing<'_>, Option<&mut GpuTimer>, FramePasses<'_>) {
        let timing = self.timing;
        let drawing = Drawing {
            gpu: &self.gpu,
            targets: &self.targets,
            scene: &self.scene,
        };
        let passes = FramePasses {
            shadow: self.shadow_pass.as_mut(),
            scene: &mut self.scene_pass,
            hair_shadow: self.hair_shadow.as_mut(),
            hull: self.hull_pass.as_mut(),
            sky: &mut self.sky_pass,
            silhouettes: self.silhouettes.as_mut(),
            debug: self.debug.as_mut(),
            light_gizmos: self.light_gizmos.as_mut(),
            post: &mut self.post,
        };
        (drawing, self.timer.as_mut().filter(|_| timing), passes)
    }

    /// The pass of registry row `id`, to rebuild (the registry's editable rows).
    pub(super) fn pass_mut(&mut self, id: PassId) -> Option<&mut dyn Pass> {
        self.split().2.pass(id)
    }

    /// Records the passes of `stage` that want to draw in this frame, in the registry's order.
    pub fn record_stage(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        stage: Stage,
        visible: &[bool],
        eye: glam::Vec3,
    ) {
        self.record_stage_from(encoder, stage, visible, eye, 0);
    }

    /// `record_stage`, the post chain running from node `post_from` on.
    pub(super) fn record_stage_from(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        stage: Stage,
        visible: &[bool],
        eye: glam::Vec3,
        post_from: usize,
    ) {
        let view = self.settings.view;
        let background = self.settings.effective_background();
        let clear = self.clear_color();
        let (shadow_maps_due, shadows) = (self.shadow_maps_due(), self.shadows_on());
        let (solo, gizmos) = (self.solo, self.settings.gizmos);
        let (drawing, timer, mut passes) = self.split();
        let mut frame = Frame {
            drawing,
            visible,
            eye,
            view,
            background,
            clear,
            shadow_maps_due,
            shadows,
            gizmos,
            solo,
            post_from,
            timer,
        };
        for row in PASSES.iter().filter(|row| row.stage == stage) {
            if let Some(pass) = passes.reborrow().pass(row.id)
                && pass.wanted(&frame)
            {
                pass.record(encoder, &mut frame);
            }
        }
    }
}
