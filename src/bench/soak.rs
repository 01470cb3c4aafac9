//! `toonbox bench --soak`: the real editor, headless (as `bench --editor` drives it), on a fresh
//! project in a temp folder, through a long session: shader saves written to disk and picked up by
//! the watcher (toon.wgsl and edges.wgsl in turn), ten parameter edits per save and a ramp
//! stroke every second save, each followed by a frame. It reports the peak RSS and the GPU objects
//! alive (wgpu's own counters: created minus freed) at the start, after the first hundred edits,
//! in the middle and at the end. Goals: the end's peak within 10% of the middle's, and nothing
//! alive at the end that the first hundred edits did not already need.

use std::fmt::Write;
use std::time::{Duration, Instant};

use egui_kittest::Harness;

use super::{patch_toon, peak_rss_mb};
use crate::app::ToonApp;
use crate::document::{ChainEdit, Document, SceneSource};
use crate::error::HostError;
use crate::param::ParamValue;

/// What `Alive` counts, in its order: six kinds of object, then the bytes buffers and textures
/// hold (tracked by the Vulkan backend; 0 on GL).
const KINDS: [&str; 8] = [
    "buffers",
    "textures",
    "views",
    "bind groups",
    "pipelines",
    "shader modules",
    "buffer bytes",
    "texture bytes",
];

/// GPU objects alive, by kind (wgpu-hal's counters), in `KINDS`' order.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Alive(pub [isize; 8]);

impl Alive {
    pub fn of(device: &wgpu::Device) -> Alive {
        let hal = device.get_internal_counters().hal;
        Alive([
            hal.buffers.read(),
            hal.textures.read(),
            hal.texture_views.read(),
            hal.bind_groups.read(),
            hal.render_pipelines.read() + hal.compute_pipelines.read(),
            hal.shader_modules.read(),
            hal.buffer_memory.read(),
            hal.texture_memory.read(),
        ])
    }

    /// Each kind's largest count of `self` and `other`.
    fn max(self, other: Alive) -> Alive {
        Alive(std::array::from_fn(|k| self.0[k].max(other.0[k])))
    }

    /// The kinds of which `self` holds more than `reference`.
    fn beyond(&self, reference: &Alive) -> Vec<String> {
        (KINDS.iter().zip(self.0).zip(reference.0))
            .filter(|((_, n), r)| n > r)
            .map(|((kind, n), r)| format!("{kind} {n} > {r}"))
            .collect()
    }
}

/// One line of the table: where in the session, peak RSS, objects alive.
struct Mark {
    at: String,
    rss_mb: f64,
    alive: Alive,
}

