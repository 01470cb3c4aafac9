//! The debugger's GPU side that every traced pass shares: the trace buffer (read back after the
//! instrumented draw), the groups that bind it, and reading one texel of a target back.

use std::collections::BTreeMap;

use super::context::Gpu;
use super::readback::map_read;
use crate::debug::{self, Layout};

/// The trace buffer, its readback, and the groups binding it: at the binding number the shader
/// asks for (after its own in the group), with the frame's depth after it for the scene pass.
/// Made on the first trace.
pub struct TraceBuffers {
    buffer: wgpu::Buffer,
    readback: wgpu::Buffer,
    /// By binding number and whether a depth texture follows.
    layouts: BTreeMap<(u32, bool), wgpu::BindGroupLayout>,
    /// By binding number and the generation of the targets whose depth it binds (none: no depth).
    groups: BTreeMap<(u32, Option<u64>), wgpu::BindGroup>,
}

impl TraceBuffers {
    pub fn new(gpu: &Gpu) -> TraceBuffers {
        let size = Layout::bytes(debug::MAX_EVENTS);
        let buffer = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("trace::buffer"),
            size,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let readback = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("trace::readback"),
            size,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        TraceBuffers {
            buffer,
            readback,
            layouts: BTreeMap::new(),
            groups: BTreeMap::new(),
        }
    }

    /// The layout of the trace's group: the buffer at `binding`, and (`depth`) an unfilterable
    /// depth texture at `binding + 1`.
    pub fn layout(&mut self, gpu: &Gpu, binding: u32, depth: bool) -> &wgpu::BindGroupLayout {
        self.layouts.entry((binding, depth)).or_insert_with(|| {
            let mut entries = vec![wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: false },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }];
            if depth {
                entries.push(wgpu::BindGroupLayoutEntry {
                    binding: binding + 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                });
            }
            (gpu.device).create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("trace::layout"),
                entries: &entries,
            })
        })
    }

    /// The group binding the buffer at `binding`, and `depth` (a targets' depth, by their
    /// generation) after it.
    pub fn group(
        &mut self,
        gpu: &Gpu,
        binding: u32,
        depth: Option<(&wgpu::TextureView, u64)>,
    ) -> wgpu::BindGroup {
        let key = (binding, depth.map(|(_, generation)| generation));
        if let Some(group) = self.groups.get(&key) {
            return group.clone();
        }
        // A group per targets: those of a resized frame replace the last ones'.
        if depth.is_some() {
            self.groups.retain(|(b, g), _| *b != binding || g.is_none());
        }
        let layout = self.layout(gpu, binding, depth.is_some()).clone();
        let mut entries = vec![wgpu::BindGroupEntry {
            binding,
            resource: self.buffer.as_entire_binding(),
        }];
        if let Some((view, _)) = depth {
            entries.push(wgpu::BindGroupEntry {
                binding: binding + 1,
                resource: wgpu::BindingResource::TextureView(view),
            });
        }
        let group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("trace::group"),
            layout: &layout,
            entries: &entries,
        });
        self.groups.insert(key, group.clone());
        group
    }

    /// Sets the header for a trace of `pixel` and zeroes the cursor and every count.
    pub fn reset(&self, gpu: &Gpu, pixel: [u32; 2]) {
        let mut header = vec![0u32; Layout::data(debug::MAX_EVENTS) as usize];
        header[Layout::PIXEL_X as usize] = pixel[0];
        header[Layout::PIXEL_Y as usize] = pixel[1];
        gpu.queue
            .write_buffer(&self.buffer, 0, bytemuck::cast_slice(&header));
    }

    /// Submits `encoder` (the instrumented draw) with a copy of the buffer, and reads it.
    pub fn read(&self, gpu: &Gpu, mut encoder: wgpu::CommandEncoder) -> Result<Vec<u32>, String> {
        let size = self.buffer.size();
        encoder.copy_buffer_to_buffer(&self.buffer, 0, &self.readback, 0, size);
        gpu.queue.submit([encoder.finish()]);
        let bytes = map_read(gpu, &self.readback, size)?;
        if let Some(e) = gpu.error_summary() {
            return Err(format!("the GPU refused the trace: {e}"));
        }
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }
}

