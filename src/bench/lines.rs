//! `toonbox bench --lines`: what the line methods cost on the default scene at `size`.
//! - The jump-flood wide outline (`shaders/post/wide_outline.wgsl`: seed, log2(width) flood steps
//!   and the compose) at 4, 16, 64 and 256 px, beside a brute-force dilation of the same widths
//!   (every pixel scans the disc of its width in the id buffer; the shader is here, in the bench,
//!   only for the comparison). The brute force at 256 px scans 16× the texels of 64 px: it is run
//!   only with `--frames` ≥ 100 (minutes on a software GPU); otherwise the table says so.
//! - The inverted hull with every material of the scene outlined, beside the scene pass.

use std::fmt::Write;

use super::{median, time_gpu, time_gpu_after};
use crate::document::{Document, SceneSource};
use crate::error::HostError;
use crate::param::ParamValue;
use crate::render::gpu_util::{color_pass, screen_pipeline, uint_texture};
use crate::render::pass::Drawing;
use crate::render::post_chain::Output;
use crate::render::readback::read_rgba8;
use crate::render::targets::COLOR_FORMAT;
use crate::render::{Gpu, Renderer};
use crate::scene::{Outline, PostPass};

const WIDTHS: [u32; 4] = [4, 16, 64, 256];

/// The brute-force dilation: `WIDTH` is a pipeline constant, so the loop bounds are constants.
const BRUTE_FORCE: &str = r#"
override WIDTH: i32 = 4;
@group(0) @binding(0) var ids: texture_2d<u32>;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) clip: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(clip.xy);
    let size = vec2<i32>(textureDimensions(ids));
    var nearest = 1e9;
    for (var dy = -WIDTH; dy <= WIDTH; dy++) {
        for (var dx = -WIDTH; dx <= WIDTH; dx++) {
            let q = clamp(p + vec2<i32>(dx, dy), vec2<i32>(0), size - 1);
            let seeded = textureLoad(ids, q, 0).r != 0u;
            let d = length(vec2<f32>(f32(dx), f32(dy)));
            nearest = select(nearest, min(nearest, d), seeded);
        }
    }
    let own = textureLoad(ids, p, 0).r != 0u;
    let ring = select(0.0, 1.0, (nearest <= f32(WIDTH)) & !own);
    return vec4<f32>(ring, ring, 0.0, 1.0);
}
"#;

/// One brute-force dilation pipeline per width, and the bind group reading the id buffer.
struct BruteForce {
    pipelines: Vec<(u32, wgpu::RenderPipeline)>,
    group: wgpu::BindGroup,
    texture: wgpu::Texture,
    output: wgpu::TextureView,
}

impl BruteForce {
    fn new(gpu: &Gpu, renderer: &Renderer) -> BruteForce {
        let device = &gpu.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("bench::brute_force"),
            source: wgpu::ShaderSource::Wgsl(BRUTE_FORCE.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("bench::brute_force"),
            entries: &[uint_texture(0, wgpu::ShaderStages::FRAGMENT)],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("bench::brute_force"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipelines = (WIDTHS.iter())
            .map(|&w| {
                let constants = [("WIDTH", w as f64)];
                let stages = (&module, &module, "fs_main");
                let label = "bench::brute_force";
                let pipeline = screen_pipeline(
                    gpu,
                    label,
                    &pipeline_layout,
                    stages,
                    COLOR_FORMAT,
                    &constants,
                );
                (w, pipeline)
            })
            .collect();
        let group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("bench::brute_force"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&renderer.targets.id_view),
            }],
        });
        let t = &renderer.targets;
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        let texture = crate::render::targets::frame_texture(
            gpu,
            "bench::brute_force_output",
            (t.width, t.height),
            COLOR_FORMAT,
            usage,
        );
        let output = texture.create_view(&Default::default());
        BruteForce {
            pipelines,
            group,
            texture,
            output,
        }
    }

    fn record(&self, encoder: &mut wgpu::CommandEncoder, width: u32) {
        let Some((_, pipeline)) = self.pipelines.iter().find(|(w, _)| *w == width) else {
            return;
        };
        let (label, black) = ("bench::brute_force", wgpu::Color::BLACK);
        let mut pass = color_pass(encoder, label, &self.output, black);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.group, &[]);
        pass.draw(0..3, 0..1);
    }
}

fn wide_outline(width: u32) -> PostPass {
    PostPass {
        shader: "shaders/post/wide_outline.wgsl".into(),
        enabled: true,
        params: [
            ("width".to_string(), ParamValue::F32(width as f32)),
            ("softness".to_string(), ParamValue::F32(0.0)),
        ]
        .into(),
    }
}

