//! toonbox under hostile input and output paths, one test per class of issue 8: a lone clone,
//! screenshot metadata, atomic writes, outputs that would replace inputs, `init`, non-regular and
//! oversized files, resource limits decided before the work, non-finite numbers, exit codes.
//!
//! Every child process runs under a deadline: a hang is a failure, never a stuck test.

use crate::common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use glam::Vec3;
use toonbox::render::View;
use toonbox::scene::{Camera, Scene};
use toonbox::screenshot::Shot;

pub(crate) fn toonbox() -> Command {
    common::toonbox("warn")
}

pub(crate) fn temp(name: &str) -> PathBuf {
    common::temp("hostile", name)
}

/// Runs `cmd` to completion within `limit`; a child still running then is killed and the test fails.
pub(crate) fn run_within(cmd: &mut Command, limit: Duration) -> Output {
    let child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_within(child, limit)
}

pub(crate) fn wait_within(mut child: Child, limit: Duration) -> Output {
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!(
                "still running after {limit:?} (hung?): {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

pub(crate) const LIMIT: Duration = Duration::from_secs(120);

pub(crate) fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).to_string()
}

pub(crate) fn render(args: &[&str], dir: &Path) -> Output {
    run_within(
        toonbox()
            .current_dir(dir)
            .args(["render", "--size", "64x48"])
            .args(args),
        LIMIT,
    )
}

/// A small scene: one sphere with `albedo`, ambient light only (so the albedo shows as it is).
pub(crate) fn scene_text(albedo: &str) -> String {
    format!(
        r#"Scene(
  cameras: [Camera(name: "main", eye: (0.0, 0.0, 3.0), target: (0.0, 0.0, 0.0), fov_y_deg: 50.0)],
  lights: Lights(ambient: Ambient(color: (1.0, 1.0, 1.0), intensity: 1.0)),
  ramps: {{"flat": Ramp(stops: [Stop(at: 0.0, value: (1.0, 1.0, 1.0))])}},
  materials: {{"m": Material(albedo: {albedo}, ka: 1.0, kd: 0.0, ramp: "flat")}},
  objects: [Object(name: "ball", mesh: "assets/meshes/sphere.obj", material: "m")],
)"#
    )
}

fn green_png(path: &Path) {
    image::RgbaImage::from_pixel(8, 8, image::Rgba([0, 255, 0, 255]))
        .save(path)
        .unwrap();
}

fn green_pixels(png: &Path) -> usize {
    image::open(png)
        .unwrap()
        .to_rgba8()
        .pixels()
        .filter(|p| p.0[1] > 150 && p.0[0] < 60 && p.0[2] < 60)
        .count()
}

fn shot(scene: Scene, camera: Camera, project: Option<PathBuf>) -> Shot {
    Shot {
        scene,
        camera,
        view: View::Albedo,
        project,
        shaders: Default::default(),
    }
}

fn write_shot(path: &Path, shot: &Shot) {
    let image = image::RgbaImage::new(16, 8);
    std::fs::write(path, toonbox::screenshot::encode(&image, shot).unwrap()).unwrap();
}

// ---- 1. A fresh clone passes its own tests ------------------------------------------------------

#[test]
fn the_test_models_are_in_the_repository_with_their_origin() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models");
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    for model in ["cow", "fandisk", "spot", "suzanne", "teapot"] {
        let file = format!("{model}.obj");
        assert!(dir.join(&file).is_file(), "{file} is not in tests/models");
        assert!(
            readme.contains(&file),
            "tests/models/README.md does not name {file}"
        );
    }
    // No test, bench or example reaches outside the repository.
    for folder in ["tests", "src", "benches", "examples"] {
        let Ok(entries) = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(folder))
        else {
            continue;
        };
        for e in entries
            .flatten()
            .filter(|e| e.path().extension().is_some_and(|x| x == "rs"))
        {
            let text = std::fs::read_to_string(e.path()).unwrap();
            let needle = ["..", "/shared"].concat();
            assert!(
                !text.contains(&needle),
                "{} reads {needle}",
                e.path().display()
            );
        }
    }
}

// ---- 2. Screenshot metadata is data, never authority ---------------------------------------------

