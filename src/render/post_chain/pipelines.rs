//! The chain's pipeline cache: one pipeline per post shader (by path), built from a shader
//! compiled here or on a live-reload worker, with the parameters and frame buffers reflected
//! from it. Swapped in only when it builds.

use super::*;

impl PostChain {
    pub(super) fn build(&self, gpu: &Gpu, shader: Compiled) -> Result<Built, Vec<Diagnostic>> {
        let params = reflect::reflect(&shader)?;
        let reads = shader.reads(&POST);
        let pipeline = gpu
            .scoped(|device| {
                let module = shader_module(device, "PostChain::module", &shader);
                let stages = (&self.vertex, &module, "fs_main");
                let layout = &self.pipeline_layout;
                screen_pipeline(
                    gpu,
                    "PostChain::pipeline",
                    layout,
                    stages,
                    gpu.color_format,
                    &[],
                )
            })
            .map_err(|e| {
                vec![Diagnostic::file(
                    &shader.path,
                    Severity::Error,
                    format!("the GPU refused the shader: {e}"),
                    vec![],
                )]
            })?;
        Ok(Built {
            pipeline,
            params,
            reads,
            shader,
            generation: 0,
        })
    }

    /// Builds a post shader compiled elsewhere (live reload compiles off the UI thread) and swaps
    /// it in; the last good pipeline stays when it fails.
    pub fn install(
        &mut self,
        gpu: &Gpu,
        path: &str,
        compiled: Compiled,
    ) -> Result<(), Vec<Diagnostic>> {
        let mut built = self.build(gpu, compiled)?;
        self.builds += 1;
        built.generation = self.builds;
        self.built.insert(path.to_string(), built);
        Ok(())
    }
}
