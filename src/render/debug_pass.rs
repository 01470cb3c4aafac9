//! Debug overlays without geometry shaders (`shaders/debug/wireframe.wgsl`, `normals.wgsl`): a
//! barycentric wireframe drawn by vertex pulling, and normal lines from the vertex buffer read as
//! storage. Both draw over the lit scene, depth-tested against it with a small bias.

use bytemuck::{Pod, Zeroable};

use super::context::Gpu;
use super::gpu_scene::GpuScene;
use super::gpu_util::{buffer, shader_module, uniform};
use super::pass::{Frame, Pass, PassError};
use super::scene_layouts::SceneLayouts;
use super::targets::{Targets, overlay_pipeline};
use super::uniforms::OBJECT_STRIDE;
use super::view::View;
use crate::shader::passes::PassId;
use crate::shader::{Library, compile};

/// Mirrors `Overlay` in both debug shaders.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct OverlayUniform {
    color: [f32; 4],
    params: [f32; 4],
}

pub struct DebugPass {
    wireframe: wgpu::RenderPipeline,
    normals: wgpu::RenderPipeline,
    overlay_group: wgpu::BindGroup,
    wire_overlay: wgpu::Buffer,
    normal_overlay: wgpu::Buffer,
    normal_group: wgpu::BindGroup,
    mesh_groups: Vec<wgpu::BindGroup>,
}

impl DebugPass {
    pub fn memory(&self, m: &mut super::memory::MemoryUse) {
        for b in [&self.wire_overlay, &self.normal_overlay] {
            m.buffer(super::memory::MemoryKind::Other, b);
        }
    }

    pub fn new(
        gpu: &Gpu,
        layouts: &SceneLayouts,
        scene: &GpuScene,
    ) -> Result<DebugPass, PassError> {
        gpu.scoped(|_| Self::create(gpu, layouts, scene))
            .and_then(|inner| inner)
            .map_err(PassError::Unsupported)
    }

    fn create(gpu: &Gpu, layouts: &SceneLayouts, scene: &GpuScene) -> Result<DebugPass, String> {
        let device = &gpu.device;
        let library = Library::default();
        let compiled =
            |path: &str| compile(&library, path, None).map_err(|d| format!("{path}: {}", d[0]));
        let (wire_shader, normal_shader) = (
            compiled(PassId::Wireframe.shader())?,
            compiled(PassId::NormalLines.shader())?,
        );
        let vf = wgpu::ShaderStages::VERTEX_FRAGMENT;
        let uniform = |binding| uniform(binding, vf, false);
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let overlay_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("DebugPass::overlay_layout"),
            entries: &[uniform(0), uniform(1)],
        });
        let mesh_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("DebugPass::mesh_layout"),
            entries: &[storage(0), storage(1)],
        });
        let overlay = |color: [f32; 4], params: [f32; 4]| {
            buffer(
                gpu,
                "DebugPass::overlay",
                bytemuck::bytes_of(&OverlayUniform { color, params }),
                wgpu::BufferUsages::UNIFORM,
            )
        };
        // Dark wires 1 px wide; light-blue normals a tenth of a unit long.
        let wire_overlay = overlay([0.02, 0.02, 0.04, 1.0], [1.0, 0.0002, 0.0, 0.0]);
        let normal_overlay = overlay([0.2, 0.5, 1.0, 1.0], [1.0, 0.0002, 0.12, 0.0]);
        let group = |uniform_buffer: &wgpu::Buffer| {
            gpu.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("DebugPass::overlay_group"),
                layout: &overlay_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: scene.frame_buffer.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: uniform_buffer.as_entire_binding(),
                    },
                ],
            })
        };
        let (overlay_group, normal_group) = (group(&wire_overlay), group(&normal_overlay));
        let mesh_groups = scene
            .meshes
            .iter()
            .map(|m| {
                gpu.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("DebugPass::mesh_group"),
                    layout: &mesh_layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: m.vertices.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: m.indices.as_entire_binding(),
                        },
                    ],
                })
            })
            .collect();
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("DebugPass::layout"),
            bind_group_layouts: &[
                Some(&overlay_layout),
                Some(&mesh_layout),
                Some(&layouts.object),
            ],
            immediate_size: 0,
        });
        let pipeline = |shader, topology| {
            let module = shader_module(device, "DebugPass::module", shader);
            overlay_pipeline(gpu, "DebugPass::pipeline", &layout, &module, topology)
        };
        let wireframe = pipeline(&wire_shader, wgpu::PrimitiveTopology::TriangleList);
        let normals = pipeline(&normal_shader, wgpu::PrimitiveTopology::LineList);
        Ok(DebugPass {
            wireframe,
            normals,
            overlay_group,
            wire_overlay,
            normal_overlay,
            normal_group,
            mesh_groups,
        })
    }

    /// Draws the wireframe and/or the normal lines of the visible objects over `targets`.
    pub fn record_lines(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &GpuScene,
        visible: &[bool],
        wireframe: bool,
        normals: bool,
    ) {
        let _ = (&self.wire_overlay, &self.normal_overlay);
        let mut pass = targets.overlay_pass(encoder, "DebugPass::record");
        for (pipeline, group, on) in [
            (&self.wireframe, &self.overlay_group, wireframe),
            (&self.normals, &self.normal_group, normals),
        ] {
            if !on {
                continue;
            }
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, group, &[]);
            for (i, object) in scene.objects.iter().enumerate() {
                if !visible.get(i).copied().unwrap_or(false) {
                    continue;
                }
                let mesh = &scene.meshes[object.mesh];
                pass.set_bind_group(1, &self.mesh_groups[object.mesh], &[]);
                pass.set_bind_group(
                    2,
                    &scene.object_bind_group,
                    &[(i as u64 * OBJECT_STRIDE) as u32],
                );
                let count = if std::ptr::eq(pipeline, &self.wireframe) {
                    mesh.index_count
                } else {
                    mesh.vertex_count * 2
                };
                pass.draw(0..count, 0..1);
            }
        }
    }
}

/// Which lines a view shows: (wireframe, normals).
fn lines_of(view: View) -> (bool, bool) {
    match view {
        View::Wireframe => (true, false),
        View::NormalLines => (false, true),
        View::WireframeNormals => (true, true),
        _ => (false, false),
    }
}

impl Pass for DebugPass {
    fn id(&self) -> PassId {
        PassId::Wireframe
    }

    /// In the wireframe and normal-line views.
    fn wanted(&self, frame: &Frame) -> bool {
        lines_of(frame.view) != (false, false)
    }

    fn record(&mut self, encoder: &mut wgpu::CommandEncoder, frame: &mut Frame) {
        let (wire, normals) = lines_of(frame.view);
        let (targets, scene) = (frame.targets, frame.scene);
        self.record_lines(encoder, targets, scene, frame.visible, wire, normals);
    }
}
