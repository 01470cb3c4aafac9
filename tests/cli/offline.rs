//! `toonbox render` beyond one PNG: a sequence's frames are the single renders at their exact
//! times, several views of one frame equal their own renders, standard output carries decodable
//! PNGs or raw frames and nothing else, and Ctrl+C leaves complete frames only.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::gpu;
use toonbox::bench::patch_toon;
use toonbox::document::{Document, SceneSource};
use toonbox::render::{Renderer, View};

fn toonbox() -> Command {
    common::toonbox("error")
}

fn run(cmd: &mut Command) -> std::process::Output {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn png(path: &Path) -> image::RgbaImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8()
}

/// A project whose toon shader darkens with scene time (its colour times 1 − t/2), so every
/// frame of a sequence is different and each one's time shows.
fn timed_project(dir: &Path) -> PathBuf {
    toonbox::document::scaffold::init(dir, false).unwrap();
    let toon = dir.join("shaders/scene/toon.wgsl");
    let text = std::fs::read_to_string(&toon).unwrap();
    let line = "out.color = vec4<f32>(color * (1.0 - 0.5 * frame.depth_range.z), alpha);";
    std::fs::write(&toon, patch_toon(&text, line).unwrap()).unwrap();
    dir.join("scenes/islands.ron")
}

