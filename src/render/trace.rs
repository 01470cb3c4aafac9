//! The debugger on the renderer: draws the frame as the editor shows it (the final view), then
//! traces one pass of it at a pixel (`crate::debug`): a post node over the chain's own outputs
//! (`post_chain/trace.rs`), the scene pass over the object the frame kept there
//! (`scene_pass/trace.rs`). The frame drawn is the frame without the debugger: the instrumented
//! pipelines write no colour. Here: what both share, the trace buffer and reading pixels back.

use std::collections::BTreeMap;

use super::context::Gpu;
use super::readback::map_read;
use super::renderer::Renderer;
use super::view::View;
use crate::debug::{self, Layout, Trace};
use crate::scene::Camera;
use crate::shader::Library;

/// Which pass of the frame to trace.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TracedPass {
    /// The scene pass: the toon shader's fragment of the object the frame shows at the pixel.
    Scene,
    /// A node of the post chain, by its index in the chain.
    Post(usize),
}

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
        let (w, h) = (self.targets.width, self.targets.height);
        if pixel[0] >= w || pixel[1] >= h {
            return Err(format!(
                "pixel {},{} is outside the {w}x{h} frame",
                pixel[0], pixel[1]
            ));
        }
        let (view, solo) = (self.settings.view, self.solo.take());
        self.settings.view = View::Final;
        self.render(camera);
        self.gpu.wait();
        let traced = match pass {
            TracedPass::Post(node) => {
                let buffers = self
                    .trace_buffers
                    .get_or_insert_with(|| TraceBuffers::new(&self.gpu));
                let drawing = super::pass::Drawing {
                    gpu: &self.gpu,
                    targets: &self.targets,
                    scene: &self.scene,
                };
                self.post.trace(drawing, buffers, library, *node, pixel)
            }
            TracedPass::Scene => self.trace_scene(camera, library, pixel),
        };
        self.settings.view = view;
        self.solo = solo;
        traced
    }

    /// The scene pass at `pixel`: the scene pass alone into the inspector's targets (its depth
    /// says which fragment the frame kept, its colour what the pass wrote), then the instrumented
    /// draw of that fragment.
    fn trace_scene(
        &mut self,
        camera: &Camera,
        library: &Library,
        pixel: [u32; 2],
    ) -> Result<Trace, String> {
        let path = crate::shader::passes::PassId::Scene.shader();
        let id = read_texel(&self.gpu, &self.targets.id, pixel)?[0];
        if id == 0.0 {
            return Err(format!(
                "the scene pass drew nothing at {},{}: the sky is there",
                pixel[0], pixel[1]
            ));
        }
        let (w, h) = (self.targets.width, self.targets.height);
        if (self.probe_targets.as_ref()).is_none_or(|t| (t.width, t.height) != (w, h)) {
            self.probe_targets = Some(super::targets::Targets::new(&self.gpu, w, h));
        }
        let object = id as usize - 1;
        let shadows = self.shadows_on();
        let variant = self.scene.variant(object, shadows);
        let buffers = (self.trace_buffers).get_or_insert_with(|| TraceBuffers::new(&self.gpu));
        (self.scene_pass).ensure_traced(&self.gpu, buffers, library, variant)?;
        let (visible, _) = self.prepare(camera);
        let draw = super::scene_pass::Draw {
            clear: self.clear_color(),
            depth_only: false,
            shadows,
        };
        let (Some(targets), Some(buffers)) = (&self.probe_targets, &mut self.trace_buffers) else {
            unreachable!("made above")
        };
        let gpu = &self.gpu;
        let mut encoder = (gpu.device).create_command_encoder(&Default::default());
        (self.scene_pass).record_objects(&mut encoder, targets, &self.scene, &visible, draw);
        gpu.queue.submit([encoder.finish()]);
        let rendered = read_texel(gpu, &targets.color, pixel)?;
        let Some((instrumented, _)) = self.scene_pass.traced(variant) else {
            return Err("the trace pipeline was not built".into());
        };
        buffers.reset(gpu, pixel);
        let depth = Some((&targets.depth_view, targets.generation));
        let group = buffers.group(gpu, instrumented.binding.binding, depth);
        let mut encoder = (gpu.device).create_command_encoder(&Default::default());
        let at = (&mut encoder, targets, &self.scene);
        (self.scene_pass).record_trace(at, (object, variant), &group, (pixel[0], pixel[1]));
        let words = buffers.read(gpu, encoder)?;
        let Some((instrumented, map)) = self.scene_pass.traced(variant) else {
            return Err("the trace pipeline was not built".into());
        };
        let mut trace = debug::decode(instrumented, map, &words, path, pixel);
        if trace.steps.is_empty() {
            return Err(format!(
                "{path}: no fragment at {},{} had the depth the frame kept there",
                pixel[0], pixel[1]
            ));
        }
        trace.rendered = Some(rendered);
        Ok(trace)
    }
}
