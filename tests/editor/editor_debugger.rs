//! The WGSL debugger in the editor, driven through its UI with egui_kittest: a pinned probe, the
//! scene pass debugged there, the values shown after their lines in the code editor, the step bar,
//! a watch, and a save of the shader that changes the watched value.

use crate::common;

use std::time::{Duration, Instant};

use common::editor::harness;
use egui_kittest::kittest::{NodeT, Queryable};

/// The text of the first label containing `part` (egui gives a label's text as its value).
fn label_with(h: &common::editor::Editor, part: &str) -> Option<String> {
    h.query_all_by_label_contains(part).next().and_then(|n| {
        let node = n.accesskit_node();
        node.label().or(node.value())
    })
}

/// The three numbers of a `name = (x, y, z)` value.
fn vec3_of(text: &str, name: &str) -> [f64; 3] {
    let at = text.find(&format!("{name} = (")).unwrap() + name.len() + 4;
    let inside = &text[at..at + text[at..].find(')').unwrap()];
    let v: Vec<f64> = inside.split(", ").map(|x| x.parse().unwrap()).collect();
    [v[0], v[1], v[2]]
}

#[test]
fn debugging_the_scene_pass_at_a_probe_shows_values_steps_and_follows_a_save() {
    let dir = std::env::temp_dir().join(format!("toonbox-editor-debugger-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let mut h = harness(Some(dir.join("scenes/islands.ron")));
    h.state_mut().panels.inspector.throttle = Duration::ZERO;
    h.state_mut().panels.debugger.throttle = Duration::ZERO;
    // A probe on the castle, then its scene pass in the debugger.
    h.get_by_label("viewport").click();
    h.run_steps(10);
    h.get_by_label("debug the scene pass").click();
    h.run_steps(5);
    let app = h.state();
    assert!(
        app.panels.debugger.error.is_none(),
        "{:?}",
        app.panels.debugger.error
    );
    let steps = app
        .panels
        .debugger
        .trace
        .as_ref()
        .map_or(0, |t| t.steps.len());
    assert!(steps > 100, "{steps} steps");
    assert_eq!(
        app.panels.code.path.as_deref(),
        Some("shaders/scene/toon.wgsl")
    );
    // Two steps on: the entry point's arguments, `in` and then `front`, shown after its line.
    h.get_by_label("step").click();
    h.run();
    h.get_by_label("step").click();
    h.run_steps(3);
    assert_eq!(h.state().panels.debugger.step, 2);
    h.get_by_label_contains(&format!("step 3 of {steps}"));
    let front = label_with(&h, "front = ").expect("no value after the entry point's line");
    assert!(
        front.contains("front = true") || front.contains("front = false"),
        "{front}"
    );
    // To the end, watching the diffuse colour `kd`: its value at the last step.
    h.get_by_label("last step").click();
    h.state_mut().panels.debugger.watch_input = "kd".into();
    h.run();
    h.get_by_label("watch").click();
    h.run_steps(3);
    let before = label_with(&h, "kd = (").expect("no watched value of kd");
    let kd = vec3_of(&before, "kd");
    // Halve it in the file: the trace is taken again and the watch shows the new value.
    let toon = dir.join("shaders/scene/toon.wgsl");
    let text = std::fs::read_to_string(&toon).unwrap();
    let line = "let kd = albedo * material.coeffs.y;";
    assert!(text.contains(line));
    let halving = text.replace(line, "let kd = albedo * material.coeffs.y * 0.5;");
    std::fs::write(&toon, halving).unwrap();
    let start = Instant::now();
    let after = loop {
        h.step();
        if let Some(now) = label_with(&h, "kd = (").filter(|t| *t != before) {
            break now;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the value did not change after the save"
        );
        std::thread::sleep(Duration::from_millis(30));
    };
    let halved = vec3_of(&after, "kd");
    for c in 0..3 {
        assert!(
            (halved[c] - kd[c] * 0.5).abs() < 2e-3,
            "{before} -> {after}"
        );
    }
    // A save that does not compile: the last trace stays, greyed, and the error shows.
    std::fs::write(&toon, text.replace(line, "let kd = albedo *;")).unwrap();
    let start = Instant::now();
    while !h.state().panels.debugger.stale {
        h.step();
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "the trace was not greyed after a broken save"
        );
        std::thread::sleep(Duration::from_millis(30));
    }
    // The code editor shows it from the next frame.
    h.step();
    let app = h.state();
    assert!(
        app.panels.debugger.trace.is_some(),
        "the last trace was dropped"
    );
    h.get_by_label_contains("the trace below is from its last good build");
    assert!(
        app.panels
            .code
            .annotations
            .as_ref()
            .is_some_and(|a| a.stale)
    );
    assert_eq!(label_with(&h, "kd = (").as_deref(), Some(after.as_str()));
    let _ = std::fs::remove_dir_all(&dir);
}
