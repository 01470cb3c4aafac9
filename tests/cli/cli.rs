//! The `toonbox` binary as a user runs it: exit codes, one-line errors, `init`, `check`, `render`.

use crate::common;

use std::path::PathBuf;
use std::process::Command;

use toonbox::bench::patch_toon;

fn toonbox() -> Command {
    common::toonbox("error")
}

fn temp(name: &str) -> PathBuf {
    common::temp("cli", name)
}

#[test]
fn malformed_scene_exits_1_with_one_line_naming_the_position() {
    let dir = temp("bad-scene");
    let scene = dir.join("bad.ron");
    std::fs::write(
        &scene,
        "Scene(\n  cameras: [\n    Camera(name: \"a\" eye: (0, 0, 1)),\n  ],\n)",
    )
    .unwrap();
    let out = toonbox()
        .args(["render"])
        .arg(&scene)
        .args(["-o"])
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        stderr.trim().lines().count(),
        1,
        "one line, no backtrace: {stderr}"
    );
    assert!(stderr.contains("bad.ron:3:"), "{stderr}");
    assert!(!dir.join("x.png").exists());
}

#[test]
fn bad_options_exit_nonzero_with_what_was_expected() {
    let out = toonbox()
        .args(["render", "-o", "/tmp/x.png", "--size", "12by5"])
        .output()
        .unwrap();
    assert_ne!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stderr).contains("WIDTHxHEIGHT"));
    let out = toonbox()
        .args(["render", "-o", "/tmp/x.png", "--view", "sparkles"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("final, lit, ambient"));
}

#[test]
fn no_adapter_exits_2() {
    // Metal and DX12 do not exist on Linux: asking for only them leaves no adapter.
    let dir = temp("no-gpu");
    let out = toonbox()
        .env("WGPU_BACKEND", "metal")
        .args(["render", "-o"])
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("no GPU adapter"));
}

#[test]
fn render_writes_a_png_of_the_requested_size() {
    let dir = temp("render");
    let png = dir.join("shot.png");
    let out = toonbox()
        .args(["render", "--size", "128x64", "--view", "albedo", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (128, 64));
}

#[test]
fn shadows_off_on_the_command_line_renders_without_them() {
    let dir = temp("shadows");
    let shot = |flag: &str| {
        let png = dir.join(format!("{flag}.png"));
        let out = toonbox()
            .args([
                "render",
                "--size",
                "160x96",
                "--view",
                "shadows",
                "--shadows",
                flag,
                "-o",
            ])
            .arg(&png)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        image::open(&png).unwrap().to_rgba8()
    };
    // A shadowed pixel: some light type's term is 0 (the background is black: not counted).
    let dark = |img: &image::RgbaImage| {
        (img.pixels())
            .filter(|p| p.0[..3] != [0, 0, 0] && p.0[..3].iter().any(|&c| c < 128))
            .count()
    };
    let (on, off) = (shot("on"), shot("off"));
    assert!(
        dark(&on) > 500,
        "the shadows view shows no shadow with --shadows on"
    );
    assert_eq!(dark(&off), 0, "--shadows off still shadows something");
    let bad = toonbox()
        .args(["render", "--shadows", "maybe", "-o"])
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&bad.stderr);
    assert!(
        !bad.status.success() && said.contains("maybe") && said.contains("off"),
        "{said}"
    );
}

#[test]
fn render_mesh_with_transparent_background_writes_alpha() {
    let dir = temp("mesh");
    let png = dir.join("cow.png");
    let cow = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models/cow.obj");
    let out = toonbox()
        .args([
            "render",
            "--size",
            "128x128",
            "--background",
            "transparent",
            "--mesh",
        ])
        .arg(&cow)
        .arg("-o")
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(&png).unwrap().to_rgba8();
    assert_eq!(img.get_pixel(0, 0).0[3], 0);
    assert!(img.pixels().any(|p| p.0[3] == 255));
}

#[test]
fn init_writes_the_project_and_refuses_to_overwrite() {
    let dir = temp("init");
    let out = toonbox().arg("init").arg(&dir).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("scenes/islands.ron").is_file());
    assert!(dir.join("shaders/scene/toon.wgsl").is_file());
    assert!(dir.join("assets/textures/brick_normal.png").is_file());

    std::fs::write(dir.join("scenes/islands.ron"), "// my edits").unwrap();
    let out = toonbox().arg("init").arg(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert_eq!(
        std::fs::read_to_string(dir.join("scenes/islands.ron")).unwrap(),
        "// my edits",
        "must not overwrite"
    );

    let out = toonbox()
        .arg("init")
        .arg(&dir)
        .arg("--force")
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_ne!(
        std::fs::read_to_string(dir.join("scenes/islands.ron")).unwrap(),
        "// my edits"
    );
}

