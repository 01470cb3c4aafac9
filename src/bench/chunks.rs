//! `toonbox bench --sequence --chunks K`: the same sequence rendered by one `toonbox render`
//! process and by K processes side by side (`--chunk i/K`), beside a one-frame process, in the
//! same run: each process's start-up cost and the cost per frame, so the chunk size a render farm
//! should use comes from measured numbers (the README's advice).

use std::fmt::Write;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::error::HostError;

/// `toonbox render` of the default scene, `frames` frames (`chunk`: part of them) into `dir`.
fn render(
    dir: &Path,
    size: (u32, u32),
    frames: u32,
    chunk: Option<(u32, u32)>,
) -> Result<Child, HostError> {
    let exe =
        std::env::current_exe().map_err(|e| HostError::User(format!("toonbox itself: {e}")))?;
    let mut cmd = Command::new(exe);
    cmd.args(["render", "--size", &format!("{}x{}", size.0, size.1)]);
    cmd.args(["--frames", &frames.to_string(), "--progress", "json", "-o"]);
    cmd.arg(dir.join("f-{frame:04}.png"));
    if let Some((i, n)) = chunk {
        cmd.args(["--chunk", &format!("{i}/{n}")]);
    }
    cmd.stdout(Stdio::null()).stderr(Stdio::null());
    cmd.spawn()
        .map_err(|e| HostError::User(format!("starting toonbox render: {e}")))
}

/// Waits for `children`; the wall time from `started`, or the first failure.
fn wait(children: Vec<Child>, started: Instant) -> Result<Duration, HostError> {
    for mut child in children {
        let status = child.wait().map_err(|e| HostError::User(e.to_string()))?;
        if !status.success() {
            return Err(HostError::User(format!(
                "a toonbox render process failed: {status}"
            )));
        }
    }
    Ok(started.elapsed())
}

pub fn run_chunks(size: (u32, u32), frames: usize, chunks: u32) -> Result<String, HostError> {
    let frames = frames.max(2) as u32;
    let chunks = chunks.clamp(1, frames);
    let root = std::env::temp_dir().join(format!("toonbox-bench-chunks-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let dir = |name: &str| root.join(name);
    let ms = |d: Duration| d.as_secs_f64() * 1000.0;
    // One frame: start-up and one frame; then every frame in one process; then K side by side.
    let t = Instant::now();
    let one_frame = wait(vec![render(&dir("single"), size, 1, None)?], t)?;
    let t = Instant::now();
    let one_process = wait(vec![render(&dir("one"), size, frames, None)?], t)?;
    let t = Instant::now();
    let parts: Vec<Child> = (0..chunks)
        .map(|i| render(&dir("chunked"), size, frames, Some((i, chunks))))
        .collect::<Result<_, _>>()?;
    let side_by_side = wait(parts, t)?;
    // The same frames, byte for byte, whichever process made them.
    let same = (0..frames).all(|f| {
        let name = format!("f-{f:04}.png");
        let (a, b) = (
            std::fs::read(dir("one").join(&name)),
            std::fs::read(dir("chunked").join(&name)),
        );
        matches!((a, b), (Ok(a), Ok(b)) if a == b)
    });
    let _ = std::fs::remove_dir_all(&root);
    let per_frame = (ms(one_process) - ms(one_frame)) / (frames - 1) as f64;
    let startup = (ms(one_frame) - per_frame).max(0.0);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "toonbox bench --sequence --chunks {chunks}: {frames} frames of the default scene at {}x{}, as PNG files, each run a `toonbox render` process\n",
        size.0, size.1
    );
    let _ = writeln!(out, "| run | wall ms |");
    let _ = writeln!(out, "|---|---:|");
    let _ = writeln!(out, "| one process, 1 frame | {:.0} |", ms(one_frame));
    let _ = writeln!(
        out,
        "| one process, {frames} frames | {:.0} |",
        ms(one_process)
    );
    let _ = writeln!(
        out,
        "| {chunks} processes side by side, {frames} frames | {:.0} |",
        ms(side_by_side)
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "start-up per process: {startup:.0} ms; per frame: {per_frame:.0} ms"
    );
    let _ = writeln!(
        out,
        "{chunks} processes ÷ one: {:.2}x the wall time on {} cores",
        ms(side_by_side) / ms(one_process).max(1e-3),
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    // Start-up under a tenth of a chunk's time: chunk >= 9 × start-up ÷ per frame.
    let least = (9.0 * startup / per_frame.max(1e-3)).ceil().max(1.0);
    let _ = writeln!(
        out,
        "chunk size for start-up <= 10% of a task: at least {least:.0} frames (9 x start-up / per frame)"
    );
    let _ = writeln!(
        out,
        "goal: the chunked frames are the single process's, byte for byte: {}",
        if same { "met" } else { "MISSED" }
    );
    Ok(out)
}
