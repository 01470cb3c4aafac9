//! `toonbox bench --reload`: write a changed shader file, time until the first completed frame
//! that uses it, through the real watcher; p50 and p95 of each step, and of the wait beyond that
//! frame's own render. Two rows in one run: a scene shader (`toon.wgsl`, which redraws the scene)
//! and a post shader (`edges.wgsl`, which redraws only the chain from its node).

use std::fmt::Write;
use std::path::Path;
use std::time::{Duration, Instant};

use super::{TOON_COLOR_LINE, patch_toon, percentile, sorted_ms};
use crate::document::Document;
use crate::error::HostError;
use crate::render::{Gpu, Renderer};
use crate::shader::passes::PassId;

/// `toonbox bench --reload`: the time from writing a changed shader file to the first completed
/// frame that uses it, through the real watcher, on a fresh project written to a temp folder.
/// The scene row paints the castle a new flat colour and checks the frame shows it; the post row
/// changes the edge lines' strength and checks the frame changed and equals one from scratch.
pub fn run_reload(size: (u32, u32), samples: usize) -> Result<String, HostError> {
    let user = |e: String| HostError::User(e);
    let (dir, mut doc) = super::watched_project("reload")?;
    let toon = dir.join("shaders/scene/toon.wgsl");
    let original = std::fs::read_to_string(&toon).map_err(|e| user(e.to_string()))?;
    let edges = dir.join(EDGES);
    let edges_original = std::fs::read_to_string(&edges).map_err(|e| user(e.to_string()))?;
    let gpu = Gpu::headless()?;
    let mut renderer = Renderer::new(&gpu, doc.inputs(), size.0, size.1);
    let camera = doc
        .scene()
        .camera(Some("castle"))
        .cloned()
        .ok_or_else(|| user("no castle camera".into()))?;
    let mut session = Session {
        gpu: &gpu,
        doc: &mut doc,
        renderer: &mut renderer,
        camera: &camera,
    };
    // The final view, as the editor shows it: the scene pass, then the chain.
    session.renderer.render(&camera);
    gpu.wait();
    let mut scene_row = Row::default();
    let nonce = Nonce::new();
    for i in 0..samples.max(1) {
        let level = (i % 2) as f32;
        let line = format!(
            "out.color = vec4<f32>({level:.1}, {:.1}, 1.0 + {}, 1.0);",
            1.0 - level,
            nonce.zero_term("in.clip.x", i)
        );
        let shader = patch_toon(&original, &line)
            .ok_or_else(|| user(format!("{}: no `{TOON_COLOR_LINE}`", toon.display())))?;
        scene_row.push(session.save(&toon, &shader, PassId::Scene.shader(), i)?);
        // The frame really uses the new shader (in the lit view, before the chain).
        let renderer = &mut *session.renderer;
        renderer.settings.view = crate::render::View::Lit;
        let image = renderer
            .render_rgba(&camera)
            .map_err(|e| user(e.to_string()))?;
        renderer.settings.view = crate::render::View::Final;
        let centre = image.get_pixel(size.0 / 2, size.1 / 2).0;
        let want = [(level * 255.0) as u8, ((1.0 - level) * 255.0) as u8, 255];
        if centre[..3] != want {
            return Err(user(format!(
                "sample {i}: the frame shows {centre:?}, expected {want:?}"
            )));
        }
    }
    session.renderer.render(&camera);
    gpu.wait();
    let mut post_row = Row::default();
    let mut last_frame = None;
    for i in 0..samples.max(1) {
        let level = if i % 2 == 0 { 0.5 } else { 1.0 };
        let shader = edges_original.replacen(EDGES_LINE, &edges_line(level, &nonce, i), 1);
        if !edges_original.contains(EDGES_LINE) {
            return Err(user(format!("{}: no `{EDGES_LINE}`", edges.display())));
        }
        post_row.push(session.save(&edges, &shader, EDGES, i)?);
        // The frame really uses the new shader: it changed, and (for the first two samples) it
        // is the frame a renderer built now from scratch draws.
        let image = (session.renderer)
            .render_rgba(&camera)
            .map_err(|e| user(e.to_string()))?;
        if last_frame.as_ref() == Some(&image) {
            return Err(user(format!(
                "sample {i}: the edges change did not change the frame"
            )));
        }
        if i < 2 {
            let mut fresh = Renderer::new(&gpu, session.doc.inputs(), size.0, size.1);
            if fresh
                .render_rgba(&camera)
                .map_err(|e| user(e.to_string()))?
                != image
            {
                return Err(user(format!(
                    "sample {i}: the frame after saving {EDGES} differs from one from scratch"
                )));
            }
        }
        last_frame = Some(image);
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "toonbox bench --reload: {} samples a row, {}x{}, final view, adapter {} ({:?})",
        scene_row.total.len(),
        size.0,
        size.1,
        gpu.info.name,
        gpu.info.backend
    );
    let _ = writeln!(
        out,
        "watcher: leading edge (debounce {} ms)\n",
        crate::document::watcher::DEBOUNCE.as_millis()
    );
    let _ = writeln!(out, "| saved | step | p50 ms | p95 ms | min ms | max ms |");
    let _ = writeln!(out, "|---|---|---:|---:|---:|---:|");
    for (file, row) in [("toon.wgsl", &scene_row), ("edges.wgsl", &post_row)] {
        let beyond = row.beyond();
        for (name, v) in [
            ("write -> watcher event drained", &row.waiting),
            ("read + compile + pipeline swap", &row.compiling),
            ("  of which the swap (pipelines built)", &row.swapping),
            ("first frame with the new shader", &row.drawing),
            ("total: write -> frame completed", &row.total),
            ("total minus that frame's render", &beyond),
        ] {
            let ms = sorted_ms(v);
            let _ = writeln!(
                out,
                "| {file} | {name} | {:.1} | {:.1} | {:.1} | {:.1} |",
                percentile(&ms, 0.5),
                percentile(&ms, 0.95),
                ms[0],
                ms[ms.len() - 1]
            );
        }
    }
    for (file, row) in [("toon.wgsl", &scene_row), ("edges.wgsl", &post_row)] {
        let (fewest, most) = (row.pipelines.iter().min(), row.pipelines.iter().max());
        let _ = writeln!(
            out,
            "{file}: each save rebuilt {} to {} pipelines{}",
            fewest.unwrap_or(&0),
            most.unwrap_or(&0),
            if file == "toon.wgsl" {
                " (one per variant the last frame drew, and the depth-only one: built at once, on every core; the others are built when a frame first draws them)"
            } else {
                ""
            }
        );
    }
    let verdict = |met: bool| if met { "met" } else { "MISSED" };
    let ms = sorted_ms(&scene_row.beyond());
    let (p50, p95) = (percentile(&ms, 0.5), percentile(&ms, 0.95));
    let _ = writeln!(
        out,
        "\ngoal beyond the frame (toon.wgsl): p50 <= 30 ms: {p50:.1} ms, {}; p95 <= 60 ms: {p95:.1} ms, {}",
        verdict(p50 <= 30.0),
        verdict(p95 <= 60.0)
    );
    let scene_frame = percentile(&sorted_ms(&scene_row.drawing), 0.5);
    let post_frame = percentile(&sorted_ms(&post_row.drawing), 0.5);
    let _ = writeln!(
        out,
        "goal: the frame after saving edges.wgsl costs under half the frame after saving \
         toon.wgsl (p50): {post_frame:.1} ms vs {scene_frame:.1} ms ({:.2}x), {}",
        post_frame / scene_frame.max(1e-3),
        verdict(post_frame < 0.5 * scene_frame)
    );
    let _ = std::fs::remove_dir_all(&dir);
    Ok(out)
}

