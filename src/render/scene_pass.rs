//! The scene pass (`shaders/scene/toon.wgsl`): draws every visible object with the reference's
//! ramp lighting into the colour and normal targets, with depth. Owns the pipeline and the three
//! bind group layouts (frame, material, object) that `GpuScene` builds its bind groups against.

use super::context::Gpu;
use super::gpu_scene::GpuScene;
use super::gpu_util::{bind_group_layouts, mesh_vertex_layout, shader_module};
use super::pass::{Frame, Pass};
use super::renderer::PassError;
use super::targets::{COLOR_FORMAT, DEPTH_FORMAT, ID_FORMAT, NORMAL_FORMAT, Targets};
use super::uniforms::OBJECT_STRIDE;
use crate::shader::Compiled;
use crate::shader::contract;
use crate::shader::passes::Stage;

pub struct ScenePass {
    pub frame_layout: wgpu::BindGroupLayout,
    pub material_layout: wgpu::BindGroupLayout,
    pub object_layout: wgpu::BindGroupLayout,
    layout: wgpu::PipelineLayout,
    pipelines: Pipelines,
}

/// Built together from one shader; replaced together only when both built cleanly.
struct Pipelines {
    /// Shades each pixel once: depth was laid down by `depth_only`, this pass tests Equal.
    shade: wgpu::RenderPipeline,
    depth_only: wgpu::RenderPipeline,
}

impl ScenePass {
    /// Builds the layouts and the pipelines; fails (with wgpu's message) if the shader does.
    pub fn new(gpu: &Gpu, shader: &Compiled) -> Result<ScenePass, PassError> {
        let device = &gpu.device;
        // The same layouts `toonbox check` builds its pipelines with: one builder, one contract.
        let mut layouts = bind_group_layouts(device, &contract::SCENE).into_iter();
        let (Some(frame_layout), Some(material_layout), Some(object_layout)) =
            (layouts.next(), layouts.next(), layouts.next())
        else {
            unreachable!("the scene contract has groups 0, 1 and 2")
        };
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("ScenePass::layout"),
            bind_group_layouts: &[
                Some(&frame_layout),
                Some(&material_layout),
                Some(&object_layout),
            ],
            immediate_size: 0,
        });
        let pipelines = Self::build(gpu, &layout, shader)?;
        Ok(ScenePass {
            frame_layout,
            material_layout,
            object_layout,
            layout,
            pipelines,
        })
    }

    /// Swaps in pipelines built from `shader` — only if they build without any wgpu error; otherwise
    /// the last good pipelines keep drawing and the error comes back.
    pub fn rebuild(&mut self, gpu: &Gpu, shader: &Compiled) -> Result<(), PassError> {
        self.pipelines = Self::build(gpu, &self.layout, shader)?;
        Ok(())
    }

    fn build(
        gpu: &Gpu,
        layout: &wgpu::PipelineLayout,
        shader: &Compiled,
    ) -> Result<Pipelines, PassError> {
        gpu.scoped(|_| Self::create_pipelines(gpu, layout, shader))
            .map_err(PassError::Refused)
    }

    fn create_pipelines(gpu: &Gpu, layout: &wgpu::PipelineLayout, shader: &Compiled) -> Pipelines {
        let module = shader_module(&gpu.device, "ScenePass::module", shader);
        let vertex_layout = mesh_vertex_layout();
        let make = |label, color: bool, compare, write| {
            let targets = [
                Some(wgpu::ColorTargetState::from(COLOR_FORMAT)),
                Some(wgpu::ColorTargetState::from(NORMAL_FORMAT)),
                Some(wgpu::ColorTargetState::from(ID_FORMAT)),
            ];
            gpu.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(vertex_layout.clone())],
                },
                // No culling: open meshes (a teapot's rim, suzanne's eyes) show their insides,
                // lit with the flipped normal.
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(write),
                    depth_compare: Some(compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: color.then(|| wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        Pipelines {
            shade: make(
                "ScenePass::shade",
                true,
                wgpu::CompareFunction::Equal,
                false,
            ),
            depth_only: make(
                "ScenePass::depth_only",
                false,
                wgpu::CompareFunction::Less,
                true,
            ),
        }
    }

    /// Draws the visible objects (`visible[i]` for object i) in two passes: a depth pre-pass, then
    /// the shading pass with an Equal depth test, so each pixel runs the toon shader once whatever
    /// the overdraw (fragment work dominates on software rasterisers). `depth_only` stops after the
    /// first pass: the benchmark's floor.
    pub fn record_objects(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &GpuScene,
        clear: wgpu::Color,
        visible: &[bool],
        depth_only: bool,
    ) {
        let depth = |load| {
            Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load,
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            })
        };
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ScenePass::depth_prepass"),
                color_attachments: &[],
                depth_stencil_attachment: depth(wgpu::LoadOp::Clear(1.0)),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.draw_objects(&mut pass, &self.pipelines.depth_only, scene, visible);
        }
        if depth_only {
            return;
        }
        let attachment = |view, clear| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("ScenePass::shade"),
            color_attachments: &[
                attachment(&targets.color_view, clear),
                attachment(&targets.normal_view, wgpu::Color::TRANSPARENT),
                attachment(&targets.id_view, wgpu::Color::TRANSPARENT),
            ],
            depth_stencil_attachment: depth(wgpu::LoadOp::Load),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        self.draw_objects(&mut pass, &self.pipelines.shade, scene, visible);
    }

    fn draw_objects(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        pipeline: &wgpu::RenderPipeline,
        scene: &GpuScene,
        visible: &[bool],
    ) {
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &scene.frame_bind_group, &[]);
        for (i, object) in scene.objects.iter().enumerate() {
            if !visible.get(i).copied().unwrap_or(false) {
                continue;
            }
            let mesh = &scene.meshes[object.mesh];
            pass.set_bind_group(1, &scene.materials[object.material].bind_group, &[]);
            pass.set_bind_group(
                2,
                &scene.object_bind_group,
                &[(i as u64 * OBJECT_STRIDE) as u32],
            );
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.index_count, 0, 0..1);
        }
    }
}

impl Pass for ScenePass {
    fn stage(&self) -> Stage {
        Stage::Scene
    }

    fn wanted(&self, _: &Frame) -> bool {
        true
    }

    fn record(&self, encoder: &mut wgpu::CommandEncoder, frame: &Frame) {
        let (targets, scene) = (frame.targets, frame.scene);
        self.record_objects(encoder, targets, scene, frame.clear, frame.visible, false);
    }
}
