//! The jump flood (`shaders/scene/flood.wgsl`): the distance field a post pass reads as
//! `scene_flood`. Before a chain node that reads it, the seed pass marks the pixels of the node's
//! outline group (from the id buffer and the scene's objects table); then steps whose offsets
//! halve from the reach down to one pixel carry each pixel's nearest seed. An outline 256 pixels
//! wide costs four steps more than one 16 pixels wide, not 256² / 16² more taps.
//!
//! Offsets of `COARSE_FROM` pixels and more run at half resolution (a quarter of the pixels, still
//! holding full-resolution seed positions): the field is brought down once, flooded coarsely,
//! brought back up (each pixel keeps the nearer of its own seed and its coarse texel's), and the
//! last full-resolution steps (2 and 1 px) settle the pixels near the seeds exactly; far out, a
//! distance can come out a few hundredths of a pixel long (the seed the way down kept for its 2×2
//! pixels), which the compose's one-pixel edge ramp hides. On a
//! software rasteriser a full-resolution step costs as much as the compose itself, so this is
//! what keeps a 256 px outline within 1.6× the cost of a 16 px one.
//!
//! Fields are `R32Uint` (a seed packed x | y << 16): two at full resolution used in turn, two at
//! half. Where the adapter has compute shaders with storage textures each pass is a compute
//! dispatch (no rasteriser set-up per pass), elsewhere a full-screen fragment pass; both run the
//! same WGSL function per pixel and give the same field (`tests/library/lines.rs` compares them). The plan
//! (`plan`) puts the seed where the last step lands in the first full field, so the chain's bind
//! groups always read the same texture.

use std::collections::HashMap;

use super::context::Gpu;
use super::gpu_util::{color_pass, screen_pipeline, shader_module, uint_texture, uniform};
use super::pass::PassError;
use super::targets::{Targets, frame_texture};
use crate::shader::passes::PassId;
use crate::shader::{Library, compile};

const FLOOD_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// Floods whose first offset is this many pixels or more run their offsets of 2 px and more at
/// half resolution (shorter ones take at most four full-resolution steps anyway).
pub const COARSE_FROM: i32 = 16;
/// Uniform entries: full-resolution steps (offset 2^i), half-resolution steps (2^i half-res
/// pixels), then one seed group per flooding chain node.
const FULL_STEPS: u64 = 0;
const HALF_STEPS: u64 = 16;
const SEEDS: u64 = 32;
/// Chain nodes past this many that read the flood share the last seed-group entry.
pub const FLOOD_NODES: u64 = 32;
const ENTRY_STRIDE: u64 = 256;
/// What a field is cleared to: no seed anywhere (flood.wgsl's NO_SEED packed in both halves).
const NO_SEED: wgpu::Color = wgpu::Color {
    r: 4294967295.0,
    g: 0.0,
    b: 0.0,
    a: 0.0,
};
/// The fields: full resolution 0 and 1 (the result is always 0), half resolution 2 and 3.
const RESULT: usize = 0;
const HALF: usize = 2;

/// Mirrors `Step` in flood.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct StepUniform {
    offset: i32,
    group: u32,
    scale: u32,
    _pad: u32,
}

/// What one pass of a flood does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Seed,
    /// Full field → half field: each texel the nearest of its 2×2 pixels' seeds.
    Down,
    Step,
    /// Half field (`coarse`) and the seeded full field (`source`) → full field.
    Up,
    /// No pipelines: field 0 cleared to "no seed".
    Clear,
}

/// One pass: what it does, the field it draws into, the fields it reads, its uniform entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Draw {
    pub kind: Kind,
    pub into: usize,
    pub source: usize,
    pub coarse: usize,
    entry: u64,
}

/// The step offsets, largest first, that carry every seed at least `reach` pixels: powers of two
/// from the one below the next power of two above `reach` down to 1 (one step when reach ≤ 1).
pub fn step_offsets(reach: f32) -> Vec<i32> {
    let reach = reach.clamp(1.0, 4096.0).ceil() as u32;
    let first = (reach + 1).next_power_of_two() / 2;
    std::iter::successors(Some(first.max(1) as i32), |k| (*k > 1).then_some(k / 2)).collect()
}

