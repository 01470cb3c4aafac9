//! `toonbox bench --editor`: the real editor, headless, driven by egui_kittest on the default
//! scene. Each phase drives the app the way a user does (the pointer over the panels, a parameter
//! edit per frame, a ramp stroke per frame, a drag on the viewport) and reads the app's own frame
//! timings (`ToonApp::timings`: the renderer's share of each frame, GPU wait included) and the
//! renderer's counters; the costs it is compared with are measured on the same renderer in the
//! same run.

use std::fmt::Write;

use eframe::egui;
use egui_kittest::Harness;

use super::{percentile, time_gpu};
use crate::app::ToonApp;
use crate::changes::Changes;
use crate::document::{ChainEdit, Document, SceneSource};
use crate::error::HostError;
use crate::param::ParamValue;
use crate::render::pass::Drawing;
use crate::render::{Created, Gpu};

/// What one phase of driven frames measured.
struct Phase {
    /// The renderer's share of each frame, ms (sorted).
    renderer_ms: Vec<f64>,
    submissions: u64,
    created: Created,
    frames: usize,
}

impl Phase {
    fn p50(&self) -> f64 {
        percentile(&self.renderer_ms, 0.5)
    }
    fn p95(&self) -> f64 {
        percentile(&self.renderer_ms, 0.95)
    }
}

/// Runs `frames` frames, calling `drive` before each, after two warm-up frames.
fn phase(
    h: &mut Harness<'_, ToonApp>,
    frames: usize,
    mut drive: impl FnMut(&mut Harness<'_, ToonApp>, usize),
) -> Phase {
    for i in 0..2 {
        drive(h, i);
        h.step();
    }
    let app = h.state_mut();
    app.times.overhead = Some(Vec::new());
    let (submissions, created) = (app.renderer.submissions, app.renderer.created());
    for i in 0..frames {
        drive(h, i + 2);
        h.step();
    }
    let app = h.state_mut();
    let timings = app.times.overhead.take().unwrap_or_default();
    let mut renderer_ms: Vec<f64> = timings.iter().map(|t| t.1 as f64).collect();
    renderer_ms.sort_by(f64::total_cmp);
    if renderer_ms.is_empty() {
        renderer_ms.push(0.0);
    }
    Phase {
        renderer_ms,
        submissions: app.renderer.submissions - submissions,
        created: app.renderer.created() - created,
        frames,
    }
}

/// The real editor on `doc` in a headless `size` window (points), started and three frames in.
/// `doc` is the built-in scene or a fresh copy of the built-in project: it has cameras, and the
/// harness has a wgpu renderer, which is all `ToonApp::new` needs (it is not user input).
pub(super) fn headless_editor(doc: Document, size: (u32, u32)) -> Harness<'static, ToonApp> {
    let mut h = Harness::builder()
        .with_size(egui::Vec2::new(size.0 as f32, size.1 as f32))
        .wgpu_setup(crate::app::wgpu_setup())
        .build_eframe(|cc| {
            ToonApp::new(cc, doc)
                .unwrap_or_else(|e| panic!("the editor did not start on the built-in scene: {e}"))
        });
    h.run();
    for _ in 0..3 {
        h.step();
    }
    h
}

