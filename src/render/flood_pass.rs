//! The jump flood (`shaders/scene/flood.wgsl`): the distance field a post pass reads as
//! `scene_flood`. Before a chain node that reads it, the seed step marks the pixels of the node's
//! outline group (from the id buffer and the scene's objects table), then log2(reach) steps
//! propagate each pixel's nearest seed, the offsets halving down to one pixel. An outline 256
//! pixels wide costs four steps more than one 16 pixels wide, not 256² / 16² more taps.
//!
//! The field is two `Rg16Uint` targets used in turn; the seed goes into whichever one makes the
//! last step land in the first, so the chain's bind groups always read the same texture.

use super::context::Gpu;
use super::gpu_util::{shader_module, uniform};
use super::renderer::PassError;
use super::targets::{COLOR_FORMAT, Targets, frame_texture};
use crate::shader::passes::PassId;
use crate::shader::{Library, compile};

const FLOOD_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg16Uint;
/// Uniform entries: one per step offset (2^i), then one seed group per flooding chain node.
const STEP_ENTRIES: u64 = 16;
/// Chain nodes past this many that read the flood share the last seed-group entry.
pub const FLOOD_NODES: u64 = 32;
const ENTRY_STRIDE: u64 = 256;
/// What a field is cleared to: no seed anywhere (flood.wgsl's NO_SEED in both channels).
const NO_SEED: wgpu::Color = wgpu::Color {
    r: 65535.0,
    g: 65535.0,
    b: 0.0,
    a: 0.0,
};

/// Mirrors `Step` in flood.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct StepUniform {
    offset: i32,
    group: u32,
    _pad: [u32; 2],
}

/// Seed, step, and the `jfa` view's picture of the field.
struct Pipelines {
    seed: wgpu::RenderPipeline,
    step: wgpu::RenderPipeline,
    show: wgpu::RenderPipeline,
}

/// The two fields at one frame size, and the bind groups that read each (for the current id
/// buffer and objects table).
struct Fields {
    size: (u32, u32),
    generation: u64,
    views: [wgpu::TextureView; 2],
    /// `reads[i]` reads field i as `source` (so it draws into the other one).
    reads: Option<(wgpu::TextureView, [wgpu::BindGroup; 2])>,
}

pub struct FloodPass {
    layout: wgpu::BindGroupLayout,
    /// The seed and step pipelines; none when the GPU refused them (then the field holds no seed
    /// anywhere, and `refused` says why).
    pipelines: Option<Pipelines>,
    pub refused: Option<PassError>,
    uniform: wgpu::Buffer,
    fields: Option<Fields>,
    /// Steps drawn so far (what the tests count).
    pub steps_drawn: u64,
}

/// The step offsets, largest first, that carry every seed at least `reach` pixels: powers of two
/// from the one below the next power of two above `reach` down to 1 (one step when reach ≤ 1).
pub fn step_offsets(reach: f32) -> Vec<i32> {
    let reach = reach.clamp(1.0, 4096.0).ceil() as u32;
    let first = (reach + 1).next_power_of_two() / 2;
    std::iter::successors(Some(first.max(1) as i32), |k| (*k > 1).then_some(k / 2)).collect()
}

