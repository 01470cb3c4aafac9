//! `toonbox bench`'s post-processing rows and goals: each post pass alone (on a white input) and
//! the enabled chain in all, beside a full-screen copy timed in the same rounds (pass, copy, pass,
//! copy…), each ratio the median of the rounds' own. A shared 2-core machine drifts by 2x within
//! a minute; two figures taken a minute apart made a 3x goal read 3.0 one run and 4.4 the next.
//! A pass whose shader did not build is reported as not built, not timed at a draw of nothing.

use std::fmt::Write;

use crate::render::pass::Drawing;
use crate::render::present_pass::PresentPass;
use crate::render::targets::{COLOR_FORMAT, frame_texture};
use crate::render::{Gpu, Renderer};
use crate::shader::passes::Stage;

/// The full-screen copy floor: the present pass from one colour texture to another of the frame's
/// size (only a colour target: the copy writes nothing else).
pub(super) struct CopyFloor {
    pass: PresentPass,
    source: wgpu::TextureView,
    target: wgpu::TextureView,
}

impl CopyFloor {
    pub(super) fn new(gpu: &Gpu, size: (u32, u32)) -> CopyFloor {
        let view = |label, usage| {
            frame_texture(gpu, label, size, COLOR_FORMAT, usage).create_view(&Default::default())
        };
        CopyFloor {
            pass: PresentPass::new(&gpu.device, COLOR_FORMAT, false),
            source: view("bench::copy_source", wgpu::TextureUsages::TEXTURE_BINDING),
            target: view("bench::copy_target", wgpu::TextureUsages::RENDER_ATTACHMENT),
        }
    }

    pub(super) fn record(&mut self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder) {
        (self.pass).record(&gpu.device, encoder, &self.source, &self.target);
    }
}

/// Median ms of some work and of the copy in the same rounds, and the median of their ratios.
#[derive(Debug, Clone, Copy)]
struct Beside {
    ms: f64,
    copy_ms: f64,
    ratio: f64,
}

/// Times `record` and the copy alternately, `frames` rounds after two untimed ones.
fn beside_copy(
    gpu: &Gpu,
    copy: &mut CopyFloor,
    frames: usize,
    mut record: impl FnMut(&mut wgpu::CommandEncoder),
) -> Beside {
    let (mut work, mut floor, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..frames.max(1) + 2 {
        let w = gpu.submit_timed("bench::post", &mut record);
        let c = gpu.submit_timed("bench::copy", |e| copy.record(gpu, e));
        if round >= 2 {
            work.push(w);
            floor.push(c);
            ratios.push(w / c.max(1e-6));
        }
    }
    Beside {
        ms: median_of(work),
        copy_ms: median_of(floor),
        ratio: median_of(ratios),
    }
}

fn median_of(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(0.0)
}

/// The post chain's measurements: each node (none where its shader is not built) and the chain
/// of the enabled nodes.
pub(super) struct Post {
    nodes: Vec<(String, bool, Option<Beside>)>,
    chain: Beside,
}

impl Post {
    pub(super) fn measure(
        gpu: &Gpu,
        renderer: &mut Renderer,
        copy: &mut CopyFloor,
        (visible, eye): (&[bool], glam::Vec3),
        frames: usize,
    ) -> Post {
        let mut nodes = Vec::new();
        for i in 0..renderer.post.nodes().len() {
            let node = &renderer.post.nodes()[i];
            let (name, enabled) = (node.shader.clone(), node.enabled);
            let timed = renderer.post.is_built(&name).then(|| {
                let (post, targets, scene) =
                    (&mut renderer.post, &renderer.targets, &renderer.scene);
                let at = Drawing {
                    gpu,
                    targets,
                    scene,
                };
                beside_copy(gpu, copy, frames, |e| post.record_one(e, at, i))
            });
            nodes.push((name, enabled, timed));
        }
        let chain = beside_copy(gpu, copy, frames, |e| {
            renderer.record_stage(e, Stage::Post, visible, eye)
        });
        Post { nodes, chain }
    }

    /// The table's rows: each node, then the chain.
    pub(super) fn rows(&self, out: &mut String) {
        let row = |out: &mut String, stage: &str, b: &Beside| {
            let _ = writeln!(
                out,
                "| {stage} | {:.3} | fullscreen copy, same rounds | {:.3} | {:.2}x |",
                b.ms, b.copy_ms, b.ratio
            );
        };
        for (name, _, timed) in &self.nodes {
            match timed {
                Some(b) => row(out, &format!("post: {name}"), b),
                None => {
                    let _ = writeln!(
                        out,
                        "| post: {name} | not built (its shader failed: `toonbox check`) | | | |"
                    );
                }
            }
        }
        row(
            out,
            &format!("post chain: {}", self.enabled().join(", ")),
            &self.chain,
        );
    }

    fn enabled(&self) -> Vec<&str> {
        (self.nodes.iter())
            .filter(|(_, enabled, _)| *enabled)
            .map(|(name, _, _)| name.rsplit('/').next().unwrap_or(name))
            .collect()
    }

    /// The chain's goals: the edge pass and the enabled anti-aliasing pass each <= 3x the copy,
    /// the enabled chain <= 8x.
    pub(super) fn goals(&self, out: &mut String) {
        let verdict = |ok: bool| if ok { "met" } else { "MISSED" };
        let node = |file: &str| {
            (self.nodes.iter())
                .find(|(name, enabled, _)| *enabled && name.ends_with(file))
                .map(|(name, _, timed)| (name.as_str(), *timed))
        };
        let aa = node("/cross_aa.wgsl").or_else(|| node("/fxaa.wgsl"));
        for (what, found) in [
            ("the edge pass", node("/edges.wgsl")),
            ("anti-aliasing", aa),
        ] {
            let _ = match found {
                Some((name, Some(b))) => writeln!(
                    out,
                    "  {what} ({name}) <= 3x a full-screen copy: {:.2}x, {}",
                    b.ratio,
                    verdict(b.ratio <= 3.0)
                ),
                Some((name, None)) => writeln!(out, "  {what} ({name}): not built, MISSED"),
                None => writeln!(out, "  {what}: not in the enabled chain (no goal)"),
            };
        }
        let _ = writeln!(
            out,
            "  the enabled post chain ({}) <= 8x a full-screen copy: {:.2}x, {}",
            self.enabled().join(", "),
            self.chain.ratio,
            verdict(self.chain.ratio <= 8.0)
        );
    }
}
