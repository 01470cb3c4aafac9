//! The debugger's draw of the sky (`crate::debug`): the sky shader's `fs_main`, instrumented, as
//! a full-screen triangle at one pixel (a scissor), with the sky's own bind group. The sky draws
//! only where no object is (the caller checks), so no depth test is needed; the pipeline writes no
//! colour, and is dropped with the sky's when its shader changes.

use super::*;
use crate::debug::{self, Instrumented, SourceMap};
use crate::render::trace_buffers::TraceBuffers;
use crate::shader::Library;

pub(super) struct Traced {
    instrumented: Instrumented,
    map: SourceMap,
    pipeline: wgpu::RenderPipeline,
}

impl SkyPass {
    /// Whether the frame draws the sky at all (the background is the sky and the scene has one).
    pub(crate) fn draws(&self, background: Background) -> bool {
        self.has_faces && background == Background::Sky
    }

    /// The instrumented pipeline of `shader` (the sky's, now drawing), built on the first trace.
    pub(crate) fn ensure_traced(
        &mut self,
        gpu: &Gpu,
        buffers: &mut TraceBuffers,
        library: &Library,
        shader: &Compiled,
    ) -> Result<(), String> {
        if self.traced.is_some() {
            return Ok(());
        }
        let path = &shader.path;
        let map = SourceMap::new(shader, library, &shader.module);
        let (module, info) = debug::specialize(&shader.module, &shader.info, "fs_main", &[])
            .map_err(|e| format!("{path}: {e}"))?;
        let max_groups = gpu.device.limits().max_bind_groups;
        let file_of = |name: Option<&str>| map.file_of(name);
        let instrumented =
            debug::instrument(&module, &info, "fs_main", (1, max_groups), false, &file_of)
                .map_err(|e| format!("{path}: {e}"))?;
        let trace_layout = buffers.layout(gpu, instrumented.binding.binding, false);
        let layout = (gpu.device).create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("SkyPass::trace_layout"),
            bind_group_layouts: &[Some(&self.layout), Some(trace_layout)],
            immediate_size: 0,
        });
        let fragment = instrumented.module.clone();
        let pipeline = gpu
            .scoped(|device| {
                let vertex = shader_module(device, "SkyPass::module", shader);
                let fragment = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("SkyPass::traced"),
                    source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(fragment)),
                });
                gpu.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some("SkyPass::trace"),
                    layout: Some(&layout),
                    vertex: wgpu::VertexState {
                        module: &vertex,
                        entry_point: Some("vs_main"),
                        compilation_options: Default::default(),
                        buffers: &[],
                    },
                    primitive: Default::default(),
                    depth_stencil: None,
                    multisample: Default::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &fragment,
                        entry_point: Some("fs_main"),
                        compilation_options: Default::default(),
                        targets: &[Some(wgpu::ColorTargetState {
                            format: gpu.color_format,
                            blend: None,
                            write_mask: wgpu::ColorWrites::empty(),
                        })],
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            })
            .map_err(|e| format!("{path}: the GPU refused the instrumented shader: {e}"))?;
        self.traced = Some(Traced {
            instrumented,
            map,
            pipeline,
        });
        Ok(())
    }

    /// The instrumented shader and its source map (after `ensure_traced`).
    pub(crate) fn traced(&self) -> Option<(&Instrumented, &SourceMap)> {
        (self.traced.as_ref()).map(|t| (&t.instrumented, &t.map))
    }

    /// Draws the sky at pixel (x, y) with the trace pipeline over `color` (nothing is written).
    pub(crate) fn record_trace(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
        trace_group: &wgpu::BindGroup,
        (x, y): (u32, u32),
    ) {
        let Some(traced) = &self.traced else { return };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("SkyPass::trace"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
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
        pass.set_scissor_rect(x, y, 1, 1);
        pass.set_pipeline(&traced.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_bind_group(traced.instrumented.binding.group, trace_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