/// The passes of a flood out to `reach` for the chain node in seed-group entry `seed_entry`, in
/// order, ending in field 0.
pub fn plan(reach: f32, seed_entry: u64) -> Vec<Draw> {
    let offsets = step_offsets(reach);
    // Coarse: every offset of 2 px and more, as half-resolution offsets of 1 texel and more (a
    // flood of its own, down to one texel); then 2 and 1 px at full resolution settle the pixels
    // near the seeds exactly. Far out, a pixel's seed is the nearest of those the way down kept
    // (one per 2×2 pixels): its distance can be a few hundredths of a pixel long. Short reaches
    // stay at full resolution.
    let (coarse, fine): (Vec<i32>, Vec<i32>) = match offsets.first() {
        Some(&first) if first >= COARSE_FROM => (
            offsets.iter().copied().filter(|k| *k >= 2).collect(),
            vec![2, 1],
        ),
        _ => (vec![], offsets),
    };
    let other = |field: usize| 1 - field;
    let log2 = |k: i32| k.trailing_zeros() as u64;
    // Full-resolution passes after the seed: the way up (if any) and the fine steps; the seed
    // goes where that many flips end in field 0.
    let flips = fine.len() + usize::from(!coarse.is_empty());
    let seeded = flips % 2;
    let draw = |kind, into, source, coarse, entry| Draw {
        kind,
        into,
        source,
        coarse,
        entry,
    };
    let mut out = vec![draw(Kind::Seed, seeded, other(seeded), HALF, seed_entry)];
    let mut current = seeded;
    if !coarse.is_empty() {
        out.push(draw(Kind::Down, HALF, seeded, HALF + 1, 0));
        let mut half = HALF;
        for k in &coarse {
            let into = 2 * HALF + 1 - half;
            out.push(draw(
                Kind::Step,
                into,
                half,
                half,
                HALF_STEPS + log2(*k / 2),
            ));
            half = into;
        }
        current = other(seeded);
        out.push(draw(Kind::Up, current, seeded, half, 0));
    }
    for k in &fine {
        let into = other(current);
        out.push(draw(Kind::Step, into, current, HALF, FULL_STEPS + log2(*k)));
        current = into;
    }
    debug_assert_eq!(current, RESULT);
    out
}

/// Seed, down, step, up, and the `jfa` view's picture of the field.
struct Pipelines {
    seed: wgpu::RenderPipeline,
    down: wgpu::RenderPipeline,
    step: wgpu::RenderPipeline,
    up: wgpu::RenderPipeline,
    show: wgpu::RenderPipeline,
}

/// The compute versions of seed, down, step and up, and their layout (the fragment one plus the
/// storage texture written).
struct Compute {
    layout: wgpu::BindGroupLayout,
    seed: wgpu::ComputePipeline,
    down: wgpu::ComputePipeline,
    step: wgpu::ComputePipeline,
    up: wgpu::ComputePipeline,
}

/// Which fields a pass's bind group reads (source, coarse) and, for a compute pass, writes.
type GroupKey = (usize, usize, Option<usize>);

/// The four fields at one frame size, and the bind groups made so far for the current id buffer
/// and objects table.
struct Fields {
    size: (u32, u32),
    generation: u64,
    views: [wgpu::TextureView; 4],
    objects: Option<wgpu::TextureView>,
    groups: HashMap<GroupKey, wgpu::BindGroup>,
}

pub struct FloodPass {
    layout: wgpu::BindGroupLayout,
    /// None when the GPU refused them (then the field holds no seed anywhere, and `refused`
    /// says why).
    pipelines: Option<Pipelines>,
    pub refused: Option<PassError>,
    /// None where the adapter has no compute with storage textures (or refused it).
    compute: Option<Compute>,
    /// Flood by compute dispatches when there are compute pipelines (on by default; the tests
    /// and the benchmark switch it to compare).
    pub use_compute: bool,
    uniform: wgpu::Buffer,
    fields: Option<Fields>,
    /// Passes drawn so far (what the tests count).
    pub passes_drawn: u64,
}

impl FloodPass {
    /// The fields, while they exist (made on the first flood, at the frame's size).
    pub fn memory(&self, m: &mut super::memory::MemoryUse) {
        use super::memory::MemoryKind;
        for view in self.fields.iter().flat_map(|f| &f.views) {
            m.view(MemoryKind::Flood, view);
        }
        m.buffer(MemoryKind::Other, &self.uniform);
    }

    pub fn new(gpu: &Gpu) -> FloodPass {
        let device = &gpu.device;
        let texture = |binding| uint_texture(binding, wgpu::ShaderStages::FRAGMENT);
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("FloodPass::layout"),
            entries: &[
                texture(0),
                texture(1),
                texture(2),
                uniform(3, wgpu::ShaderStages::FRAGMENT, true),
                texture(4),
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
        let compute = (device.limits().max_storage_textures_per_shader_stage >= 1)
            .then(|| gpu.scoped(|_| Self::compute(gpu)).ok().flatten())
            .flatten();
        let mut entries = vec![0u8; ((SEEDS + FLOOD_NODES) * ENTRY_STRIDE) as usize];
        for (first, scale) in [(FULL_STEPS, 1), (HALF_STEPS, 2)] {
            for i in 0..16 {
                let step = StepUniform {
                    offset: 1 << i,
                    group: 0,
                    scale,
                    _pad: 0,
                };
                let at = ((first + i) * ENTRY_STRIDE) as usize;
                entries[at..at + 16].copy_from_slice(bytemuck::bytes_of(&step));
            }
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
            use_compute: compute.is_some(),
            compute,
            uniform,
            fields: None,
            passes_drawn: 0,
        }
    }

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
        let pipeline = |label, entry, format| {
            let stages = (&module, &module, entry);
            screen_pipeline(gpu, label, &pipeline_layout, stages, format, &[])
        };
        Ok(Pipelines {
            seed: pipeline("FloodPass::seed", "fs_seed", FLOOD_FORMAT),
            down: pipeline("FloodPass::down", "fs_down", FLOOD_FORMAT),
            step: pipeline("FloodPass::step", "fs_step", FLOOD_FORMAT),
            up: pipeline("FloodPass::up", "fs_up", FLOOD_FORMAT),
            show: pipeline("FloodPass::show", "fs_show", gpu.color_format),
        })
    }

