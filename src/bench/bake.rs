//! `toonbox bench --bake`: `bake-face-shadow` on nine nested 1024² masks (written as PNG files,
//! read, baked, the map written, as the command does), and the bake alone (goal: the whole
//! command under 1 s).

use crate::error::HostError;
use crate::scene::face_shadow::{self, Mask};

const SIDE: u32 = 1024;
const MASKS: usize = 9;

/// Mask k of the nine: lit right of a wavy line that moves right as the angle grows.
fn lit(k: usize, x: u32, y: u32) -> bool {
    let t = (k as f32 + 0.5) / MASKS as f32;
    let (u, v) = (x as f32 / SIDE as f32, y as f32 / SIDE as f32);
    u > -0.1 + 1.1 * t + 0.05 * (v * 9.0).sin() * t * (1.0 - t)
}

fn angle(k: usize) -> f32 {
    10.0 + 20.0 * k as f32
}

/// The bench's report.
pub fn run_bake(runs: usize) -> Result<String, HostError> {
    let user = |e: String| HostError::User(e);
    let dir = std::env::temp_dir().join(format!("toonbox-bench-bake-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| user(e.to_string()))?;
    let mut paths = Vec::new();
    for k in 0..MASKS {
        let image = image::GrayImage::from_fn(SIDE, SIDE, |x, y| {
            image::Luma([if lit(k, x, y) { 255 } else { 0 }])
        });
        let path = dir.join(format!("mask-{k}.png"));
        image.save(&path).map_err(|e| user(e.to_string()))?;
        paths.push(path);
    }
    let angles: Vec<f32> = (0..MASKS).map(angle).collect();
    let out = dir.join("face_shadow.png");
    let (mut whole, mut alone) = (Vec::new(), Vec::new());
    for _ in 0..runs.max(1) {
        let started = std::time::Instant::now();
        let baked = crate::bake::bake_files(&paths, &angles, &out).map_err(user)?;
        whole.push(started.elapsed().as_secs_f64() * 1000.0);
        alone.push(baked.ms);
    }
    // The bake alone once more, from masks in memory (no PNG decoding).
    let masks: Vec<Mask> = (0..MASKS)
        .map(|k| Mask {
            name: format!("mask {k}"),
            angle: angle(k),
            width: SIDE,
            height: SIDE,
            lit: (0..SIDE * SIDE)
                .map(|i| lit(k, i % SIDE, i / SIDE))
                .collect(),
        })
        .collect();
    let started = std::time::Instant::now();
    face_shadow::bake(masks).map_err(|e| user(e.to_string()))?;
    let in_memory = started.elapsed().as_secs_f64() * 1000.0;
    let _ = std::fs::remove_dir_all(&dir);
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (whole, alone) = (median(&mut whole), median(&mut alone));
    let met = if whole < 1000.0 { "met" } else { "MISSED" };
    Ok(format!(
        "toonbox bench --bake: {MASKS} masks of {SIDE}x{SIDE}, {} runs (median)\n\n\
         | step | ms |\n|---|---:|\n\
         | bake-face-shadow: read and decode the masks, bake, write the map | {whole:.1} |\n\
         | of which the bake (nesting check, distance transforms, thresholds) | {alone:.1} |\n\
         | the bake from masks in memory | {in_memory:.1} |\n\n\
         goal: bake-face-shadow on nine 1024² masks < 1 s: {whole:.0} ms, {met}",
        runs.max(1)
    ))
}
