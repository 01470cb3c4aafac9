//! The pixel inspector's probe, in two halves:
//! - **the terms**: the scene pass drawn once more, into the inspector's own targets, with the toon
//!   shader's `fs_probe` entry point, which shades exactly as `fs_main` does (the same functions)
//!   and, at the probed pixel, writes every term of its lighting into a storage buffer (group 3):
//!   no CPU copy of the lighting that could drift from what is drawn. A project's toon.wgsl
//!   without `fs_probe` cannot be probed, and says so.
//! - **the trace**: the frame itself, rendered as `Renderer::render` renders it, with the pixel's
//!   colour copied out after every stage and every post pass: what each changed, and so which
//!   outline methods drew on it.
//!
//! Several pixels (the editor's pinned probes) are probed in one submission and one readback.

use bytemuck::{Pod, Zeroable};

use super::context::Gpu;
use super::renderer::{Renderer, TRACED_STAGES};
use crate::scene::Camera;
use crate::shader::contract::PROBE;
use crate::shader::passes::Stage;

/// Lights of each type the probe reports (the light uniform's capacity).
pub const PROBE_LIGHTS: [usize; 3] = [8, 16, 16];

/// One light's terms (mirrors `ProbeLight` in toon.wgsl).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct ProbeLightData {
    /// N·L, R·V (to the shininess), attenuation, spot term
    pub geometry: [f32; 4],
    /// shadow term, diffuse ramp coordinate u, specular coordinate, second coordinate v
    pub coords: [f32; 4],
    /// The diffuse ramp's value at u (rgb)
    pub ramp: [f32; 4],
    pub diffuse: [f32; 4],
    pub specular: [f32; 4],
}

/// Mirrors `Probe` in toon.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct ProbeData {
    /// x, y: the pixel (in); z: 1 once written, w: the object id (out)
    pub pixel: [u32; 4],
    /// world position, view depth
    pub position: [f32; 4],
    pub geometric_normal: [f32; 4],
    pub mapped_normal: [f32; 4],
    pub albedo: [f32; 4],
    pub ambient: [f32; 4],
    pub rim: [f32; 4],
    /// The scene pass's colour (linear), alpha
    pub lit: [f32; 4],
    /// directional, point, spot lights; w: the light slot this draw probes (in)
    pub counts: [u32; 4],
    pub lights: [ProbeLightData; 40],
    /// Face shadow at the pixel for the first directional light: threshold (0..1 of 180°), the
    /// light's angle in degrees, 1 when read mirrored, 1 when the material has one
    pub face: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<ProbeData>() == PROBE as usize);

/// No light: the draw that probes the terms every light shares (a scene without lights).
const NO_LIGHT: u32 = 40;

/// The colour of one pixel after each traced stage and post pass (sRGB RGBA8, as the frame holds
/// it).
#[derive(Debug, Clone, PartialEq)]
pub struct PixelTrace {
    /// After the scene, the inverted hulls, the sky and the overlays (strokes, debug lines).
    pub stages: Vec<(Stage, [u8; 4])>,
    /// Each post pass that ran, in order.
    pub post: Vec<PostStep>,
    /// The finished frame's pixel.
    pub final_color: [u8; 4],
}

#[derive(Debug, Clone, PartialEq)]
pub struct PostStep {
    /// The chain node, and its shader.
    pub node: usize,
    pub shader: String,
    /// It reads the scene's geometry (an edge or outline pass).
    pub outline: bool,
    pub before: [u8; 4],
    pub after: [u8; 4],
}

impl PixelTrace {
    /// The outline methods that changed the pixel: "inverted hull", "strokes" (silhouettes and
    /// creases from the geometry), and each post pass that reads the geometry, by its shader.
    pub fn outlines(&self) -> Vec<String> {
        let mut before = None;
        let mut methods = Vec::new();
        for (stage, color) in &self.stages {
            let changed = before.is_some_and(|b| b != *color);
            match stage {
                Stage::Outline if changed => methods.push("inverted hull".to_string()),
                Stage::Overlay if changed => methods.push("strokes".to_string()),
                _ => {}
            }
            before = Some(*color);
        }
        let post = self
            .post
            .iter()
            .filter(|p| p.outline && p.before != p.after);
        methods.extend(post.map(|p| p.shader.clone()));
        methods
    }
}

/// One probed pixel: its terms and its trace.
#[derive(Debug, Clone)]
pub struct Probed {
    pub pixel: (u32, u32),
    pub data: ProbeData,
    pub trace: PixelTrace,
}