    /// The compute pipelines, or none if the shader does not build.
    fn compute(gpu: &Gpu) -> Option<Compute> {
        let device = &gpu.device;
        let shader = compile(&Library::default(), PassId::Flood.shader(), None).ok()?;
        let module = shader_module(device, "FloodPass::compute_module", &shader);
        let stage = wgpu::ShaderStages::COMPUTE;
        let texture = |binding| uint_texture(binding, stage);
        let output = wgpu::BindGroupLayoutEntry {
            binding: 5,
            visibility: stage,
            ty: wgpu::BindingType::StorageTexture {
                access: wgpu::StorageTextureAccess::WriteOnly,
                format: FLOOD_FORMAT,
                view_dimension: wgpu::TextureViewDimension::D2,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("FloodPass::compute_layout"),
            entries: &[
                texture(0),
                texture(1),
                texture(2),
                uniform(3, stage, true),
                texture(4),
                output,
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("FloodPass::compute_pipeline_layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = |entry| {
            gpu.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("FloodPass::compute"),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        Some(Compute {
            seed: pipeline("cs_seed"),
            down: pipeline("cs_down"),
            step: pipeline("cs_step"),
            up: pipeline("cs_up"),
            layout,
        })
    }

    /// Whether this adapter floods with compute dispatches.
    pub fn has_compute(&self) -> bool {
        self.compute.is_some()
    }

    /// The field the last flood left (what a chain node binds as `scene_flood`), made at the
    /// targets' size if it is not yet.
    /// Lets the fields go (the next `result` or `record` makes them again).
    pub fn release(&mut self) {
        self.fields = None;
    }

    pub fn result(&mut self, gpu: &Gpu, targets: &Targets) -> &wgpu::TextureView {
        let storage = self.compute.is_some();
        &ensure_fields(&mut self.fields, gpu, targets, storage).views[RESULT]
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
        let entry = SEEDS + (node as u64).min(FLOOD_NODES - 1);
        let seed = StepUniform {
            offset: 0,
            group,
            scale: 1,
            _pad: 0,
        };
        let bytes = bytemuck::bytes_of(&seed);
        (gpu.queue).write_buffer(&self.uniform, entry * ENTRY_STRIDE, bytes);
        let draws = match self.pipelines {
            Some(_) => plan(reach, entry),
            None => vec![Draw {
                kind: Kind::Clear,
                into: RESULT,
                source: 1,
                coarse: HALF,
                entry: 0,
            }],
        };
        let fields = ensure_fields(&mut self.fields, gpu, targets, self.compute.is_some());
        let compute = self
            .compute
            .as_ref()
            .filter(|_| self.use_compute && self.pipelines.is_some());
        if fields.objects.as_ref() != Some(objects) {
            fields.groups.clear();
            fields.objects = Some(objects.clone());
        }
        let key = |d: &Draw| (d.source, d.coarse, compute.map(|_| d.into));
        for draw in &draws {
            if !fields.groups.contains_key(&key(draw)) {
                let layout = compute.map_or(&self.layout, |c| &c.layout);
                let layout = (layout, &self.uniform);
                let group = bind_group(gpu, layout, targets, objects, &fields.views, key(draw));
                fields.groups.insert(key(draw), group);
            }
        }
        if let Some(c) = compute {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("FloodPass::compute"),
                timestamp_writes: None,
            });
            for draw in &draws {
                pass.set_pipeline(match draw.kind {
                    Kind::Seed => &c.seed,
                    Kind::Down => &c.down,
                    Kind::Up => &c.up,
                    Kind::Step | Kind::Clear => &c.step,
                });
                let group = &fields.groups[&key(draw)];
                pass.set_bind_group(0, group, &[(draw.entry * ENTRY_STRIDE) as u32]);
                let size = fields.size;
                let (w, h) = match draw.into >= HALF {
                    true => (size.0.div_ceil(2), size.1.div_ceil(2)),
                    false => size,
                };
                pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
                self.passes_drawn += 1;
            }
            return;
        }
        for draw in &draws {
            let into = &fields.views[draw.into];
            let mut pass = color_pass(encoder, "FloodPass::pass", into, NO_SEED);
            self.passes_drawn += 1;
            let Some(p) = &self.pipelines else {
                continue;
            };
            pass.set_pipeline(match draw.kind {
                Kind::Seed => &p.seed,
                Kind::Down => &p.down,
                Kind::Up => &p.up,
                Kind::Step | Kind::Clear => &p.step,
            });
            let group = &fields.groups[&key(draw)];
            pass.set_bind_group(0, group, &[(draw.entry * ENTRY_STRIDE) as u32]);
            pass.draw(0..3, 0..1);
        }
    }

    /// Draws the last flood's field as a picture into `into` (the `jfa` view).
    pub fn record_show(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        into: &wgpu::TextureView,
    ) {
        let (Some(p), Some(fields)) = (&self.pipelines, &mut self.fields) else {
            return;
        };
        let Some(objects) = fields.objects.clone() else {
            return;
        };
        let key = (RESULT, HALF, None);
        if !fields.groups.contains_key(&key) {
            let layout = (&self.layout, &self.uniform);
            let group = bind_group(gpu, layout, targets, &objects, &fields.views, key);
            fields.groups.insert(key, group);
        }
        let group = &fields.groups[&key];
        let mut pass = color_pass(encoder, "FloodPass::show", into, wgpu::Color::BLACK);
        pass.set_pipeline(&p.show);
        pass.set_bind_group(0, group, &[0]);
        pass.draw(0..3, 0..1);
    }
}

/// The bind group reading field `source` and half field `coarse` and, for a compute pass,
/// writing `into` (never one it reads: `plan` keeps them apart).
fn bind_group(
    gpu: &Gpu,
    (layout, uniform): (&wgpu::BindGroupLayout, &wgpu::Buffer),
    targets: &Targets,
    objects: &wgpu::TextureView,
    views: &[wgpu::TextureView; 4],
    (source, coarse, into): GroupKey,
) -> wgpu::BindGroup {
    let view = |binding, view| wgpu::BindGroupEntry {
        binding,
        resource: wgpu::BindingResource::TextureView(view),
    };
    let mut entries = vec![
        view(0, &targets.id_view),
        view(1, objects),
        view(2, &views[source]),
        wgpu::BindGroupEntry {
            binding: 3,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: uniform,
                offset: 0,
                size: wgpu::BufferSize::new(16),
            }),
        },
        view(4, &views[coarse]),
    ];
    entries.extend(into.map(|i| view(5, &views[i])));
    gpu.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("FloodPass::group"),
        layout,
        entries: &entries,
    })
}

