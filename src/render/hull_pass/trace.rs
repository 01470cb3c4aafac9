//! The debugger's draw of the inverted hulls (`crate::debug`): the hull shader's `fs_main`,
//! instrumented, over every outlined object's hull at one pixel (a scissor). Like the scene pass's
//! trace it draws without a depth attachment and records only the fragment at the depth the frame
//! kept there, which is a hull's only where a hull is what the frame shows. Its pipeline writes no
//! colour.

use super::*;
use crate::debug::{self, Instrumented, SourceMap};
use crate::render::trace_buffers::{TraceBuffers, TraceVertex, trace_pass, trace_pipeline};

pub(super) struct Traced {
    instrumented: Instrumented,
    map: SourceMap,
    pipeline: wgpu::RenderPipeline,
}

impl HullPass {
    /// The instrumented pipeline (the outline colour, not the `hull` view's), built on the first
    /// trace; the trace group's layout at group 3.
    pub(crate) fn ensure_traced(
        &mut self,
        gpu: &Gpu,
        buffers: &mut TraceBuffers,
        layouts: &SceneLayouts,
    ) -> Result<(), String> {
        if self.traced.is_some() {
            return Ok(());
        }
        let shader = &self.shader;
        let path = &shader.path;
        let map = SourceMap::new(shader, &Library::default(), &shader.module);
        let groups = (3, gpu.device.limits().max_bind_groups);
        let instrumented = debug::instrument_pass(shader, &map, &[("HEAT", 0.0)], groups, true)?;
        if instrumented.binding.group != 3 {
            return Err(format!("{path}: the trace buffer would not be in group 3"));
        }
        let trace_layout = buffers.layout(gpu, instrumented.binding.binding, true);
        let layout = (gpu.device).create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("HullPass::trace_layout"),
            bind_group_layouts: &[
                Some(&layouts.frame),
                Some(&layouts.material),
                Some(&layouts.object),
                Some(trace_layout),
            ],
            immediate_size: 0,
        });
        let hull_layout = wgpu::VertexBufferLayout {
            array_stride: 32,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &HULL_ATTRIBUTES,
        };
        let fragment = instrumented.module.clone();
        let pipeline = gpu
            .scoped(|device| {
                let vertex = shader_module(device, "HullPass::module", shader);
                let constants = [("HEAT", 0.0)];
                let vertex = TraceVertex {
                    module: &vertex,
                    constants: &constants,
                    buffers: &[Some(mesh_vertex_layout()), Some(hull_layout)],
                    // Meshes wind counter-clockwise seen from outside: the back faces, as drawn.
                    primitive: wgpu::PrimitiveState {
                        cull_mode: Some(wgpu::Face::Front),
                        ..Default::default()
                    },
                };
                trace_pipeline(gpu, "HullPass::trace", &layout, vertex, fragment)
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

    /// Draws the visible outlined objects' hulls at pixel (x, y) with the trace pipeline over
    /// `targets` (nothing is written to them).
    pub(crate) fn record_trace(
        &self,
        (encoder, targets, scene, visible): (
            &mut wgpu::CommandEncoder,
            &Targets,
            &GpuScene,
            &[bool],
        ),
        trace_group: &wgpu::BindGroup,
        (x, y): (u32, u32),
    ) {
        let Some(traced) = &self.traced else { return };
        let mut pass = trace_pass(encoder, "HullPass::trace", &targets.color_view, [x, y]);
        pass.set_pipeline(&traced.pipeline);
        pass.set_bind_group(3, trace_group, &[]);
        draw_hulls(&mut pass, scene, visible);
    }
}