/// `toonbox bench --editor`: see the module documentation. `size`: the window, in points.
pub fn run_editor(size: (u32, u32), frames: usize) -> Result<String, HostError> {
    let frames = frames.max(3);
    let started = std::time::Instant::now();
    // Say clearly when there is no adapter, before the harness starts.
    let probe = Gpu::headless()?;
    let adapter = format!("{} ({:?})", probe.info.name, probe.info.backend);
    drop(probe);
    let doc = Document::open(&SceneSource::default())?;
    let mut h = headless_editor(doc, size);
    let viewport = h.state().viewport_rect;
    let pixels = {
        let t = &h.state().renderer.targets;
        (t.width, t.height)
    };

    // 1. UI-only repaints: the pointer moving over the panels.
    let left = egui::pos2(40.0, 120.0);
    let ui_only = phase(&mut h, frames, |h, i| {
        h.hover_at(left + egui::vec2(0.0, (i % 20) as f32 * 12.0));
    });

    // 2. A parameter edit of node k per frame (color_adjust's brightness, as its slider does).
    let node = (h.state().doc.scene().post.iter())
        .position(|p| p.shader.ends_with("color_adjust.wgsl"))
        .ok_or_else(|| HostError::User("the default chain has no color_adjust".into()))?;
    let drag = phase(&mut h, frames, |h, i| {
        h.state_mut().doc.edit_chain(ChainEdit::SetParam {
            node,
            name: "brightness".into(),
            value: ParamValue::F32(0.01 * (i % 30) as f32),
        });
    });

    // 3. A ramp paint stroke per frame (as the ramp painter's brush does).
    let ramp = phase(&mut h, frames, |h, i| {
        paint_stroke(&mut h.state_mut().doc, 0.3 + 0.01 * (i % 30) as f32);
    });

    // 3b. The same strokes with four pinned probes: live as the editor keeps them (at most every
    // `throttle`), then taken again on every frame.
    let pins = [(0.5, 0.45), (0.3, 0.6), (0.7, 0.55), (0.5, 0.8)].map(|(x, y)| egui::vec2(x, y));
    h.state_mut().panels.inspector.pins = pins.to_vec();
    let ramp_pinned = phase(&mut h, frames, |h, i| {
        paint_stroke(&mut h.state_mut().doc, 0.3 + 0.01 * (i % 30) as f32);
    });
    let throttle = h.state().panels.inspector.throttle;
    h.state_mut().panels.inspector.throttle = std::time::Duration::ZERO;
    let ramp_probed = phase(&mut h, frames, |h, i| {
        paint_stroke(&mut h.state_mut().doc, 0.3 + 0.01 * (i % 30) as f32);
    });
    h.state_mut().panels.inspector.throttle = throttle;
    h.state_mut().panels.inspector.pins.clear();
    h.step();

    // 4. Orbiting: a primary-button drag across the viewport, as the user turns the camera.
    let centre = viewport.center();
    h.drag_at(centre);
    let orbit = phase(&mut h, frames, |h, i| {
        h.hover_at(centre + egui::vec2(4.0 * (i % 40) as f32, 0.0));
    });
    let interactive = format!(
        "{} while dragging (a full frame took {:.0} ms)",
        h.state().panels.frame.interactive.readout(),
        h.state()
            .panels
            .frame
            .interactive
            .full_frame_ms()
            .unwrap_or(0.0)
    );
    h.drop_at(centre);
    h.step();

    // What those frames are compared with, on the same renderer at the same size.
    let app = h.state_mut();
    let camera = app.camera();
    let renderer = &mut app.renderer;
    let gpu = renderer.gpu.clone();
    renderer.render(&camera);
    gpu.wait();
    let full = {
        let mut ms = Vec::new();
        for _ in 0..frames.min(8) {
            renderer.invalidate();
            let t = std::time::Instant::now();
            renderer.render(&camera);
            gpu.wait();
            ms.push(t.elapsed());
        }
        super::median(ms)
    };
    // The same ramp stroke on the renderer alone, outside the app.
    let ramp_alone = {
        let mut ms = Vec::new();
        for i in 0..frames.min(8) {
            paint_stroke(&mut app.doc, 0.5 + 0.01 * i as f32);
            let t = std::time::Instant::now();
            let changes = app.doc.poll();
            app.renderer.apply(&changes, app.doc.inputs());
            app.renderer.render(&camera);
            gpu.wait();
            ms.push(t.elapsed());
        }
        super::median(ms)
    };
    // Four probes alone (the traced frame and the probe draws), on the same renderer.
    let probe_alone = {
        let (w, h) = (app.renderer.targets.width, app.renderer.targets.height);
        let at = pins.map(|p| ((p.x * w as f32) as u32, (p.y * h as f32) as u32));
        let mut ms = Vec::new();
        for _ in 0..frames.min(8) {
            let t = std::time::Instant::now();
            (app.renderer.probe_pixels(&camera, &at)).map_err(HostError::User)?;
            ms.push(t.elapsed());
        }
        super::median(ms)
    };
    let renderer = &mut app.renderer;
    let chain_from_node = time_gpu(&gpu, frames.min(8), |e| {
        let (post, targets, scene) = (&mut renderer.post, &renderer.targets, &renderer.scene);
        let at = Drawing {
            gpu: &gpu,
            targets,
            scene,
        };
        post.record_from(e, at, false, node, None);
    });
    renderer.invalidate();

    let mut out = String::new();
    let _ = writeln!(
        out,
        "toonbox bench --editor: the default scene in a {}x{} window (viewport {}x{} px), {frames} frames per phase, adapter {adapter}\n",
        size.0, size.1, pixels.0, pixels.1
    );
    let _ = writeln!(
        out,
        "| phase | renderer p50 ms | p95 ms | submissions / frame | created / frame (buffers, textures, bind groups, pipelines) |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|---|");
    for (name, p) in [
        ("UI-only repaint (pointer over the panels)", &ui_only),
        ("parameter edit on node k (color_adjust)", &drag),
        ("ramp paint stroke", &ramp),
        (
            "ramp paint stroke, 4 pinned probes (live, throttled)",
            &ramp_pinned,
        ),
        (
            "ramp paint stroke, 4 pinned probes taken every frame",
            &ramp_probed,
        ),
        ("camera orbit (viewport drag)", &orbit),
    ] {
        let per = |n: u64| n as f64 / p.frames as f64;
        let c = p.created;
        let _ = writeln!(
            out,
            "| {name} | {:.2} | {:.2} | {:.2} | {:.2}, {:.2}, {:.2}, {:.2} |",
            p.p50(),
            p.p95(),
            per(p.submissions),
            per(c.buffers),
            per(c.textures),
            per(c.bind_groups),
            per(c.pipelines)
        );
    }
    let _ = writeln!(
        out,
        "\nfull frame from scratch: {full:.2} ms; ramp stroke on the renderer alone: {ramp_alone:.2} ms; chain from node {node} alone: {chain_from_node:.2} ms; four probes alone: {probe_alone:.2} ms ({:.2}x a full frame); orbit: {interactive}\n",
        probe_alone / full.max(1e-6)
    );
    let verdict = |met: bool| if met { "met" } else { "MISSED" };
    let _ = writeln!(
        out,
        "goal UI-only repaint: 0 submissions: {}, {}",
        ui_only.submissions,
        verdict(ui_only.submissions == 0)
    );
    let ratio = drag.p50() / chain_from_node.max(1e-6);
    let _ = writeln!(
        out,
        "goal parameter edit / chain from k <= 1.2: {ratio:.2}, {}",
        verdict(ratio <= 1.2)
    );
    let ratio = ramp.p50() / full.max(1e-6);
    let _ = writeln!(
        out,
        "goal ramp paint frame / (scene pass + chain) <= 1.2: {ratio:.2}, {}",
        verdict(ratio <= 1.2)
    );
    let _ = writeln!(
        out,
        "camera-orbit frame / full frame: {:.2} (at the interactive resolution)",
        orbit.p50() / full.max(1e-6)
    );
    let steady = [&ui_only, &drag, &ramp]
        .iter()
        .map(|p| p.created.total())
        .sum::<u64>();
    let _ = writeln!(
        out,
        "goal steady-state creations per frame = 0 (repaint, parameter, ramp): {steady} in all, {}",
        verdict(steady == 0)
    );
    let c = orbit.created;
    let _ = writeln!(
        out,
        "the orbit created {} textures and {} bind groups in {} frames: the targets and the chain's outputs at the interactive resolution, made once when it began",
        c.textures, c.bind_groups, orbit.frames
    );
    let memory = h.state().renderer.memory();
    let _ = write!(out, "\n{}", memory.table());
    if let Some(mb) = super::peak_rss_mb() {
        let _ = writeln!(
            out,
            "goal peak RSS after {:.0} s of use <= 350 MB: {mb:.0} MB, {}",
            started.elapsed().as_secs_f64(),
            verdict(mb <= 350.0)
        );
    }
    Ok(out)
}

/// One ramp-painter stroke: the first ramp's first stop takes `red` (what the brush does to the
/// scene, without the UI).
pub(super) fn paint_stroke(doc: &mut crate::document::Document, red: f32) {
    let what = Changes {
        ramps: true,
        ..Default::default()
    };
    doc.edit(what, |scene| {
        let Some(stop) = (scene.ramps.values_mut().next()).and_then(|r| r.stops.first_mut()) else {
            return false;
        };
        stop.value[0] = red;
        true
    });
}