/// Where a traced frame's pixel copies go: one 256-byte slot per (step, pixel).
pub struct TraceCopies {
    pixels: Vec<(u32, u32)>,
    steps: usize,
    buffer: wgpu::Buffer,
}

/// Bytes between two copies in a trace buffer (a copy's offset alignment is generous).
const TRACE_SLOT: u64 = 256;

impl TraceCopies {
    /// Steps traced with `post_passes` post passes: the stages, each pass, the final pixel.
    fn steps(post_passes: usize) -> usize {
        TRACED_STAGES.len() + post_passes + 1
    }

    /// A buffer for `slots` copies.
    fn buffer(gpu: &Gpu, slots: usize) -> wgpu::Buffer {
        gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("TraceCopies::buffer"),
            size: TRACE_SLOT * slots.max(1) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        })
    }

    pub fn final_step(&self) -> usize {
        self.steps - 1
    }

    /// Copies each pixel of `texture` (an RGBA8 frame target) into the slots of `step`.
    pub fn copy(&self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture, step: usize) {
        for (k, &(x, y)) in self.pixels.iter().enumerate() {
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d { x, y, z: 0 },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &self.buffer,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: TRACE_SLOT * (k * self.steps + step) as u64,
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
        }
    }

    /// Reads the copies back (after the submission): per pixel, the colour at each step.
    fn read(&self, gpu: &Gpu) -> Result<Vec<Vec<[u8; 4]>>, String> {
        let size = TRACE_SLOT * (self.steps * self.pixels.len()) as u64;
        let bytes = super::readback::map_read(gpu, &self.buffer, size)?;
        Ok((0..self.pixels.len())
            .map(|k| {
                (0..self.steps)
                    .map(|step| {
                        let at = (TRACE_SLOT as usize) * (k * self.steps + step);
                        [bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]
                    })
                    .collect()
            })
            .collect())
    }
}

/// The probe's storage buffer, the questions copied into it before each probe draw, the answers
/// copied out after it, and the trace's copies: made once, and again only when a probe needs more
/// room, so probing again creates nothing.
pub struct ProbeBuffers {
    pub buffer: wgpu::Buffer,
    asks: wgpu::Buffer,
    answers: wgpu::Buffer,
    /// How many (pixel, light) draws the buffers hold.
    capacity: usize,
    trace: wgpu::Buffer,
    trace_slots: usize,
    /// Group 3, for the inspector's targets of this generation.
    group: Option<(u64, wgpu::BindGroup)>,
}

impl ProbeBuffers {
    pub fn memory(&self, m: &mut super::memory::MemoryUse) {
        for b in [&self.buffer, &self.asks, &self.answers, &self.trace] {
            m.buffer(super::memory::MemoryKind::Probe, b);
        }
    }