/// The post shader the bench saves, and the line it changes (the line colour's strength).
const EDGES: &str = "shaders/post/edges.wgsl";
const EDGES_LINE: &str = "return vec4<f32>(mix(color.rgb, line_color, e), max(color.a, e));";

fn edges_line(level: f32, nonce: &Nonce, i: usize) -> String {
    format!(
        "return vec4<f32>(mix(color.rgb, line_color * ({level:.1} + {}), e), max(color.a, e));",
        nonce.zero_term("in.clip.x", i)
    )
}

/// What makes each saved shader one no cache has seen: Mesa keeps compiled shaders on disk, keyed
/// by the code its compiler optimised, so a bench that saved the same two texts in turn would
/// time cache hits from its third save on (and from its first in a second run), where a user's
/// every save is new code. Each save adds `min(x, 0.0) * run * (i + 1)`: `x` is a fragment's
/// position (never negative, so the term is zero and the image unchanged, but known only at run
/// time, so no compiler folds it away), `run` this run's own number and `i` the save's, both
/// exact in f32.
struct Nonce(u32);

impl Nonce {
    fn new() -> Self {
        let since = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH);
        // Below 2^24, so the literal is exact in f32; a run a second later gets another.
        Self(since.map_or(1, |d| (d.as_secs() % 16_000_000) as u32 + 1))
    }

    /// The WGSL term for save `i`, zero for any `x` >= 0.
    fn zero_term(&self, x: &str, i: usize) -> String {
        format!("min({x}, 0.0) * {}.0 * {}.0", self.0, i + 1)
    }
}

