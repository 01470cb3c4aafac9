//! The editor driven through its UI with egui_kittest on the software adapter: toggling and
//! reordering post passes (the chain and the rendered image change, and swapping back restores it),
//! and the error overlay appearing for a broken shader on disk and vanishing when it is fixed.

use crate::common;

use std::time::{Duration, Instant};

use common::editor::harness;
use egui_kittest::kittest::Queryable;
use toonbox::app::Status;
use toonbox::app::ToonApp;
use toonbox::bench::patch_toon;
use toonbox::document::autosave_path;

fn stems(app: &ToonApp) -> Vec<(String, bool)> {
    app.scene()
        .post
        .iter()
        .map(|p| (p.shader.rsplit('/').next().unwrap().to_string(), p.enabled))
        .collect()
}

#[test]
fn toggling_a_pass_in_the_node_list_changes_the_chain_and_the_image() {
    let mut h = harness(None);
    let before = h.state_mut().frame_image().unwrap();
    assert!(stems(h.state())[0] == ("edges.wgsl".to_string(), true));
    h.get_by_label("edges").click();
    h.run();
    assert!(
        !h.state().scene().post[0].enabled,
        "the checkbox did not disable the pass"
    );
    let after = h.state_mut().frame_image().unwrap();
    assert!(
        common::fraction_differing(&before, &after, 0.1) > 0.01,
        "disabling the outlines changed nothing"
    );
    h.get_by_label("edges").click();
    h.run();
    assert!(
        h.state_mut().frame_image().unwrap() == before,
        "re-enabling must restore the image"
    );
}

#[test]
fn reordering_passes_in_the_node_list_changes_the_image_and_back() {
    let mut h = harness(None);
    // Make the order matter: enable posterize (last) and move it above color_adjust.
    h.get_by_label("posterize").click();
    h.run();
    let original_order = stems(h.state());
    let before = h.state_mut().frame_image().unwrap();
    // posterize is row 6 (0-based): five moves up put it at row 1.
    for _ in 0..5 {
        let ups: Vec<_> = h.get_all_by_label("up").collect();
        let row = stems(h.state())
            .iter()
            .position(|(s, _)| s == "posterize.wgsl")
            .unwrap();
        ups[row].click();
        h.run();
    }
    let moved = stems(h.state());
    assert_eq!(moved[1].0, "posterize.wgsl", "{moved:?}");
    let after = h.state_mut().frame_image().unwrap();
    assert!(
        common::fraction_differing(&before, &after, 0.02) > 0.01,
        "reordering changed nothing"
    );
    for _ in 0..5 {
        let downs: Vec<_> = h.get_all_by_label("down").collect();
        let row = stems(h.state())
            .iter()
            .position(|(s, _)| s == "posterize.wgsl")
            .unwrap();
        downs[row].click();
        h.run();
    }
    assert_eq!(stems(h.state()), original_order);
    assert!(
        h.state_mut().frame_image().unwrap() == before,
        "swapping back must restore the image"
    );
}

#[test]
fn a_broken_shader_on_disk_shows_in_the_overlay_until_fixed() {
    let dir = std::env::temp_dir().join(format!("toonbox-editor-overlay-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let mut h = harness(Some(dir.join("scenes/islands.ron")));
    assert!(
        h.query_all_by_label_contains("problem(s)").next().is_none(),
        "no overlay while all is well"
    );
    let toon = dir.join("shaders/scene/toon.wgsl");
    let good = std::fs::read_to_string(&toon).unwrap();
    let broken = patch_toon(&good, "out.color = vec4<f32>(color, 1.0) +;").unwrap();
    let line = broken.lines().position(|l| l.contains("1.0) +;")).unwrap() + 1;
    std::fs::write(&toon, &broken).unwrap();
    let wanted = format!("shaders/scene/toon.wgsl:{line}:");
    let start = Instant::now();
    while h.query_all_by_label_contains(&wanted).next().is_none() {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "no overlay entry naming {wanted}"
        );
        std::thread::sleep(Duration::from_millis(30));
        h.step();
    }
    std::fs::write(&toon, &good).unwrap();
    let start = Instant::now();
    while h.query_all_by_label_contains("problem(s)").next().is_some() {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "the overlay did not vanish after the fix"
        );
        std::thread::sleep(Duration::from_millis(30));
        h.step();
    }
}