    pub fn new(gpu: &Gpu, draws: usize, trace_slots: usize) -> ProbeBuffers {
        let size = PROBE as u64;
        let make = |label, size, usage| {
            gpu.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        ProbeBuffers {
            buffer: make(
                "Probe::buffer",
                size,
                U::STORAGE | U::COPY_DST | U::COPY_SRC,
            ),
            asks: make(
                "Probe::asks",
                size * draws as u64,
                U::COPY_SRC | U::COPY_DST,
            ),
            answers: make(
                "Probe::answers",
                size * draws as u64,
                U::COPY_DST | U::MAP_READ,
            ),
            capacity: draws,
            trace: TraceCopies::buffer(gpu, trace_slots),
            trace_slots,
            group: None,
        }
    }

    /// The trace of `pixels` through a chain of `post_passes`, into this trace buffer.
    fn trace(&self, pixels: &[(u32, u32)], post_passes: usize) -> TraceCopies {
        TraceCopies {
            pixels: pixels.to_vec(),
            steps: TraceCopies::steps(post_passes),
            buffer: self.trace.clone(),
        }
    }

    /// Group 3 of a probe draw (made once per `targets`): the buffer, and the depth the probe's
    /// pre-pass laid down.
    fn bind_group(
        &mut self,
        gpu: &Gpu,
        layout: &wgpu::BindGroupLayout,
        targets: &super::targets::Targets,
    ) -> wgpu::BindGroup {
        if let Some((generation, group)) = &self.group
            && *generation == targets.generation
        {
            return group.clone();
        }
        let group = self.create_bind_group(gpu, layout, &targets.depth_view);
        self.group = Some((targets.generation, group.clone()));
        group
    }

    fn create_bind_group(
        &self,
        gpu: &Gpu,
        layout: &wgpu::BindGroupLayout,
        depth_view: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("Probe::bind_group"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(depth_view),
                },
            ],
        })
    }

    /// Writes the questions: draw i asks for `draws[i]`'s pixel and light slot (directional 0..8,
    /// point 8..24, spot 24..40; 40: none), every term zeroed.
    fn ask(&self, gpu: &Gpu, draws: &[((u32, u32), u32)]) {
        let asks: Vec<ProbeData> = (draws.iter())
            .map(|&((x, y), slot)| {
                let mut data = ProbeData::zeroed();
                data.pixel = [x, y, 0, 0];
                data.counts[3] = slot;
                data
            })
            .collect();
        gpu.queue
            .write_buffer(&self.asks, 0, bytemuck::cast_slice(&asks));
    }

    /// Records the copy of question `draw` into the probe buffer (before its draw).
    fn record_ask(&self, encoder: &mut wgpu::CommandEncoder, draw: usize) {
        let size = PROBE as u64;
        encoder.copy_buffer_to_buffer(&self.asks, size * draw as u64, &self.buffer, 0, size);
    }

    /// Records the copy of the probe buffer into answer `draw` (after its draw).
    fn record_answer(&self, encoder: &mut wgpu::CommandEncoder, draw: usize) {
        let size = PROBE as u64;
        encoder.copy_buffer_to_buffer(&self.buffer, 0, &self.answers, size * draw as u64, size);
    }

    /// Maps the answers (after the submission holding the draws) and reads the first `draws`.
    fn read(&self, gpu: &Gpu, draws: usize) -> Result<Vec<ProbeData>, String> {
        let bytes = super::readback::map_read(gpu, &self.answers, PROBE as u64 * draws as u64)?;
        Ok((bytes.chunks_exact(PROBE as usize))
            .map(bytemuck::pod_read_unaligned::<ProbeData>)
            .collect())
    }
}