/// The times of one row's samples.
#[derive(Default)]
struct Row {
    total: Vec<Duration>,
    waiting: Vec<Duration>,
    compiling: Vec<Duration>,
    drawing: Vec<Duration>,
    swapping: Vec<Duration>,
    pipelines: Vec<u64>,
}

/// One save: write, watcher event drained, compiled and swapped in, first frame done; how long
/// the `apply` that swapped the pipelines in took, and how many pipelines it built.
struct Times {
    written: Instant,
    drained: Instant,
    compiled: Instant,
    done: Instant,
    swap: Duration,
    pipelines: u64,
}

impl Row {
    fn push(&mut self, t: Times) {
        self.total.push(t.done - t.written);
        self.waiting.push(t.drained - t.written);
        self.compiling.push(t.compiled - t.drained);
        self.drawing.push(t.done - t.compiled);
        self.swapping.push(t.swap);
        self.pipelines.push(t.pipelines);
    }

    /// Beyond the frame: what the user waits for that is not the new frame's own render.
    fn beyond(&self) -> Vec<Duration> {
        (self.total.iter().zip(&self.drawing))
            .map(|(t, d)| *t - *d)
            .collect()
    }
}

struct Session<'a> {
    gpu: &'a Gpu,
    doc: &'a mut Document,
    renderer: &'a mut Renderer,
    camera: &'a crate::scene::Camera,
}

impl Session<'_> {
    /// Writes `text` to `file` and runs editor frames until the pass of `shader` is rebuilt and
    /// a frame with it has completed.
    fn save(
        &mut self,
        file: &Path,
        text: &str,
        shader: &str,
        i: usize,
    ) -> Result<Times, HostError> {
        let user = |e: String| HostError::User(e);
        let written = Instant::now();
        std::fs::write(file, text).map_err(|e| user(e.to_string()))?;
        loop {
            let drained = Instant::now();
            let changes = self.doc.poll();
            let before = self.gpu.created().pipelines;
            let applying = Instant::now();
            let applied = self.renderer.apply(&changes, self.doc.inputs());
            let swap = applying.elapsed();
            let pipelines = self.gpu.created().pipelines - before;
            if applied.rebuilt.iter().any(|s| s == shader) {
                let compiled = Instant::now();
                self.renderer.render(self.camera);
                self.gpu.wait();
                let done = Instant::now();
                return Ok(Times {
                    written,
                    drained,
                    compiled,
                    done,
                    swap,
                    pipelines,
                });
            }
            if written.elapsed() > Duration::from_secs(10) {
                return Err(user(format!(
                    "sample {i}: no reload of {shader} within 10 s; diagnostics: {:?}",
                    self.renderer.diagnostics()
                )));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}
