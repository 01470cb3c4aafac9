//! The present pass (`shaders/scene/present.wgsl`): a full-screen copy of a texture into a target.
//! The editor uses the sRGB-encoding variant to hand egui an `Rgba8Unorm` copy of the frame (GL has
//! no view formats, so the sRGB target can't simply be viewed as linear); the benchmark uses the
//! plain copy as its fullscreen floor.

use super::gpu_util::{bind_group_layouts, color_pass, shader_module};
use crate::shader::contract;

pub struct PresentPass {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
    sampler: wgpu::Sampler,
    /// The bind group of the last source copied (the editor copies the same few textures every
    /// frame: none is made again).
    group: Option<(wgpu::TextureView, wgpu::BindGroup)>,
}

impl PresentPass {
    /// `encode_srgb`: write sRGB-encoded values (for a linear 8-bit target egui will show).
    /// Uses the built-in `shaders/scene/present.wgsl` (tested to compile; not user-replaceable).
    pub fn new(
        device: &wgpu::Device,
        target: wgpu::TextureFormat,
        encode_srgb: bool,
    ) -> PresentPass {
        let compiled = crate::shader::fullscreen_vertex();
        let module = shader_module(device, "PresentPass::module", &compiled);
        let Some(layout) = bind_group_layouts(device, &contract::PRESENT)
            .into_iter()
            .next()
        else {
            unreachable!("the present contract has group 0")
        };
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("PresentPass::pipeline_layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("PresentPass::pipeline"),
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
                entry_point: Some(if encode_srgb {
                    "fs_encode_srgb"
                } else {
                    "fs_copy"
                }),
                compilation_options: Default::default(),
                targets: &[Some(target.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("PresentPass::sampler"),
            ..Default::default()
        });
        PresentPass {
            layout,
            pipeline,
            sampler,
            group: None,
        }
    }

    pub fn record(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        source: &wgpu::TextureView,
        target: &wgpu::TextureView,
    ) {
        if self.group.as_ref().is_none_or(|(view, _)| view != source) {
            let group = self.bind_group(device, source);
            self.group = Some((source.clone(), group));
        }
        let Some((_, bind_group)) = &self.group else {
            unreachable!("set above")
        };
        let mut pass = color_pass(encoder, "PresentPass::record", target, wgpu::Color::BLACK);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.draw(0..3, 0..1);
    }

    fn bind_group(&self, device: &wgpu::Device, source: &wgpu::TextureView) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("PresentPass::bind_group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(source),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        })
    }
}