/// `toonbox bench --soak`: see the module documentation. `saves` shader saves (edits are ten
/// times as many, strokes half); `size`: the window, in points.
pub fn run_soak(size: (u32, u32), saves: usize) -> Result<String, HostError> {
    let user = |e: String| HostError::User(e);
    let started = Instant::now();
    let saves = saves.max(4);
    let dir = std::env::temp_dir().join(format!("toonbox-bench-soak-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    crate::document::scaffold::init(&dir, false)?;
    let toon_path = "shaders/scene/toon.wgsl";
    let edges_path = "shaders/post/edges.wgsl";
    let toon = std::fs::read_to_string(dir.join(toon_path)).map_err(|e| user(e.to_string()))?;
    let edges = std::fs::read_to_string(dir.join(edges_path)).map_err(|e| user(e.to_string()))?;
    // Two versions of each shader, saved in turn (as an artist toggles a line).
    let versions = |i: usize| -> Result<(&str, String), HostError> {
        let level = ((i / 2) % 2) as f32;
        Ok(match i % 2 {
            0 => {
                let line = format!(
                    "out.color = vec4<f32>(color * {:.1}, alpha);",
                    0.5 + level * 0.5
                );
                let text = patch_toon(&toon, &line)
                    .ok_or_else(|| user(format!("{toon_path}: no colour line to patch")))?;
                (toon_path, text)
            }
            _ => (edges_path, format!("{edges}\n// save {level}\n")),
        })
    };
    let doc = Document::open(&SceneSource {
        scene: Some(dir.join("scenes/islands.ron")),
        ..Default::default()
    })?;
    let mut h = super::editor::headless_editor(doc, size);
    let node = (h.state().doc.scene().post.iter())
        .position(|p| p.shader.ends_with("color_adjust.wgsl"))
        .ok_or_else(|| user("the default chain has no color_adjust".into()))?;
    let alive = |h: &Harness<'_, ToonApp>| Alive::of(&h.state().renderer.gpu.device);
    let mark = |h: &Harness<'_, ToonApp>, at: String| Mark {
        at,
        rss_mb: peak_rss_mb().unwrap_or(0.0),
        alive: alive(h),
    };
    let mut marks = vec![mark(&h, "start (the editor open, 3 frames)".into())];
    let (mut edits, mut strokes) = (0usize, 0usize);
    let mut reference = Alive::default();
    let mut save_ms = Vec::with_capacity(saves);
    for round in 0..saves {
        // A shader save, through the file and the watcher: stepped until the document has read
        // the new text (the frame of that step applied it).
        let (path, text) = versions(round)?;
        let want = crate::files::content_hash(text.as_bytes());
        let written = Instant::now();
        std::fs::write(dir.join(path), &text).map_err(|e| user(format!("{path}: {e}")))?;
        loop {
            h.step();
            if h.state().doc.project().read_hash(path) == Some(want) {
                break;
            }
            if written.elapsed() > Duration::from_secs(10) {
                return Err(user(format!(
                    "save {round} of {path}: not reloaded within 10 s"
                )));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        save_ms.push(written.elapsed().as_secs_f64() * 1000.0);
        // Ten parameter edits, a frame each (the colour adjust's brightness, as its slider does).
        for k in 0..10 {
            h.state_mut().doc.edit_chain(ChainEdit::SetParam {
                node,
                name: "brightness".into(),
                value: ParamValue::F32(0.01 * ((round * 10 + k) % 30) as f32),
            });
            h.step();
            edits += 1;
        }
        if round % 2 == 1 {
            super::editor::paint_stroke(&mut h.state_mut().doc, 0.3 + 0.01 * (round % 30) as f32);
            h.step();
            strokes += 1;
        }
        if edits <= 110 {
            reference = reference.max(alive(&h));
        }
        if edits == 110 {
            marks.push(mark(
                &h,
                format!("after the first {edits} edits and {} saves", round + 1),
            ));
        }
        if round + 1 == saves / 2 {
            marks.push(mark(
                &h,
                format!(
                    "middle: {} saves, {edits} edits, {strokes} strokes",
                    round + 1
                ),
            ));
        }
    }
    marks.push(mark(
        &h,
        format!("end: {saves} saves, {edits} edits, {strokes} strokes"),
    ));
    let problems: Vec<String> = (h.state().doc.problems.all().iter())
        .map(|d| d.to_string())
        .collect();
    drop(h);
    let _ = std::fs::remove_dir_all(&dir);

    let mut out = String::new();
    let _ = writeln!(
        out,
        "toonbox bench --soak: the editor on a fresh project in a {}x{} window, {saves} shader saves (toon.wgsl and edges.wgsl in turn, through the watcher), {edits} parameter edits, {strokes} ramp strokes, a frame after each; {:.0} s\n",
        size.0,
        size.1,
        started.elapsed().as_secs_f64()
    );
    let _ = writeln!(
        out,
        "| when | peak RSS MB | alive: buffers, textures, views, bind groups, pipelines, shader modules | GPU MB: buffers, textures |"
    );
    let _ = writeln!(out, "|---|---:|---|---|");
    let mb = |b: isize| b as f64 / (1024.0 * 1024.0);
    for m in &marks {
        let [counts @ .., buffer_bytes, texture_bytes] = m.alive.0;
        let counts: Vec<String> = counts.iter().map(isize::to_string).collect();
        let _ = writeln!(
            out,
            "| {} | {:.0} | {} | {:.1}, {:.1} |",
            m.at,
            m.rss_mb,
            counts.join(", "),
            mb(buffer_bytes),
            mb(texture_bytes)
        );
    }
    let _ = writeln!(
        out,
        "(the counts are wgpu's own: created minus freed. wgpu-hal 30's Vulkan backend subtracts each texture it frees but never adds the ones it makes, so there the texture count only falls: read its texture MB)"
    );
    save_ms.sort_by(f64::total_cmp);
    let _ = writeln!(
        out,
        "\nsave → reloaded frame: p50 {:.1} ms, p95 {:.1} ms (the watcher's latency included)",
        super::percentile(&save_ms, 0.5),
        super::percentile(&save_ms, 0.95)
    );
    if !problems.is_empty() {
        let _ = writeln!(out, "problems at the end: {}", problems.join("; "));
    }
    let verdict = |met: bool| if met { "met" } else { "MISSED" };
    let (middle, end) = (&marks[marks.len() - 2], &marks[marks.len() - 1]);
    let growth = end.rss_mb / middle.rss_mb.max(1.0);
    let _ = writeln!(
        out,
        "goal peak RSS at the end <= 1.1x the middle: {growth:.3}x ({:.0} → {:.0} MB), {}",
        middle.rss_mb,
        end.rss_mb,
        verdict(growth <= 1.1)
    );
    let beyond = end.alive.beyond(&reference);
    let _ = writeln!(
        out,
        "goal nothing alive at the end beyond what the first hundred edits needed: {}, {}",
        match beyond.is_empty() {
            true => "none".to_string(),
            false => beyond.join(", "),
        },
        verdict(beyond.is_empty())
    );
    Ok(out)
}