#[test]
fn a_screenshot_embeds_the_scene_and_from_png_reproduces_it() {
    let dir = std::env::temp_dir().join(format!("toonbox-editor-shot-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let mut h = harness(Some(dir.join("scenes/islands.ron")));
    // Change the chain first: the shot must carry the edited chain, not the file's.
    h.get_by_label("posterize").click();
    h.run();
    h.get_by_label("Screenshot").click();
    h.run();
    let path = match &h.state().status {
        Status::Wrote(p) => p.clone(),
        other => panic!("no screenshot: {other:?}"),
    };
    assert!(path.starts_with(&dir), "{}", path.display());
    let shot = image::open(&path).unwrap().to_rgba8();
    let (meta, size) = toonbox::screenshot::read(&path).unwrap();
    assert_eq!(size, shot.dimensions());
    assert!(
        meta.scene
            .post
            .iter()
            .any(|p| p.shader.ends_with("posterize.wgsl") && p.enabled),
        "the edited chain is embedded"
    );
    let again = dir.join("again.png");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_toonbox"))
        .args(["render", "--from-png"])
        .arg(&path)
        .arg("-o")
        .arg(&again)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let again = image::open(&again).unwrap().to_rgba8();
    assert_eq!(again.dimensions(), shot.dimensions());
    let differing = common::fraction_differing(&shot, &again, 0.05);
    assert!(
        differing < 0.002,
        "--from-png differs from the shot in {:.2}% of pixels",
        differing * 100.0
    );
    // A second shot never overwrites the first.
    h.get_by_label("Screenshot").click();
    h.run();
    let second = h.state().status.written().cloned().expect("a second shot");
    assert_ne!(second, path);
}

#[test]
fn autosave_survives_a_crash_and_is_offered_back() {
    let dir = std::env::temp_dir().join(format!("toonbox-editor-autosave-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let scene_file = dir.join("scenes/islands.ron");
    let original = std::fs::read_to_string(&scene_file).unwrap();
    {
        let mut h = harness(Some(scene_file.clone()));
        h.get_by_label("posterize").click();
        h.run();
        assert!(h.state().doc.is_dirty());
        h.state_mut().autosave_now().unwrap();
        // The session ends here without saving: a crash.
    }
    assert_eq!(
        std::fs::read_to_string(&scene_file).unwrap(),
        original,
        "the user's file must not be touched"
    );
    assert!(autosave_path(&scene_file).is_file());
    let mut h = harness(Some(scene_file.clone()));
    assert!(
        h.state().doc.restore_offer().is_some(),
        "no restore offered"
    );
    h.get_by_label("Restore autosave").click();
    h.run();
    let post = &h.state().scene().post;
    assert!(
        post.iter()
            .any(|p| p.shader.ends_with("posterize.wgsl") && p.enabled),
        "the autosaved edit was not restored"
    );
    // Saving writes the file (atomically) and clears the autosave.
    h.state_mut().save().unwrap();
    let saved = toonbox::scene::Scene::load(&scene_file).unwrap();
    assert!(
        saved
            .post
            .iter()
            .any(|p| p.shader.ends_with("posterize.wgsl") && p.enabled)
    );
    assert!(
        saved.cameras.iter().any(|c| c.name == "editor"),
        "the viewport camera is saved too"
    );
    assert!(
        saved.cameras.iter().any(|c| c.name == "main"),
        "the scene's own cameras are kept"
    );
    assert!(!autosave_path(&scene_file).exists());
}

#[test]
fn the_scene_panels_hide_objects_and_remove_lights() {
    let mut h = harness(None);
    // Fold the frame panel away, so the light panel's buttons fit in the left panel.
    h.get_by_label("Frame").click();
    h.run();
    let before = h.state_mut().frame_image().unwrap();
    h.get_by_label("Objects").click();
    h.run();
    h.get_by_label("castle").click();
    h.run();
    let castle = h
        .state()
        .scene()
        .objects
        .iter()
        .find(|o| o.name == "castle")
        .unwrap();
    assert!(!castle.visible);
    let hidden = h.state_mut().frame_image().unwrap();
    assert!(
        common::fraction_differing(&before, &hidden, 0.1) > 0.02,
        "hiding the castle changed little"
    );
    h.get_by_label("Lights").click();
    h.run();
    let removes: Vec<_> = h.get_all_by_label("remove light").collect();
    assert_eq!(removes.len(), 3, "one button per light");
    removes[2].click();
    h.run();
    assert!(
        h.state().scene().lights.spot.is_empty(),
        "the spot light was not removed"
    );
    assert!(h.state().doc.is_dirty());
}

#[test]
fn a_lights_linking_is_edited_in_its_panel() {
    let mut h = harness(None);
    h.get_by_label("Frame").click();
    h.run();
    let before = h.state_mut().frame_image().unwrap();
    h.get_by_label("Lights").click();
    h.run();
    // The first light (the sun) lights only the castle from now on.
    let field = h.get_all_by_label("lights only").next().unwrap();
    field.focus();
    field.type_text("castle");
    h.run_steps(4);
    let sun = &h.state().scene().lights.directional[0];
    assert_eq!(sun.lights_only, ["castle"]);
    assert!(sun.shadows_only.is_empty());
    let linked = h.state_mut().frame_image().unwrap();
    assert!(
        common::fraction_differing(&before, &linked, 0.1) > 0.05,
        "the islands lit by the sun alone look the same"
    );
    assert!(h.state().doc.is_dirty());
}

#[test]
fn painting_on_the_ramp_changes_it_live_and_undo_restores_it() {
    let mut h = harness(None);
    h.get_by_label("Ramp painter").click();
    h.run();
    let name = h
        .state()
        .panels
        .ramps
        .selected
        .clone()
        .expect("a ramp is selected");
    let ramp_before = h.state().scene().ramps[&name].clone();
    let image_before = h.state_mut().frame_image().unwrap();
    // A white hard brush in the middle of the ramp.
    h.get_by_label("ramp canvas").click();
    h.run();
    let ramp_after = h.state().scene().ramps[&name].clone();
    assert_ne!(
        ramp_after.bake(),
        ramp_before.bake(),
        "painting did not change the ramp's texels"
    );
    assert_eq!(
        ramp_after.evaluate(0.5),
        [1.0; 3],
        "the painted texels take the brush value"
    );
    let image_after = h.state_mut().frame_image().unwrap();
    assert!(
        common::fraction_differing(&image_before, &image_after, 0.02) > 0.005,
        "the scene did not follow the ramp"
    );
    // The histogram saw the frame's ramp coordinates.
    assert!(
        h.state().panels.ramps.histogram[0].iter().sum::<u32>() > 0,
        "no directional coordinates measured"
    );
    h.get_by_label("undo").click();
    h.run();
    assert_eq!(
        h.state().scene().ramps[&name].bake(),
        ramp_before.bake(),
        "undo did not restore the ramp"
    );
    assert!(
        h.state_mut().frame_image().unwrap() == image_before,
        "undo did not restore the image"
    );
    h.get_by_label("redo").click();
    h.run();
    assert_eq!(h.state().scene().ramps[&name].bake(), ramp_after.bake());
    h.get_by_label("3 bands").click();
    h.run();
    let mut distinct = h.state().scene().ramps[&name].bake();
    distinct.dedup();
    assert_eq!(distinct.len(), 3, "the 3-band preset");
}

#[test]
fn clicking_an_overlay_entry_opens_the_code_editor_there_and_saving_reloads() {
    let dir = std::env::temp_dir().join(format!("toonbox-editor-code-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let mut h = harness(Some(dir.join("scenes/islands.ron")));
    let toon = dir.join("shaders/scene/toon.wgsl");
    let good = std::fs::read_to_string(&toon).unwrap();
    let broken = patch_toon(&good, "out.color = vec4<f32>(color, 1.0) +;").unwrap();
    let line = broken.lines().position(|l| l.contains("1.0) +;")).unwrap() as u32 + 1;
    std::fs::write(&toon, &broken).unwrap();
    let column = broken
        .lines()
        .nth(line as usize - 1)
        .unwrap()
        .find("+;")
        .unwrap()
        + 2;
    // The entry's own text: "file:line:col  message" (the rendered excerpt below it has "--> ").
    let wanted = format!("shaders/scene/toon.wgsl:{line}:{column}  ");
    let start = Instant::now();
    let entry = loop {
        if let Some(node) = h.query_by_label_contains(&wanted) {
            break node;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "no clickable overlay entry for {wanted}"
        );
        std::thread::sleep(Duration::from_millis(30));
        h.step();
    };
    entry.click();
    h.run();
    assert_eq!(
        h.state().panels.code.path.as_deref(),
        Some("shaders/scene/toon.wgsl")
    );
    assert_eq!(
        h.state().panels.code.cursor_line_shown,
        Some(line),
        "the editor shows the diagnostic's line"
    );
    assert_eq!(
        h.state().panels.code.text,
        broken,
        "the editor holds the file as on disk"
    );
    // Fix it in the editor and save: the file is written and the overlay goes away.
    h.state_mut().panels.code.text = good.clone();
    h.state_mut().save_code().unwrap();
    assert_eq!(std::fs::read_to_string(&toon).unwrap(), good);
    let start = Instant::now();
    while h.query_all_by_label_contains("problem(s)").next().is_some() {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "saving from the editor did not clear the overlay"
        );
        std::thread::sleep(Duration::from_millis(30));
        h.step();
    }
    // An external change reloads a clean buffer; with unsaved edits it asks instead.
    std::fs::write(
        &toon,
        good.replace("// The scene pass", "// The scene pass (edited outside)"),
    )
    .unwrap();
    h.run();
    assert!(
        h.state().panels.code.text.contains("edited outside"),
        "a clean buffer follows the disk"
    );
    h.state_mut()
        .panels
        .code
        .text
        .push_str("\n// my unsaved edit\n");
    std::fs::write(&toon, &good).unwrap();
    h.run();
    assert!(
        h.state().panels.code.conflict,
        "unsaved edits and an external change must ask"
    );
    assert!(
        h.state().panels.code.text.contains("my unsaved edit"),
        "unsaved edits are never thrown away silently"
    );
}

#[test]
fn an_image_sequence_renders_with_progress_and_can_be_cancelled() {
    let dir = std::env::temp_dir().join(format!("toonbox-editor-seq-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let mut h = harness(Some(dir.join("scenes/islands.ron")));
    h.state_mut().panels.sequence.settings.frames = 3;
    h.get_by_label("Render sequence").click();
    h.run();
    let run = h
        .state()
        .panels
        .sequence
        .run
        .clone()
        .expect("a sequence started");
    assert_eq!(
        (run.next, run.total, run.error.clone()),
        (3, 3, None),
        "all frames written"
    );
    let files: Vec<_> = std::fs::read_dir(&run.dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    let mut files = files;
    files.sort();
    assert_eq!(
        files,
        ["frame-00001.png", "frame-00002.png", "frame-00003.png"]
    );
    let first = image::open(run.dir.join("frame-00001.png")).unwrap();
    assert!(first.width() > 0 && first.height() > 0);
    assert!(
        h.state().clock.is_paused(),
        "rendering a sequence does not move the clock"
    );
    // A long one, cancelled after it started.
    h.state_mut().panels.sequence.settings.frames = 500;
    h.get_by_label("Render sequence").click();
    h.step();
    h.step();
    h.get_by_label("Cancel").click();
    h.run();
    assert!(
        h.state().panels.sequence.run.is_none(),
        "cancel stops the run"
    );
    let second = dir.join("sequences/seq-0002");
    let written = std::fs::read_dir(&second).map(|d| d.count()).unwrap_or(0);
    assert!(written < 500, "cancel came too late: {written} frames");
}

#[test]
fn main_window_snapshot() {
    let mut h = harness(None);
    // Frame timings change from run to run: fold them away. The README shows this picture: open
    // the lights and the ramp painter.
    h.get_by_label("Frame").click();
    h.run();
    h.get_by_label("Lights").click();
    h.get_by_label("Ramp painter").click();
    h.run();
    // GL and Vulkan rasterise a few edge pixels differently: tolerate 0.5% of the window.
    let options = egui_kittest::SnapshotOptions::new()
        .output_path(std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots"))
        .threshold(2.0)
        .max_failed_pixels(egui_kittest::OsThreshold::new(2400));
    // Checked here: a result left to the harness's drop was never reported (a missing snapshot
    // passed).
    let result = h.try_snapshot_options("main_window", &options);
    assert!(result.is_ok(), "main window snapshot: {result:?}");
}

#[test]
fn profile_mode_times_every_stage_and_each_post_pass() {
    let mut h = harness(None);
    h.get_by_label("profile stages").click();
    h.run();
    assert!(h.state().panels.frame.profile);
    // The node list shows a time beside each enabled pass: frame time, the stage summary, and one
    // per pass row (six rows in the default chain). GPU timestamps come back a frame or two late.
    let start = Instant::now();
    loop {
        h.step();
        let timed = h.query_all_by_label_contains(" ms").count();
        if timed >= 8 {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "expected a time beside every pass, found {timed} timed labels"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(
        h.query_by_label_contains("post chain").is_some(),
        "the stage summary is shown"
    );
}

#[test]
fn opening_a_scene_through_the_dialog_interface_and_recent_files() {
    let dir = std::env::temp_dir().join(format!("toonbox-editor-open-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let mut h = harness(None);
    let banding = dir.join("scenes/banding.ron");
    h.state_mut().dialogs = Box::new(toonbox::app::dialogs::NoDialogs {
        open: Some(banding.clone()),
        save: Some(dir.join("exported.png")),
        ..Default::default()
    });
    h.get_by_label("Open…").click();
    h.run();
    assert_eq!(
        h.state().scene().objects.len(),
        1,
        "the banding scene (one sphere) is open"
    );
    assert_eq!(
        h.state().persisted.recent.first(),
        Some(&banding.canonicalize().unwrap())
    );
    h.get_by_label("Export PNG…").click();
    h.run();
    assert!(dir.join("exported.png").is_file(), "{:?}", h.state().status);
    let (shot, _) = toonbox::screenshot::read(&dir.join("exported.png")).unwrap();
    assert_eq!(shot.scene.objects.len(), 1);
}

#[test]
fn the_light_gizmos_switch_marks_the_lights_and_leaves_no_trace_when_off() {
    let mut h = harness(None);
    let before = h.state_mut().frame_image().unwrap();
    h.get_by_label("light gizmos").click();
    h.run();
    assert!(h.state().renderer.settings.gizmos, "the switch did nothing");
    let marked = h.state_mut().frame_image().unwrap();
    // The default scene's point and spot light: two markers of 9 px in radius at most.
    let changed = (marked.pixels().zip(before.pixels()))
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        (100..2 * 300).contains(&changed),
        "{changed} pixels changed: not two light markers"
    );
    h.get_by_label("light gizmos").click();
    h.run();
    assert!(
        h.state_mut().frame_image().unwrap() == before,
        "switching the gizmos off must restore the frame"
    );
}
