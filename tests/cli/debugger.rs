//! `toonbox debug`: the trace of a post pass at a pixel, checked against values computed here
//! from the pixel's position (`tests/shaders/traced.wgsl`), and its refusals.

use serde_json::Value;

use crate::common::{root, temp, toonbox};

const SHADER: &str = "shaders/post/traced.wgsl";

/// A fresh project whose chain starts with the traced shader (the rest as scaffolded).
fn project(name: &str) -> std::path::PathBuf {
    let dir = temp("debugger", name);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let text = std::fs::read_to_string(root().join("tests/shaders/traced.wgsl")).unwrap();
    std::fs::write(dir.join(SHADER), text).unwrap();
    let scene = dir.join("scenes/islands.ron");
    let text = std::fs::read_to_string(&scene).unwrap();
    let edges = "PostPass(shader: \"shaders/post/edges.wgsl\"";
    assert!(text.contains(edges));
    let text = text.replacen(
        edges,
        &format!("PostPass(shader: \"{SHADER}\"), {edges}"),
        1,
    );
    std::fs::write(&scene, text).unwrap();
    dir
}

fn debug(dir: &std::path::Path, pass: &str, pixel: &str) -> std::process::Output {
    toonbox("error")
        .current_dir(dir)
        .args([
            "debug",
            "scenes/islands.ron",
            "--size",
            "320x192",
            "--pixel",
            pixel,
        ])
        .args(["--pass", pass])
        .output()
        .unwrap()
}

/// The steps named `name` of kind `kind`, their values in order.
fn values(trace: &Value, kind: &str, name: &str) -> Vec<Value> {
    (trace["steps"].as_array().unwrap().iter())
        .filter(|s| s["kind"] == kind && s["name"] == name)
        .map(|s| s["value"].clone())
        .collect()
}

