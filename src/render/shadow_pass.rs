//! Cast shadows (`shaders/scene/shadow.wgsl`): each shadowed light's casters drawn depth-only into
//! slices of one depth texture array, which the scene pass reads with a comparison sampler. The
//! shadow term then scales the light's ramp coordinates (see `toon.wgsl`), so a shadowed pixel
//! takes the ramp's first band rather than a darkened copy of the lit one.
//!
//! `ShadowMaps` (`shadow_maps.rs`) is the scene's side (the array, the slices fitted by `shadow_fit`, the uniform the
//! scene shader reads), built with the `GpuScene`; `ShadowPass` is the pipeline that fills it. The
//! maps depend on the lights and the objects only: the renderer draws them once per scene build
//! and keeps them while the camera, the time, the ramps or the post chain change.

use super::context::Gpu;
use super::gpu_scene::GpuScene;
use super::gpu_util::{depth_attachment, mesh_vertex_layout, shader_module, uniform};
use super::pass::{Frame, Pass, PassError};
use super::shadow_maps::{SHADOW_FORMAT, SLICE_STRIDE};
use super::uniforms::{MAX_SHADOW_SLICES, OBJECT_STRIDE};
use crate::shader::passes::PassId;
use crate::shader::{Library, compile};

/// The depth-only pipeline that draws casters into the slices.
pub struct ShadowPass {
    pipeline: wgpu::RenderPipeline,
    slice_buffer: wgpu::Buffer,
    slice_bind_group: wgpu::BindGroup,
}

impl ShadowPass {
    /// Builds the pipeline against the scene pass's object layout (the same per-object buffer).
    pub fn new(gpu: &Gpu, object_layout: &wgpu::BindGroupLayout) -> Result<ShadowPass, PassError> {
        gpu.scoped(|_| Self::create(gpu, object_layout))
            .map_err(PassError::Refused)
            .and_then(|inner| inner)
    }

    fn create(gpu: &Gpu, object_layout: &wgpu::BindGroupLayout) -> Result<ShadowPass, PassError> {
        let device = &gpu.device;
        let path = PassId::Shadow.shader();
        let shader = compile(&Library::default(), path, None)
            .map_err(|d| PassError::Refused(format!("{path}: {}", d[0])))?;
        let slice_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ShadowPass::slice_layout"),
            entries: &[uniform(0, wgpu::ShaderStages::VERTEX, true)],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("ShadowPass::layout"),
            bind_group_layouts: &[Some(&slice_layout), Some(object_layout)],
            immediate_size: 0,
        });
        let module = shader_module(device, "ShadowPass::module", &shader);
        let pipeline = gpu.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("ShadowPass::pipeline"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(mesh_vertex_layout())],
            },
            // Both sides cast: open meshes and single-sided planes shadow too.
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: SHADOW_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                // Slope-scaled: surfaces grazing the light push their depth back, against acne.
                bias: wgpu::DepthBiasState {
                    constant: 0,
                    slope_scale: 1.5,
                    clamp: 0.0,
                },
            }),
            multisample: Default::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        });
        let slice_buffer = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ShadowPass::slices"),
            size: SLICE_STRIDE * MAX_SHADOW_SLICES as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let slice_bind_group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ShadowPass::slice_bind_group"),
            layout: &slice_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &slice_buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(64),
                }),
            }],
        });
        Ok(ShadowPass {
            pipeline,
            slice_buffer,
            slice_bind_group,
        })
    }

    /// Draws every slice of `scene`'s maps: one depth-only pass per slice, its casters only.
    pub fn record_maps(&self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, scene: &GpuScene) {
        let maps = &scene.shadow_maps;
        let mut matrices = vec![0u8; SLICE_STRIDE as usize * maps.slices.len()];
        for (i, slice) in maps.slices.iter().enumerate() {
            let at = i * SLICE_STRIDE as usize;
            matrices[at..at + 64]
                .copy_from_slice(bytemuck::cast_slice(&slice.view_proj.to_cols_array()));
        }
        if !matrices.is_empty() {
            gpu.queue.write_buffer(&self.slice_buffer, 0, &matrices);
        }
        // One pass per layer (one clear), each of its tiles drawn in its own viewport.
        for (layer, view) in maps.layer_views.iter().enumerate() {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ShadowPass::layer"),
                color_attachments: &[],
                depth_stencil_attachment: depth_attachment(view, wgpu::LoadOp::Clear(1.0)),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            let in_layer =
                (maps.slices.iter().enumerate()).filter(|(_, s)| s.layer == layer as u32);
            for (i, slice) in in_layer {
                let (x, y, res) = (slice.origin.0, slice.origin.1, slice.resolution);
                pass.set_viewport(x as f32, y as f32, res as f32, res as f32, 0.0, 1.0);
                pass.set_scissor_rect(x, y, res, res);
                let offset = (i as u64 * SLICE_STRIDE) as u32;
                pass.set_bind_group(0, &self.slice_bind_group, &[offset]);
                for &o in &slice.casters {
                    let object_offset = (o as u64 * OBJECT_STRIDE) as u32;
                    pass.set_bind_group(1, &scene.object_bind_group, &[object_offset]);
                    scene.meshes[scene.objects[o].mesh].draw(&mut pass);
                }
            }
        }
    }
}

impl Pass for ShadowPass {
    fn id(&self) -> PassId {
        PassId::Shadow
    }

    fn wanted(&self, frame: &Frame) -> bool {
        frame.shadow_maps_due && frame.scene.shadow_maps.any()
    }

    fn record(&mut self, encoder: &mut wgpu::CommandEncoder, frame: &mut Frame) {
        self.record_maps(frame.gpu, encoder, frame.scene);
    }
}