#[test]
fn screenshot_metadata_never_widens_what_is_read() {
    let secret = temp("shot-secret");
    green_png(&secret.join("secret.png"));
    // The screenshots sit in a project of their own: that is the project they render in.
    let dir = temp("shot");
    assert!(
        run_within(toonbox().arg("init").arg(&dir), LIMIT)
            .status
            .success()
    );
    let camera = Scene::parse(&scene_text("Color((1.0, 1.0, 1.0))"), "x")
        .unwrap()
        .cameras[0]
        .clone();

    // The embedded root points at the secret folder and the texture is relative to it: the root is
    // only a hint, so the texture is not found there.
    let relative = Scene::parse(&scene_text(r#"Texture("secret.png")"#), "x").unwrap();
    write_shot(
        &dir.join("a.png"),
        &shot(relative, camera.clone(), Some(secret.clone())),
    );
    let out = render(&["--from-png", "a.png", "-o", "a_out.png"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("the screenshot names the project"),
        "{}",
        stderr(&out)
    );
    assert_eq!(
        green_pixels(&dir.join("a_out.png")),
        0,
        "the secret texture was read"
    );

    // An absolute path goes through the same guard as a scene file's, and --allow-outside (given
    // on the command line) is what lets it through.
    let absolute = Scene::parse(
        &scene_text(&format!(
            r#"Texture("{}")"#,
            secret.join("secret.png").display()
        )),
        "x",
    )
    .unwrap();
    write_shot(
        &dir.join("b.png"),
        &shot(absolute, camera.clone(), Some("/".into())),
    );
    let out = render(&["--from-png", "b.png", "-o", "b_out.png"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("--allow-outside"), "{}", stderr(&out));
    assert_eq!(green_pixels(&dir.join("b_out.png")), 0);
    let out = render(
        &[
            "--from-png",
            "b.png",
            "-o",
            "b_allowed.png",
            "--allow-outside",
        ],
        &dir,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        green_pixels(&dir.join("b_allowed.png")) > 100,
        "--allow-outside was ignored"
    );

    // --view and --size on the command line override the embedded ones.
    let out = render(
        &[
            "--from-png",
            "b.png",
            "-o",
            "depth.png",
            "--allow-outside",
            "--view",
            "depth",
        ],
        &dir,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        green_pixels(&dir.join("depth.png")),
        0,
        "--view was ignored"
    );
    assert_eq!(image::open(dir.join("depth.png")).unwrap().width(), 64);

    // An embedded camera is checked as a scene file's camera is.
    for bad in [
        Camera {
            eye: Vec3::NAN,
            ..camera.clone()
        },
        Camera {
            far: f32::INFINITY,
            ..camera.clone()
        },
        Camera {
            eye: camera.target,
            ..camera.clone()
        },
    ] {
        let plain = Scene::parse(&scene_text("Color((1.0, 1.0, 1.0))"), "x").unwrap();
        write_shot(&dir.join("bad.png"), &shot(plain, bad, None));
        let out = render(&["--from-png", "bad.png", "-o", "bad_out.png"], &dir);
        assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
        assert!(stderr(&out).contains("embedded camera"), "{}", stderr(&out));
        assert!(!dir.join("bad_out.png").exists());
    }
}

#[test]
fn an_oversized_metadata_entry_has_its_own_message() {
    let dir = temp("shot-bomb");
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, 1, 1);
        encoder.set_color(png::ColorType::Rgba);
        let mut writer = encoder.write_header().unwrap();
        // 64 MiB of text compresses to some 64 KiB.
        let mut chunk = png::text_metadata::ITXtChunk::new("toonbox:scene", " ".repeat(64 << 20));
        chunk.compressed = true;
        writer.write_text_chunk(&chunk).unwrap();
        writer.write_image_data(&[0, 0, 0, 0]).unwrap();
    }
    assert!(
        bytes.len() < 1 << 20,
        "the bomb is small: {} bytes",
        bytes.len()
    );
    let started = Instant::now();
    let err = toonbox::screenshot::parse(&bytes, "bomb.png").unwrap_err();
    assert!(err.contains("decompresses to more than"), "{err}");
    assert!(!err.contains("not a toonbox screenshot"), "{err}");
    assert!(started.elapsed() < Duration::from_secs(5));
    std::fs::write(dir.join("bomb.png"), &bytes).unwrap();
    let out = render(&["--from-png", "bomb.png", "-o", "x.png"], &dir);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("limit"), "{}", stderr(&out));
}

// ---- 3. Every write is atomic and checked ----------------------------------------------------------

#[test]
fn write_errors_exit_1_and_name_the_path() {
    let dir = temp("write-errors");
    let out = render(&["-o", "/dev/full", "--view", "albedo"], &dir);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("/dev/full"), "{}", stderr(&out));
    assert!(stderr(&out).contains("no space"), "{}", stderr(&out));

    // A closed pipe: the reader is gone before the PNG is written.
    let child = toonbox()
        .current_dir(&dir)
        .args([
            "render",
            "--size",
            "64x48",
            "--view",
            "albedo",
            "-o",
            "/dev/stdout",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut child = child;
    drop(child.stdout.take());
    let out = wait_within(child, LIMIT);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("/dev/stdout"), "{}", stderr(&out));

    // A folder as the output.
    let out = render(&["-o", ".", "--view", "albedo"], &dir);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
}

#[test]
fn a_kill_during_a_render_leaves_the_old_file_or_the_new_one() {
    let dir = temp("kill");
    let out_png = dir.join("out.png");
    let old = b"the previous render".to_vec();
    let mut saw_new = false;
    let delays = [
        0, 30, 80, 150, 300, 500, 800, 1200, 1800, 2600, 4000, 6000, 9000, 15000,
    ];
    for (i, delay_ms) in delays.into_iter().enumerate() {
        if saw_new && i >= 8 {
            break;
        }
        std::fs::write(&out_png, &old).unwrap();
        let mut child = toonbox()
            .current_dir(&dir)
            .args(["render", "--size", "320x192", "-o", "out.png"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        let _ = child.kill();
        let _ = child.wait();
        let now = std::fs::read(&out_png).unwrap();
        if now != old {
            let img = image::load_from_memory(&now)
                .unwrap_or_else(|e| panic!("killed after {delay_ms} ms: a broken file: {e}"));
            assert_eq!((img.width(), img.height()), (320, 192));
            saw_new = true;
        }
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        assert_eq!(
            names,
            ["out.png"],
            "killed after {delay_ms} ms: stray files"
        );
    }
    assert!(
        saw_new,
        "no render finished within 4 s; the test proved nothing"
    );
}

// ---- 4. Outputs never replace inputs ---------------------------------------------------------------

#[test]
fn an_output_that_would_replace_an_input_is_refused() {
    let dir = temp("inputs");
    assert!(
        run_within(toonbox().arg("init").arg(&dir), LIMIT)
            .status
            .success()
    );
    let scene = "scenes/islands.ron";
    let keep = |p: &str| std::fs::read(dir.join(p)).unwrap();
    let before_scene = keep(scene);
    let texture = "assets/textures/brick_albedo.png";
    let before_texture = keep(texture);
    #[cfg(unix)]
    std::os::unix::fs::symlink(dir.join(scene), dir.join("link.png")).unwrap();
    std::fs::hard_link(dir.join(scene), dir.join("hard.png")).unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec![scene, "-o", scene],
        vec![scene, "-o", texture],
        vec![scene, "-o", "shaders/scene/toon.wgsl"],
        vec![scene, "-o", "link.png"],
        vec![scene, "-o", "hard.png"],
        vec![
            "--mesh",
            "assets/meshes/sphere.obj",
            "-o",
            "assets/meshes/sphere.obj",
        ],
    ];
    for args in &cases {
        let out = render(args, &dir);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("refused"),
            "{args:?}: {}",
            stderr(&out)
        );
    }
    assert_eq!(keep(scene), before_scene);
    assert_eq!(keep(texture), before_texture);
    assert!(
        std::fs::symlink_metadata(dir.join("link.png"))
            .unwrap()
            .is_symlink()
    );

    // A screenshot re-rendered onto itself.
    let out = render(&[scene, "-o", "shot.png", "--view", "albedo"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let plain = Scene::parse(&scene_text("Color((1.0, 0.0, 0.0))"), "x").unwrap();
    let camera = plain.cameras[0].clone();
    write_shot(&dir.join("shot.png"), &shot(plain, camera, None));
    let before_shot = keep("shot.png");
    let out = render(&["--from-png", "shot.png", "-o", "shot.png"], &dir);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert_eq!(keep("shot.png"), before_shot);
}

// ---- 5. init never writes outside its folder, and is all or nothing --------------------------------

#[cfg(unix)]
#[test]
fn init_never_writes_through_a_link_and_is_all_or_nothing() {
    let outside = temp("init-outside");
    std::fs::write(outside.join("victim.txt"), b"mine").unwrap();

    // A linked folder inside DIR: refused, nothing written anywhere.
    let dir = temp("init-linked-folder");
    std::os::unix::fs::symlink(&outside, dir.join("scenes")).unwrap();
    let out = run_within(toonbox().arg("init").arg(&dir).arg("--force"), LIMIT);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("symbolic link"), "{}", stderr(&out));
    assert_eq!(std::fs::read_dir(&outside).unwrap().count(), 1);
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "init wrote a partial project"
    );

    // A linked file: --force replaces the link itself; its target is untouched.
    let dir = temp("init-linked-file");
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    std::os::unix::fs::symlink(outside.join("victim.txt"), dir.join("scenes/islands.ron")).unwrap();
    let out = run_within(toonbox().arg("init").arg(&dir), LIMIT);
    assert_eq!(
        out.status.code(),
        Some(1),
        "without --force: {}",
        stderr(&out)
    );
    let out = run_within(toonbox().arg("init").arg(&dir).arg("--force"), LIMIT);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(std::fs::read(outside.join("victim.txt")).unwrap(), b"mine");
    let meta = std::fs::symlink_metadata(dir.join("scenes/islands.ron")).unwrap();
    assert!(meta.is_file(), "the link was written through");

    // Something in the way of a later file: nothing at all is written.
    let dir = temp("init-blocked");
    std::fs::create_dir_all(dir.join("shaders/post/fxaa.wgsl")).unwrap();
    let out = run_within(toonbox().arg("init").arg(&dir).arg("--force"), LIMIT);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(!dir.join("scenes").exists(), "init wrote a partial project");
    assert!(!dir.join("assets").exists(), "init wrote a partial project");
}

// ---- 6. Only regular files are read, and reads are bounded -----------------------------------------

#[cfg(unix)]
fn fifo(path: &Path) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    assert_eq!(
        unsafe { libc::mkfifo(c.as_ptr(), 0o644) },
        0,
        "mkfifo {}",
        path.display()
    );
}