fn one(trace: &Value, kind: &str, name: &str) -> Value {
    let found = values(trace, kind, name);
    assert_eq!(found.len(), 1, "{kind} {name}: {found:?}");
    found[0].clone()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The pass's output at the pixel (`output`, or its `color` member) equals the pixel the frame has
/// (`rendered`, an 8-bit sRGB target) within 1/255.
fn assert_output_is_rendered(trace: &Value) -> Vec<f64> {
    let output = &trace["output"];
    let output = if output.is_object() {
        &output["color"]
    } else {
        output
    };
    let output: Vec<f64> = output.as_array().unwrap().iter().map(f).collect();
    let rendered: Vec<f64> = trace["rendered"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    let encode = |v: f64| toonbox::color::linear_to_srgb(v as f32) as f64;
    for c in 0..3 {
        assert!(
            (encode(output[c]) - encode(rendered[c])).abs() <= 1.0 / 255.0 + 1e-6,
            "{output:?} vs {rendered:?}"
        );
    }
    output
}

/// The 1-based line of `text` in the test shader.
fn line_of(text: &str) -> u64 {
    let source = std::fs::read_to_string(root().join("tests/shaders/traced.wgsl")).unwrap();
    (source.lines().position(|l| l.trim() == text)).unwrap_or_else(|| panic!("no line {text}"))
        as u64
        + 1
}

#[test]
fn a_post_pass_traced_at_a_pixel_records_every_value_it_computes() {
    let dir = project("values");
    let (x, y) = (60.0, 40.0);
    let out = debug(&dir, SHADER, "60,40");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let trace: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(trace["pass"], SHADER);
    // Lets, with their file, line, column and type.
    assert_eq!(one(&trace, "let", "p"), serde_json::json!([x, y]));
    let a = x + y * 0.5;
    assert_eq!(f(&one(&trace, "let", "a")), a);
    let let_a = (trace["steps"].as_array().unwrap().iter())
        .find(|s| s["name"] == "a")
        .unwrap();
    assert_eq!(let_a["file"], SHADER);
    assert_eq!(
        let_a["line"].as_u64(),
        Some(line_of("let a = p.x + p.y * 0.5;"))
    );
    assert_eq!(let_a["type"], "f32");
    // A var reassigned in a loop that breaks: its initial value and every assignment, in order;
    // the loop's iterations.
    let sums: Vec<f64> = values(&trace, "assign", "sum").iter().map(f).collect();
    assert_eq!(sums, [0.0, 0.0, 1.0, 3.0, 6.0]);
    let iterations = (trace["steps"].as_array().unwrap().iter())
        .filter(|s| {
            s["kind"] == "iteration"
                && s["line"].as_u64() == Some(line_of("for (var i = 0u; i < 10u; i++) {"))
        })
        .count();
    assert_eq!(iterations, 5, "i = 0..3 and the one that breaks");
    // A function called twice: its arguments and returns, one call depth down.
    let args: Vec<f64> = values(&trace, "argument", "x").iter().map(f).collect();
    assert_eq!(args, [a, 2.0 * a]);
    let returns: Vec<f64> = values(&trace, "return", "twice").iter().map(f).collect();
    assert_eq!(returns, [2.0 * a, 4.0 * a]);
    let depth_in_twice = (trace["steps"].as_array().unwrap().iter())
        .find(|s| s["name"] == "x")
        .map(|s| s["depth"].clone());
    assert_eq!(depth_in_twice, Some(Value::from(2)));
    // if/else: the var's initial value, the branch that ran; the line that did not run is absent.
    assert_eq!(
        values(&trace, "assign", "side"),
        [Value::from(0.0), Value::from(1.0)]
    );
    let lines: Vec<u64> = (trace["steps"].as_array().unwrap().iter())
        .filter_map(|s| s["line"].as_u64())
        .collect();
    assert!(!lines.contains(&line_of("side = 2.0;")));
    assert!(lines.contains(&line_of("side = 1.0;")));
    // switch: 40 % 3 = 1.
    assert_eq!(
        values(&trace, "assign", "s"),
        [Value::from(0.0), Value::from(11.0)]
    );
    assert!(values(&trace, "branch", "case 1").len() == 1);
    assert!(values(&trace, "branch", "default").is_empty());
    // Matrix and vector operations.
    assert_eq!(
        one(&trace, "let", "m"),
        serde_json::json!([[1.0, 2.0], [3.0, 4.0]])
    );
    assert_eq!(one(&trace, "let", "mv"), serde_json::json!([4.0, 6.0]));
    // A derivative, and textureSample beside textureLoad of the previous pass at the pixel.
    assert_eq!(f(&one(&trace, "let", "d")), 1.0);
    let prev = one(&trace, "let", "prev");
    let sampled = one(&trace, "let", "sampled");
    for c in 0..4 {
        assert!(
            (f(&prev[c]) - f(&sampled[c])).abs() < 2.0 / 255.0,
            "{prev} vs {sampled}"
        );
    }
    // A loop run 1,000 times: the first 256 kept, the rest counted.
    let truncated = trace["truncated"].as_array().unwrap();
    let n = truncated
        .iter()
        .find(|t| t["kind"] == "iteration" && t["line"].as_u64() == Some(line_of("loop {")));
    let n = n.unwrap_or_else(|| panic!("no truncated loop in {truncated:?}"));
    assert_eq!(
        (n["recorded"].as_u64(), n["more"].as_u64()),
        (Some(256), Some(744))
    );
    // The output: what the pass returned, and the pixel the frame has (8 bits, sRGB) within 1/255.
    let output: Vec<f64> = trace["output"].as_array().unwrap().iter().map(f).collect();
    let want = [(a / 64.0).fract(), 0.6, 0.25, 1.0];
    for (o, w) in output.iter().zip(want) {
        assert!((o - w).abs() < 1e-5, "{output:?} vs {want:?}");
    }
    assert_output_is_rendered(&trace);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn debug_refuses_what_it_cannot_trace_with_a_reason() {
    let dir = project("refusals");
    for (pass, pixel, expected) in [
        (SHADER, "320,10", "outside the 320x192 frame"),
        (
            "shaders/post/nope.wgsl",
            "1,1",
            "is not in the scene's post chain",
        ),
        ("shaders/post/fxaa.wgsl", "1,1", "is disabled in the chain"),
        (&format!("{SHADER}#x"), "1,1", "after `#` comes a number"),
        (&format!("{SHADER}#3"), "1,1", "#3 is not one of them"),
    ] {
        let out = debug(&dir, pass, pixel);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{pass}: {stderr}");
        assert!(stderr.contains(expected), "{pass}: {stderr}");
    }
    // A pass whose shader does not compile: its diagnostic, naming the file and line.
    let shader = dir.join(SHADER);
    let text = std::fs::read_to_string(&shader).unwrap();
    let broken = text.clone() + "fn oops() -> f32 { return undefined_name; }\n";
    std::fs::write(&shader, &broken).unwrap();
    let line = broken.lines().count();
    let out = debug(&dir, SHADER, "1,1");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let wanted = format!("does not compile, so it drew nothing: {SHADER}:{line}:");
    assert!(stderr.contains(&wanted), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_sky_traced_where_no_object_is_ends_in_the_pixel_drawn() {
    let dir = project("sky");
    let out = debug(&dir, "sky", "5,5");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let trace: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(trace["pass"], "shaders/scene/sky.wgsl");
    let direction = one(&trace, "let", "direction");
    let length: f64 = (0..3).map(|c| f(&direction[c]).powi(2)).sum::<f64>().sqrt();
    assert!((length - 1.0).abs() < 1e-4, "{direction}");
    assert_output_is_rendered(&trace);
    // Where an object is, the sky drew nothing.
    let out = debug(&dir, "sky", "160,100");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("the sky drew nothing at 160,100"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_inverted_hull_traced_where_it_is_the_outline_returns_its_colour() {
    let run = |pixel: &str| {
        toonbox("error")
            .current_dir(root())
            .args([
                "debug",
                "scenes/outline_lab.ron",
                "--size",
                "320x192",
                "--pass",
                "hull",
            ])
            .args(["--pixel", pixel])
            .output()
            .unwrap()
    };
    // The first castle's screen-space hull, as `toonbox inspect` lists it there.
    let out = run("30,90");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let trace: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(trace["pass"], "shaders/scene/hull.wgsl");
    // Not the `hull` view: the outline colour's branch ran, the heat one did not.
    assert_eq!(values(&trace, "branch", "else").len(), 1);
    let output = assert_output_is_rendered(&trace);
    let encode = |v: f64| toonbox::color::linear_to_srgb(v as f32) as f64;
    // The material's outline colour, (0.1, 0.12, 0.3) in sRGB.
    for (c, want) in [0.1, 0.12, 0.3].into_iter().enumerate() {
        assert!((encode(output[c]) - want).abs() < 2e-3, "{output:?}");
    }
    let out = run("300,110");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("no inverted hull is what the frame shows at 300,110"),
        "{stderr}"
    );
}
