//! `toonbox bench --soak`'s goals as a regression test, on a short session: the editor through
//! shader saves, parameter edits and ramp strokes keeps its peak RSS and its GPU objects alive
//! where they were once the first hundred edits had run. It runs as its own process: the peak
//! RSS it reads is the process's, and this test binary's other tests share theirs.

use crate::common;

#[test]
fn a_short_soak_keeps_memory_and_gpu_objects_flat() {
    let out = common::toonbox("off")
        .args(["bench", "--soak", "24", "--size", "640x400"])
        .output()
        .unwrap_or_else(|e| panic!("toonbox did not start: {e}"));
    let report = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "the soak did not run: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("{report}");
    for goal in [
        "goal peak RSS at the end <= 1.1x the middle",
        "goal nothing alive at the end beyond what the first hundred edits needed",
    ] {
        let line = (report.lines())
            .find(|l| l.starts_with(goal))
            .unwrap_or_else(|| panic!("no line `{goal}` in:\n{report}"));
        assert!(line.ends_with(", met"), "{line}\n{report}");
    }
    // The GPU objects are counted (wgpu's counters are on): a live editor holds hundreds.
    let start = (report.lines())
        .find(|l| l.starts_with("| start"))
        .unwrap_or_else(|| panic!("no start row in:\n{report}"));
    // | when | RSS | buffers, textures, … | MB … |: the third cell's first count.
    let alive = start.split('|').nth(3).unwrap_or_default();
    let buffers: i64 = (alive.split(',').next())
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or(0);
    assert!(buffers > 10, "{start}");
}