pub fn run_lines(size: (u32, u32), frames: usize) -> Result<String, HostError> {
    let frames = frames.max(1);
    let mut doc = Document::open(&SceneSource::default())?;
    // Every material outlined (2 px), and the chain: one wide outline per width.
    doc.edit(Default::default(), |scene| {
        for m in scene.materials.values_mut() {
            m.outline = Some(Outline::default());
        }
        scene.post = WIDTHS.iter().map(|&w| wide_outline(w)).collect();
        true
    });
    let gpu = Gpu::headless()?;
    let mut renderer = Renderer::new(&gpu, doc.inputs(), size.0, size.1);
    let camera = (doc.scene().camera(None).cloned())
        .ok_or_else(|| HostError::User("the default scene has no camera".into()))?;
    renderer.render(&camera);
    gpu.wait();
    let (visible, _) = renderer.prepare(&camera);
    let scene_ms = time_gpu(&gpu, frames, |e| renderer.record_scene(e, &visible, false));
    let hull_ms = time_gpu(&gpu, frames, |e| renderer.record_hulls(e, &visible));
    // The ids the flood and the brute force read: this frame's.
    renderer.render(&camera);
    gpu.wait();
    // The widths take turns, frame after frame, so a slow spell of the machine slows them all
    // alike and their ratios hold; the first two rounds warm up.
    let mut passes = Vec::new();
    // Per width: the flood by compute dispatches (where the adapter has them), by fragment passes.
    let mut samples = vec![[Vec::new(), Vec::new()]; WIDTHS.len()];
    let compute = renderer.post.flood.has_compute();
    {
        let (post, targets, scene) = (&mut renderer.post, &renderer.targets, &renderer.scene);
        let at = Drawing {
            gpu: &gpu,
            targets,
            scene,
        };
        for node in 0..WIDTHS.len() {
            let before = post.flood.passes_drawn;
            gpu.submit_timed("bench::count", |e| post.record_one(e, at, node));
            passes.push(post.flood.passes_drawn - before + 1);
        }
        for round in 0..frames + 2 {
            for (node, times) in samples.iter_mut().enumerate() {
                for (mode, by_compute) in [(0, true), (1, false)] {
                    post.flood.use_compute = by_compute && compute;
                    let ms = gpu.submit_timed("bench::jfa", |e| post.record_one(e, at, node));
                    if round >= 2 {
                        times[mode].push(std::time::Duration::from_secs_f64(ms / 1e3));
                    }
                }
            }
        }
        post.flood.use_compute = compute;
    }
    let jfa: Vec<Jfa> = (WIDTHS.iter().zip(passes).zip(samples))
        .map(|((&width, passes), [by_compute, by_fragments])| Jfa {
            width,
            passes,
            ms: median(by_compute),
            fragments_ms: median(by_fragments),
            by_compute: compute,
        })
        .collect();
    // What each JFA width drew (ring pixels of its output on white), to check the brute force
    // against: the same ring, or its timings mean nothing.
    let mut jfa_rings = Vec::new();
    for node in 0..WIDTHS.len() {
        let (post, targets, scene) = (&mut renderer.post, &renderer.targets, &renderer.scene);
        let at = Drawing {
            gpu: &gpu,
            targets,
            scene,
        };
        gpu.submit_timed("bench::jfa_ring", |e| post.record_one(e, at, node));
        let output = post.output_texture(Output::Ping(0), targets);
        let rgba = read_rgba8(&gpu, output).map_err(HostError::User)?;
        // Half covered or more (the compose's edge ramp gives d = width half): blue ≤ 214.
        jfa_rings.push(rgba.chunks_exact(4).filter(|p| p[2] < 215).count());
    }
    let brute = BruteForce::new(&gpu, &renderer);
    let mut brute_ms = Vec::new();
    for &w in &WIDTHS {
        let runs = match w {
            0..=16 => frames.min(10),
            17..=64 => 1,
            _ if frames >= 100 => 1,
            _ => 0,
        };
        let ms = (runs > 0).then(|| time_gpu_after(&gpu, 1, runs, |e| brute.record(e, w)));
        let ring = match ms {
            Some(_) => {
                let rgba = read_rgba8(&gpu, &brute.texture).map_err(HostError::User)?;
                Some(rgba.chunks_exact(4).filter(|p| p[0] > 128).count())
            }
            None => None,
        };
        brute_ms.push((w, ms.zip(ring)));
    }
    if let Some(e) = gpu.error_summary() {
        return Err(HostError::User(format!("{e}; timings are not valid")));
    }
    let rings = Rings {
        jfa: jfa_rings,
        brute: brute_ms.iter().map(|(_, b)| b.map(|b| b.1)).collect(),
    };
    let brute_ms: Vec<(u32, Option<f64>)> =
        brute_ms.iter().map(|(w, b)| (*w, b.map(|b| b.0))).collect();
    let stages = (scene_ms, hull_ms);
    Ok(report(size, frames, &gpu, stages, &jfa, &brute_ms, &rings))
}

