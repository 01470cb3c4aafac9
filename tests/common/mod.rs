//! Shared helpers for the GPU tests: one software-adapter context per test binary, and golden-image
//! comparison with tolerances.
//!
//! Goldens live in `tests/golden/NAME.png`. A comparison computes, per pixel, the largest channel
//! difference (0..1, alpha included); it passes when the mean and the 99th percentile of that error
//! are under the thresholds. On failure the actual image and an amplified difference image are written
//! to `tests/output/`. Goldens are only (re)written when `TOONBOX_UPDATE_GOLDEN=1` is set, and every
//! new golden must be looked at before it is committed. A missing golden is a failure, never a skip.

#![allow(dead_code)]

pub mod editor;
pub mod gltf;

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

use image::RgbaImage;
use toonbox::document::{Document, SceneSource};
use toonbox::render::{Background, Gpu, Renderer, View};

/// The one GPU context of this test binary. With no adapter the tests fail, loudly.
pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| match Gpu::headless() {
        Ok(gpu) => {
            eprintln!("GPU tests on: {} ({:?})", gpu.info.name, gpu.info.backend);
            gpu
        }
        Err(e) => panic!(
            "GPU tests need an adapter and none was found: {e}. On a machine without a GPU install \
             mesa-vulkan-drivers (lavapipe) or use WGPU_BACKEND=gl (llvmpipe)."
        ),
    })
}

/// The device of the tests that count the GPU objects they create (`Gpu::created`), and the turn
/// to use it: nothing else in the binary creates objects on it, and one counting test runs at a
/// time, so the counts are the test's own while other tests run on `gpu()`.
pub fn counting_gpu() -> (std::sync::MutexGuard<'static, ()>, &'static Gpu) {
    static TURN: std::sync::Mutex<()> = std::sync::Mutex::new(());
    static GPU: OnceLock<Gpu> = OnceLock::new();
    let turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
    let gpu = GPU.get_or_init(|| {
        Gpu::headless().unwrap_or_else(|e| panic!("GPU tests need an adapter: {e}"))
    });
    (turn, gpu)
}

/// The `toonbox` binary, quiet but for errors and warnings.
pub fn toonbox(log: &str) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_toonbox"));
    c.env("RUST_LOG", log);
    c
}

