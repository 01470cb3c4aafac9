//! The debugger's draw of one chain node (`crate::debug`): the node's instrumented shader with
//! the node's own bind groups, over the frame the chain last drew, at one pixel (a scissor), its
//! trace buffer read back. The pipeline writes no colour, so the chain's outputs stay as drawn;
//! it is kept until the node's shader is rebuilt, so a second trace builds nothing.

use super::*;
use crate::debug::{self, Instrumented, Layout, SourceMap};
use crate::render::readback::map_read;

/// A node's instrumented pipeline, for the build of its shader it was made from.
pub(super) struct Traced {
    generation: usize,
    instrumented: Instrumented,
    map: SourceMap,
    pipeline: wgpu::RenderPipeline,
}

/// The trace buffer and the group that binds it (one per chain, made on the first trace).
pub(super) struct TraceBuffers {
    buffer: wgpu::Buffer,
    readback: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    group: wgpu::BindGroup,
}

impl PostChain {
    /// Traces node `node` at `pixel` over the frame the chain last drew (`at`): the node must be
    /// enabled and built. `library` reads the shader's imports again (to place their lines).
    pub fn trace(
        &mut self,
        at: Drawing<'_>,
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
        let (width, height) = (at.targets.width, at.targets.height);
        if pixel[0] >= width || pixel[1] >= height {
            return Err(format!(
                "pixel {},{} is outside the {width}x{height} frame",
                pixel[0], pixel[1]
            ));
        }
        self.ensure_outputs(at);
        self.ensure_trace_buffers(at.gpu);
        self.ensure_traced(at.gpu, library, &path)?;
        let previous = match position.checked_sub(1) {
            Some(before) => Input::Ping(before),
            None => Input::Scene,
        };
        let frame_group = (self.frame_group(at, previous, self.reads_flood(node))).clone();
        let (Some(traced), Some(buffers)) = (self.traced.get(&path), self.trace_buffers.as_ref())
        else {
            return Err("the trace pipeline was not built".into());
        };
        // The header: the pixel, any depth; the cursor, overflow and every count at zero.
        let mut header = vec![0u32; Layout::data(debug::MAX_EVENTS) as usize];
        header[Layout::PIXEL_X as usize] = pixel[0];
        header[Layout::PIXEL_Y as usize] = pixel[1];
        header[Layout::DEPTH as usize] = Layout::ANY_DEPTH;
        at.gpu
            .queue
            .write_buffer(&buffers.buffer, 0, bytemuck::cast_slice(&header));
        let mut encoder = (at.gpu.device).create_command_encoder(&Default::default());
        {
            let into = &self.outputs[position].1;
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("PostChain::trace"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: into,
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
            pass.set_pipeline(&traced.pipeline);
            pass.set_bind_group(0, &frame_group, &[]);
            pass.set_bind_group(1, &self.nodes[node].params_group, &[]);
            pass.set_bind_group(traced.instrumented.binding.group, &buffers.group, &[]);
            pass.draw(0..3, 0..1);
        }
        let size = buffers.buffer.size();
        encoder.copy_buffer_to_buffer(&buffers.buffer, 0, &buffers.readback, 0, size);
        at.gpu.queue.submit([encoder.finish()]);
        let bytes = map_read(at.gpu, &buffers.readback, size)?;
        if let Some(e) = at.gpu.error_summary() {
            return Err(format!("the GPU refused the trace: {e}"));
        }
        let words: Vec<u32> = bytemuck::pod_collect_to_vec(&bytes);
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
        trace.rendered = Some(self.pixel_of(at.gpu, position, pixel)?);
        Ok(trace)
    }

    /// The node at chain position `position`'s output at `pixel`, as floats.
    fn pixel_of(&self, gpu: &Gpu, position: usize, pixel: [u32; 2]) -> Result<[f32; 4], String> {
        let texture = &self.outputs[position].0;
        let texel = texture.format().block_copy_size(None).unwrap_or(4);
        let buffer = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("PostChain::trace_pixel"),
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
        Ok(texel_floats(texture.format(), &bytes))
    }

    fn ensure_trace_buffers(&mut self, gpu: &Gpu) {
        if self.trace_buffers.is_some() {
            return;
        }
        let size = Layout::bytes(debug::MAX_EVENTS);
        let buffer = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("PostChain::trace_buffer"),
            size,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let readback = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("PostChain::trace_readback"),
            size,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let layout = trace_layout(&gpu.device);
        let group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("PostChain::trace_group"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        });
        self.trace_buffers = Some(TraceBuffers {
            buffer,
            readback,
            layout,
            group,
        });
    }

    /// The instrumented pipeline of `path`'s current build, made when there is none for it.
    fn ensure_traced(&mut self, gpu: &Gpu, library: &Library, path: &str) -> Result<(), String> {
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
        let instrumented = debug::instrument(
            &shader.module,
            &shader.info,
            "fs_main",
            max_groups,
            &|name| map.file_of(name),
        )
        .map_err(|e| format!("{path}: {e}"))?;
        let Some(buffers) = self.trace_buffers.as_ref() else {
            return Err("no trace buffer".into());
        };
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
        layouts.push(Some(&buffers.layout));
        let vertex = &self.vertex;
        let module = instrumented.module.clone();
        let pipeline = gpu
            .scoped(|device| {
                let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some("PostChain::trace_layout"),
                    bind_group_layouts: &layouts,
                    immediate_size: 0,
                });
                let fragment = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("PostChain::trace_module"),
                    source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(module)),
                });
                gpu.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some("PostChain::trace_pipeline"),
                    layout: Some(&layout),
                    vertex: wgpu::VertexState {
                        module: vertex,
                        entry_point: Some("vs_main"),
                        compilation_options: Default::default(),
                        buffers: &[],
                    },
                    primitive: Default::default(),
                    depth_stencil: None,
                    multisample: Default::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &fragment,
                        entry_point: Some("fs_main"),
                        compilation_options: Default::default(),
                        // The frame stays as drawn: the trace writes only its buffer.
                        targets: &[Some(wgpu::ColorTargetState {
                            format: gpu.color_format,
                            blend: None,
                            write_mask: wgpu::ColorWrites::empty(),
                        })],
                    }),
                    multiview_mask: None,
                    cache: None,
                })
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

fn trace_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("PostChain::trace_buffer_layout"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: false },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    })
}

/// One texel of `format` as four floats: as stored for float formats, 0..1 for unorm ones (an sRGB
/// one's colour decoded to linear, what the shader wrote).
fn texel_floats(format: wgpu::TextureFormat, bytes: &[u8]) -> [f32; 4] {
    use wgpu::TextureFormat as F;
    let mut out = [0.0; 4];
    match format {
        F::Rgba16Float => {
            for (i, c) in bytes.chunks_exact(2).take(4).enumerate() {
                out[i] = half::f16::from_le_bytes([c[0], c[1]]).to_f32();
            }
        }
        F::Rgba32Float => {
            for (i, c) in bytes.chunks_exact(4).take(4).enumerate() {
                out[i] = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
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
