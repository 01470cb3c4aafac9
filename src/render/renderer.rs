//! `Renderer`: one frame of the scene — cull, scene pass, sky — into offscreen targets that the
//! editor shows, the CLI writes to PNG and the benchmark times.

use thiserror::Error;

use super::context::Gpu;
use super::cull::Frustum;
use super::gpu_scene::GpuScene;
use super::scene_pass::ScenePass;
use super::sky_pass::SkyPass;
use super::targets::Targets;
use super::uniforms::{FrameUniforms, LightsUniform};
use super::view::{Background, RenderSettings};
use crate::scene::assets::SceneAssets;
use crate::scene::project::builtin;
use crate::scene::{Camera, Project, Scene, srgb_to_linear};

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
    /// Substitutions made while building (a project shader that failed validation, too many lights).
    pub warnings: Vec<String>,
    pub(crate) scene_pass: ScenePass,
    sky_pass: SkyPass,
    pub(crate) scene: GpuScene,
    has_sky: bool,
}

/// A pass's WGSL: the project's copy if it validates, else the built-in one (with a warning).
fn shader_source(project: &Project, name: &str, warnings: &mut Vec<String>) -> String {
    let builtin_src = || {
        String::from_utf8_lossy(builtin(&format!("shaders/{name}.wgsl")).unwrap_or_default())
            .to_string()
    };
    match crate::shader::source(project, name) {
        Ok(src) => match crate::shader::validate(&src, &format!("shaders/{name}.wgsl")) {
            Ok(_) => src,
            Err(e) => {
                warnings.push(format!("{e}\n(using the built-in shaders/{name}.wgsl)"));
                builtin_src()
            }
        },
        Err(e) => {
            warnings.push(e.to_string());
            builtin_src()
        }
    }
}

impl Renderer {
    pub fn new(
        gpu: &Gpu,
        scene: &Scene,
        assets: &SceneAssets,
        project: &Project,
        width: u32,
        height: u32,
    ) -> Renderer {
        let mut warnings = LightsUniform::overflow_warnings(scene);
        let scene_pass = ScenePass::new(
            &gpu.device,
            &shader_source(project, "scene/toon", &mut warnings),
        );
        let gpu_scene = GpuScene::new(gpu, &scene_pass, scene, assets);
        let sky_pass = SkyPass::new(
            gpu,
            &shader_source(project, "scene/sky", &mut warnings),
            &gpu_scene,
            assets.sky.as_ref(),
        );
        Renderer {
            gpu: gpu.clone(),
            targets: Targets::new(&gpu.device, width, height),
            settings: RenderSettings::default(),
            warnings,
            scene_pass,
            sky_pass,
            scene: gpu_scene,
            has_sky: assets.sky.is_some(),
        }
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
        self.gpu
            .queue
            .write_buffer(&s.frame_buffer, 0, bytemuck::bytes_of(&frame));
        let frustum = Frustum::from_view_proj(proj * view);
        let visible: Vec<bool> = s
            .objects
            .iter()
            .map(|o| frustum.intersects_aabb(o.world_min, o.world_max))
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

    /// Renders one frame into `targets` and submits it.
    pub fn render(&self, camera: &Camera) -> FrameStats {
        let (visible, stats) = self.prepare(camera);
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("Renderer::render"),
            });
        self.record_scene(&mut encoder, &visible, false);
        self.record_sky(&mut encoder);
        self.gpu.queue.submit([encoder.finish()]);
        stats
    }

    /// Renders one frame and reads it back as tightly packed sRGB RGBA8 rows.
    pub fn render_rgba(&self, camera: &Camera) -> Result<image::RgbaImage, RenderError> {
        self.render(camera);
        let rgba = super::readback::read_rgba8(&self.gpu, &self.targets.color)
            .map_err(RenderError::Readback)?;
        image::RgbaImage::from_raw(self.targets.width, self.targets.height, rgba)
            .ok_or_else(|| RenderError::Readback("the readback has the wrong size".into()))
    }
}
