//! `toonbox bench --reload`: write a changed shader file, time until the first completed frame
//! that uses it, through the real watcher; p50 and p95 of each step, and of the wait beyond that
//! frame's own render.

use std::fmt::Write;
use std::time::{Duration, Instant};

use super::{TOON_COLOR_LINE, patch_toon, percentile, sorted_ms};
use crate::cli::CliError;
use crate::document::{Document, SceneSource};
use crate::render::{Gpu, Renderer};
use crate::shader::passes::PassId;

/// `toonbox bench --reload`: the time from writing a changed shader file to the first completed
/// frame that uses it, through the real watcher, on a fresh project written to a temp folder.
/// Each sample paints the castle a new flat colour and checks the frame shows it.
pub fn run_reload(size: (u32, u32), samples: usize) -> Result<String, CliError> {
    let user = |e: String| CliError::User(e);
    let dir = std::env::temp_dir().join(format!("toonbox-bench-reload-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    crate::cli::init(&dir, false)?;
    let toon = dir.join("shaders/scene/toon.wgsl");
    let original = std::fs::read_to_string(&toon).map_err(|e| user(e.to_string()))?;
    let gpu = Gpu::headless()?;
    let mut doc = Document::open(&SceneSource {
        scene: Some(dir.join("scenes/islands.ron")),
        ..Default::default()
    })?;
    doc.watch(|| {})?;
    let mut renderer = Renderer::new(&gpu, doc.inputs(), size.0, size.1);
    renderer.settings.view = crate::render::View::Lit;
    let camera = doc
        .scene()
        .camera(Some("castle"))
        .cloned()
        .ok_or_else(|| user("no castle camera".into()))?;
    renderer.render(&camera);
    gpu.wait();
    let (mut total, mut waiting, mut compiling, mut drawing) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for i in 0..samples.max(1) {
        let level = (i % 2) as f32;
        let line = format!(
            "out.color = vec4<f32>({level:.1}, {:.1}, 1.0, 1.0);",
            1.0 - level
        );
        let shader = patch_toon(&original, &line)
            .ok_or_else(|| user(format!("{}: no `{TOON_COLOR_LINE}`", toon.display())))?;
        let written = Instant::now();
        std::fs::write(&toon, shader).map_err(|e| user(e.to_string()))?;
        loop {
            let before = Instant::now();
            let changes = doc.poll();
            let applied = renderer.apply(&changes, doc.inputs());
            if applied.rebuilt.iter().any(|s| s == PassId::Scene.shader()) {
                let compiled = Instant::now();
                renderer.render(&camera);
                gpu.wait();
                let done = Instant::now();
                total.push(done - written);
                waiting.push(before - written);
                compiling.push(compiled - before);
                drawing.push(done - compiled);
                break;
            }
            if written.elapsed() > Duration::from_secs(10) {
                return Err(user(format!(
                    "sample {i}: no reload within 10 s; diagnostics: {:?}",
                    renderer.diagnostics()
                )));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        // The frame really uses the new shader.
        let image = renderer
            .render_rgba(&camera)
            .map_err(|e| user(e.to_string()))?;
        let centre = image.get_pixel(size.0 / 2, size.1 / 2).0;
        let want = [(level * 255.0) as u8, ((1.0 - level) * 255.0) as u8, 255];
        if centre[..3] != want {
            return Err(user(format!(
                "sample {i}: the frame shows {centre:?}, expected {want:?}"
            )));
        }
    }
    // Beyond the frame: what the user waits for that is not the new frame's own render.
    let beyond: Vec<Duration> = total.iter().zip(&drawing).map(|(t, d)| *t - *d).collect();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "toonbox bench --reload: {} samples, {}x{}, adapter {} ({:?})",
        total.len(),
        size.0,
        size.1,
        gpu.info.name,
        gpu.info.backend
    );
    let _ = writeln!(
        out,
        "watcher: leading edge (debounce {} ms)\n",
        crate::shader::watcher::DEBOUNCE.as_millis()
    );
    let _ = writeln!(out, "| step | p50 ms | p95 ms | min ms | max ms |");
    let _ = writeln!(out, "|---|---:|---:|---:|---:|");
    for (name, v) in [
        ("write -> watcher event drained", &waiting),
        ("read + compile + pipeline swap", &compiling),
        ("first frame with the new shader", &drawing),
        ("total: write -> frame completed", &total),
        ("total minus that frame's render", &beyond),
    ] {
        let ms = sorted_ms(v);
        let _ = writeln!(
            out,
            "| {name} | {:.1} | {:.1} | {:.1} | {:.1} |",
            percentile(&ms, 0.5),
            percentile(&ms, 0.95),
            ms[0],
            ms[ms.len() - 1]
        );
    }
    let ms = sorted_ms(&beyond);
    let (p50, p95) = (percentile(&ms, 0.5), percentile(&ms, 0.95));
    let verdict = |met: bool| if met { "met" } else { "MISSED" };
    let _ = writeln!(
        out,
        "\ngoal beyond the frame: p50 <= 30 ms: {p50:.1} ms, {}; p95 <= 60 ms: {p95:.1} ms, {}",
        verdict(p50 <= 30.0),
        verdict(p95 <= 60.0)
    );
    let _ = std::fs::remove_dir_all(&dir);
    Ok(out)
}