#[test]
fn a_sequence_is_the_single_renders_at_exact_times() {
    let dir = common::temp("offline", "sequence");
    let scene = timed_project(&dir.join("project"));
    let out = dir.join("out");
    run(toonbox()
        .arg("render")
        .arg(&scene)
        .args([
            "--size", "160x96", "--frames", "5", "--fps", "4", "--orbit", "40", "-o",
        ])
        .arg(out.join("frame-{frame:04}.png")));
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let expected: Vec<String> = (0..5).map(|i| format!("frame-{i:04}.png")).collect();
    assert_eq!(names, expected, "exactly the five numbered frames");
    // Each frame is what one render of the scene at i / 4 s, the camera turned 40·i/5 degrees,
    // gives.
    let doc = Document::open(&SceneSource {
        scene: Some(scene.clone()),
        ..Default::default()
    })
    .unwrap();
    let camera = doc.scene().camera(None).unwrap().clone();
    let mut renderer = Renderer::new(gpu(), doc.inputs(), 160, 96);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    let mut frames = Vec::new();
    for i in 0..5u32 {
        let angle = (40.0 * i as f32 / 5.0).to_radians();
        let offset = glam::Quat::from_rotation_y(angle) * (camera.eye - camera.target);
        let turned = toonbox::scene::Camera {
            eye: camera.target + offset,
            ..camera.clone()
        };
        let time = i as f32 / 4.0;
        let mut single = renderer
            .render_image(&turned, (160, 96), View::Final, time)
            .unwrap();
        single.pixels_mut().for_each(|p| p.0[3] = 255);
        let written = png(&out.join(&expected[i as usize]));
        assert!(
            written == single,
            "frame {i} differs from its single render"
        );
        frames.push(written);
    }
    assert!(frames.windows(2).all(|w| w[0] != w[1]), "frames repeat");
    // Run again: the same bytes (deterministic).
    let again = dir.join("again");
    run(toonbox()
        .arg("render")
        .arg(&scene)
        .args([
            "--size", "160x96", "--frames", "5", "--fps", "4", "--orbit", "40", "-o",
        ])
        .arg(again.join("f{frame}.png")));
    for (i, frame) in frames.iter().enumerate() {
        assert!(
            png(&again.join(format!("f{i}.png"))) == *frame,
            "run 2, frame {i}"
        );
    }
    // A sequence into one name is refused before any work.
    let out = toonbox()
        .arg("render")
        .arg(&scene)
        .args(["--frames", "3", "-o"])
        .arg(dir.join("one.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("{frame}"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn several_views_of_one_frame_equal_their_own_renders() {
    let dir = common::temp("offline", "layers");
    run(toonbox()
        .args([
            "render",
            "--size",
            "160x96",
            "--view",
            "final,edges,directional,ids",
            "-o",
        ])
        .arg(dir.join("{view}.png")));
    for view in ["final", "edges", "directional", "ids"] {
        let alone = dir.join(format!("alone-{view}.png"));
        run(toonbox()
            .args(["render", "--size", "160x96", "--view", view, "-o"])
            .arg(&alone));
        assert!(
            png(&dir.join(format!("{view}.png"))) == png(&alone),
            "{view} differs from its own render"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn standard_output_carries_pngs_or_raw_frames_and_nothing_else() {
    let out = run(toonbox().args(["render", "--size", "64x40", "--frames", "3", "-o", "-"]));
    // Three PNGs back to back (each ends with its IEND chunk and that chunk's CRC): each
    // decodes, and together they are all of it.
    let mut rest = out.stdout.as_slice();
    let mut decoded = 0;
    while !rest.is_empty() {
        let end = rest
            .windows(4)
            .position(|w| w == b"IEND")
            .expect("an IEND chunk")
            + 8;
        let image = image::load_from_memory_with_format(&rest[..end], image::ImageFormat::Png)
            .expect("a whole PNG");
        assert_eq!(image.width(), 64);
        rest = &rest[end..];
        decoded += 1;
    }
    assert_eq!(decoded, 3);
    let raw = run(toonbox().args([
        "render", "--size", "64x40", "--frames", "2", "--raw", "-o", "-",
    ]));
    assert_eq!(raw.stdout.len(), 2 * 64 * 40 * 4);
    // Raw frame 0 is the PNG's pixels.
    let first = image::load_from_memory(&out.stdout).unwrap().to_rgba8();
    assert_eq!(&raw.stdout[..64 * 40 * 4], first.as_raw().as_slice());
}

#[test]
fn ctrl_c_leaves_complete_frames_only() {
    let dir = common::temp("offline", "interrupt");
    let child = toonbox()
        .args(["render", "--size", "96x64", "--frames", "100000", "-o"])
        .arg(dir.join("f-{frame:06}.png"))
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let count = || std::fs::read_dir(&dir).unwrap().count();
    while count() < 3 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no frames written"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // SAFETY: sending a signal to our own child process.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let out = child.wait_with_output().unwrap();
    // Exit status 3: interrupted, with complete frames left (a farm manager can resume).
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"));
    let files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(files.len() >= 3 && files.len() < 100000);
    for (i, _) in files.iter().enumerate() {
        // Numbered from 0 with no gap, each a whole PNG; no temporary beside them.
        let path = dir.join(format!("f-{i:06}.png"));
        assert_eq!(png(&path).dimensions(), (96, 64), "{}", path.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn from_png_names_the_shaders_that_changed_since_the_shot() {
    use toonbox::screenshot::{self, Shot};
    let dir = common::temp("offline", "shader-hashes");
    let project = dir.join("project");
    toonbox::document::scaffold::init(&project, false).unwrap();
    let doc = Document::open(&SceneSource {
        scene: Some(project.join("scenes/islands.ron")),
        ..Default::default()
    })
    .unwrap();
    let shot = Shot {
        scene: doc.scene().clone(),
        camera: doc.scene().camera(None).unwrap().clone(),
        view: View::Final,
        project: None,
        shaders: screenshot::shader_hashes(doc.library(), doc.scene()),
    };
    assert!(shot.shaders.contains_key("shaders/scene/toon.wgsl"));
    assert!(shot.shaders.contains_key("shaders/post/edges.wgsl"));
    let png = project.join("shot.png");
    screenshot::save(&png, &image::RgbaImage::new(16, 8), &shot, false).unwrap();
    let again = |name: &str| {
        let out = common::toonbox("warn")
            .args(["render", "--size", "64x32", "--from-png"])
            .arg(&png)
            .arg("-o")
            .arg(dir.join(name))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    assert!(
        !again("same.png").contains("other versions"),
        "nothing changed yet"
    );
    let edges = project.join("shaders/post/edges.wgsl");
    let text = std::fs::read_to_string(&edges).unwrap();
    std::fs::write(&edges, text + "\n// tweaked after the shot\n").unwrap();
    let warned = again("changed.png");
    assert!(
        warned.contains("other versions of shaders/post/edges.wgsl"),
        "{warned}"
    );
    assert!(!warned.contains("toon.wgsl"), "{warned}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A tall quad turned 15° about the view axis: its left edge is a long straight slanted
/// silhouette.
fn slanted_quad(dir: &Path) -> PathBuf {
    let (s, c) = 15f32.to_radians().sin_cos();
    let corners = [(-0.4, -2.0), (0.4, -2.0), (0.4, 2.0), (-0.4, 2.0)];
    let mut obj = String::new();
    for (x, y) in corners {
        obj.push_str(&format!("v {} {} 0\n", x * c - y * s, x * s + y * c));
    }
    obj.push_str("vn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n");
    let path = dir.join("quad.obj");
    std::fs::write(&path, obj).unwrap();
    path
}

fn render_quad(obj: &Path, out: &Path, view: &str, ssaa: &str) -> image::RgbaImage {
    run(toonbox()
        .args([
            "render",
            "--size",
            "160x96",
            "--background",
            "#ffffff",
            "--view",
            view,
        ])
        .args(["--ssaa", ssaa, "--mesh"])
        .arg(obj)
        .arg("-o")
        .arg(out));
    png(out)
}

fn luma(p: &image::Rgba<u8>) -> f32 {
    (p.0[0] as f32 + p.0[1] as f32 + p.0[2] as f32) / (3.0 * 255.0)
}

/// Per row of the middle half of the quad, the sub-pixel x where the row first falls below half
/// way between the background (white) and the quad: the left silhouette's position.
fn crossings(image: &image::RgbaImage) -> Vec<(f32, f32)> {
    let inside = luma(image.get_pixel(image.width() / 2, image.height() / 2));
    let half = (1.0 + inside) / 2.0;
    let all: Vec<(f32, f32)> = (0..image.height())
        .filter_map(|y| {
            let row: Vec<f32> = (0..image.width())
                .map(|x| luma(image.get_pixel(x, y)))
                .collect();
            let x = row.windows(2).position(|w| w[0] >= half && w[1] < half)?;
            let t = (row[x] - half) / (row[x] - row[x + 1]);
            Some((y as f32, x as f32 + t))
        })
        .collect();
    // Away from the corners, where the first crossing is on the top or bottom edge.
    let n = all.len();
    all[n / 4..n - n / 4].to_vec()
}

/// The RMS distance of points from their least-squares line x = a + b·y: the stair steps.
fn stair_steps(points: &[(f32, f32)]) -> f32 {
    let n = points.len() as f32;
    let (my, mx) = points
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
    let (sxy, syy) = points.iter().fold((0.0, 0.0), |a, p| {
        (a.0 + (p.0 - my) * (p.1 - mx), a.1 + (p.0 - my) * (p.0 - my))
    });
    let b = sxy / syy;
    let residual: f32 = points
        .iter()
        .map(|p| (p.1 - (mx + b * (p.0 - my))).powi(2))
        .sum();
    (residual / n).sqrt()
}

/// The outline's width in pixels per row: how much darker the final frame is than the lit one,
/// as a share of the line's contrast, summed across the row.
fn line_width(final_look: &image::RgbaImage, lit: &image::RgbaImage) -> f32 {
    let rows = final_look.height() * 3 / 8..final_look.height() * 5 / 8;
    let count = rows.len() as f32;
    let ink = 0.09;
    let total: f32 = rows
        .map(|y| {
            (0..final_look.width())
                .map(|x| {
                    let (f, l) = (luma(final_look.get_pixel(x, y)), luma(lit.get_pixel(x, y)));
                    ((l - f) / (l - ink).max(0.05)).clamp(0.0, 1.0)
                })
                .sum::<f32>()
        })
        .sum();
    total / count
}

#[test]
fn supersampling_smooths_the_stair_steps_and_keeps_outlines_as_wide() {
    let dir = common::temp("offline", "ssaa");
    let obj = slanted_quad(&dir);
    let steps = |ssaa: &str| {
        let image = render_quad(&obj, &dir.join(format!("albedo{ssaa}.png")), "albedo", ssaa);
        let points = crossings(&image);
        assert!(points.len() > 30, "the edge crosses {} rows", points.len());
        stair_steps(&points)
    };
    let (plain, smooth) = (steps("1"), steps("4"));
    assert!(
        smooth < plain * 0.5,
        "stair steps: {smooth:.3} px with --ssaa 4 against {plain:.3} px without"
    );
    let width = |ssaa: &str| {
        let f = render_quad(&obj, &dir.join(format!("final{ssaa}.png")), "final", ssaa);
        let l = render_quad(&obj, &dir.join(format!("lit{ssaa}.png")), "lit", ssaa);
        line_width(&f, &l)
    };
    let (w1, w4) = (width("1"), width("4"));
    eprintln!("stair steps {plain:.3} -> {smooth:.3} px; outline {w1:.2} -> {w4:.2} px");
    assert!(
        w1 > 1.0,
        "the outline is {w1:.2} px wide without supersampling"
    );
    assert!(
        (w4 - w1).abs() <= 1.0,
        "the outline is {w4:.2} px wide with --ssaa 4 against {w1:.2} px without"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn exr_and_16_bit_png_carry_more_than_8_bits_and_alpha_stays_transparent() {
    let dir = common::temp("offline", "formats");
    let render = |name: &str, extra: &[&str]| {
        let path = dir.join(name);
        run(toonbox()
            .args(["render", "--size", "160x96"])
            .args(extra)
            .arg("-o")
            .arg(&path));
        path
    };
    let png8 = png(&render("eight.png", &[]));
    // EXR: linear floats, finite, and as sRGB the 8-bit frame (rendered in half floats, so a
    // step or two apart in places).
    let exr = image::open(render("frame.exr", &[])).unwrap().to_rgba32f();
    assert_eq!(exr.dimensions(), (160, 96));
    assert!(
        exr.pixels()
            .all(|p| p.0.iter().all(|v| v.is_finite() && *v >= 0.0))
    );
    let to_srgb = |l: f32| 255.0 * toonbox::color::linear_to_srgb(l);
    let mut error = 0.0;
    for (e, p) in exr.pixels().zip(png8.pixels()) {
        for c in 0..3 {
            error += (to_srgb(e.0[c]) - p.0[c] as f32).abs();
        }
    }
    let mean = error / (3.0 * 160.0 * 96.0);
    assert!(
        mean < 1.5,
        "the EXR is {mean:.2} steps from the PNG on average"
    );
    // The sky's blue is linear in the EXR: far below its sRGB value.
    let (sky_exr, sky_png) = (exr.get_pixel(5, 2).0, png8.get_pixel(5, 2).0);
    assert!(
        sky_exr[0] < sky_png[0] as f32 / 255.0 * 0.8,
        "{sky_exr:?} vs {sky_png:?}"
    );
    // --linear: the lit buffer before the post chain (no edges, no colour adjustment).
    let lit = image::open(render("lit.exr", &["--linear"]))
        .unwrap()
        .to_rgba32f();
    let differing = lit
        .pixels()
        .zip(exr.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(differing > 1000, "--linear changed {differing} pixels");
    // 16-bit PNG: more than 256 levels are used.
    let path = render("deep.png", &["--depth", "16"]);
    let deep = image::open(&path).unwrap();
    assert!(
        matches!(deep, image::DynamicImage::ImageRgba16(_)),
        "{:?}",
        deep.color()
    );
    let deep = deep.to_rgba16();
    let fine = deep
        .pixels()
        .flat_map(|p| p.0[..3].to_vec())
        .filter(|v| v % 257 != 0)
        .count();
    assert!(fine > 1000, "only {fine} samples between the 8-bit levels");
    // A transparent background stays transparent in every format.
    let transparent = ["--background", "transparent"];
    let corner_alpha = |a: f32, name: &str| assert!(a < 0.01, "{name}: alpha {a} on the sky");
    corner_alpha(
        png(&render("t.png", &transparent)).get_pixel(0, 0).0[3] as f32,
        "png",
    );
    let t16 = image::open(render(
        "t16.png",
        &["--background", "transparent", "--depth", "16"],
    ));
    corner_alpha(
        t16.unwrap().to_rgba16().get_pixel(0, 0).0[3] as f32,
        "png16",
    );
    let texr = image::open(render("t.exr", &transparent))
        .unwrap()
        .to_rgba32f();
    corner_alpha(texr.get_pixel(0, 0).0[3], "exr");
    assert!(texr.get_pixel(80, 60).0[3] > 0.99, "the island is opaque");
    let raw = run(toonbox().args([
        "render",
        "--size",
        "160x96",
        "--background",
        "transparent",
        "--raw",
        "-o",
        "-",
    ]));
    corner_alpha(raw.stdout[3] as f32, "raw");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The bytes of every file in `dir`, by name.
fn files_in(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    (std::fs::read_dir(dir).unwrap())
        .map(|e| e.unwrap().path())
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect()
}

#[test]
fn frame_sets_and_chunks_write_each_frame_under_its_own_number_with_the_same_bytes() {
    let dir = common::temp("offline", "chunks");
    let scene = timed_project(&dir.join("project"));
    let render = |set: &str, chunk: Option<&str>, out: &Path| {
        let mut cmd = toonbox();
        cmd.arg("render").arg(&scene).args([
            "--size", "96x64", "--frames", set, "--fps", "4", "--orbit", "90", "-o",
        ]);
        cmd.arg(out.join("f-{frame:04}.png"));
        if let Some(chunk) = chunk {
            cmd.args(["--chunk", chunk]);
        }
        run(&mut cmd)
    };
    // One process, all five frames; then the same set in two chunks, in two other processes.
    let (one, two) = (dir.join("one"), dir.join("two"));
    render("5", None, &one);
    render("5", Some("0/2"), &two);
    let first: Vec<String> = files_in(&two).into_keys().collect();
    assert_eq!(first, ["f-0000.png", "f-0001.png"], "chunk 0/2 of 5 frames");
    render("5", Some("1/2"), &two);
    assert_eq!(
        files_in(&one),
        files_in(&two),
        "the chunks' frames differ from one process's"
    );
    // A set with ranges, lists and steps: only its frames, under their own numbers, and each the
    // bytes the single process wrote for that frame.
    let listed = dir.join("listed");
    render("1-3:2,4", None, &listed);
    let got = files_in(&listed);
    assert_eq!(
        got.keys().cloned().collect::<Vec<_>>(),
        ["f-0001.png", "f-0003.png", "f-0004.png"]
    );
    for (name, bytes) in &got {
        assert!(
            files_in(&one)[name] == *bytes,
            "{name} differs from the single process's"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_frame_sets_and_chunks_are_refused_before_any_work_and_an_empty_chunk_is_not_an_error() {
    let dir = common::temp("offline", "bad-sets");
    for (args, expected) in [
        (vec!["--frames", "5-1"], "ends before it starts"),
        (vec!["--frames", "1-"], "has no end"),
        (vec!["--frames", "1-3:0"], "step of 0"),
        (vec!["--frames", "a-b"], "is not a frame number"),
        (vec!["--frames", ""], "empty"),
        (vec!["--frames", "0-20000000"], "more than 10000000 frames"),
        (vec!["--frames", "4", "--chunk", "4/4"], "does not exist"),
        (vec!["--frames", "4", "--chunk", "0/0"], "0 parts"),
        (
            vec!["--frames", "4", "--chunk", "-1/2"],
            "not a whole number",
        ),
    ] {
        let out = toonbox()
            .args(["render", "--size", "32x24"])
            .args(&args)
            .arg("-o")
            .arg(dir.join("f-{frame}.png"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} was accepted");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
    assert!(
        std::fs::read_dir(&dir).unwrap().next().is_none(),
        "a refused run wrote a file"
    );
    // More parts than frames: the empty part says so and succeeds.
    let out = run(toonbox()
        .args([
            "render", "--size", "32x24", "--frames", "2", "--chunk", "0/3", "-o",
        ])
        .arg(dir.join("f-{frame}.png")));
    assert!(String::from_utf8_lossy(&out.stderr).contains("has no frames: nothing to render"));
    assert!(std::fs::read_dir(&dir).unwrap().next().is_none());
    // With --progress json, a manager gets its JSON end line (and nothing else) there too.
    let out = run(toonbox()
        .args([
            "render",
            "--size",
            "32x24",
            "--frames",
            "2",
            "--chunk",
            "0/3",
            "--progress",
            "json",
            "-o",
        ])
        .arg(dir.join("f-{frame}.png")));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let line: serde_json::Value = serde_json::from_str(stderr.trim()).unwrap();
    assert_eq!(
        (line["event"].as_str(), line["written"].as_u64()),
        (Some("done"), Some(0))
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn progress_json_is_a_line_per_frame_written_and_one_at_the_end() {
    let dir = common::temp("offline", "progress-json");
    let out = run(toonbox()
        .args([
            "render",
            "--size",
            "48x32",
            "--frames",
            "2-4",
            "--progress",
            "json",
            "-o",
        ])
        .arg(dir.join("f-{frame}.png")));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<serde_json::Value> = (stderr.lines())
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l}")))
        .collect();
    assert_eq!(lines.len(), 4, "{stderr}");
    for (i, line) in lines[..3].iter().enumerate() {
        assert_eq!(line["event"], "frame");
        assert_eq!(line["frame"], 2 + i as u64);
        assert_eq!(line["index"], i as u64);
        assert_eq!(line["total"], 3);
        assert!(line["ms"].as_f64().unwrap() > 0.0);
        // Reported once written.
        assert!(
            Path::new(line["path"].as_str().unwrap()).is_file(),
            "{line}"
        );
    }
    assert_eq!(lines[3]["event"], "done");
    assert_eq!(lines[3]["written"], 3);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn resume_keeps_complete_frames_of_the_same_inputs_and_renders_the_rest_again() {
    let dir = common::temp("offline", "resume");
    let scene = timed_project(&dir.join("project"));
    let out = dir.join("out");
    let render = |extra: &[&str]| {
        let mut cmd = toonbox();
        cmd.arg("render").arg(&scene);
        cmd.args([
            "--size",
            "48x32",
            "--frames",
            "4",
            "--fps",
            "4",
            "--progress",
            "json",
        ]);
        cmd.args(extra).arg("-o").arg(out.join("f-{frame}.png"));
        cmd.output().unwrap()
    };
    let events = |out: &std::process::Output, kind: &str| -> Vec<u64> {
        (String::from_utf8_lossy(&out.stderr).lines())
            .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
            .filter(|v| v["event"] == kind)
            .filter_map(|v| v["frame"].as_u64())
            .collect()
    };
    assert!(render(&[]).status.success());
    let first = files_in(&out);
    // A frame cut short (as by a killed task), one missing: those two are made again, the others
    // kept as they were.
    let one = out.join("f-1.png");
    let bytes = std::fs::read(&one).unwrap();
    std::fs::write(&one, &bytes[..bytes.len() / 2]).unwrap();
    std::fs::remove_file(out.join("f-2.png")).unwrap();
    let resumed = render(&["--resume"]);
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    assert_eq!(events(&resumed, "kept"), [0, 3]);
    assert_eq!(events(&resumed, "frame"), [1, 2]);
    assert_eq!(files_in(&out), first, "the resumed frames differ");
    // Other inputs (a changed shader): nothing is kept.
    let toon = dir.join("project/shaders/scene/toon.wgsl");
    let text = std::fs::read_to_string(&toon).unwrap();
    std::fs::write(
        &toon,
        text.replace(
            "(1.0 - 0.5 * frame.depth_range.z)",
            "(1.0 - 0.25 * frame.depth_range.z)",
        ),
    )
    .unwrap();
    let stale = render(&["--resume"]);
    assert!(stale.status.success());
    assert!(
        events(&stale, "kept").is_empty(),
        "frames of another shader were kept"
    );
    assert_eq!(events(&stale, "frame"), [0, 1, 2, 3]);
    // A folder where a frame goes, or a format without the stamp: refused before any work.
    std::fs::remove_file(out.join("f-3.png")).unwrap();
    std::fs::create_dir(out.join("f-3.png")).unwrap();
    let folder = render(&["--resume"]);
    assert_eq!(folder.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&folder.stderr).contains("is a folder, not a frame"));
    // EXR frames carry the stamp as a header attribute: a truncated one is made again, the
    // others kept, with the same bytes.
    let exr_out = dir.join("exr");
    let exr = |extra: &[&str]| {
        let mut cmd = toonbox();
        cmd.arg("render").arg(&scene);
        cmd.args(["--size", "32x24", "--frames", "3", "--progress", "json"]);
        cmd.args(extra).arg("-o").arg(exr_out.join("e-{frame}.exr"));
        cmd.output().unwrap()
    };
    assert!(exr(&[]).status.success());
    let first = files_in(&exr_out);
    let one = exr_out.join("e-1.exr");
    let bytes = std::fs::read(&one).unwrap();
    std::fs::write(&one, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let resumed = exr(&["--resume"]);
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    assert_eq!(events(&resumed, "kept"), [0, 2]);
    assert_eq!(events(&resumed, "frame"), [1]);
    assert_eq!(files_in(&exr_out), first, "the resumed EXR frames differ");
    let jpeg = toonbox()
        .args([
            "render", "--size", "32x24", "--frames", "2", "--resume", "-o",
        ])
        .arg(dir.join("j-{frame}.jpg"))
        .output()
        .unwrap();
    assert_eq!(jpeg.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&jpeg.stderr).contains("--resume keeps PNG and EXR frames"));
    std::fs::remove_dir_all(&dir).ok();
}
