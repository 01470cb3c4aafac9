//! Inverted-hull outlines (`shaders/scene/hull.wgsl`): after the scene pass, each object whose
//! material has an `outline` is drawn again with only its back faces, pushed out along its welded
//! smooth normals (`GpuMesh::hull`) and filled with the outline colour. The shell shows only where
//! it sticks out past the object (the scene's depth hides the rest), which is a line as wide as
//! the push: the classic console-game outline, with a width per material and per vertex.

use super::context::Gpu;
use super::gpu_scene::GpuScene;
use super::gpu_util::{depth_attachment, mesh_vertex_layout, shader_module};
use super::pass::{Frame, Pass, PassError};
use super::scene_layouts::SceneLayouts;
use super::targets::{DEPTH_FORMAT, Targets};
use super::uniforms::OBJECT_STRIDE;
use super::view::View;
use crate::shader::passes::PassId;
use crate::shader::{Compiled, Library, compile};

/// `GpuMesh::hull`: smooth normal (location 4) and vertex colour (location 5).
const HULL_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![4 => Float32x4, 5 => Float32x4];

mod trace;

pub struct HullPass {
    /// Draws the outline colour.
    outline: wgpu::RenderPipeline,
    /// The `hull` view: false colour by the width's scale.
    heat: wgpu::RenderPipeline,
    /// The shader both are built from (the debugger instruments it).
    shader: Compiled,
    /// The debugger's instrumented pipeline (`trace.rs`), built on the first trace.
    traced: Option<trace::Traced>,
}

impl HullPass {
    /// Builds both pipelines against the scene pass's layouts; fails with wgpu's message.
    pub fn new(gpu: &Gpu, layouts: &SceneLayouts) -> Result<HullPass, PassError> {
        gpu.scoped(|_| Self::create(gpu, layouts))
            .map_err(PassError::Refused)
            .and_then(|built| built)
    }

    fn create(gpu: &Gpu, layouts: &SceneLayouts) -> Result<HullPass, PassError> {
        let path = PassId::Hull.shader();
        let shader = compile(&Library::default(), path, None)
            .map_err(|d| PassError::Refused(format!("{path}: {}", d[0])))?;
        let module = shader_module(&gpu.device, "HullPass::module", &shader);
        let layout = gpu
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("HullPass::layout"),
                bind_group_layouts: &[
                    Some(&layouts.frame),
                    Some(&layouts.material),
                    Some(&layouts.object),
                ],
                immediate_size: 0,
            });
        let hull_layout = wgpu::VertexBufferLayout {
            array_stride: 32,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &HULL_ATTRIBUTES,
        };
        let pipeline = |label, heat: bool| {
            let constants = [("HEAT", heat as u8 as f64)];
            let options = wgpu::PipelineCompilationOptions {
                constants: &constants,
                ..Default::default()
            };
            gpu.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: options.clone(),
                    buffers: &[Some(mesh_vertex_layout()), Some(hull_layout.clone())],
                },
                // Meshes wind counter-clockwise seen from outside: keep the back faces.
                primitive: wgpu::PrimitiveState {
                    cull_mode: Some(wgpu::Face::Front),
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: options.clone(),
                    targets: &[Some(gpu.color_format.into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        Ok(HullPass {
            outline: pipeline("HullPass::outline", false),
            heat: pipeline("HullPass::heat", true),
            shader,
            traced: None,
        })
    }

    /// Draws the hulls of the visible outlined objects over the scene colour, testing and writing
    /// the scene's depth. `heat`: the `hull` view's false colour.
    pub fn record_hulls(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &GpuScene,
        visible: &[bool],
        heat: bool,
    ) {
        if !outlined(scene, visible).any(|_| true) {
            return;
        }
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("HullPass::hulls"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &targets.color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: depth_attachment(&targets.depth_view, wgpu::LoadOp::Load),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(if heat { &self.heat } else { &self.outline });
        draw_hulls(&mut pass, scene, visible);
    }
}

/// Each visible outlined object's hull, with groups 0 to 2 (the pipeline is set).
fn draw_hulls(pass: &mut wgpu::RenderPass<'_>, scene: &GpuScene, visible: &[bool]) {
    pass.set_bind_group(0, &scene.frame_bind_group, &[]);
    for i in outlined(scene, visible) {
        let object = &scene.objects[i];
        let mesh = &scene.meshes[object.mesh];
        pass.set_bind_group(1, &scene.materials[object.material].bind_group, &[]);
        let offset = (i as u64 * OBJECT_STRIDE) as u32;
        pass.set_bind_group(2, &scene.object_bind_group, &[offset]);
        pass.set_vertex_buffer(1, mesh.hull.slice(..));
        mesh.draw(pass);
    }
}

/// The objects drawn with a hull: visible, and their material has an outline.
fn outlined<'a>(scene: &'a GpuScene, visible: &'a [bool]) -> impl Iterator<Item = usize> + 'a {
    (scene.objects.iter().enumerate())
        .filter(|(i, o)| visible.get(*i).copied().unwrap_or(false) && !o.hidden)
        .filter(|(_, o)| scene.materials[o.material].outline)
        .map(|(i, _)| i)
}

impl Pass for HullPass {
    fn id(&self) -> PassId {
        PassId::Hull
    }

    /// The finished views and the `hull` view have outlines; the ingredient views do not.
    fn wanted(&self, frame: &Frame) -> bool {
        matches!(frame.view, View::Final | View::Lit | View::Hull)
    }

    fn record(&mut self, encoder: &mut wgpu::CommandEncoder, frame: &mut Frame) {
        let heat = frame.view == View::Hull;
        self.record_hulls(encoder, frame.targets, frame.scene, frame.visible, heat);
    }
}
