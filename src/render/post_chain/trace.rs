//! The debugger's draw of one chain node (`crate::debug`): the node's instrumented shader with
//! the node's own bind groups, over the frame the chain last drew, at one pixel (a scissor), its
//! trace buffer read back. The pipeline writes no colour, so the chain's outputs stay as drawn;
//! it is kept until the node's shader is rebuilt, so a second trace builds nothing.

use super::*;
use crate::debug::{self, Instrumented, SourceMap};
use crate::render::trace_buffers::{
    TraceBuffers, TraceVertex, read_texel, trace_pass, trace_pipeline,
};

/// A node's instrumented pipeline, for the build of its shader it was made from.
pub(super) struct Traced {
    generation: usize,
    instrumented: Instrumented,
    map: SourceMap,
    pipeline: wgpu::RenderPipeline,
}

impl PostChain {
    /// Traces node `node` at `pixel` over the frame the chain last drew (`at`): the node must be
    /// enabled and built. `library` reads the shader's imports again (to place their lines).
    pub fn trace(
        &mut self,
        at: Drawing<'_>,
        buffers: &mut TraceBuffers,
        library: &Library,
        node: usize,
        pixel: [u32; 2],
    ) -> Result<debug::Trace, String> {
        let Some(entry) = self.nodes.get(node) else {
            return Err(format!("the chain has no node {node}"));
        };
        let path = entry.shader.clone();
        if !entry.enabled {
            return Err(format!("{path} is disabled in the chain: it drew nothing"));
        }
        let runnable = self.runnable(false);
        let Some(position) = runnable.iter().position(|&n| n == node) else {
            return Err(format!("{path} has no working build: it drew nothing"));
        };
        self.ensure_outputs(at);
        self.ensure_traced(at.gpu, buffers, library, &path)?;
        let previous = match position.checked_sub(1) {
            Some(before) => Input::Ping(before),
            None => Input::Scene,
        };
        let frame_group = (self.frame_group(at, previous, self.reads_flood(node))).clone();
        let Some(traced) = self.traced.get(&path) else {
            return Err("the trace pipeline was not built".into());
        };
        buffers.reset(at.gpu, pixel);
        let binding = traced.instrumented.binding;
        let trace_group = buffers.group(at.gpu, binding.binding, None);
        let mut encoder = (at.gpu.device).create_command_encoder(&Default::default());
        {
            let into = &self.outputs[position].1;
            let mut pass = trace_pass(&mut encoder, "PostChain::trace", into, pixel);
            pass.set_pipeline(&traced.pipeline);
            pass.set_bind_group(0, &frame_group, &[]);
            pass.set_bind_group(1, &self.nodes[node].params_group, &[]);
            pass.set_bind_group(binding.group, &trace_group, &[]);
            pass.draw(0..3, 0..1);
        }
        let words = buffers.read(at.gpu, encoder)?;
        let name = match self.nodes.iter().filter(|n| n.shader == path).count() {
            1 => path.clone(),
            _ => {
                let k = self.nodes[..node]
                    .iter()
                    .filter(|n| n.shader == path)
                    .count();
                format!("{path}#{k}")
            }
        };
        let mut trace = debug::decode(&traced.instrumented, &traced.map, &words, &name, pixel);
        trace.rendered = Some(read_texel(at.gpu, &self.outputs[position].0, pixel)?);
        Ok(trace)
    }

    /// The instrumented pipeline of `path`'s current build, made when there is none for it.
    fn ensure_traced(
        &mut self,
        gpu: &Gpu,
        buffers: &mut TraceBuffers,
        library: &Library,
        path: &str,
    ) -> Result<(), String> {
        let Some(built) = self.built.get(path) else {
            return Err(format!("{path} has no working build"));
        };
        if self
            .traced
            .get(path)
            .is_some_and(|t| t.generation == built.generation)
        {
            return Ok(());
        }
        let shader = &built.shader;
        let max_groups = gpu.device.limits().max_bind_groups;
        let map = SourceMap::new(shader, library, &shader.module);
        let groups = (2, max_groups);
        let instrumented = debug::instrument_pass(shader, &map, &[], groups, false)?;
        let group = instrumented.binding.group as usize;
        let empty = (gpu.device).create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("PostChain::trace_empty"),
            entries: &[],
        });
        let mut layouts: Vec<Option<&wgpu::BindGroupLayout>> =
            vec![Some(&self.frame_layout), Some(&self.params_layout)];
        while layouts.len() < group {
            layouts.push(Some(&empty));
        }
        layouts.truncate(group);
        let trace_layout = buffers.layout(gpu, instrumented.binding.binding, false);
        layouts.push(Some(trace_layout));
        let vertex = &self.vertex;
        let module = instrumented.module.clone();
        let pipeline = gpu
            .scoped(|device| {
                let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some("PostChain::trace_layout"),
                    bind_group_layouts: &layouts,
                    immediate_size: 0,
                });
                let vertex = TraceVertex {
                    module: vertex,
                    constants: &[],
                    buffers: &[],
                    primitive: Default::default(),
                };
                trace_pipeline(gpu, "PostChain::trace", &layout, vertex, module)
            })
            .map_err(|e| format!("{path}: the GPU refused the instrumented shader: {e}"))?;
        let generation = built.generation;
        self.traced.insert(
            path.to_string(),
            Traced {
                generation,
                instrumented,
                map,
                pipeline,
            },
        );
        Ok(())
    }
}
