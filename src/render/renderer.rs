//! `Renderer`: one frame of the scene — cull, scene pass, sky — into offscreen targets that the
//! editor shows, the CLI writes to PNG and the benchmark times.

use thiserror::Error;

use super::context::Gpu;
use super::cull::Frustum;
use super::debug_pass::DebugPass;
use super::gpu_scene::GpuScene;
use super::post_chain::{Output, PostChain};
use super::scene_pass::ScenePass;
use super::silhouette_pass::SilhouettePass;
use super::sky_pass::SkyPass;
use super::targets::Targets;
use super::uniforms::{FrameUniforms, LightsUniform};
use super::view::{Background, RenderSettings, View};
use std::collections::BTreeMap;

use crate::diagnostic::{Diagnostic, Severity};
use crate::scene::assets::SceneAssets;
use crate::scene::{Camera, Scene, srgb_to_linear};
use crate::shader::contract::{self, Contract};
use crate::shader::{Compiled, Library};

#[derive(Debug, Error)]
pub enum RenderError {
    #[error("reading the frame back failed: {0}")]
    Readback(String),
}

/// Milliseconds per stage of a profiled frame (see `Renderer::render_timed`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StageTimes {
    pub scene: f32,
    pub sky: f32,
    /// Silhouettes and debug overlays.
    pub overlays: f32,
    /// Each post pass alone (0 when disabled), then ("chain", the whole chain).
    pub post: Vec<(String, f32)>,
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
    /// Problems found while building: a project shader that failed (the built-in one draws
    /// instead), too many lights.
    pub diagnostics: Vec<Diagnostic>,
    pub(crate) scene_pass: ScenePass,
    sky_pass: SkyPass,
    pub(crate) scene: GpuScene,
    has_sky: bool,
    /// The shaders now drawing, by path (what a reload compares against).
    shaders: BTreeMap<String, Compiled>,
    pub post: PostChain,
    /// Strokes from the geometry's edges (none if the adapter cannot run the compute pass).
    silhouettes: Option<SilhouettePass>,
    /// Wireframe and normal-line overlays (none if the adapter lacks vertex storage buffers).
    debug: Option<DebugPass>,
    /// Where the last frame's result is.
    output: Output,
}

/// The passes whose shaders a project may replace, with their contracts.
pub const PASS_SHADERS: [(&str, &Contract); 2] = [(TOON, &contract::SCENE), (SKY, &contract::SKY)];
const TOON: &str = "shaders/scene/toon.wgsl";
const SKY: &str = "shaders/scene/sky.wgsl";

/// A pass's shader from the project; if it fails, the built-in one and the project's diagnostics.
fn initial_shader(
    library: &Library,
    path: &str,
    contract: &Contract,
    diagnostics: &mut Vec<Diagnostic>,
) -> Compiled {
    match crate::shader::compile(library, path, Some(contract)) {
        Ok(c) => c,
        Err(found) => {
            diagnostics.extend(
                found
                    .into_iter()
                    .map(|d| d.with_note("using the built-in shader until this is fixed")),
            );
            builtin_shader(path, contract)
        }
    }
}

fn builtin_shader(path: &str, contract: &Contract) -> Compiled {
    crate::shader::builtin(path, Some(contract))
}

