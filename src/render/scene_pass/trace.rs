//! The debugger's draw of the scene pass (`crate::debug`): the toon shader's `fs_main`,
//! specialised to the variant of the object the frame shows at the pixel and instrumented, over
//! that object alone, at one pixel (a scissor). Like the inspector's probe it draws without a
//! depth attachment (a shader that writes a buffer runs even where a depth test fails), and only
//! the fragment at the depth the frame kept there records. Its pipelines write no colour; they
//! are dropped with the rest when the shader changes, so a second trace builds nothing.

use super::*;
use crate::debug::{self, Instrumented, SourceMap};
use crate::render::trace_buffers::TraceBuffers;
use crate::shader::Library;

/// The instrumented shader by variant, with its pipeline, and the source map they share.
pub(super) struct Traced {
    map: SourceMap,
    variants: BTreeMap<Variant, (Instrumented, wgpu::RenderPipeline)>,
}

impl ScenePass {
    /// The trace pipeline of `variant` (built on its first trace since the shader was built).
    pub(crate) fn ensure_traced(
        &mut self,
        gpu: &Gpu,
        buffers: &mut TraceBuffers,
        library: &Library,
        variant: Variant,
    ) -> Result<(), String> {
        let shader = &self.shader;
        let path = shader.path.clone();
        let traced = (self.pipelines.traced).get_or_insert_with(|| Traced {
            map: SourceMap::new(shader, library, &shader.module),
            variants: BTreeMap::new(),
        });
        if traced.variants.contains_key(&variant) {
            return Ok(());
        }
        let failed = |e: String| format!("{path}: {e}");
        let constants = variant.constants(shader);
        let groups = (3, gpu.device.limits().max_bind_groups);
        let instrumented = debug::instrument_pass(shader, &traced.map, &constants, groups, true)?;
        let binding = instrumented.binding;
        if binding.group != 3 {
            return Err(failed(format!(
                "the trace buffer would be in group {}, but the scene pass binds groups 0 to 2",
                binding.group
            )));
        }
        let fragment = Compiled {
            module: instrumented.module.clone(),
            info: instrumented.info.clone(),
            ..shader.clone()
        };
        let trace_layout = buffers.layout(gpu, binding.binding, true);
        let layout = gpu
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("ScenePass::trace_layout"),
                bind_group_layouts: &[
                    Some(&self.layouts.frame),
                    Some(&self.layouts.material),
                    Some(&self.layouts.object),
                    Some(trace_layout),
                ],
                immediate_size: 0,
            });
        let pipeline = gpu
            .scoped(|_| {
                let (v, purpose) = (Some(variant), Purpose::Trace);
                Self::create_pipeline_for(gpu, &layout, shader, v, purpose, Some(&fragment))
            })
            .map_err(|e| failed(format!("the GPU refused the instrumented shader: {e}")))?;
        traced.variants.insert(variant, (instrumented, pipeline));
        Ok(())
    }

    /// The instrumented shader of `variant` and the source map (after `ensure_traced`).
    pub(crate) fn traced(&self, variant: Variant) -> Option<(&Instrumented, &SourceMap)> {
        let traced = self.pipelines.traced.as_ref()?;
        let (instrumented, _) = traced.variants.get(&variant)?;
        Some((instrumented, &traced.map))
    }

    /// Draws object `object` at pixel (x, y) with the trace pipeline of `variant`, its group 3
    /// the trace buffer, over `targets` (nothing is written to them).
    pub(crate) fn record_trace(
        &self,
        (encoder, targets, scene): (&mut wgpu::CommandEncoder, &Targets, &GpuScene),
        (object, variant): (usize, Variant),
        trace_group: &wgpu::BindGroup,
        (x, y): (u32, u32),
    ) {
        let Some((_, pipeline)) =
            (self.pipelines.traced.as_ref()).and_then(|t| t.variants.get(&variant))
        else {
            return;
        };
        let mut pass = Self::colour_pass(encoder, "ScenePass::trace", targets, None, None);
        pass.set_bind_group(3, trace_group, &[]);
        pass.set_scissor_rect(x, y, 1, 1);
        let only: Vec<bool> = (0..scene.objects.len()).map(|i| i == object).collect();
        self.draw_objects(&mut pass, |_| Some(pipeline), scene, &only);
    }
}
