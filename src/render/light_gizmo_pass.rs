//! Light gizmos (`shaders/debug/light_gizmos.wgsl`): where the point and spot lights are, drawn
//! over the frame as flat markers in each light's colour when `RenderSettings::gizmos` is on (the
//! editor's "light gizmos" switch), so a light placed inside a castle wall can still be found. The
//! pass reads only the scene's frame group (camera and lights): it holds no scene data and
//! survives every scene rebuild.

use super::context::Gpu;
use super::gpu_util::shader_module;
use super::pass::{Frame, Pass, PassError};
use super::scene_layouts::SceneLayouts;
use super::targets::overlay_pipeline;
use crate::shader::passes::PassId;
use crate::shader::{Library, compile};

pub struct LightGizmoPass {
    pipeline: wgpu::RenderPipeline,
}

impl LightGizmoPass {
    pub fn new(gpu: &Gpu, layouts: &SceneLayouts) -> Result<LightGizmoPass, PassError> {
        let path = PassId::LightGizmos.shader();
        let shader = compile(&Library::default(), path, None)
            .map_err(|d| PassError::Refused(format!("{path}: {}", d[0])))?;
        gpu.scoped(|device| {
            let module = shader_module(device, "LightGizmoPass::module", &shader);
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("LightGizmoPass::layout"),
                bind_group_layouts: &[Some(&layouts.frame)],
                immediate_size: 0,
            });
            let list = wgpu::PrimitiveTopology::TriangleList;
            let pipeline =
                overlay_pipeline(gpu, "LightGizmoPass::pipeline", &layout, &module, list);
            LightGizmoPass { pipeline }
        })
        .map_err(PassError::Refused)
    }
}

impl Pass for LightGizmoPass {
    fn id(&self) -> PassId {
        PassId::LightGizmos
    }

    /// When the gizmos are switched on and the scene has a point or spot light.
    fn wanted(&self, frame: &Frame) -> bool {
        let [_, points, spots] = frame.scene.light_counts;
        frame.gizmos && points + spots > 0
    }

    fn record(&mut self, encoder: &mut wgpu::CommandEncoder, frame: &mut Frame) {
        let [_, points, spots] = frame.scene.light_counts;
        let mut pass = frame
            .targets
            .overlay_pass(encoder, "LightGizmoPass::record");
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &frame.scene.frame_bind_group, &[]);
        pass.draw(0..6, 0..points + spots);
    }
}