/// A fresh, empty temporary folder for one test (`group` and `name` keep tests apart).
pub fn temp(group: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("toonbox-{group}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A scene of `scenes/tests/`, opened as the CLI would open it.
pub fn test_scene(file: &str) -> Document {
    Document::open(&SceneSource {
        scene: Some(root().join("scenes/tests").join(file)),
        ..Default::default()
    })
    .unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// A renderer for `doc` at `size` on a plain `background`; the scene must build without a
/// diagnostic.
pub fn fresh_renderer(doc: &Document, size: (u32, u32), background: [f32; 3]) -> Renderer {
    let mut renderer = Renderer::new(gpu(), doc.inputs(), size.0, size.1);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    renderer.settings.background = Some(Background::Color(background));
    renderer
}

/// One frame of `doc` by a fresh renderer at `size`, from its camera `camera` (none: the first), in
/// `view`, on a plain `background`; the scene must build without a diagnostic.
pub fn render_frame(
    doc: &Document,
    size: (u32, u32),
    camera: Option<&str>,
    view: View,
    background: [f32; 3],
) -> RgbaImage {
    let mut renderer = fresh_renderer(doc, size, background);
    renderer.settings.view = view;
    let camera = doc.scene().camera(camera).expect("the camera").clone();
    renderer.render_rgba(&camera).expect("render")
}

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub struct Difference {
    pub mean: f32,
    pub p99: f32,
    pub max: f32,
    pub image: RgbaImage,
}

/// Per-pixel error = the largest channel difference, 0..1.
pub fn difference(a: &RgbaImage, b: &RgbaImage) -> Difference {
    assert_eq!(a.dimensions(), b.dimensions(), "images differ in size");
    let mut errors: Vec<f32> = Vec::with_capacity((a.width() * a.height()) as usize);
    let mut image = RgbaImage::new(a.width(), a.height());
    for ((pa, pb), out) in a.pixels().zip(b.pixels()).zip(image.pixels_mut()) {
        let e = (0..4).map(|c| pa.0[c].abs_diff(pb.0[c])).max().unwrap_or(0);
        errors.push(e as f32 / 255.0);
        let v = (e as u32 * 4).min(255) as u8;
        *out = image::Rgba([v, v, v, 255]);
    }
    let mean = errors.iter().sum::<f32>() / errors.len().max(1) as f32;
    let mut sorted = errors.clone();
    sorted.sort_by(f32::total_cmp);
    let p99 = sorted[((sorted.len() as f32 * 0.99) as usize).min(sorted.len() - 1)];
    let max = sorted.last().copied().unwrap_or(0.0);
    Difference {
        mean,
        p99,
        max,
        image,
    }
}

/// Tolerances: mean error ≤ 1%, 99th percentile ≤ 10% (rasterisers differ on edge pixels), and at
/// most 0.3% of the pixels off by more than 10% (so a change confined to a small region still fails).
/// Measured between lavapipe and llvmpipe-GL on Mesa 22.3.6: 0 pixels off by more than 10%.
pub const MEAN_TOLERANCE: f32 = 0.01;
pub const P99_TOLERANCE: f32 = 0.10;
pub const OUTLIER_FRACTION: f32 = 0.003;

/// Compares `actual` with `tests/golden/NAME.png` (see the module docs).
pub fn assert_golden(name: &str, actual: &RgbaImage) {
    assert_golden_within(name, actual, OUTLIER_FRACTION);
}

/// For images of 1-pixel lines (`LineList`), which GL and Vulkan rasterise by different rules:
/// up to 2% of the pixels may differ by more than 10%.
pub fn assert_golden_lines(name: &str, actual: &RgbaImage) {
    assert_golden_within(name, actual, 0.02);
}

fn assert_golden_within(name: &str, actual: &RgbaImage, outlier_limit: f32) {
    let golden_path = root().join("tests/golden").join(format!("{name}.png"));
    let out_dir = root().join("tests/output");
    if std::env::var("TOONBOX_UPDATE_GOLDEN").as_deref() == Ok("1") {
        actual.save(&golden_path).expect("write golden");
        eprintln!(
            "updated {} — look at it before committing",
            golden_path.display()
        );
        return;
    }
    let _ = std::fs::create_dir_all(&out_dir);
    let actual_path = out_dir.join(format!("{name}.actual.png"));
    let golden = match image::open(&golden_path) {
        Ok(g) => g.to_rgba8(),
        Err(e) => {
            let _ = actual.save(&actual_path);
            panic!(
                "golden {} is missing or unreadable ({e}); the actual image is at {}. Look at it, then \
                 run with TOONBOX_UPDATE_GOLDEN=1 to accept it",
                golden_path.display(),
                actual_path.display()
            );
        }
    };
    let d = difference(&golden, actual);
    let outliers = fraction_differing(&golden, actual, 0.10);
    if d.mean > MEAN_TOLERANCE || d.p99 > P99_TOLERANCE || outliers > outlier_limit {
        let diff_path = out_dir.join(format!("{name}.diff.png"));
        let _ = actual.save(&actual_path);
        let _ = d.image.save(&diff_path);
        panic!(
            "{name}: differs from its golden: mean error {:.4} (limit {MEAN_TOLERANCE}), p99 {:.4} (limit \
             {P99_TOLERANCE}), {:.2}% of pixels off by >10% (limit {:.1}%), max {:.3}. Actual: {}, difference: {}",
            d.mean,
            d.p99,
            outliers * 100.0,
            outlier_limit * 100.0,
            d.max,
            actual_path.display(),
            diff_path.display()
        );
    }
}

/// Fraction of pixels whose largest channel difference exceeds `threshold` (0..1).
pub fn fraction_differing(a: &RgbaImage, b: &RgbaImage, threshold: f32) -> f32 {
    let limit = (threshold * 255.0) as u8;
    let n = a
        .pixels()
        .zip(b.pixels())
        .filter(|(pa, pb)| (0..4).any(|c| pa.0[c].abs_diff(pb.0[c]) > limit))
        .count();
    n as f32 / (a.width() * a.height()) as f32
}
