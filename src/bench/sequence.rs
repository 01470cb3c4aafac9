//! `toonbox bench --sequence`: a 60-frame sequence of the default scene written to PNG files the
//! way `toonbox render --frames` writes it, beside a single frame rendered and read back from
//! scratch on the same device in the same run. The goal: time per frame ÷ single frame ≤ 1.1,
//! with no reload and no scene rebuild per frame.

use std::fmt::Write;
use std::time::Instant;

use crate::document::{Document, SceneSource};
use crate::error::HostError;
use crate::offline::pattern::{Destination, Pattern};
use crate::offline::{self, Plan};
use crate::render::{Gpu, RenderSettings, View};

pub fn run_sequence(size: (u32, u32), frames: usize) -> Result<String, HostError> {
    let frames = frames.max(2) as u32;
    let user = |e: String| HostError::User(e);
    let doc = Document::open(&SceneSource::default())?;
    let camera = (doc.scene().camera(None))
        .ok_or_else(|| user("the built-in scene has no camera".into()))?
        .clone();
    // A single frame from scratch: render and read back, as `toonbox render` does for one.
    let gpu = Gpu::headless()?;
    let adapter = format!("{} ({:?})", gpu.info.name, gpu.info.backend);
    let mut renderer = offline::renderer(&gpu, &doc, size)?;
    renderer
        .render_rgba(&camera)
        .map_err(|e| user(e.to_string()))?;
    let mut single = Vec::new();
    for i in 0..5 {
        renderer.invalidate();
        renderer.time = i as f32;
        let t = Instant::now();
        renderer
            .render_rgba(&camera)
            .map_err(|e| user(e.to_string()))?;
        single.push(t.elapsed());
    }
    let single_ms = super::median(single);
    let encode_ms = {
        let image = renderer
            .render_rgba(&camera)
            .map_err(|e| user(e.to_string()))?;
        let t = Instant::now();
        let image = offline::sink::Pixels::Srgb8(image);
        offline::sink::encode(&image, offline::sink::Format::Png8).map_err(user)?;
        t.elapsed().as_secs_f64() * 1000.0
    };
    drop(renderer);
    let dir = std::env::temp_dir().join(format!("toonbox-bench-sequence-{}", std::process::id()));
    let pattern = dir.join("frame-{frame:04}.png");
    let plan = Plan {
        doc,
        camera,
        settings: RenderSettings::default(),
        views: vec![View::Final],
        size,
        frames: offline::frames::FrameSet::parse(&frames.max(1).to_string()).map_err(user)?,
        chunk: None,
        fps: 24.0,
        orbit_deg: 0.0,
        orbit_frames: None,
        destination: Destination::Files(Pattern::parse(&pattern.to_string_lossy()).map_err(user)?),
        raw: false,
        ssaa: 1,
        depth16: false,
        linear: false,
        inputs: vec![],
        progress_json: false,
        resume: false,
    };
    let t = Instant::now();
    let ran = offline::render(plan);
    let total_ms = t.elapsed().as_secs_f64() * 1000.0;
    let _ = std::fs::remove_dir_all(&dir);
    let ran = ran?;
    let per_frame = total_ms / frames as f64;
    let ratio = ran.steady_ms / single_ms.max(1e-6);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "toonbox bench --sequence: the default scene, {frames} frames at {}x{} (24 fps) written as PNG, adapter {adapter}\n",
        size.0, size.1
    );
    let _ = writeln!(out, "| measure | ms |");
    let _ = writeln!(out, "|---|---:|");
    let _ = writeln!(
        out,
        "| single frame from scratch, rendered and read back (median of 5) | {single_ms:.2} |"
    );
    let _ = writeln!(
        out,
        "| PNG encode of one frame (fast compression, on the writer thread in a sequence) | {encode_ms:.2} |"
    );
    let _ = writeln!(
        out,
        "| sequence, whole run incl. start-up | {total_ms:.0} |"
    );
    let _ = writeln!(out, "| sequence, whole run / frames | {per_frame:.2} |");
    let _ = writeln!(
        out,
        "| sequence, per frame after the first (the steady cost) | {:.2} |",
        ran.steady_ms
    );
    let verdict = if ratio <= 1.1 { "met" } else { "MISSED" };
    let _ = writeln!(
        out,
        "\ngoal time per frame / single frame <= 1.1: {ratio:.2}, {verdict}"
    );
    let c = ran.created_after_first;
    let _ = writeln!(
        out,
        "{} images written; scene rebuilds: {}; GPU objects created after the first frame: {} buffers, {} textures, {} bind groups, {} pipelines",
        ran.written, ran.scene_builds, c.buffers, c.textures, c.bind_groups, c.pipelines
    );
    Ok(out)
}