impl FloodPass {
    pub fn new(gpu: &Gpu) -> FloodPass {
        let device = &gpu.device;
        let texture = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Uint,
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("FloodPass::layout"),
            entries: &[
                texture(0),
                texture(1),
                texture(2),
                uniform(3, wgpu::ShaderStages::FRAGMENT, true),
            ],
        });
        let built = gpu
            .scoped(|_| Self::pipelines(gpu, &layout))
            .map_err(PassError::Refused)
            .and_then(|built| built);
        let (pipelines, refused) = match built {
            Ok(p) => (Some(p), None),
            Err(e) => (None, Some(e)),
        };
        let mut entries = vec![0u8; ((STEP_ENTRIES + FLOOD_NODES) * ENTRY_STRIDE) as usize];
        for i in 0..STEP_ENTRIES as usize {
            let step = StepUniform {
                offset: 1 << i,
                group: 0,
                _pad: [0; 2],
            };
            let at = i * ENTRY_STRIDE as usize;
            entries[at..at + 16].copy_from_slice(bytemuck::bytes_of(&step));
        }
        let uniform = super::gpu_util::buffer(
            gpu,
            "FloodPass::steps",
            &entries,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        FloodPass {
            layout,
            pipelines,
            refused,
            uniform,
            fields: None,
            steps_drawn: 0,
        }
    }

    /// The seed and step pipelines.
    fn pipelines(gpu: &Gpu, layout: &wgpu::BindGroupLayout) -> Result<Pipelines, PassError> {
        let path = PassId::Flood.shader();
        let shader = compile(&Library::default(), path, None)
            .map_err(|d| PassError::Refused(format!("{path}: {}", d[0])))?;
        let module = shader_module(&gpu.device, "FloodPass::module", &shader);
        let pipeline_layout =
            (gpu.device).create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("FloodPass::pipeline_layout"),
                bind_group_layouts: &[Some(layout)],
                immediate_size: 0,
            });
        let pipeline = |label, entry, format: wgpu::TextureFormat| {
            gpu.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets: &[Some(format.into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        Ok(Pipelines {
            seed: pipeline("FloodPass::seed", "fs_seed", FLOOD_FORMAT),
            step: pipeline("FloodPass::step", "fs_step", FLOOD_FORMAT),
            show: pipeline("FloodPass::show", "fs_show", COLOR_FORMAT),
        })
    }

    /// The field the last flood left (what a chain node binds as `scene_flood`), made at the
    /// targets' size if it is not yet.
    pub fn result(&mut self, gpu: &Gpu, targets: &Targets) -> &wgpu::TextureView {
        &ensure_fields(&mut self.fields, gpu, targets).views[0]
    }

    /// Floods the seeds of outline `group` (0: every object) at least `reach` pixels out, into
    /// `result`. `node` is the chain node asking (its seed group has its own uniform entry).
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        objects: &wgpu::TextureView,
        node: usize,
        group: u32,
        reach: f32,
    ) {
        let slot = STEP_ENTRIES + (node as u64).min(FLOOD_NODES - 1);
        let seed = StepUniform {
            offset: 0,
            group,
            _pad: [0; 2],
        };
        gpu.queue.write_buffer(
            &self.uniform,
            slot * ENTRY_STRIDE,
            bytemuck::bytes_of(&seed),
        );
        let (layout, uniform) = (&self.layout, &self.uniform);
        let pipelines = self.pipelines.as_ref();
        let mut drawn = 0;
        let fields = ensure_fields(&mut self.fields, gpu, targets);
        let stale = (fields.reads.as_ref()).is_none_or(|(o, _)| o != objects);
        if stale {
            let group_reading = |source: &wgpu::TextureView| {
                let view = |binding, view| wgpu::BindGroupEntry {
                    binding,
                    resource: wgpu::BindingResource::TextureView(view),
                };
                gpu.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("FloodPass::group"),
                    layout,
                    entries: &[
                        view(0, &targets.id_view),
                        view(1, objects),
                        view(2, source),
                        wgpu::BindGroupEntry {
                            binding: 3,
                            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                buffer: uniform,
                                offset: 0,
                                size: wgpu::BufferSize::new(16),
                            }),
                        },
                    ],
                })
            };
            let groups = [
                group_reading(&fields.views[0]),
                group_reading(&fields.views[1]),
            ];
            fields.reads = Some((objects.clone(), groups));
        }
        // Without pipelines: one pass that clears field 0 to "no seed".
        let offsets = match pipelines {
            Some(_) => step_offsets(reach),
            None => vec![],
        };
        // The seed goes where the last step's output is field 0.
        let mut target = offsets.len() % 2;
        let mut draws: Vec<(usize, u64, bool)> = vec![(target, slot, true)];
        for k in &offsets {
            target = 1 - target;
            draws.push((target, k.trailing_zeros() as u64, false));
        }
        let Some((_, groups)) = &fields.reads else {
            return;
        };
        for (into, entry, is_seed) in draws {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("FloodPass::step"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &fields.views[into],
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(NO_SEED),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let Some(p) = pipelines else {
                continue;
            };
            pass.set_pipeline(if is_seed { &p.seed } else { &p.step });
            // Drawing into field `into` reads the other one.
            pass.set_bind_group(0, &groups[1 - into], &[(entry * ENTRY_STRIDE) as u32]);
            pass.draw(0..3, 0..1);
            drawn += 1;
        }
        self.steps_drawn += drawn;
    }

    /// Draws the last flood's field as a picture into `into` (the `jfa` view).
    pub fn record_show(&self, encoder: &mut wgpu::CommandEncoder, into: &wgpu::TextureView) {
        let (Some(p), Some(fields)) = (&self.pipelines, &self.fields) else {
            return;
        };
        let Some((_, groups)) = &fields.reads else {
            return;
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("FloodPass::show"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: into,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&p.show);
        // groups[0] reads field 0, where every flood ends.
        pass.set_bind_group(0, &groups[0], &[0]);
        pass.draw(0..3, 0..1);
    }
}

/// The fields at the targets' size (made again after a resize).
fn ensure_fields<'a>(
    fields: &'a mut Option<Fields>,
    gpu: &Gpu,
    targets: &Targets,
) -> &'a mut Fields {
    let size = (targets.width, targets.height);
    let current =
        (fields.as_ref()).is_some_and(|f| f.size == size && f.generation == targets.generation);
    if !current {
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        let view = || {
            frame_texture(gpu, "FloodPass::field", size, FLOOD_FORMAT, usage)
                .create_view(&Default::default())
        };
        *fields = Some(Fields {
            size,
            generation: targets.generation,
            views: [view(), view()],
            reads: None,
        });
    }
    fields.get_or_insert_with(|| unreachable!("made above"))
}

#[cfg(test)]
mod tests {
    use super::step_offsets;

    #[test]
    fn the_steps_reach_at_least_as_far_as_asked_in_log2_steps() {
        assert_eq!(step_offsets(1.0), vec![1]);
        assert_eq!(step_offsets(8.0), vec![8, 4, 2, 1]);
        assert_eq!(step_offsets(16.0), vec![16, 8, 4, 2, 1]);
        assert_eq!(step_offsets(256.0).len(), 9);
        for reach in [1.0, 3.0, 7.5, 64.0, 200.0, 256.0] {
            // Offsets k, k/2, …, 1 carry a seed up to 2k − 1 pixels.
            let carried: i32 = step_offsets(reach).iter().sum();
            assert!(carried as f32 >= reach, "{reach}: {carried}");
        }
    }
}
