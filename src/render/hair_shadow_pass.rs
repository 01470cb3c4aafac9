//! The hair shadow (`shaders/scene/hair_shadow.wgsl`), in the scene stage after the toon shading:
//! the objects whose material receives it are darkened where a caster's silhouette, offset toward
//! the light on the screen, covers them. It reads the frame's id target (object id, linear depth)
//! and each object's caster and receiver flags (`GpuScene::hair`), and multiplies into the lit
//! colour, so the outlines, sky and post passes drawn after it are untouched.

use super::context::Gpu;
use super::gpu_util::shader_module;
use super::pass::{Frame, Pass, PassError};
use super::scene_layouts::SceneLayouts;
use super::view::View;
use crate::shader::passes::PassId;
use crate::shader::{Library, compile};

pub struct HairShadowPass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    /// The bind group of the id target and the object flags it was made for (made again when
    /// either is replaced: a resize, a scene rebuild).
    bound: Option<(wgpu::TextureView, wgpu::Buffer, wgpu::BindGroup)>,
}

impl HairShadowPass {
    pub fn new(gpu: &Gpu, layouts: &SceneLayouts) -> Result<HairShadowPass, PassError> {
        let path = PassId::HairShadow.shader();
        let shader = compile(&Library::default(), path, None)
            .map_err(|d| PassError::Refused(format!("{path}: {}", d[0])))?;
        gpu.scoped(|device| {
            let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty,
                count: None,
            };
            let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("HairShadowPass::layout"),
                entries: &[
                    entry(
                        0,
                        wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Uint,
                            view_dimension: wgpu::TextureViewDimension::D2,
                            multisampled: false,
                        },
                    ),
                    entry(
                        1,
                        wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Storage { read_only: true },
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                    ),
                ],
            });
            let module = shader_module(device, "HairShadowPass::module", &shader);
            let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("HairShadowPass::pipeline_layout"),
                bind_group_layouts: &[Some(&layouts.frame), Some(&layout)],
                immediate_size: 0,
            });
            // colour × destination; the destination's alpha kept.
            let multiply = wgpu::BlendState {
                color: wgpu::BlendComponent {
                    src_factor: wgpu::BlendFactor::Dst,
                    dst_factor: wgpu::BlendFactor::Zero,
                    operation: wgpu::BlendOperation::Add,
                },
                alpha: wgpu::BlendComponent {
                    src_factor: wgpu::BlendFactor::Zero,
                    dst_factor: wgpu::BlendFactor::One,
                    operation: wgpu::BlendOperation::Add,
                },
            };
            let pipeline = gpu.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("HairShadowPass::pipeline"),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: gpu.color_format,
                        blend: Some(multiply),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            });
            HairShadowPass {
                pipeline,
                layout,
                bound: None,
            }
        })
        .map_err(PassError::Refused)
    }
}

impl Pass for HairShadowPass {
    fn id(&self) -> PassId {
        PassId::HairShadow
    }

    /// In the shaded views, when some material casts the shadow and some receives it.
    fn wanted(&self, frame: &Frame) -> bool {
        frame.scene.hair.is_some() && matches!(frame.view, View::Final | View::Lit)
    }

    fn record(&mut self, encoder: &mut wgpu::CommandEncoder, frame: &mut Frame) {
        let Some(hair) = &frame.scene.hair else {
            return;
        };
        let view = &frame.targets.id_view;
        let fresh =
            |b: &(wgpu::TextureView, wgpu::Buffer, wgpu::BindGroup)| b.0 == *view && b.1 == *hair;
        if !self.bound.as_ref().is_some_and(fresh) {
            let group = frame.gpu.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("HairShadowPass::bind_group"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: hair.as_entire_binding(),
                    },
                ],
            });
            self.bound = Some((view.clone(), hair.clone(), group));
        }
        let Some((_, _, group)) = &self.bound else {
            return;
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("HairShadowPass::record"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &frame.targets.color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &frame.scene.frame_bind_group, &[]);
        pass.set_bind_group(1, group, &[]);
        pass.draw(0..3, 0..1);
    }
}
