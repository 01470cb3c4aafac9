//! Silhouettes by geometry, done right (`shaders/scene/silhouette_extract.wgsl` and
//! `silhouette_draw.wgsl`). The reference tried this with geometry shaders and failed: segments faced
//! the wrong way and left gaps. Here a compute pass classifies every edge of each visible object's
//! adjacency list (silhouette, crease, boundary), appends the survivors to a segment buffer and counts
//! them straight into the indirect draw's instance count; the draw expands each segment into a
//! camera-facing quad of a width in pixels on the outside of the silhouette, with shared vertex
//! offsets so joins have no gaps, depth-tested against the scene with a small bias.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

use super::context::Gpu;
use super::gpu_scene::GpuScene;
use super::gpu_util::{buffer, shader_module, uniform, upload_image};
use super::pass::{Frame, Pass, PassError};
use super::targets::{Targets, overlay_pipeline};
use super::view::View;
use crate::scene::assets::Image;
use crate::scene::edges::EdgeMesh;
use crate::scene::mesh::MeshData;
use crate::scene::{SilhouetteMethod, Silhouettes, srgb_to_linear};
use crate::shader::passes::PassId;
use crate::shader::{Library, compile};

/// Mirrors `Extract` in silhouette_extract.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct ExtractUniform {
    model: [[f32; 4]; 4],
    normal_matrix: [[f32; 4]; 4],
    eye_object: [f32; 4],
    params: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<ExtractUniform>() == 160);

/// Mirrors `Stroke` in silhouette_draw.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct StrokeUniform {
    color: [f32; 4],
    params: [f32; 4],
    /// texture length (px), wobble (px), wobble wavelength (px), textured (1) or not (0)
    style: [f32; 4],
}

/// Bytes of one `Segment` (four vec4).
const SEGMENT_SIZE: u64 = 64;
/// At most this many strokes a frame (16 MB of segments).
const MAX_SEGMENTS: u64 = 1 << 18;

struct MeshEdges {
    /// Interleaved welded position and smooth normal (two vec4 each).
    vertices: wgpu::Buffer,
    edges: wgpu::Buffer,
    count: u32,
}

struct ObjectEdges {
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    count: u32,
    model: Mat4,
}

pub struct SilhouettePass {
    extract: wgpu::ComputePipeline,
    draw: wgpu::RenderPipeline,
    extract_layout: wgpu::BindGroupLayout,
    draw_group: wgpu::BindGroup,
    stroke: wgpu::Buffer,
    args: wgpu::Buffer,
    segments: wgpu::Buffer,
    objects: Vec<ObjectEdges>,
    pub settings: Silhouettes,
}

