//! The debugger's draw of the sky (`crate::debug`): the sky shader's `fs_main`, instrumented, as
//! a full-screen triangle at one pixel (a scissor), with the sky's own bind group. The sky draws
//! only where no object is (the caller checks), so no depth test is needed; the pipeline writes no
//! colour, and is dropped with the sky's when its shader changes.

use super::*;
use crate::debug::{self, Instrumented, SourceMap};
use crate::render::trace_buffers::{TraceBuffers, TraceVertex, trace_pass, trace_pipeline};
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
        let groups = (1, gpu.device.limits().max_bind_groups);
        let instrumented = debug::instrument_pass(shader, &map, &[], groups, false)?;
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
                let vertex = TraceVertex {
                    module: &vertex,
                    constants: &[],
                    buffers: &[],
                    primitive: Default::default(),
                };
                trace_pipeline(gpu, "SkyPass::trace", &layout, vertex, fragment)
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
        let mut pass = trace_pass(encoder, "SkyPass::trace", color, [x, y]);
        pass.set_pipeline(&traced.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_bind_group(traced.instrumented.binding.group, trace_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