#[cfg(unix)]
#[test]
fn fifos_and_devices_are_errors_never_hangs() {
    let dir = temp("fifos");
    assert!(
        run_within(toonbox().arg("init").arg(&dir), LIMIT)
            .status
            .success()
    );
    fifo(&dir.join("scenes/fifo.ron"));
    fifo(&dir.join("assets/meshes/fifo.obj"));
    let short = Duration::from_secs(60);
    // As the scene, the mesh, a `check` argument: exit 1 naming the FIFO.
    for args in [
        vec!["render", "scenes/fifo.ron", "-o", "x.png"],
        vec!["render", "--mesh", "assets/meshes/fifo.obj", "-o", "x.png"],
        vec!["render", "/dev/zero", "-o", "x.png"],
    ] {
        let out = run_within(toonbox().current_dir(&dir).args(&args), short);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("not a regular file"),
            "{args:?}: {}",
            stderr(&out)
        );
    }
    fifo(&dir.join("shaders/post/fifo.wgsl"));
    let out = run_within(
        toonbox()
            .current_dir(&dir)
            .args(["check", "--no-gpu", "shaders/post/fifo.wgsl"]),
        short,
    );
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("not a regular file"),
        "{}",
        stderr(&out)
    );

    // As a texture, a shader and a mesh the scene uses: a warning and a placeholder, and the render
    // completes.
    std::fs::remove_file(dir.join("shaders/post/fifo.wgsl")).unwrap();
    std::fs::remove_file(dir.join("assets/textures/brick_albedo.png")).unwrap();
    fifo(&dir.join("assets/textures/brick_albedo.png"));
    std::fs::remove_file(dir.join("shaders/scene/sky.wgsl")).unwrap();
    fifo(&dir.join("shaders/scene/sky.wgsl"));
    std::fs::remove_file(dir.join("assets/meshes/castle.obj")).unwrap();
    fifo(&dir.join("assets/meshes/castle.obj"));
    let out = render(&["scenes/islands.ron", "-o", "ok.png"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    for name in ["brick_albedo.png", "sky.wgsl", "castle.obj"] {
        assert!(
            stderr(&out).contains(name),
            "no warning for {name}: {}",
            stderr(&out)
        );
    }
    // /dev/zero as a texture (reachable with --allow-outside) is not read until memory runs out.
    let zero = scene_text(r#"Texture("/dev/zero")"#);
    std::fs::write(dir.join("scenes/zero.ron"), zero).unwrap();
    let out = render(
        &["scenes/zero.ron", "--allow-outside", "-o", "zero.png"],
        &dir,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("character device"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn oversized_files_are_refused_with_their_limit() {
    let dir = temp("oversized");
    let big = dir.join("big.ron");
    let mut f = std::fs::File::create(&big).unwrap();
    let limit = toonbox::files::FileKind::Scene.limit();
    f.write_all(&vec![b' '; limit as usize + 1]).unwrap();
    drop(f);
    let out = render(&["big.ron", "-o", "x.png"], &dir);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("too large"), "{}", stderr(&out));
    assert!(stderr(&out).contains("16.0 MiB"), "{}", stderr(&out));
}

// ---- 7. Resource limits are decided before the work ------------------------------------------------

/// A PNG whose header claims `w`×`h` (the pixel data is missing: decoding would fail later).
fn png_header(w: u32, h: u32) -> Vec<u8> {
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, w, h);
        encoder.set_color(png::ColorType::Grayscale);
        let mut writer = encoder.write_header().unwrap();
        // An empty zlib stream: enough for a decoder to read the header and stop at the data.
        writer
            .write_chunk(
                png::chunk::IDAT,
                &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
            )
            .unwrap();
        drop(writer);
    }
    bytes
}

#[test]
fn image_bombs_are_refused_from_their_header() {
    use toonbox::scene::assets::{Image, ImageBudget};
    for (w, h) in [(16384, 16384), (16385, 2), (9000, 9000)] {
        let bytes = png_header(w, h);
        assert!(bytes.len() < 200);
        let started = Instant::now();
        let err = Image::decode(&bytes).unwrap_err();
        assert!(
            err.contains("larger than toonbox decodes"),
            "{w}×{h}: {err}"
        );
        assert!(started.elapsed() < Duration::from_secs(1));
    }
    // A lower budget, injected: a real 64×64 image over a 32-pixel budget.
    let mut png = Vec::new();
    image::RgbaImage::new(64, 64)
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let small = ImageBudget {
        max_side: 32,
        max_pixels: 1024,
    };
    assert!(Image::decode_within(&png, small, None).is_err());
    assert!(Image::decode(&png).is_ok());

    // Through a scene: the bomb as an albedo and as a sky face, each a warning, and the render
    // completes quickly.
    let dir = temp("bombs");
    assert!(
        run_within(toonbox().arg("init").arg(&dir), LIMIT)
            .status
            .success()
    );
    std::fs::write(
        dir.join("assets/textures/brick_albedo.png"),
        png_header(16384, 16384),
    )
    .unwrap();
    std::fs::write(dir.join("assets/sky/px.png"), png_header(16385, 2)).unwrap();
    let started = Instant::now();
    let out = render(&["scenes/islands.ron", "-o", "bomb.png"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("brick_albedo.png"),
        "{}",
        stderr(&out)
    );
    assert!(stderr(&out).contains("px.png"), "{}", stderr(&out));
    assert!(started.elapsed() < Duration::from_secs(60));
}

#[test]
fn sky_faces_must_be_square_and_of_one_size() {
    let dir = temp("sky");
    assert!(
        run_within(toonbox().arg("init").arg(&dir), LIMIT)
            .status
            .success()
    );
    image::RgbaImage::new(16, 8)
        .save(dir.join("assets/sky/nz.png"))
        .unwrap();
    let out = render(&["scenes/islands.ron", "-o", "sky.png"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("square and all of one size"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn device_limits_give_placeholders_and_warnings_not_aborts() {
    use toonbox::cli::render_from;
    use toonbox::document::Document;
    use toonbox::render::{Gpu, RenderSettings};
    use toonbox::scene::{Project, assets};
    // A device with a 256-texel limit (a ramp's width), so the limit paths run without gigabytes.
    let gpu = Gpu::headless_within(Some(256)).expect("a software adapter");
    assert_eq!(gpu.device.limits().max_texture_dimension_2d, 256);
    let dir = temp("device-limits");
    std::fs::create_dir_all(dir.join("assets/textures")).unwrap();
    image::RgbaImage::from_pixel(300, 200, image::Rgba([0, 200, 0, 255]))
        .save(dir.join("assets/textures/big.png"))
        .unwrap();
    image::RgbaImage::from_pixel(300, 300, image::Rgba([90, 160, 255, 255]))
        .save(dir.join("assets/textures/sky.png"))
        .unwrap();
    let mut text = scene_text(r#"Texture("assets/textures/big.png")"#);
    let face = r#""assets/textures/sky.png""#;
    text = text.replace(
        "objects:",
        &format!("sky: Sky(px: {face}, nx: {face}, py: {face}, ny: {face}, pz: {face}, nz: {face}),\n  objects:"),
    );
    // 300 ramps: more rows than the atlas can hold.
    let ramps: String = (0..300)
        .map(|i| format!(r#""r{i:03}": Ramp(stops: [Stop(at: 0.0, value: (1.0, 1.0, 1.0))]),"#))
        .collect();
    text = text.replace(r#"ramps: {"#, &format!("ramps: {{{ramps}"));
    text = text.replace(r#"ramp: "flat""#, r#"ramp: "r299""#);
    let scene = Scene::parse(&text, "limits.ron").unwrap();
    let project = Project::at(&dir);
    let assets = assets::load(&scene, &project);
    let loaded = Document::new(scene, project, assets);
    let camera = loaded.scene().cameras[0].clone();
    let settings = RenderSettings {
        view: View::Albedo,
        ..RenderSettings::default()
    };
    let image = render_from(&gpu, &loaded, &camera, (48, 32), settings).expect("renders");
    assert_eq!(image.dimensions(), (48, 32));
    let renderer = toonbox::render::Renderer::new(&gpu, loaded.inputs(), 48, 32);
    let warnings: Vec<String> = renderer
        .diagnostics()
        .iter()
        .map(|d| d.to_string())
        .collect();
    let all = warnings.join("\n");
    assert!(
        all.contains("300×200 is over this GPU's texture limit (256); downscaled to 256×170"),
        "{all}"
    );
    assert!(all.contains("ramp atlas holds 256"), "{all}");
    assert!(all.contains("sky faces of 300×300"), "{all}");
    assert!(gpu.errors.lock().unwrap().is_empty(), "{:?}", gpu.errors);

    // A size beyond the device is an error before any work.
    let err = render_from(&gpu, &loaded, &camera, (257, 32), settings).unwrap_err();
    assert!(err.to_string().contains("at most 256x256"), "{err}");
}

#[test]
fn large_frames_read_back_in_stripes() {
    use toonbox::render::readback::{read_rgba8, read_rgba8_in_stripes};
    let gpu = common::gpu();
    let (w, h) = (300u32, 77u32);
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: None,
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let pixels: Vec<u8> = (0..w * h * 4).map(|i| (i * 7 % 251) as u8).collect();
    gpu.queue.write_texture(
        texture.as_image_copy(),
        &pixels,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(4 * w),
            rows_per_image: Some(h),
        },
        texture.size(),
    );
    // 5 rows per stripe (a padded row is 1280 bytes), and a last stripe of 2.
    assert_eq!(
        read_rgba8_in_stripes(gpu, &texture, 5 * 1280).unwrap(),
        pixels
    );
    assert_eq!(read_rgba8_in_stripes(gpu, &texture, 1).unwrap(), pixels);
    assert_eq!(read_rgba8(gpu, &texture).unwrap(), pixels);
}

fn fan_obj(n: usize, apex_height: f32) -> String {
    let mut obj = String::from("v 0 0 0\n");
    for i in 0..n {
        let a = i as f32 / n as f32 * std::f32::consts::TAU;
        obj.push_str(&format!("v {} {} {apex_height}\n", a.cos(), a.sin()));
    }
    for i in 0..n {
        obj.push_str(&format!("f 1 {} {}\n", i + 2, (i + 1) % n + 2));
    }
    obj
}

/// A 400×200 grid of quads: 160k triangles, six around each vertex.
fn grid_obj() -> String {
    let (w, h) = (400, 200);
    let mut obj = String::new();
    for y in 0..=h {
        for x in 0..=w {
            obj.push_str(&format!(
                "v {} {} {}\n",
                x as f32 / 40.0,
                y as f32 / 40.0,
                ((x * y) % 7) as f32 * 0.01
            ));
        }
    }
    for y in 0..h {
        for x in 0..w {
            let i = y * (w + 1) + x + 1;
            obj.push_str(&format!("f {} {} {} {}\n", i, i + 1, i + w + 2, i + w + 1));
        }
    }
    obj
}

#[test]
fn normals_and_adjacency_of_a_huge_fan_are_not_quadratic() {
    use toonbox::scene::edges::EdgeMesh;
    use toonbox::scene::mesh::MeshOptions;
    use toonbox::scene::obj::load_obj;
    let time = |obj: &str| {
        let started = Instant::now();
        let loaded =
            load_obj(obj, "m.obj", MeshOptions::default(), |_| Err(String::new())).expect("loads");
        let edges = EdgeMesh::build(&loaded.mesh);
        (started.elapsed(), loaded.mesh.indices.len() / 3, edges)
    };
    let (grid, grid_triangles, _) = time(&grid_obj());
    eprintln!("160k-triangle grid: normals + adjacency in {grid:?}");
    assert_eq!(grid_triangles, 160_000);
    // Flat and as a cone: one vertex with 160k triangles around it, which costs about what the
    // grid does (it took 38.7 s when the normals were quadratic in the triangles at a vertex).
    for apex in [0.0, -0.5] {
        let (took, triangles, edges) = time(&fan_obj(160_000, apex));
        eprintln!("160k-triangle fan (apex height {apex}): normals + adjacency in {took:?}");
        assert_eq!(triangles, 160_000);
        assert_eq!(edges.boundary_edges, 160_000);
        assert!(
            took < grid * 4 + Duration::from_secs(1),
            "apex {apex}: {took:?} against {grid:?} for the grid"
        );
    }
}

#[test]
fn a_huge_face_line_is_linear_or_an_error() {
    use toonbox::scene::mesh::MeshOptions;
    use toonbox::scene::obj::load_obj;
    // 10 MB on one `f` line, over the four corners of a square (most of the fan is degenerate).
    let mut obj = String::from("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf");
    while obj.len() < 10_000_000 {
        obj.push_str(" 1 2 3 4");
    }
    obj.push('\n');
    let started = Instant::now();
    let result = load_obj(&obj, "huge.obj", MeshOptions::default(), |_| {
        Err(String::new())
    });
    let took = started.elapsed();
    eprintln!(
        "a {} MB face line: {} in {took:?}",
        obj.len() / 1_000_000,
        if result.is_ok() { "loaded" } else { "refused" }
    );
    assert!(took < Duration::from_secs(15), "{took:?}");
    if let Err(e) = result {
        assert!(e.to_string().contains("huge.obj:5"), "{e}");
    }
}

#[test]
fn shaders_are_capped_in_size_and_compile_time() {
    use toonbox::scene::Project;
    use toonbox::shader::{Library, compile};
    let dir = temp("big-shader");
    std::fs::create_dir_all(dir.join("shaders/post")).unwrap();
    // 100k statements.
    let mut src =
        String::from("@fragment fn fs_main() -> @location(0) vec4<f32> {\n var x = 0.0;\n");
    for _ in 0..100_000 {
        src.push_str(" x = x + 1.0;\n");
    }
    src.push_str(" return vec4<f32>(x);\n}\n");
    std::fs::write(dir.join("shaders/post/big.wgsl"), &src).unwrap();
    let started = Instant::now();
    let err = compile(
        &Library::new(Project::at(&dir)),
        "shaders/post/big.wgsl",
        None,
    )
    .unwrap_err();
    assert!(started.elapsed() < Duration::from_secs(2));
    assert!(
        err[0].to_string().contains("too large for a shader"),
        "{}",
        err[0]
    );
    // The time budget, on a stand-in for a slow compile.
    let slow = toonbox::shader::compile::guarded(Duration::from_millis(50), || {
        std::thread::sleep(Duration::from_secs(2));
    });
    assert!(matches!(
        slow,
        Err(toonbox::shader::compile::GuardError::TimedOut(_))
    ));
}

// ---- 8. Numbers are finite and in range --------------------------------------------------------------

#[test]
fn non_finite_and_out_of_range_numbers_are_errors_with_positions() {
    let good = scene_text("Color((1.0, 1.0, 1.0))");
    assert!(Scene::parse(&good, "s.ron").is_ok());
    let cases = [
        ("fov_y_deg: 50.0", "fov_y_deg: 50.0, far: inf", "far"),
        ("fov_y_deg: 50.0", "fov_y_deg: 50.0, far: 1e39", "far"),
        ("eye: (0.0, 0.0, 3.0)", "eye: (0.0, NaN, 3.0)", "eye"),
        ("eye: (0.0, 0.0, 3.0)", "eye: (0.0, inf, 3.0)", "eye"),
        ("eye: (0.0, 0.0, 3.0)", "eye: (0.0, 0.0, 0.0)", "eye"),
        ("fov_y_deg: 50.0", "fov_y_deg: 180.0", "fov"),
        ("fov_y_deg: 50.0", "fov_y_deg: 50.0, near: 0.0", "near"),
        (
            "fov_y_deg: 50.0",
            "fov_y_deg: 50.0, near: 10.0, far: 5.0",
            "near",
        ),
        ("intensity: 1.0", "intensity: -1.0", "intensity"),
        ("intensity: 1.0", "intensity: 1e39", "intensity"),
        ("ka: 1.0", "ka: NaN", "ka"),
    ];
    for (from, to, what) in cases {
        let text = good.replacen(from, to, 1);
        assert_ne!(text, good);
        let err = Scene::parse(&text, "s.ron").unwrap_err().to_string();
        assert!(err.starts_with("s.ron:"), "{what}: {err}");
        // file:line:col
        let position: Vec<&str> = err.splitn(4, ':').collect();
        assert!(
            position.len() == 4
                && position[1].parse::<u32>().is_ok()
                && position[2].parse::<u32>().is_ok(),
            "{what}: no line and column: {err}"
        );
    }
    // A post parameter of 1e39 is an error (one outside its @range is clamped with a warning:
    // tests/library/reflect.rs).
    let post = good.replacen(
        "objects:",
        r#"post: [PostPass(shader: "shaders/post/posterize.wgsl", params: {"levels": F32(1e39)})], objects:"#,
        1,
    );
    assert!(Scene::parse(&post, "s.ron").is_err());
    // OBJ coordinates of ±3e38 are finite but out of range.
    use toonbox::scene::mesh::MeshOptions;
    use toonbox::scene::obj::load_obj;
    let obj = "v 0 0 0\nv 3e38 0 0\nv 0 -3e38 0\nf 1 2 3\n";
    let err = load_obj(obj, "big.obj", MeshOptions::default(), |_| {
        Err(String::new())
    })
    .unwrap_err();
    assert!(err.to_string().contains("big.obj:2"), "{err}");
    assert!(err.to_string().contains("out of range"), "{err}");
}

// ---- 9. Exit codes and messages keep the README's promise ------------------------------------------

#[test]
fn usage_errors_exit_1_and_messages_say_what_is_wrong() {
    let dir = temp("usage");
    for args in [
        vec!["render", "-o", "x.png", "--size", "0x0"],
        vec!["render", "-o", "x.png", "--view", "bogus"],
        vec!["render", "-o", "x.png", "--background", "#12"],
        vec!["render", "-o", ""],
        vec!["render", "", "-o", "x.png"],
        vec!["frobnicate"],
    ] {
        let out = run_within(toonbox().current_dir(&dir).args(&args), LIMIT);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
    }
    let out = run_within(toonbox().args(["render", "-o", ""]), LIMIT);
    assert!(stderr(&out).contains("empty"), "{}", stderr(&out));
    let out = run_within(toonbox().arg("--help"), LIMIT);
    assert_eq!(out.status.code(), Some(0));
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    assert!(
        readme.contains("| 2 | no GPU adapter"),
        "the README's exit-code table"
    );
}

#[test]
fn a_bom_is_accepted_in_scenes_and_shaders() {
    let scene = format!("\u{feff}{}", scene_text("Color((1.0, 1.0, 1.0))"));
    Scene::parse(&scene, "bom.ron").expect("a BOM before a scene");
    use toonbox::scene::Project;
    use toonbox::shader::{Library, compile};
    let dir = temp("bom");
    std::fs::create_dir_all(dir.join("shaders/post")).unwrap();
    let builtin = toonbox::project::builtin("shaders/post/posterize.wgsl").unwrap();
    let mut bytes = "\u{feff}".as_bytes().to_vec();
    bytes.extend_from_slice(builtin);
    std::fs::write(dir.join("shaders/post/posterize.wgsl"), bytes).unwrap();
    let contract = toonbox::shader::passes::contract_for("shaders/post/posterize.wgsl");
    compile(
        &Library::new(Project::at(&dir)),
        "shaders/post/posterize.wgsl",
        contract,
    )
    .expect("a BOM before a shader");
}

#[test]
fn messages_are_spelled_and_aim_at_the_cause() {
    use toonbox::scene::mesh::MeshOptions;
    use toonbox::scene::obj::load_obj;
    let err = load_obj(
        "v 0 0 0\nf 1 2 3\n",
        "m.obj",
        MeshOptions::default(),
        |_| Err(String::new()),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("1 vertices") || err.contains("has 1 vertex"),
        "{err}"
    );
    assert!(!err.contains("vertexs"), "{err}");

    // A shader whose only imports are unused: the real cause, not "found `#`".
    use toonbox::scene::Project;
    use toonbox::shader::{Library, compile};
    let dir = temp("unused-import");
    std::fs::create_dir_all(dir.join("shaders/post")).unwrap();
    let src = "#import toonbox::fullscreen::FullscreenVertex\n\n@fragment\nfn fs_main() -> @location(0) vec4<f32> {\n    return vec4<f32>(1.0, 0.0, 0.0, oops);\n}\n";
    std::fs::write(dir.join("shaders/post/p.wgsl"), src).unwrap();
    let err = compile(
        &Library::new(Project::at(&dir)),
        "shaders/post/p.wgsl",
        None,
    )
    .unwrap_err();
    let text = err[0].to_string();
    assert!(!text.contains("found `#`"), "{text}");
    assert!(text.contains("oops"), "{text}");
}

#[test]
fn a_project_shader_toonbox_never_reads_is_reported() {
    let dir = temp("unused-shader");
    assert!(
        run_within(toonbox().arg("init").arg(&dir), LIMIT)
            .status
            .success()
    );
    assert!(
        !dir.join("shaders/scene/present.wgsl").exists(),
        "init copies only shaders a project can change"
    );
    // An unchanged copy (older projects have one) is not worth a warning; an edited one is.
    let present = toonbox::project::builtin("shaders/scene/present.wgsl").unwrap();
    std::fs::write(dir.join("shaders/scene/present.wgsl"), present).unwrap();
    let out = render(
        &["scenes/islands.ron", "-o", "x.png", "--view", "albedo"],
        &dir,
    );
    assert!(!stderr(&out).contains("present.wgsl"), "{}", stderr(&out));
    let mut edited = present.to_vec();
    edited.extend_from_slice(b"\n// my edit\n");
    std::fs::write(dir.join("shaders/scene/present.wgsl"), edited).unwrap();
    let out = render(
        &["scenes/islands.ron", "-o", "x.png", "--view", "albedo"],
        &dir,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("present.wgsl"), "{}", stderr(&out));
    assert!(stderr(&out).contains("changes nothing"), "{}", stderr(&out));
}

// ---- a 2D ramp's image goes through the same path guard as a texture ---------------------------

#[test]
fn a_ramp_image_outside_the_project_is_refused_unless_allowed() {
    let secret = temp("ramp-secret");
    green_png(&secret.join("secret.png"));
    let dir = temp("ramp-image");
    assert!(
        run_within(toonbox().arg("init").arg(&dir), LIMIT)
            .status
            .success()
    );
    // The ball's ramp reads every row from the image; ambient only, so the ramp shows as it is.
    let text = scene_text("Color((1.0, 1.0, 1.0))")
        .replace(
            r#"ramps: {"flat": Ramp(stops: [Stop(at: 0.0, value: (1.0, 1.0, 1.0))])}"#,
            &format!(
                r#"ramps: {{"flat": Ramp(stops: [], axis: Facing, image: "{}")}}"#,
                secret.join("secret.png").display()
            ),
        )
        .replace("ka: 1.0, kd: 0.0", "ka: 0.0, kd: 1.0")
        .replace(
            "lights: Lights(ambient: Ambient(color: (1.0, 1.0, 1.0), intensity: 1.0))",
            "lights: Lights(ambient: Ambient(intensity: 0.0), directional: [Directional(direction: (0.0, 0.0, -1.0))])",
        );
    assert!(text.contains("secret.png"), "{text}");
    std::fs::write(dir.join("scenes/ramp.ron"), &text).unwrap();
    let out = render(&["scenes/ramp.ron", "-o", "out.png"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("--allow-outside"), "{}", stderr(&out));
    assert_eq!(
        green_pixels(&dir.join("out.png")),
        0,
        "the ramp image outside was read"
    );
    let out = render(
        &["scenes/ramp.ron", "-o", "allowed.png", "--allow-outside"],
        &dir,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        green_pixels(&dir.join("allowed.png")) > 100,
        "--allow-outside was ignored"
    );
}

// ---- the strokes' line texture goes through the same path guard -------------------------------

#[test]
fn a_line_texture_outside_the_project_is_refused_unless_allowed() {
    let secret = temp("line-secret");
    green_png(&secret.join("secret.png"));
    let dir = temp("line-texture");
    assert!(
        run_within(toonbox().arg("init").arg(&dir), LIMIT)
            .status
            .success()
    );
    // White strokes: a green texture read would make them green.
    let text = scene_text("Color((0.0, 0.0, 0.0))").replace(
        "objects: [",
        &format!(
            r#"silhouettes: Silhouettes(enabled: true, width_px: 4.0, color: (1.0, 1.0, 1.0), texture: "{}"),
  objects: ["#,
            secret.join("secret.png").display()
        ),
    );
    assert!(text.contains("secret.png"), "{text}");
    std::fs::write(dir.join("scenes/strokes.ron"), &text).unwrap();
    let out = render(&["scenes/strokes.ron", "-o", "out.png"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("--allow-outside"), "{}", stderr(&out));
    assert_eq!(
        green_pixels(&dir.join("out.png")),
        0,
        "the line texture outside was read"
    );
    let out = render(
        &["scenes/strokes.ron", "-o", "allowed.png", "--allow-outside"],
        &dir,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        green_pixels(&dir.join("allowed.png")) > 100,
        "--allow-outside was ignored"
    );
}