fn storage(
    binding: u32,
    read_only: bool,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl SilhouettePass {
    /// The stroke and segment buffers (the edge lists live in the objects' bind groups).
    pub fn memory(&self, m: &mut super::memory::MemoryUse) {
        for b in [&self.stroke, &self.args, &self.segments] {
            m.buffer(super::memory::MemoryKind::Other, b);
        }
        for o in &self.objects {
            m.buffer(super::memory::MemoryKind::Other, &o.uniform);
        }
    }

    /// Builds the edge buffers of every mesh the scene draws; `meshes` are in `GpuScene` order.
    /// Everything is created inside error scopes: an adapter that lacks something (compute,
    /// storage buffers in vertex shaders) gives an error, not a crash.
    pub fn new(
        gpu: &Gpu,
        scene: &GpuScene,
        meshes: &[&MeshData],
        settings: Silhouettes,
        texture: Option<&Image>,
    ) -> Result<SilhouettePass, PassError> {
        gpu.scoped(|_| Self::create(gpu, scene, meshes, settings, texture))
            .and_then(|inner| inner)
            .map_err(PassError::Unsupported)
    }

    fn create(
        gpu: &Gpu,
        scene: &GpuScene,
        meshes: &[&MeshData],
        settings: Silhouettes,
        texture: Option<&Image>,
    ) -> Result<SilhouettePass, String> {
        let device = &gpu.device;
        let library = Library::default();
        let compiled =
            |path: &str| compile(&library, path, None).map_err(|d| format!("{path}: {}", d[0]));
        let extract_shader = compiled(PassId::SilhouetteExtract.shader())?;
        let draw_shader = compiled(PassId::SilhouetteDraw.shader())?;
        let compute = wgpu::ShaderStages::COMPUTE;
        let extract_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("SilhouettePass::extract_layout"),
            entries: &[
                uniform(0, compute, false),
                storage(1, true, compute),
                storage(2, true, compute),
                storage(3, false, compute),
                storage(4, false, compute),
            ],
        });
        let vertex = wgpu::ShaderStages::VERTEX_FRAGMENT;
        let draw_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("SilhouettePass::draw_layout"),
            entries: &[
                uniform(0, vertex, false),
                uniform(1, vertex, false),
                storage(2, true, wgpu::ShaderStages::VERTEX),
                wgpu::BindGroupLayoutEntry {
                    binding: 3,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 4,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        // The line texture (a white texel without one): repeating along the stroke, clamped
        // across it.
        let white = Image::solid([255; 4]);
        let line_texture = upload_image(
            gpu,
            "SilhouettePass::line_texture",
            texture.unwrap_or(&white),
            wgpu::TextureFormat::Rgba8UnormSrgb,
            false,
        );
        let line_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("SilhouettePass::line_sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        // Room for a stroke per edge of every object (an edge is at most one stroke; a mesh has
        // fewer edges than indices), at most MAX_SEGMENTS: 1.4 MB for the default scene, not 16.
        let capacity = (scene.objects.iter())
            .map(|o| scene.meshes[o.mesh].index_count as u64)
            .sum::<u64>()
            .clamp(1, MAX_SEGMENTS);
        let segments = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("SilhouettePass::segments"),
            size: SEGMENT_SIZE * capacity,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let args = buffer(
            gpu,
            "SilhouettePass::args",
            bytemuck::cast_slice(&[6u32, 0, 0, 0]),
            wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::INDIRECT
                | wgpu::BufferUsages::COPY_DST,
        );
        let stroke = buffer(
            gpu,
            "SilhouettePass::stroke",
            &[0; std::mem::size_of::<StrokeUniform>()],
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let draw_group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("SilhouettePass::draw_group"),
            layout: &draw_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: scene.frame_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: stroke.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: segments.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&line_texture),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Sampler(&line_sampler),
                },
            ],
        });
        let storage_usage = wgpu::BufferUsages::STORAGE;
        let mesh_edges: Vec<MeshEdges> = meshes
            .iter()
            .map(|m| {
                let e = EdgeMesh::build(m);
                let mut vertices: Vec<[f32; 4]> = e
                    .positions
                    .iter()
                    .zip(&e.normals)
                    .flat_map(|(p, n)| [*p, *n])
                    .collect();
                // Storage bindings may not be empty.
                if vertices.is_empty() {
                    vertices = vec![[0.0; 4]; 2];
                }
                let edges = if e.edges.is_empty() {
                    vec![crate::scene::edges::Edge {
                        v0: 0,
                        v1: 0,
                        opposite0: 0,
                        opposite1: 0,
                    }]
                } else {
                    e.edges.clone()
                };
                MeshEdges {
                    vertices: buffer(
                        gpu,
                        "SilhouettePass::vertices",
                        bytemuck::cast_slice(&vertices),
                        storage_usage,
                    ),
                    edges: buffer(
                        gpu,
                        "SilhouettePass::edges",
                        bytemuck::cast_slice(&edges),
                        storage_usage,
                    ),
                    count: e.edges.len() as u32,
                }
            })
            .collect();
        let objects = scene
            .objects
            .iter()
            .map(|o| {
                let mesh = &mesh_edges[o.mesh];
                let uniform = gpu.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("SilhouettePass::extract_uniform"),
                    size: std::mem::size_of::<ExtractUniform>() as u64,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                let bind_group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("SilhouettePass::extract_group"),
                    layout: &extract_layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: uniform.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: mesh.vertices.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: mesh.edges.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 3,
                            resource: segments.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 4,
                            resource: args.as_entire_binding(),
                        },
                    ],
                });
                ObjectEdges {
                    uniform,
                    bind_group,
                    count: mesh.count,
                    model: o.model,
                }
            })
            .collect();
        let (extract, draw) = gpu.scoped(|device| {
            let extract_module =
                shader_module(device, "SilhouettePass::extract_module", &extract_shader);
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("SilhouettePass::extract_pipeline_layout"),
                bind_group_layouts: &[Some(&extract_layout)],
                immediate_size: 0,
            });
            let extract = gpu.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("SilhouettePass::extract"),
                layout: Some(&layout),
                module: &extract_module,
                entry_point: Some("extract_edges"),
                compilation_options: Default::default(),
                cache: None,
            });
            let draw_module = shader_module(device, "SilhouettePass::draw_module", &draw_shader);
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("SilhouettePass::draw_pipeline_layout"),
                bind_group_layouts: &[Some(&draw_layout)],
                immediate_size: 0,
            });
            let draw = overlay_pipeline(
                gpu,
                "SilhouettePass::draw",
                &layout,
                &draw_module,
                wgpu::PrimitiveTopology::TriangleList,
            );
            (extract, draw)
        })?;
        Ok(SilhouettePass {
            extract,
            draw,
            extract_layout,
            draw_group,
            stroke,
            args,
            segments,
            objects,
            settings,
        })
    }

    /// Extraction (compute) and strokes (draw) for the visible objects, seen from `eye`.
    pub fn record_strokes(
        &self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        visible: &[bool],
        eye: Vec3,
    ) {
        let _ = &self.extract_layout;
        let _ = &self.segments;
        gpu.queue
            .write_buffer(&self.args, 0, bytemuck::cast_slice(&[6u32, 0, 0, 0]));
        let color = srgb_to_linear(self.settings.color);
        let stroke = StrokeUniform {
            color: [color[0], color[1], color[2], 1.0],
            params: [
                self.settings.width_px,
                self.settings.depth_bias,
                targets.width as f32,
                targets.height as f32,
            ],
            style: [
                self.settings.texture_length_px.max(1.0),
                self.settings.wobble_px,
                self.settings.wobble_scale_px.max(1.0),
                self.settings.texture.is_some() as u32 as f32,
            ],
        };
        gpu.queue
            .write_buffer(&self.stroke, 0, bytemuck::bytes_of(&stroke));
        let cos_crease = self.settings.crease_deg.to_radians().cos();
        for (i, o) in self.objects.iter().enumerate() {
            let eye_object = o.model.inverse().transform_point3(eye);
            let u = ExtractUniform {
                model: o.model.to_cols_array_2d(),
                normal_matrix: o.model.inverse().transpose().to_cols_array_2d(),
                eye_object: eye_object.extend(1.0).to_array(),
                params: [
                    cos_crease,
                    self.settings.creases as u32 as f32,
                    (self.settings.method == SilhouetteMethod::Smooth) as u32 as f32,
                    0.0,
                ],
            };
            if visible.get(i).copied().unwrap_or(false) {
                gpu.queue
                    .write_buffer(&o.uniform, 0, bytemuck::bytes_of(&u));
            }
        }
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("SilhouettePass::extract"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.extract);
            for (i, o) in self.objects.iter().enumerate() {
                if visible.get(i).copied().unwrap_or(false) && o.count > 0 {
                    pass.set_bind_group(0, &o.bind_group, &[]);
                    pass.dispatch_workgroups(o.count.div_ceil(64), 1, 1);
                }
            }
        }
        let mut pass = targets.overlay_pass(encoder, "SilhouettePass::draw");
        pass.set_pipeline(&self.draw);
        pass.set_bind_group(0, &self.draw_group, &[]);
        pass.draw_indirect(&self.args, 0);
    }
}

impl Pass for SilhouettePass {
    fn id(&self) -> PassId {
        PassId::SilhouetteDraw
    }

    /// In the silhouette views and, when the scene enables strokes, the final one.
    fn wanted(&self, frame: &Frame) -> bool {
        match frame.view {
            View::Silhouettes | View::SilhouetteWireframe => true,
            View::Final => self.settings.enabled,
            _ => false,
        }
    }

    fn record(&mut self, encoder: &mut wgpu::CommandEncoder, frame: &mut Frame) {
        if frame.view == View::SilhouetteWireframe {
            // Strokes alone on white, still hidden behind the surfaces in front of them.
            let _clear = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("SilhouettePass::white"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &frame.targets.color_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
        }
        self.record_strokes(frame.gpu, encoder, frame.targets, frame.visible, frame.eye);
    }
}