/// The texel of `texture` at `pixel`, as four floats: as stored for float formats, 0..1 for unorm
/// ones (an sRGB one's colour decoded to linear, what the shader wrote), unsigned integers as
/// floats.
pub fn read_texel(gpu: &Gpu, texture: &wgpu::Texture, pixel: [u32; 2]) -> Result<[f32; 4], String> {
    let format = texture.format();
    let texel = format
        .block_copy_size(None)
        .ok_or_else(|| format!("{format:?} cannot be read back"))?;
    let buffer = gpu.create_buffer(&wgpu::BufferDescriptor {
        label: Some("trace::texel"),
        size: wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = (gpu.device).create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d {
                x: pixel[0],
                y: pixel[1],
                z: 0,
            },
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: None,
                rows_per_image: None,
            },
        },
        wgpu::Extent3d {
            width: 1,
            height: 1,
            depth_or_array_layers: 1,
        },
    );
    gpu.queue.submit([encoder.finish()]);
    let bytes = map_read(gpu, &buffer, texel as u64)?;
    Ok(texel_floats(format, &bytes))
}

fn texel_floats(format: wgpu::TextureFormat, bytes: &[u8]) -> [f32; 4] {
    use wgpu::TextureFormat as F;
    let mut out = [0.0; 4];
    let word = |c: &[u8]| f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    match format {
        F::Rgba16Float => {
            for (i, c) in bytes.chunks_exact(2).take(4).enumerate() {
                out[i] = half::f16::from_le_bytes([c[0], c[1]]).to_f32();
            }
        }
        F::Rgba32Uint | F::R32Uint => {
            for (i, c) in bytes.chunks_exact(4).take(4).enumerate() {
                out[i] = u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f32;
            }
        }
        F::Rgba32Float | F::R32Float => {
            for (i, c) in bytes.chunks_exact(4).take(4).enumerate() {
                out[i] = word(c);
            }
        }
        _ => {
            let order = match format {
                F::Bgra8Unorm | F::Bgra8UnormSrgb => [2usize, 1, 0, 3],
                _ => [0, 1, 2, 3],
            };
            for (i, &k) in order.iter().enumerate() {
                out[i] = bytes.get(k).copied().unwrap_or(0) as f32 / 255.0;
            }
            // An sRGB target stores the shader's linear colour encoded: decode it back.
            if format.is_srgb() {
                for c in &mut out[..3] {
                    *c = crate::color::srgb_to_linear(*c);
                }
            }
        }
    }
    out
}

/// The vertex stage a trace pipeline draws with (the pass's own) and its primitive state.
pub struct TraceVertex<'a> {
    pub module: &'a wgpu::ShaderModule,
    pub constants: &'a [(&'a str, f64)],
    pub buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    pub primitive: wgpu::PrimitiveState,
}

/// A pipeline drawing `fragment` (an instrumented, specialised module: no constants) after
/// `vertex`, into one target of the frame's colour format with an empty write mask (the trace
/// writes only its buffer), without depth (the trace compares depth itself where it must).
pub fn trace_pipeline(
    gpu: &Gpu,
    label: &str,
    layout: &wgpu::PipelineLayout,
    vertex: TraceVertex<'_>,
    fragment: naga::Module,
) -> wgpu::RenderPipeline {
    let fragment = (gpu.device).create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(fragment)),
    });
    gpu.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: vertex.module,
            entry_point: Some("vs_main"),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants: vertex.constants,
                ..Default::default()
            },
            buffers: vertex.buffers,
        },
        primitive: vertex.primitive,
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &fragment,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: gpu.color_format,
                blend: None,
                write_mask: wgpu::ColorWrites::empty(),
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// A render pass over `view` (kept as it is, no depth) drawing only at `pixel`.
pub fn trace_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    view: &wgpu::TextureView,
    pixel: [u32; 2],
) -> wgpu::RenderPass<'e> {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Load,
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_scissor_rect(pixel[0], pixel[1], 1, 1);
    pass
}