/// The fields at the targets' size (made again after a resize).
fn ensure_fields<'a>(
    fields: &'a mut Option<Fields>,
    gpu: &Gpu,
    targets: &Targets,
    storage: bool,
) -> &'a mut Fields {
    let size = (targets.width, targets.height);
    let current =
        (fields.as_ref()).is_some_and(|f| f.size == size && f.generation == targets.generation);
    if !current {
        let mut usage =
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        if storage {
            usage |= wgpu::TextureUsages::STORAGE_BINDING;
        }
        let half = (size.0.div_ceil(2), size.1.div_ceil(2));
        let view = |size| {
            frame_texture(gpu, "FloodPass::field", size, FLOOD_FORMAT, usage)
                .create_view(&Default::default())
        };
        *fields = Some(Fields {
            size,
            generation: targets.generation,
            views: [view(size), view(size), view(half), view(half)],
            objects: None,
            groups: HashMap::new(),
        });
    }
    fields.get_or_insert_with(|| unreachable!("made above"))
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn every_plan_ends_in_field_0_and_never_reads_what_it_draws_into() {
        for reach in [1.0, 2.0, 3.0, 4.0, 8.0, 17.0, 64.0, 256.0] {
            let draws = plan(reach, SEEDS);
            assert_eq!(draws.last().map(|d| d.into), Some(RESULT), "{reach}");
            for d in &draws {
                assert!(d.into != d.source && d.into != d.coarse, "{reach}: {d:?}");
            }
            let offsets = step_offsets(reach);
            let expected = match offsets[0] >= COARSE_FROM {
                // Seed, down, the coarse steps (all but 1 px), up, 2 and 1 px.
                true => 1 + 1 + (offsets.len() - 1) + 1 + 2,
                false => 1 + offsets.len(),
            };
            assert_eq!(draws.len(), expected, "{reach}");
        }
        // Four more coarse steps from 16 to 256 px, nothing else.
        assert_eq!(plan(256.0, SEEDS).len() - plan(16.0, SEEDS).len(), 4);
    }
}
