//! `toonbox bench --debug`: the time from a request to a trace ready, for the scene pass and a
//! post pass, beside a full frame in the same run. A click (a trace of a pixel, the pass's shader
//! unchanged) reuses the instrumented pipeline; a save (the shader changed on disk) recompiles,
//! instruments and builds it again, which on a software rasteriser is mostly the driver compiling
//! the instrumented copy. Each saved shader is code no cache has seen (as in `bench --reload`).

use std::fmt::Write;
use std::time::{Duration, Instant};

use super::{TOON_COLOR_LINE, median, patch_toon};
use crate::error::HostError;
use crate::render::trace::TracedPass;
use crate::render::{Gpu, Renderer};

const EDGES: &str = "shaders/post/edges.wgsl";

/// `toonbox bench --debug`: `clicks` traces of each pass at pixels across the frame, and a few
/// saves, at `size`, on a fresh project written to a temp folder.
pub fn run_debug(size: (u32, u32), clicks: usize) -> Result<String, HostError> {
    let user = |e: String| HostError::User(e);
    let (dir, mut doc) = super::watched_project("debug")?;
    let toon = dir.join("shaders/scene/toon.wgsl");
    let original = std::fs::read_to_string(&toon).map_err(|e| user(e.to_string()))?;
    let gpu = Gpu::headless()?;
    let mut renderer = Renderer::new(&gpu, doc.inputs(), size.0, size.1);
    let camera = (doc.scene().camera(Some("castle")).cloned())
        .ok_or_else(|| user("no castle camera".into()))?;
    // A full frame: everything redrawn, shadow maps kept (as while the camera moves).
    let mut frames = Vec::new();
    for round in 0..5 {
        renderer.invalidate();
        gpu.wait();
        let t = Instant::now();
        renderer.render(&camera);
        gpu.wait();
        if round >= 2 {
            frames.push(t.elapsed());
        }
    }
    let frame = median(frames);
    // Pixels on objects (the scene pass draws there), spread over the frame.
    let pixels = object_pixels(&mut renderer, &camera, size, clicks.max(1))?;
    let library = doc.inputs().library.clone();
    let mut rows = Vec::new();
    for (name, pass) in [
        ("scene pass (toon.wgsl)", TracedPass::Scene),
        ("post pass (edges.wgsl)", post_node(&renderer, EDGES)?),
    ] {
        // The first trace builds the instrumented pipeline; the clicks after it build nothing.
        let first = Instant::now();
        renderer
            .trace(&camera, &library, &pass, pixels[0])
            .map_err(user)?;
        let first = first.elapsed();
        let before = gpu.created().pipelines;
        let mut clicked = Vec::new();
        for &pixel in &pixels {
            let t = Instant::now();
            renderer
                .trace(&camera, &library, &pass, pixel)
                .map_err(user)?;
            clicked.push(t.elapsed());
        }
        let built = gpu.created().pipelines - before;
        rows.push((name, first, clicked, built));
    }
    // Saves of toon.wgsl: compiled, swapped in, instrumented and traced.
    let mut saves = Vec::new();
    let stamp = std::process::id() as f32;
    for i in 0..3 {
        let line = format!(
            "out.color = vec4<f32>(color + min(in.clip.x, 0.0) * {stamp:.1} * {}.0, alpha);",
            i + 1
        );
        let text = patch_toon(&original, &line)
            .ok_or_else(|| user(format!("{}: no `{TOON_COLOR_LINE}`", toon.display())))?;
        let t = Instant::now();
        std::fs::write(&toon, text).map_err(|e| user(e.to_string()))?;
        let deadline = t + Duration::from_secs(30);
        loop {
            let changes = doc.poll();
            let applied = renderer.apply(&changes, doc.inputs());
            if applied.rebuilt.iter().any(|s| s.ends_with("toon.wgsl")) {
                break;
            }
            if Instant::now() > deadline {
                return Err(user(format!(
                    "save {i}: toon.wgsl was not rebuilt within 30 s"
                )));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        renderer
            .trace(&camera, &library, &TracedPass::Scene, pixels[0])
            .map_err(user)?;
        saves.push(t.elapsed());
    }
    let _ = std::fs::remove_dir_all(&dir);
    let ms = |d: Duration| d.as_secs_f64() * 1000.0;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "toonbox bench --debug: {}x{}, {} clicks a pass, adapter {} ({:?})\n",
        size.0,
        size.1,
        pixels.len(),
        gpu.info.name,
        gpu.info.backend
    );
    let _ = writeln!(out, "| request | p50 ms | p95 ms | ÷ full frame (p50) |");
    let _ = writeln!(out, "|---|---:|---:|---:|");
    let _ = writeln!(out, "| full frame | {frame:.1} | | 1.00 |");
    let verdict = |met: bool| if met { "met" } else { "MISSED" };
    let mut goals = Vec::new();
    for (name, first, clicked, built) in &rows {
        let sorted = super::sorted_ms(clicked);
        let (p50, p95) = (
            super::percentile(&sorted, 0.5),
            super::percentile(&sorted, 0.95),
        );
        let _ = writeln!(
            out,
            "| click, {name} | {p50:.1} | {p95:.1} | {:.2} |",
            p50 / frame
        );
        let _ = writeln!(
            out,
            "| first trace, {name} (instrumented pipeline built) | {:.1} | | {:.2} |",
            ms(*first),
            ms(*first) / frame
        );
        goals.push(format!(
            "goal: a click's trace of the {name} <= 1.5x a full frame (p50): {:.2}x, {}",
            p50 / frame,
            verdict(p50 <= 1.5 * frame)
        ));
        goals.push(format!(
            "goal: a second trace of the {name} creates no pipeline: {built} created, {}",
            verdict(*built == 0)
        ));
    }
    let sorted = super::sorted_ms(&saves);
    let (p50, p95) = (
        super::percentile(&sorted, 0.5),
        super::percentile(&sorted, 0.95),
    );
    let _ = writeln!(
        out,
        "| save of toon.wgsl -> its trace (compile, instrument, pipeline, trace) | {p50:.1} | {p95:.1} | {:.2} |",
        p50 / frame
    );
    goals.push(format!(
        "goal: a save's trace of the scene pass <= 1.5x a full frame (p50): {:.2}x, {}",
        p50 / frame,
        verdict(p50 <= 1.5 * frame)
    ));
    let _ = writeln!(out);
    for g in goals {
        let _ = writeln!(out, "{g}");
    }
    Ok(out)
}

/// The chain's node running `path`.
fn post_node(renderer: &Renderer, path: &str) -> Result<TracedPass, HostError> {
    (renderer.post.nodes().iter())
        .position(|n| n.shader == path && n.enabled)
        .map(TracedPass::Post)
        .ok_or_else(|| HostError::User(format!("the default chain has no enabled {path}")))
}

/// Up to `n` pixels on objects, spread over a grid across the frame.
fn object_pixels(
    renderer: &mut Renderer,
    camera: &crate::scene::Camera,
    size: (u32, u32),
    n: usize,
) -> Result<Vec<[u32; 2]>, HostError> {
    let grid: Vec<(u32, u32)> = (1..8)
        .flat_map(|i| (1..6).map(move |j| (i * size.0 / 8, j * size.1 / 6)))
        .collect();
    let probed = (renderer.probe_pixels(camera, &grid)).map_err(HostError::User)?;
    let on: Vec<[u32; 2]> = (probed.iter())
        .filter(|p| p.data.pixel[2] == 1)
        .map(|p| [p.pixel.0, p.pixel.1])
        .take(n)
        .collect();
    if on.is_empty() {
        return Err(HostError::User("no object in view to trace".into()));
    }
    Ok(on)
}