/// The silhouette pass for a scene; if the adapter cannot build it, a warning and none.
fn build_silhouettes(
    gpu: &Gpu,
    gpu_scene: &GpuScene,
    scene: &Scene,
    assets: &SceneAssets,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<SilhouettePass> {
    let meshes: Vec<&crate::scene::mesh::MeshData> = assets.meshes.values().collect();
    match SilhouettePass::new(gpu, gpu_scene, &meshes, scene.silhouettes.clone()) {
        Ok(pass) => Some(pass),
        Err(e) => {
            diagnostics.push(Diagnostic::file(
                "shaders/scene/silhouette_extract.wgsl",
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
                "shaders/debug/wireframe.wgsl",
                Severity::Warning,
                format!("the wireframe and normal-line views are unavailable on this adapter: {e}"),
                vec![],
            ));
        })
        .ok()
}

impl Renderer {
    pub fn new(
        gpu: &Gpu,
        scene: &Scene,
        assets: &SceneAssets,
        library: &Library,
        width: u32,
        height: u32,
    ) -> Renderer {
        let mut diagnostics: Vec<Diagnostic> = LightsUniform::overflow_warnings(scene)
            .into_iter()
            .map(|w| Diagnostic::file("scene", Severity::Warning, w, vec![]))
            .collect();
        let toon = initial_shader(library, TOON, &contract::SCENE, &mut diagnostics);
        let sky = initial_shader(library, SKY, &contract::SKY, &mut diagnostics);
        // A project shader that validated but that wgpu refused: fall back to the built-in one.
        let refused = |path: &str, e: String| {
            Diagnostic::file(
                path,
                Severity::Error,
                format!("the GPU refused the shader: {e}"),
                vec!["using the built-in shader".into()],
            )
        };
        let (scene_pass, toon) = match ScenePass::new(gpu, &toon) {
            Ok(pass) => (pass, toon),
            Err(e) => {
                diagnostics.push(refused(TOON, e));
                let fallback = builtin_shader(TOON, &contract::SCENE);
                (
                    ScenePass::new(gpu, &fallback)
                        .unwrap_or_else(|e| panic!("built-in {TOON}: {e}")),
                    fallback,
                )
            }
        };
        let gpu_scene = GpuScene::new(gpu, &scene_pass, scene, assets);
        let silhouettes = build_silhouettes(gpu, &gpu_scene, scene, assets, &mut diagnostics);
        let debug = build_debug(gpu, &scene_pass, &gpu_scene, &mut diagnostics);
        let mut post = PostChain::new(gpu);
        post.set_entries(gpu, library, &scene.post);
        diagnostics.extend(
            post.nodes
                .iter()
                .flat_map(|n| n.diagnostics.iter().cloned()),
        );
        let (sky_pass, sky) = match SkyPass::new(gpu, &sky, &gpu_scene, assets.sky.as_ref()) {
            Ok(pass) => (pass, sky),
            Err(e) => {
                diagnostics.push(refused(SKY, e));
                let fallback = builtin_shader(SKY, &contract::SKY);
                let pass = SkyPass::new(gpu, &fallback, &gpu_scene, assets.sky.as_ref())
                    .unwrap_or_else(|e| panic!("built-in {SKY}: {e}"));
                (pass, fallback)
            }
        };
        let mut renderer = Renderer {
            gpu: gpu.clone(),
            targets: Targets::new(&gpu.device, width, height),
            settings: RenderSettings::default(),
            time: 0.0,
            solo: None,
            diagnostics,
            scene_pass,
            sky_pass,
            scene: gpu_scene,
            has_sky: assets.sky.is_some(),
            shaders: [(TOON.to_string(), toon), (SKY.to_string(), sky)].into(),
            post,
            silhouettes,
            debug,
            output: Output::Scene,
        };
        let limits = renderer.limit_warnings();
        renderer.diagnostics.extend(limits);
        renderer
    }

    /// Recompiles one pass shader from `library` and swaps it in if everything comes back clean.
    /// `Ok(false)`: the inputs are unchanged (or `path` is not a pass), nothing was rebuilt.
    /// `Err`: the diagnostics; the last good pipeline keeps drawing.
    pub fn reload_shader(
        &mut self,
        library: &Library,
        path: &str,
    ) -> Result<bool, Vec<Diagnostic>> {
        let Some(contract) = Renderer::contract_of(path) else {
            return Ok(false);
        };
        let compiled = crate::shader::compile(library, path, Some(contract))?;
        self.install_shader(library, path, compiled)
    }

    /// The contract a pass shader is compiled against (none: not a pass this renderer draws).
    pub fn contract_of(path: &str) -> Option<&'static Contract> {
        if path.starts_with("shaders/post/") {
            return Some(&contract::POST);
        }
        PASS_SHADERS
            .iter()
            .find(|(p, _)| *p == path)
            .map(|(_, c)| *c)
    }

    /// Builds the pipelines of a pass shader compiled elsewhere (live reload compiles off the UI
    /// thread) and swaps them in; false when its inputs are unchanged.
    pub fn install_shader(
        &mut self,
        library: &Library,
        path: &str,
        compiled: Compiled,
    ) -> Result<bool, Vec<Diagnostic>> {
        if path.starts_with("shaders/post/") {
            let rebuilt = self.post.install(&self.gpu, path, compiled)?;
            if rebuilt {
                // Re-merge the stored values against the new parameter layout.
                let entries = self.post.entries();
                self.post.set_entries(&self.gpu, library, &entries);
            }
            return Ok(rebuilt);
        }
        if self
            .shaders
            .get(path)
            .is_some_and(|c| c.inputs_hash == compiled.inputs_hash)
        {
            return Ok(false);
        }
        let built = if path == TOON {
            self.scene_pass.rebuild(&self.gpu, &compiled)
        } else if path == SKY {
            self.sky_pass.rebuild(&self.gpu, &compiled)
        } else {
            return Ok(false);
        };
        built.map_err(|e| {
            vec![Diagnostic::file(
                path,
                Severity::Error,
                format!("the GPU refused the shader: {e}"),
                vec![],
            )]
        })?;
        self.shaders.insert(path.to_string(), compiled);
        Ok(true)
    }

    /// For each pass shader now drawing: the files it is made of (itself and its imports).
    pub fn shader_inputs(&self) -> BTreeMap<String, Vec<String>> {
        let mut inputs = self.post.inputs();
        inputs.extend(self.pass_inputs());
        inputs
    }

    fn pass_inputs(&self) -> BTreeMap<String, Vec<String>> {
        self.shaders
            .iter()
            .map(|(p, c)| {
                (
                    p.clone(),
                    std::iter::once(p.clone())
                        .chain(c.imports.iter().cloned())
                        .collect(),
                )
            })
            .collect()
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

    /// Replaces the scene (after a scene file or an asset changed), keeping the shaders.
    pub fn set_scene(&mut self, scene: &Scene, assets: &SceneAssets, library: &Library) {
        self.scene = GpuScene::new(&self.gpu, &self.scene_pass, scene, assets);
        let mut ignored = Vec::new();
        self.silhouettes = build_silhouettes(&self.gpu, &self.scene, scene, assets, &mut ignored);
        self.debug = build_debug(&self.gpu, &self.scene_pass, &self.scene, &mut ignored);
        self.post.set_entries(&self.gpu, library, &scene.post);
        if let Ok(pass) = SkyPass::new(
            &self.gpu,
            &self.shaders[SKY],
            &self.scene,
            assets.sky.as_ref(),
        ) {
            self.sky_pass = pass;
        }
        self.has_sky = assets.sky.is_some();
    }

    pub fn resize(&mut self, width: u32, height: u32) {
        if (width.max(1), height.max(1)) != (self.targets.width, self.targets.height) {
            self.targets = Targets::new(&self.gpu.device, width, height);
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
        frame.counts = [s.light_counts[0], s.light_counts[1], s.light_counts[2], 0];
        frame.depth_range[2] = self.time;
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

    fn clear_color(&self) -> wgpu::Color {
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

    /// Stage 2: the scene pass (or, for the benchmark's floor, the same geometry depth-only).
    pub fn record_scene(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        visible: &[bool],
        depth_only: bool,
    ) {
        self.scene_pass.record(
            encoder,
            &self.targets,
            &self.scene,
            self.clear_color(),
            visible,
            depth_only,
        );
    }

    /// Stage 3: the sky, when the background is the sky and the scene has one.
    pub fn record_sky(&self, encoder: &mut wgpu::CommandEncoder) {
        if self.has_sky && self.settings.effective_background() == Background::Sky {
            self.sky_pass.record(encoder, &self.targets);
        }
    }

    /// Silhouette strokes, for the silhouette views and, when the scene enables them, the final one.
    pub fn record_silhouettes(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        visible: &[bool],
        eye: glam::Vec3,
    ) {
        let Some(pass) = &self.silhouettes else {
            return;
        };
        let wanted = match self.settings.view {
            View::Silhouettes | View::SilhouetteWireframe => true,
            View::Final => pass.settings.enabled,
            _ => false,
        };
        if !wanted {
            return;
        }
        if self.settings.view == View::SilhouetteWireframe {
            // Strokes alone on white, still hidden behind the surfaces in front of them.
            let _clear = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("Renderer::white"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.targets.color_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
        }
        pass.record(&self.gpu, encoder, &self.targets, visible, eye);
    }

    /// Debug overlays for the wireframe and normal-line views.
    pub fn record_debug(&self, encoder: &mut wgpu::CommandEncoder, visible: &[bool]) {
        let (wire, normals) = match self.settings.view {
            View::Wireframe => (true, false),
            View::NormalLines => (false, true),
            View::WireframeNormals => (true, true),
            _ => return,
        };
        if let Some(debug) = &self.debug {
            debug.record(encoder, &self.targets, &self.scene, visible, wire, normals);
        }
    }

    /// Stage 4: the post chain (the final view), or the edge passes alone (the edges view).
    pub fn record_post(&mut self, encoder: &mut wgpu::CommandEncoder) {
        let edges_only = |shader: &str| {
            shader
                .rsplit('/')
                .next()
                .is_some_and(|n| n.starts_with("edges"))
        };
        self.output = match (self.settings.view, self.solo) {
            (View::Final, Some(i)) => self.post.record_solo(
                &self.gpu,
                encoder,
                &self.targets,
                &self.scene.frame_buffer,
                i,
            ),
            (View::Final, None) => self.post.record(
                &self.gpu,
                encoder,
                &self.targets,
                &self.scene.frame_buffer,
                None,
            ),
            (View::Edges, _) => self.post.record(
                &self.gpu,
                encoder,
                &self.targets,
                &self.scene.frame_buffer,
                Some(&edges_only),
            ),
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

    /// Re-bakes the ramps after their stops changed (live ramp painting); rebuilds the scene when
    /// the set of ramps itself changed.
    pub fn update_ramps(&mut self, scene: &Scene, assets: &SceneAssets, library: &Library) {
        if !self.scene.update_ramps(&self.gpu, scene) {
            let mut assets = assets.clone();
            assets.ramp_rows = scene.ramps.keys().cloned().collect();
            assets.ramp_atlas = scene.ramps.values().flat_map(|r| r.bake()).collect();
            self.set_scene(scene, &assets, library);
        }
    }

    /// Replaces the post chain's entries (order, enabled flags, parameter values): compiles only
    /// shaders not seen before; the next frame shows the change.
    pub fn set_post_entries(&mut self, library: &Library, entries: &[crate::scene::PostPass]) {
        self.post.set_entries(&self.gpu, library, entries);
    }

    /// Diagnostics of the post chain's entries (broken shaders, dropped parameter values).
    pub fn post_diagnostics(&self) -> Vec<Diagnostic> {
        self.post
            .nodes
            .iter()
            .flat_map(|n| n.diagnostics.iter().cloned())
            .collect()
    }

    /// Renders one frame into `targets` and submits it.
    /// Renders one frame with each stage submitted and waited for on its own, timing each (the
    /// editor's profile mode: slower, but it says where the milliseconds go). Post passes are timed
    /// one by one, so the chain's result is the same as `render`'s.
    pub fn render_timed(&mut self, camera: &Camera) -> (FrameStats, StageTimes) {
        let (visible, stats) = self.prepare(camera);
        let gpu = self.gpu.clone();
        let ms = |label, record: &mut dyn FnMut(&mut wgpu::CommandEncoder)| {
            gpu.submit_timed(label, record) as f32
        };
        let mut times = StageTimes {
            scene: ms("Renderer::scene", &mut |e| {
                self.record_scene(e, &visible, false)
            }),
            sky: ms("Renderer::sky", &mut |e| self.record_sky(e)),
            overlays: ms("Renderer::overlays", &mut |e| {
                self.record_silhouettes(e, &visible, camera.eye);
                self.record_debug(e, &visible);
            }),
            post: Vec::new(),
        };
        // Each enabled pass alone, for the node list; then the whole chain last, so its result is
        // the frame shown (timing a pass alone overwrites a ping-pong target).
        for i in 0..self.post.nodes.len() {
            let name = self.post.nodes[i].shader.clone();
            let enabled = self.post.nodes[i].enabled;
            let (post, targets, frame) = (&mut self.post, &self.targets, &self.scene.frame_buffer);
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
        (stats, times)
    }

    pub fn render(&mut self, camera: &Camera) -> FrameStats {
        let (visible, stats) = self.prepare(camera);
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("Renderer::render"),
            });
        self.record_scene(&mut encoder, &visible, false);
        self.record_sky(&mut encoder);
        self.record_silhouettes(&mut encoder, &visible, camera.eye);
        self.record_debug(&mut encoder, &visible);
        self.record_post(&mut encoder);
        self.gpu.queue.submit([encoder.finish()]);
        stats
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