impl Renderer {
    /// The pixel inspector: every term of the toon shading at each of `pixels` of the frame
    /// `camera` sees (from the scene shader's own `fs_probe`), and each pixel's colour through the
    /// frame. The frame is rendered as `render` would (the targets hold it afterwards, and the
    /// next `render` of the same camera has nothing to do). `data.pixel[2]` is 0 where no object
    /// covers the pixel (the sky).
    pub fn probe_pixels(
        &mut self,
        camera: &Camera,
        pixels: &[(u32, u32)],
    ) -> Result<Vec<Probed>, String> {
        let (w, h) = (self.targets.width, self.targets.height);
        if let Some((x, y)) = pixels.iter().find(|(x, y)| *x >= w || *y >= h) {
            return Err(format!("pixel {x},{y} is outside the {w}x{h} frame"));
        }
        if !self.scene_pass.can_probe() {
            return Err(format!(
                "{} has no `fs_probe` entry point, so its pixels cannot be inspected \
                 (the built-in one has it: compare with `toonbox init`)",
                crate::shader::passes::PassId::Scene.shader()
            ));
        }
        // The buffers first (the trace's copies among them): one probe draw per (pixel, light),
        // as the shader probes one light a draw, by its slot.
        let post_passes = self.post.runnable(false).len();
        let [d, p, s] = self.scene.light_counts.map(|c| c as usize);
        let mut slots: Vec<u32> = (0..d.min(PROBE_LIGHTS[0]))
            .chain((0..p.min(PROBE_LIGHTS[1])).map(|i| 8 + i))
            .chain((0..s.min(PROBE_LIGHTS[2])).map(|i| 24 + i))
            .map(|slot| slot as u32)
            .collect();
        if slots.is_empty() {
            slots.push(NO_LIGHT);
        }
        let draws: Vec<((u32, u32), u32)> = (pixels.iter())
            .flat_map(|&px| slots.iter().map(move |&slot| (px, slot)))
            .collect();
        let trace_slots = TraceCopies::steps(post_passes) * pixels.len();
        let roomy = |b: &ProbeBuffers| b.capacity >= draws.len() && b.trace_slots >= trace_slots;
        if !self.probe.as_ref().is_some_and(roomy) {
            self.probe = Some(ProbeBuffers::new(&self.gpu, draws.len(), trace_slots));
        }
        if (self.probe_targets.as_ref()).is_none_or(|t| (t.width, t.height) != (w, h)) {
            self.probe_targets = Some(super::targets::Targets::new(&self.gpu, w, h));
        }
        // The frame, traced.
        let Some(trace) = self.probe.as_ref().map(|b| b.trace(pixels, post_passes)) else {
            unreachable!("made above")
        };
        self.render_traced(camera, &trace);
        let runnable = self.post.runnable(false);
        let traced_post = matches!((self.settings.view, self.solo), (super::View::Final, None));
        // The terms: a depth pre-pass into the inspector's own targets, then the probe draws.
        let variants = self.scene.variants();
        (self.scene_pass)
            .ensure_probes(&self.gpu, &variants)
            .map_err(|e| e.to_string())?;
        let (visible, _) = self.prepare(camera);
        let shadows = self.shadows_on();
        let prepass = super::scene_pass::Draw {
            clear: self.clear_color(),
            depth_only: true,
            shadows,
        };
        let (Some(buffers), Some(targets)) = (&mut self.probe, &self.probe_targets) else {
            unreachable!("made above")
        };
        let group = buffers.bind_group(&self.gpu, &self.layouts.probe, targets);
        buffers.ask(&self.gpu, &draws);
        let mut encoder =
            (self.gpu.device).create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("Renderer::probe"),
            });
        let scene = &self.scene;
        (self.scene_pass).record_objects(&mut encoder, targets, scene, &visible, prepass);
        for (i, &(pixel, _)) in draws.iter().enumerate() {
            buffers.record_ask(&mut encoder, i);
            let draw = (&mut encoder, targets, scene, visible.as_slice());
            (self.scene_pass).record_probe(draw, shadows, &group, pixel);
            buffers.record_answer(&mut encoder, i);
        }
        self.gpu.queue.submit([encoder.finish()]);
        let answers = buffers.read(&self.gpu, draws.len())?;
        let colours = trace.read(&self.gpu)?;
        let post_names: Vec<(usize, String, bool)> = (runnable.iter())
            .map(|&n| {
                let shader = self.post.nodes()[n].shader.clone();
                (n, shader, self.post.reads_geometry(n))
            })
            .collect();
        let probed = (pixels.iter().enumerate()).map(|(k, &pixel)| {
            let mine = &answers[k * slots.len()..(k + 1) * slots.len()];
            let mut data = mine[0];
            for (answer, &slot) in mine.iter().zip(&slots) {
                if slot < NO_LIGHT {
                    data.lights[slot as usize] = answer.lights[slot as usize];
                }
            }
            let c = &colours[k];
            let stages = TRACED_STAGES
                .iter()
                .copied()
                .zip(c.iter().copied())
                .collect();
            let scene_color = c[TRACED_STAGES.len() - 1];
            let post = (post_names.iter().enumerate())
                .filter(|_| traced_post)
                .map(|(position, (node, shader, outline))| PostStep {
                    node: *node,
                    shader: shader.clone(),
                    outline: *outline,
                    before: position
                        .checked_sub(1)
                        .map_or(scene_color, |b| c[TRACED_STAGES.len() + b]),
                    after: c[TRACED_STAGES.len() + position],
                })
                .collect();
            let trace = PixelTrace {
                stages,
                post,
                final_color: c[trace.final_step()],
            };
            Probed { pixel, data, trace }
        });
        Ok(probed.collect())
    }

    /// One pixel's terms (see `probe_pixels`), and the finished frame's pixel there.
    pub fn probe(
        &mut self,
        camera: &Camera,
        pixel: (u32, u32),
    ) -> Result<(ProbeData, [u8; 4]), String> {
        let probed = self.probe_pixels(camera, &[pixel])?;
        let first = probed.into_iter().next().ok_or("nothing was probed")?;
        Ok((first.data, first.trace.final_color))
    }

    /// A frame of the `ramp-coords` view at the renderer's size, and each pixel's object id
    /// (index + 1; 0: none): what the ramp painter's band mask is made from.
    pub fn ramp_coords_and_ids(
        &mut self,
        camera: &Camera,
    ) -> Result<(image::RgbaImage, Vec<u32>), String> {
        let size = (self.targets.width, self.targets.height);
        let time = self.time;
        let coords = (self.render_image(camera, size, super::View::RampCoords, time))
            .map_err(|e| e.to_string())?;
        // The targets still hold that frame (same size: nothing was made anew).
        let bytes = super::readback::read_rgba8(&self.gpu, &self.targets.id)?;
        // Four u32 channels per pixel; the id is the first.
        let ids = (bytes.chunks_exact(16))
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        Ok((coords, ids))
    }
}