#[test]
fn a_project_from_init_renders_its_own_edited_shader() {
    let dir = temp("project-shader");
    assert!(toonbox().arg("init").arg(&dir).status().unwrap().success());
    // The user's toon shader paints everything pure red.
    let toon = dir.join("shaders/scene/toon.wgsl");
    let src = std::fs::read_to_string(&toon).unwrap();
    let edited = patch_toon(&src, "out.color = vec4<f32>(1.0, 0.0, 0.0, 1.0);").unwrap();
    std::fs::write(&toon, edited).unwrap();
    let png = dir.join("red.png");
    let out = toonbox()
        .arg("render")
        .arg(dir.join("scenes/islands.ron"))
        .args(["--size", "64x64", "--view", "lit", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(&png).unwrap().to_rgba8();
    assert_eq!(
        img.get_pixel(32, 40).0,
        [255, 0, 0, 255],
        "the project's shader was not used"
    );
}

#[test]
fn check_validates_shaders_and_exits_1_on_errors() {
    let out = toonbox().arg("check").output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = temp("check");
    let bad = dir.join("bad.wgsl");
    std::fs::write(&bad, "fn f() -> f32 {\n  return 1.0 +;\n}\n").unwrap();
    let out = toonbox().arg("check").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("bad.wgsl:2:"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_broken_project_shader_falls_back_to_the_builtin_with_a_warning() {
    let dir = temp("broken-shader");
    assert!(toonbox().arg("init").arg(&dir).status().unwrap().success());
    std::fs::write(
        dir.join("shaders/scene/toon.wgsl"),
        "// oops\nfn fs_main( {\n",
    )
    .unwrap();
    let png = dir.join("out.png");
    let out = toonbox()
        .env("RUST_LOG", "warn")
        .arg("render")
        .arg(dir.join("scenes/islands.ron"))
        .args(["--size", "64x64", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("shaders/scene/toon.wgsl:2:"),
        "the warning names the file and line: {stderr}"
    );
    assert!(stderr.contains("using the built-in"), "{stderr}");
    assert!(png.is_file());
}

#[test]
fn check_applies_pass_contracts_and_no_gpu_skips_pipelines() {
    let dir = temp("check-contract");
    assert!(toonbox().arg("init").arg(&dir).status().unwrap().success());
    let toon = dir.join("shaders/scene/toon.wgsl");
    let src = std::fs::read_to_string(&toon).unwrap();
    std::fs::write(&toon, src.replace("fn fs_main(", "fn fs_mian(")).unwrap();
    let out = toonbox()
        .arg("check")
        .arg("--no-gpu")
        .arg(&toon)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("missing entry point `fs_main`"), "{stderr}");
    let line = src.lines().position(|l| l.contains("fn fs_main(")).unwrap() + 1;
    assert!(
        stderr.contains(&format!("shaders/scene/toon.wgsl:{line}:4")),
        "{stderr}"
    );
    assert!(stderr.contains("^"), "a caret under the span: {stderr}");
    // The same file outside any project is plain WGSL: no contract, so it is fine.
    let loose = temp("check-loose").join("toon.wgsl");
    std::fs::write(
        &loose,
        src.replace(
            "#import toonbox::frame::Frame",
            &std::fs::read_to_string(dir.join("shaders/common/frame.wgsl"))
                .unwrap()
                .replace("#define_import_path toonbox::frame", ""),
        )
        .replace("fn fs_main(", "fn fs_mian("),
    )
    .unwrap();
    let out = toonbox()
        .arg("check")
        .arg("--no-gpu")
        .arg(&loose)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("plain WGSL"));
}

#[test]
fn inspect_prints_a_pixel_breakdown_that_agrees_with_render() {
    let dir = temp("inspect");
    let png = dir.join("frame.png");
    let size = "320x192";
    // The default scene: a pixel on the castle's island, one on the sea, one on the sky, one on
    // the castle's outline (where the roof meets the island).
    let out = toonbox()
        .args(["render", "--size", size, "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let frame = image::open(&png).unwrap().to_rgba8();
    for (x, y, hit) in [
        (160, 110, true),
        (60, 170, true),
        (10, 5, false),
        (160, 96, true),
    ] {
        let out = toonbox()
            .args(["inspect", "--size", size, "--pixel", &format!("{x},{y}")])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(report["hit"], hit, "({x}, {y}): {report}");
        let shown = frame.get_pixel(x, y).0;
        for c in 0..3 {
            let inspected = report["final"][c].as_u64().unwrap() as i64;
            assert!(
                (inspected - shown[c] as i64).abs() <= 1,
                "({x}, {y}): {report} vs {shown:?}"
            );
        }
        // The trace: each post pass starts from what the one before left, the last ends at the
        // final pixel, and the edge pass is named where (only where) it drew.
        let post = report["post"].as_array().unwrap();
        assert!(post.len() >= 2, "{report}");
        assert_eq!(post[0]["before"], report["stages"][3]["color"], "{report}");
        for pair in post.windows(2) {
            assert_eq!(pair[0]["after"], pair[1]["before"], "{report}");
        }
        assert_eq!(post.last().unwrap()["after"], report["final"], "{report}");
        let outlined =
            (report["outlines"].as_array().unwrap().iter()).any(|o| o == "shaders/post/edges.wgsl");
        assert_eq!(outlined, (x, y) == (160, 96), "({x}, {y}): {report}");
        if hit {
            assert!(report["object"].is_string(), "{report}");
            let lights = report["lights"].as_array().unwrap();
            assert!(!lights.is_empty() && lights[0]["u"].is_number(), "{report}");
        }
    }
    // A pixel outside the frame is a user error naming it.
    let out = toonbox()
        .args(["inspect", "--size", size, "--pixel", "400,10"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("outside the 320x192 frame"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn render_prints_diagnostics_as_check_does_without_log_prefixes() {
    let dir = temp("messages");
    toonbox::document::scaffold::init(&dir, false).unwrap();
    // A broken post shader and a missing texture.
    let edges = dir.join("shaders/post/edges.wgsl");
    let text = std::fs::read_to_string(&edges).unwrap();
    std::fs::write(
        &edges,
        text + "\nfn oops() -> f32 { return undefined_name; }\n",
    )
    .unwrap();
    let scene = dir.join("scenes/islands.ron");
    let text = std::fs::read_to_string(&scene).unwrap();
    assert!(text.contains("assets/textures/brick_albedo.png"));
    std::fs::write(
        &scene,
        text.replace(
            "assets/textures/brick_albedo.png",
            "assets/textures/missing.png",
        ),
    )
    .unwrap();
    // No RUST_LOG: what a user sees.
    let plain = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_toonbox"))
            .env_remove("RUST_LOG")
            .current_dir(&dir)
            .args(args)
            .output()
            .unwrap();
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let rendered = plain(&[
        "render",
        "scenes/islands.ron",
        "--size",
        "64x32",
        "-o",
        "out.png",
    ]);
    let checked = plain(&["check", "shaders/post/edges.wgsl"]);
    // check's block for the shader (its last line is the summary).
    let block: String = checked
        .lines()
        .take_while(|l| !l.starts_with("toonbox:"))
        .collect::<Vec<_>>()
        .join("\n");
    assert!(block.starts_with("error:"), "{checked}");
    assert!(
        rendered.contains(block.trim_end()),
        "render said:\n{rendered}\ncheck said:\n{checked}"
    );
    assert!(
        rendered.contains("warning:") && rendered.contains("assets/textures/missing.png"),
        "{rendered}"
    );
    for prefix in ["WARN", "ERROR", "[20", "toonbox::"] {
        assert!(
            !rendered.contains(prefix),
            "a log prefix `{prefix}`:\n{rendered}"
        );
    }
    // --quiet hides the warning, not the error.
    let quiet = plain(&[
        "render",
        "scenes/islands.ron",
        "--size",
        "64x32",
        "-o",
        "q.png",
        "--quiet",
    ]);
    assert!(
        !quiet.contains("warning:") && quiet.contains("error:"),
        "{quiet}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bake_face_shadow_refuses_bad_masks_naming_what_is_wrong() {
    let dir = common::temp("cli", "bake-face");
    let mask = |name: &str, w: u32, edge: u32| {
        let path = dir.join(name);
        image::GrayImage::from_fn(w, 16, |x, _| image::Luma([if x >= edge { 255 } else { 0 }]))
            .save(&path)
            .unwrap();
        path
    };
    let (front, side) = (mask("front.png", 16, 4), mask("side.png", 16, 12));
    let (small, odd) = (mask("small.png", 8, 4), mask("odd.png", 16, 2));
    std::fs::write(dir.join("broken.png"), b"not a png").unwrap();
    let out = dir.join("map.png");
    let bake = |masks: &[&std::path::Path], angles: &str| {
        toonbox()
            .arg("bake-face-shadow")
            .args(masks)
            .args(["--angles", angles, "-o"])
            .arg(&out)
            .output()
            .unwrap()
    };
    let cases: [(&[&std::path::Path], &str, &str); 5] = [
        (&[&front], "20", "at least two masks"),
        (&[&front, &side], "20", "one angle per mask"),
        (&[&front, &small], "20,60", "same size"),
        // Lit at 60° where unlit at 20°: the first such texel and both masks named.
        (&[&front, &odd], "20,60", "texel (2, 0) is unlit in"),
        (&[&front, &dir.join("broken.png")], "20,60", "broken.png"),
    ];
    for (masks, angles, expected) in cases {
        let run = bake(masks, angles);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{expected}: {err}");
        assert!(err.contains(expected), "expected `{expected}` in: {err}");
        assert!(!out.exists(), "a refused bake wrote the map");
    }
    let run = bake(&[&side, &front], "100,20");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let map = image::open(&out).unwrap().to_luma8();
    // Lit in both masks: up to beyond the last mask, 180°; in neither: only from the front.
    assert_eq!(
        (map.get_pixel(15, 0).0[0], map.get_pixel(0, 0).0[0]),
        (255, 0)
    );
    // A mask is never written over.
    let run = toonbox()
        .arg("bake-face-shadow")
        .args([&front, &side])
        .args(["--angles", "20,100", "-o"])
        .arg(&front)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("refused"));
    let _ = std::fs::remove_dir_all(&dir);
}
