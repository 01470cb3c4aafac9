//! Live reload with real files and the real watcher: one test per way editors save, plus imports,
//! scene and texture changes, unchanged content, broken-then-fixed, and paused time. Each waits (at
//! most `WAIT`) for the first frame that shows the new content, a distinct colour at the centre.

use crate::common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use toonbox::bench::{TOON_COLOR_LINE, patch_toon};
use toonbox::changes::Source;
use toonbox::clock::Clock;
use toonbox::diagnostic::Diagnostic;
use toonbox::document::{Document, SceneSource};
use toonbox::render::{Applied, Gpu, Renderer, View};
use toonbox::scene::Camera;

const WAIT: Duration = Duration::from_secs(10);
const TOON: &str = "shaders/scene/toon.wgsl";

struct Fixture {
    dir: PathBuf,
    doc: Document,
    renderer: Renderer,
    camera: Camera,
    original: String,
}

fn fixture(name: &str, prepare: impl FnOnce(&Path)) -> Fixture {
    fixture_on(common::gpu(), name, prepare)
}

fn fixture_on(gpu: &Gpu, name: &str, prepare: impl FnOnce(&Path)) -> Fixture {
    let dir = std::env::temp_dir().join(format!("toonbox-reload-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let original = std::fs::read_to_string(dir.join(TOON)).unwrap();
    assert!(original.contains(TOON_COLOR_LINE));
    prepare(&dir);
    let mut doc = Document::open(&SceneSource {
        scene: Some(dir.join("scenes/islands.ron")),
        ..Default::default()
    })
    .unwrap();
    doc.watch(|| {}).unwrap();
    let mut renderer = Renderer::new(gpu, doc.inputs(), 32, 32);
    renderer.settings.view = View::Lit;
    let camera = doc.scene().camera(Some("castle")).unwrap().clone();
    Fixture {
        dir,
        doc,
        renderer,
        camera,
        original,
    }
}

/// The toon shader painting every object one flat colour (linear; 0 and 1 stay exact in sRGB).
fn flat(original: &str, rgb: [u8; 3]) -> String {
    let c = rgb.map(|v| v as f32 / 255.0);
    let line = format!(
        "out.color = vec4<f32>({:.1}, {:.1}, {:.1}, 1.0);",
        c[0], c[1], c[2]
    );
    patch_toon(original, &line).unwrap()
}

impl Fixture {
    fn path(&self, rel: &str) -> PathBuf {
        self.dir.join(rel)
    }

    /// One frame's worth of reload: the document's changes applied, the problems collected.
    fn update(&mut self) -> Applied {
        let changes = self.doc.poll();
        let applied = self.renderer.apply(&changes, self.doc.inputs());
        self.doc.problems.set_renderer(applied.problems.clone());
        applied
    }

    /// The current problems of a project file.
    fn problems(&self, path: &str) -> Vec<Diagnostic> {
        let source = Source::File(path.to_string());
        self.doc.problems.of(&source).into_iter().cloned().collect()
    }

    fn centre(&mut self) -> [u8; 4] {
        // From scratch each time: what draws is what the pipelines now hold.
        self.renderer.invalidate();
        let image = self.renderer.render_rgba(&self.camera).unwrap();
        image.get_pixel(16, 16).0
    }

    /// Updates and renders until the centre pixel satisfies `want`; returns the time it took.
    fn wait_until(&mut self, what: &str, want: impl Fn([u8; 4]) -> bool) -> Duration {
        let start = Instant::now();
        loop {
            self.update();
            let pixel = self.centre();
            if want(pixel) {
                return start.elapsed();
            }
            assert!(
                start.elapsed() < WAIT,
                "{what}: still {pixel:?} after {WAIT:?}; diagnostics: {:?}",
                self.doc.problems.all()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn wait_for(&mut self, rgb: [u8; 3]) -> Duration {
        self.wait_until(&format!("waiting for {rgb:?}"), |p| p[..3] == rgb)
    }
}

const RED: [u8; 3] = [255, 0, 0];
const GREEN: [u8; 3] = [0, 255, 0];
const BLUE: [u8; 3] = [0, 0, 255];

/// A save of the toon shader builds, before its first frame, only the variants the last frame drew
/// (and the depth-only pipeline); a variant first drawn after the save (shadows turned off) is
/// built then, from the new shader: that frame shows the new colour too.
#[test]
fn a_toon_save_builds_the_drawn_variants_first_and_the_rest_from_the_new_shader() {
    let (_turn, gpu) = common::counting_gpu();
    let mut fx = fixture_on(gpu, "drawn-variants", |_| {});
    fx.centre();
    let before = gpu.created().pipelines;
    std::fs::write(fx.path(TOON), flat(&fx.original, RED)).unwrap();
    fx.wait_for(RED);
    let built = gpu.created().pipelines - before;
    // The objects the castle view sees draw with two of the scene's four shade variants (shadowed,
    // and shadowed within reach of a shadowed local light), the depth-only pipeline besides; the
    // scene's other variants wait until a frame draws them.
    assert_eq!(built, 3, "pipelines built for the save");
    fx.renderer.settings.shadows = false;
    assert_eq!(
        fx.centre()[..3],
        RED,
        "the variant built later is the new shader's"
    );
    assert_eq!(
        gpu.created().pipelines - before,
        built + 1,
        "the shadows-off variant is built when first drawn"
    );
    assert!(
        fx.renderer.diagnostics().is_empty(),
        "{:?}",
        fx.renderer.diagnostics()
    );
}

#[test]
fn save_in_place() {
    let mut fx = fixture("in-place", |_| {});
    std::fs::write(fx.path(TOON), flat(&fx.original, RED)).unwrap();
    fx.wait_for(RED);
}

#[test]
fn save_atomically_with_a_temp_file_and_rename() {
    let mut fx = fixture("atomic", |_| {});
    let temp = fx.path("shaders/scene/.toon.wgsl.tmp4711");
    std::fs::write(&temp, flat(&fx.original, GREEN)).unwrap();
    std::fs::rename(&temp, fx.path(TOON)).unwrap();
    fx.wait_for(GREEN);
}

#[test]
fn save_like_vim_backup_remove_create() {
    let mut fx = fixture("vim", |_| {});
    let probe = fx.path("shaders/scene/4913");
    std::fs::write(&probe, "").unwrap();
    std::fs::remove_file(&probe).unwrap();
    let backup = fx.path("shaders/scene/toon.wgsl~");
    std::fs::rename(fx.path(TOON), &backup).unwrap();
    std::fs::write(fx.path(TOON), flat(&fx.original, BLUE)).unwrap();
    std::fs::remove_file(&backup).unwrap();
    fx.wait_for(BLUE);
}

#[test]
fn delete_then_recreate() {
    let mut fx = fixture("recreate", |_| {});
    std::fs::remove_file(fx.path(TOON)).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    fx.update();
    std::fs::write(fx.path(TOON), flat(&fx.original, RED)).unwrap();
    fx.wait_for(RED);
}

#[test]
fn rename_into_place_from_another_folder() {
    let mut fx = fixture("rename-in", |_| {});
    let elsewhere = fx.dir.join("drafts");
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::fs::write(elsewhere.join("toon.wgsl"), flat(&fx.original, GREEN)).unwrap();
    std::fs::rename(elsewhere.join("toon.wgsl"), fx.path(TOON)).unwrap();
    fx.wait_for(GREEN);
}

#[test]
fn a_burst_of_saves_ends_with_the_last_one() {
    let mut fx = fixture("burst", |_| {});
    for i in 0..30u8 {
        std::fs::write(fx.path(TOON), flat(&fx.original, [i * 8, 255 - i * 8, 0])).unwrap();
    }
    std::fs::write(fx.path(TOON), flat(&fx.original, BLUE)).unwrap();
    fx.wait_for(BLUE);
    // ... and stays there once the watcher has settled.
    std::thread::sleep(Duration::from_millis(300));
    fx.update();
    assert_eq!(fx.centre()[..3], BLUE);
}

#[test]
fn editing_an_imported_file_recompiles_its_dependents() {
    let tint = |rgb: &str| {
        format!(
            "#define_import_path toonbox::tint\n\nfn tint() -> vec3<f32> {{\n    return vec3<f32>({rgb});\n}}\n"
        )
    };
    let mut fx = fixture("import", |dir| {
        std::fs::write(dir.join("shaders/common/tint.wgsl"), tint("1.0, 0.0, 0.0")).unwrap();
        let toon = std::fs::read_to_string(dir.join(TOON)).unwrap();
        let toon = toon.replace(
            "#import toonbox::frame::Frame",
            "#import toonbox::frame::Frame\n#import toonbox::tint::tint",
        );
        std::fs::write(
            dir.join(TOON),
            patch_toon(&toon, "out.color = vec4<f32>(tint(), 1.0);").unwrap(),
        )
        .unwrap();
    });
    assert!(
        fx.renderer.diagnostics().is_empty(),
        "{:?}",
        fx.renderer.diagnostics()
    );
    fx.wait_for(RED);
    std::fs::write(fx.path("shaders/common/tint.wgsl"), tint("0.0, 1.0, 0.0")).unwrap();
    fx.wait_for(GREEN);
}

#[test]
fn a_scene_file_change_reloads_the_scene() {
    let mut fx = fixture("scene", |_| {});
    let before = fx.centre();
    let scene = fx.path("scenes/islands.ron");
    let text = std::fs::read_to_string(&scene).unwrap();
    let edited = text.replacen("material: \"brick\"", "material: \"grass\"", 1);
    assert_ne!(text, edited);
    std::fs::write(&scene, edited).unwrap();
    let took = fx.wait_until("castle turns to grass", |p| {
        p != before && p[1] > p[0] && p[1] > p[2]
    });
    assert!(took < WAIT);
    // A broken scene file keeps the last good scene and says where it is broken.
    std::fs::write(
        &scene,
        text.replacen("Camera(name: \"main\",", "Camera(name: \"main\"", 1),
    )
    .unwrap();
    let start = Instant::now();
    while fx.problems("scenes/islands.ron").is_empty() {
        fx.update();
        assert!(start.elapsed() < WAIT, "no diagnostic for the broken scene");
        std::thread::sleep(Duration::from_millis(20));
    }
    let d = &fx.problems("scenes/islands.ron")[0];
    assert_eq!(
        d.line as usize,
        text.lines()
            .position(|l| l.contains("Camera(name: \"main\""))
            .unwrap()
            + 1,
        "{d}"
    );
    let pixel = fx.centre();
    assert!(pixel[1] > pixel[0], "the last good scene keeps drawing");
}

#[test]
fn a_texture_change_reloads_it() {
    let mut fx = fixture("texture", |_| {});
    let before = fx.centre();
    assert!(before[0] > before[2], "bricks are red: {before:?}");
    let blue = image::RgbaImage::from_pixel(8, 8, image::Rgba([0, 0, 255, 255]));
    // Written next to it and renamed over, as image editors do.
    let temp = fx.path("assets/textures/brick_albedo.tmp.png");
    blue.save(&temp).unwrap();
    std::fs::rename(&temp, fx.path("assets/textures/brick_albedo.png")).unwrap();
    fx.wait_until("bricks turn blue", |p| p[2] > p[0]);
}

#[test]
fn unchanged_content_and_swap_files_do_not_recompile() {
    let mut fx = fixture("unchanged", |_| {});
    std::fs::write(fx.path("shaders/scene/.toon.wgsl.swp"), "swap").unwrap();
    std::fs::write(fx.path(TOON), &fx.original).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let mut rebuilt = Vec::new();
    let start = Instant::now();
    while start.elapsed() < Duration::from_millis(600) {
        let r = fx.update();
        rebuilt.extend(r.rebuilt);
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        rebuilt.is_empty(),
        "rebuilt {rebuilt:?} for unchanged content"
    );
}

#[test]
fn a_broken_save_shows_its_diagnostic_until_fixed() {
    let mut fx = fixture("broken", |_| {});
    let before = fx.centre();
    let broken = patch_toon(&fx.original, "out.color = vec4<f32>(color, 1.0) +;").unwrap();
    let line = broken.lines().position(|l| l.contains("1.0) +;")).unwrap() as u32 + 1;
    std::fs::write(fx.path(TOON), &broken).unwrap();
    let start = Instant::now();
    while fx.problems(TOON).is_empty() {
        fx.update();
        assert!(start.elapsed() < WAIT, "no diagnostic appeared");
        std::thread::sleep(Duration::from_millis(20));
    }
    let d = &fx.problems(TOON)[0];
    assert_eq!((d.path.as_str(), d.line), (TOON, line), "{d}");
    assert_eq!(fx.centre(), before, "the last good pipeline keeps drawing");
    std::fs::write(fx.path(TOON), flat(&fx.original, GREEN)).unwrap();
    fx.wait_for(GREEN);
    assert!(fx.doc.problems.is_empty(), "{:?}", fx.doc.problems.all());
}

#[test]
fn a_reload_while_paused_stays_paused() {
    let timed = |original: &str, blue: &str| {
        let line = format!("out.color = vec4<f32>(fract(frame.depth_range.z), 0.0, {blue}, 1.0);");
        patch_toon(original, &line).unwrap()
    };
    let mut fx = fixture("paused", |dir| {
        let toon = std::fs::read_to_string(dir.join(TOON)).unwrap();
        std::fs::write(dir.join(TOON), timed(&toon, "0.0")).unwrap();
    });
    let mut clock = Clock::paused_at(0.5);
    fx.renderer.time = clock.tick();
    let red_at_half = fx.centre()[0];
    assert!(
        (185..=190).contains(&red_at_half),
        "sRGB of 0.5 is 188, got {red_at_half}"
    );
    std::fs::write(fx.path(TOON), timed(&fx.original, "1.0")).unwrap();
    let start = Instant::now();
    loop {
        fx.renderer.time = clock.tick();
        fx.update();
        let p = fx.centre();
        if p[2] == 255 {
            assert_eq!(p[0], red_at_half, "time moved during the reload");
            break;
        }
        assert!(start.elapsed() < WAIT);
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(clock.is_paused());
    assert_eq!(clock.seconds(), 0.5);
}

#[test]
fn editing_a_post_pass_reloads_the_chain() {
    let mut fx = fixture("post", |_| {});
    fx.renderer.settings.view = View::Final;
    let adjust = fx.path("shaders/post/color_adjust.wgsl");
    let original = std::fs::read_to_string(&adjust).unwrap();
    let edited = original.replace(
        "return vec4<f32>(max(rgb, vec3<f32>(0.0)), c.a);",
        "return vec4<f32>(1.0, 0.0, 1.0, 1.0);",
    );
    assert_ne!(original, edited);
    std::fs::write(&adjust, edited).unwrap();
    // Everything after color_adjust (the anti-aliasing) keeps a flat magenta flat.
    fx.wait_for([255, 0, 255]);
    // A broken post pass keeps its last good pipeline and reports where it broke.
    std::fs::write(
        &adjust,
        original.replace(
            "let c = previous_here(in.clip.xy);",
            "let c = previous_here(in.clip.xy)",
        ),
    )
    .unwrap();
    let start = Instant::now();
    while fx.problems("shaders/post/color_adjust.wgsl").is_empty() {
        fx.update();
        assert!(
            start.elapsed() < WAIT,
            "no diagnostic for the broken post pass"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(
        fx.centre()[..3],
        [255, 0, 255],
        "the last good post pipeline keeps drawing"
    );
}

#[test]
fn a_half_written_save_then_the_whole_file_ends_clean_with_the_final_content() {
    use std::io::Write;
    let mut fx = fixture("half-written", |_| {});
    let full = flat(&fx.original, RED);
    let (first, rest) = full.as_bytes().split_at(full.len() / 2);
    let mut file = std::fs::File::create(fx.path(TOON)).unwrap();
    file.write_all(first).unwrap();
    file.flush().unwrap();
    // The leading edge reads the half and reports it broken...
    let start = Instant::now();
    while fx.problems(TOON).is_empty() {
        fx.update();
        assert!(
            start.elapsed() < WAIT,
            "the half-written file was never read"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    // ... until the rest of the same save arrives.
    file.write_all(rest).unwrap();
    drop(file);
    fx.wait_for(RED);
    std::thread::sleep(Duration::from_millis(200));
    fx.update();
    assert!(
        fx.doc.problems.is_empty(),
        "an error of the half-written file was left: {:?}",
        fx.doc.problems.all()
    );
    assert_eq!(fx.centre()[..3], RED);
}

#[test]
fn the_first_change_shows_while_the_file_keeps_changing() {
    // The leading edge, without a timing bound: the file changes every few milliseconds for as long
    // as the test waits, so a debounce that waits for a quiet moment would never fire. The first
    // event must be read and drawn while the writes go on.
    use std::io::Write;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    let mut fx = fixture("leading-edge", |_| {});
    let mut file = std::fs::File::create(fx.path(TOON)).unwrap();
    file.write_all(flat(&fx.original, GREEN).as_bytes())
        .unwrap();
    file.flush().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let writer = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            let mut ticks = 0u64;
            while !stop.load(Ordering::Relaxed) {
                // Each append is a new, still valid content (a comment line).
                let _ = writeln!(file, "// tick {ticks}");
                let _ = file.flush();
                ticks += 1;
                std::thread::sleep(Duration::from_millis(5));
            }
            ticks
        })
    };
    fx.wait_for(GREEN);
    stop.store(true, Ordering::Relaxed);
    let ticks = writer.join().unwrap();
    assert!(ticks > 0, "the writer never ran alongside the wait");
}