/// One width's flood: its passes (with the compose) and median times by the default path (compute
/// where the adapter has it) and by fragment passes.
struct Jfa {
    width: u32,
    passes: u64,
    ms: f64,
    fragments_ms: f64,
    /// The default path is compute dispatches.
    by_compute: bool,
}

/// Ring pixels each method drew, per width (none: not run).
struct Rings {
    jfa: Vec<usize>,
    brute: Vec<Option<usize>>,
}

fn report(
    size: (u32, u32),
    frames: usize,
    gpu: &Gpu,
    (scene_ms, hull_ms): (f64, f64),
    jfa: &[Jfa],
    brute: &[(u32, Option<f64>)],
    rings: &Rings,
) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "toonbox bench --lines: the default scene, {}x{}, medians of {frames} frames (brute force: fewer)",
        size.0, size.1
    );
    let _ = writeln!(out, "adapter: {} ({:?})\n", gpu.info.name, gpu.info.backend);
    let _ = writeln!(
        out,
        "| width | JFA passes (flood + compose) | JFA ms | JFA ms, fragment passes | brute-force ms | brute ÷ JFA | ring px (JFA / brute) |"
    );
    let _ = writeln!(out, "|---:|---:|---:|---:|---:|---:|---:|");
    for (i, (j, (_, b))) in jfa.iter().zip(brute).enumerate() {
        let (w, steps, ms, fragments) = (j.width, j.passes, j.ms, j.fragments_ms);
        let (b, ratio) = match b {
            Some(b) => (format!("{b:.1}"), format!("{:.1}×", b / ms.max(1e-6))),
            None => ("not run (use --frames 100)".into(), "—".into()),
        };
        let brute_ring = rings.brute[i].map_or("—".into(), |r| r.to_string());
        let ring = format!("{} / {brute_ring}", rings.jfa[i]);
        let _ = writeln!(
            out,
            "| {w} px | {steps} | {ms:.2} | {fragments:.2} | {b} | {ratio} | {ring} |"
        );
    }
    let jfa_at = |w: u32| jfa.iter().find(|j| j.width == w).map_or(0.0, |j| j.ms);
    let fragments_at = |w: u32| {
        jfa.iter()
            .find(|j| j.width == w)
            .map_or(0.0, |j| j.fragments_ms)
    };
    let brute_at = |w: u32| brute.iter().find(|b| b.0 == w).and_then(|b| b.1);
    let _ = writeln!(out, "\n| stage | median ms |\n|---|---:|");
    let _ = writeln!(out, "| scene pass | {scene_ms:.2} |");
    let _ = writeln!(
        out,
        "| inverted hull (every material, 2 px) | {hull_ms:.2} |"
    );
    let verdict = |ok: bool| if ok { "met" } else { "MISSED" };
    let growth = jfa_at(256) / jfa_at(16).max(1e-6);
    let path = if jfa.iter().all(|j| j.by_compute) {
        "compute"
    } else {
        "fragment passes"
    };
    let _ = writeln!(
        out,
        "\ngoal: JFA 256 px ÷ JFA 16 px <= 1.6 ({path}): {growth:.2}, {}",
        verdict(growth <= 1.6)
    );
    let _ = writeln!(
        out,
        "  (by fragment passes: {:.2})",
        fragments_at(256) / fragments_at(16).max(1e-6)
    );
    match brute_at(64) {
        Some(b) => {
            let _ = writeln!(
                out,
                "goal: JFA 64 px <= brute force 64 px ÷ 10: {:.2} vs {:.2} ms, {}",
                jfa_at(64),
                b / 10.0,
                verdict(jfa_at(64) <= b / 10.0)
            );
        }
        None => {
            let _ = writeln!(out, "goal: JFA 64 px vs brute force: not measured");
        }
    }
    let share = hull_ms / scene_ms.max(1e-6);
    let _ = writeln!(
        out,
        "goal: hull <= 40% of the scene pass: {:.0}%, {}",
        share * 100.0,
        verdict(share <= 0.4)
    );
    out
}
