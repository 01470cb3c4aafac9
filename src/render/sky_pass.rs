//! The sky pass (`shaders/scene/sky.wgsl`): the cube map drawn with a full-screen triangle at depth
//! 1 after the opaque geometry (LessEqual, no depth write), so only uncovered pixels pay for it.

use std::sync::Arc;

use super::context::Gpu;
use super::gpu_scene::GpuScene;
use super::gpu_util::{bind_group_layouts, shader_module};
use super::pass::{Frame, Pass, PassError};
use super::targets::overlay_pipeline;
use super::view::Background;
use crate::diagnostic::{Diagnostic, Severity};
use crate::scene::assets::Image;
use crate::shader::Compiled;
use crate::shader::contract;
use crate::shader::passes::PassId;

mod trace;

pub struct SkyPass {
    pipeline: wgpu::RenderPipeline,
    pipeline_layout: wgpu::PipelineLayout,
    /// Group 0's layout (the debugger's pipeline binds it too).
    layout: wgpu::BindGroupLayout,
    bind_group: wgpu::BindGroup,
    /// What the device's limits changed (faces downscaled).
    pub warnings: Vec<Diagnostic>,
    /// The scene has a sky (otherwise the placeholder checker is bound, and never drawn).
    has_faces: bool,
    /// The cube the bind group holds (what the memory table counts).
    cube: wgpu::TextureView,
    /// The debugger's instrumented pipeline (`trace.rs`), dropped when the shader changes.
    traced: Option<trace::Traced>,
}

impl SkyPass {
    pub fn memory(&self, m: &mut super::memory::MemoryUse) {
        m.view(super::memory::MemoryKind::Sky, &self.cube);
    }

    /// `faces`: six square images in +X, −X, +Y, −Y, +Z, −Z order (the placeholder checker if none).
    pub fn new(
        gpu: &Gpu,
        shader: &Compiled,
        scene: &GpuScene,
        faces: Option<&[Arc<Image>; 6]>,
    ) -> Result<SkyPass, PassError> {
        let device = &gpu.device;
        let has_faces = faces.is_some();
        let Some(layout) = bind_group_layouts(device, &contract::SKY)
            .into_iter()
            .next()
        else {
            unreachable!("the sky contract has group 0")
        };
        let fallback;
        let faces = match faces {
            Some(f) => f,
            None => {
                fallback = std::array::from_fn(|_| Arc::new(Image::checker()));
                &fallback
            }
        };
        // Faces over the device's limit are downscaled (they are square and of one size: see
        // `scene::assets`).
        let max_side = device.limits().max_texture_dimension_2d;
        let fitted: Option<Vec<Image>> = faces.iter().map(|f| f.fit_within(max_side)).collect();
        let warnings = fitted
            .iter()
            .map(|fitted| {
                Diagnostic::file(
                    "sky",
                    Severity::Warning,
                    format!(
                        "sky faces of {0}×{0} are over this GPU's texture limit ({max_side}); downscaled to {1}×{1}",
                        faces[0].width, fitted[0].width
                    ),
                    vec![],
                )
            })
            .collect();
        let faces: Vec<&Image> = match &fitted {
            Some(f) => f.iter().collect(),
            None => faces.iter().map(|f| &**f).collect(),
        };
        let size = faces[0].width;
        let cube = gpu.create_texture(&wgpu::TextureDescriptor {
            label: Some("SkyPass::cube"),
            size: wgpu::Extent3d {
                width: size,
                height: size,
                depth_or_array_layers: 6,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        for (layer, face) in faces.iter().enumerate() {
            gpu.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &cube,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: 0,
                        y: 0,
                        z: layer as u32,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                &face.rgba,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4 * size),
                    rows_per_image: Some(size),
                },
                wgpu::Extent3d {
                    width: size,
                    height: size,
                    depth_or_array_layers: 1,
                },
            );
            // One face's staging copy at a time (4 MB for a 1024² face, not 24 MB for six):
            // submitted and waited for before the next is written.
            gpu.queue.submit([]);
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
        }
        let view = cube.create_view(&wgpu::TextureViewDescriptor {
            label: Some("SkyPass::cube_view"),
            dimension: Some(wgpu::TextureViewDimension::Cube),
            ..Default::default()
        });
        let sky_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("SkyPass::sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let bind_group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("SkyPass::bind_group"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: scene.frame_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&sky_sampler),
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("SkyPass::pipeline_layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = gpu
            .scoped(|_| Self::create_pipeline(gpu, &pipeline_layout, shader))
            .map_err(PassError::Refused)?;
        Ok(SkyPass {
            has_faces,
            cube: view,
            warnings,
            pipeline,
            pipeline_layout,
            layout,
            bind_group,
            traced: None,
        })
    }

    fn create_pipeline(
        gpu: &Gpu,
        layout: &wgpu::PipelineLayout,
        shader: &Compiled,
    ) -> wgpu::RenderPipeline {
        let module = shader_module(&gpu.device, "SkyPass::module", shader);
        overlay_pipeline(
            gpu,
            "SkyPass::pipeline",
            layout,
            &module,
            wgpu::PrimitiveTopology::TriangleList,
        )
    }
}

impl Pass for SkyPass {
    /// Swaps in a pipeline built from `shader` only if it builds cleanly (see `ScenePass::rebuild`).
    fn rebuild(&mut self, gpu: &Gpu, shader: &Compiled) -> Result<(), PassError> {
        self.pipeline = gpu
            .scoped(|_| Self::create_pipeline(gpu, &self.pipeline_layout, shader))
            .map_err(PassError::Refused)?;
        self.traced = None;
        Ok(())
    }

    fn id(&self) -> PassId {
        PassId::Sky
    }

    /// When the background is the sky and the scene has one.
    fn wanted(&self, frame: &Frame) -> bool {
        self.has_faces && frame.background == Background::Sky
    }

    fn record(&mut self, encoder: &mut wgpu::CommandEncoder, frame: &mut Frame) {
        let mut pass = frame.targets.overlay_pass(encoder, "SkyPass::record");
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
