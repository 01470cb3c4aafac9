//! The debugger on the renderer: draws the frame as the editor shows it (the final view), then
//! traces one pass of it at a pixel (`crate::debug`). A post node is traced over the chain's own
//! outputs; the frame drawn is the frame without the debugger, untouched by the trace.

use super::renderer::Renderer;
use super::view::View;
use crate::debug::Trace;
use crate::scene::Camera;
use crate::shader::Library;

/// Which pass of the frame to trace.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TracedPass {
    /// A node of the post chain, by its index in the chain.
    Post(usize),
}

impl Renderer {
    /// Draws the final view from `camera` and traces `pass` at `pixel` (from the top left).
    /// `library` reads the pass's imports (to place their lines).
    pub fn trace(
        &mut self,
        camera: &Camera,
        library: &Library,
        pass: &TracedPass,
        pixel: [u32; 2],
    ) -> Result<Trace, String> {
        let (view, solo) = (self.settings.view, self.solo.take());
        self.settings.view = View::Final;
        self.render(camera);
        self.gpu.wait();
        let drawing = super::pass::Drawing {
            gpu: &self.gpu,
            targets: &self.targets,
            scene: &self.scene,
        };
        let traced = match pass {
            TracedPass::Post(node) => self.post.trace(drawing, library, *node, pixel),
        };
        self.settings.view = view;
        self.solo = solo;
        traced
    }
}
