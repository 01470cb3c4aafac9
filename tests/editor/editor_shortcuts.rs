//! Shortcuts work where the user is (egui_kittest on the real editor): F12, Ctrl+S and space act
//! with nothing focused and with a panel's button focused (which must not take space as a click),
//! and while typing in the code editor Ctrl+S saves the code, not the scene, and space is typed.

use crate::common;

use common::editor::harness;
use eframe::egui::{self, Key, Modifiers};
use egui_kittest::kittest::Queryable;

fn project(name: &str) -> std::path::PathBuf {
    let dir = common::temp("shortcuts", name);
    toonbox::document::scaffold::init(&dir, true).unwrap();
    dir
}

fn screenshots(dir: &std::path::Path) -> usize {
    std::fs::read_dir(dir.join("screenshots")).map_or(0, |d| d.count())
}

#[test]
fn f12_and_space_work_with_nothing_or_a_button_focused() {
    let dir = project("f12-space");
    let mut h = harness(Some(dir.join("scenes/islands.ron")));
    // Nothing focused.
    h.key_press(Key::F12);
    h.run_steps(6);
    assert_eq!(screenshots(&dir), 1, "F12 with nothing focused");
    let paused = h.state().clock.is_paused();
    h.key_press(Key::Space);
    h.run_steps(6);
    assert_ne!(
        h.state().clock.is_paused(),
        paused,
        "space with nothing focused"
    );
    // A panel's button focused: "Step" would step the clock if space reached it as a click.
    h.get_by_label("Step").focus();
    h.run_steps(6);
    let before = (h.state().clock.is_paused(), h.state().clock.seconds());
    h.key_press(Key::Space);
    h.run_steps(6);
    assert_ne!(
        h.state().clock.is_paused(),
        before.0,
        "space with a button focused"
    );
    h.key_press(Key::Space);
    h.run_steps(6);
    h.key_press(Key::F12);
    h.run_steps(6);
    assert_eq!(screenshots(&dir), 2, "F12 with a button focused");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ctrl_s_saves_the_scene_but_the_code_while_typing_in_it() {
    let dir = project("ctrl-s");
    let mut h = harness(Some(dir.join("scenes/islands.ron")));
    let scene = dir.join("scenes/islands.ron");
    // An edit to the scene, then Ctrl+S from the viewport.
    let what = toonbox::changes::Changes {
        objects: true,
        ..Default::default()
    };
    h.state_mut().doc.edit(what, |s| {
        s.lights.ambient.intensity = 0.123;
        true
    });
    h.get_by_label("viewport").click();
    h.run_steps(6);
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run_steps(6);
    let saved = std::fs::read_to_string(&scene).unwrap();
    assert!(
        saved.contains("0.123"),
        "Ctrl+S from the viewport saved no scene"
    );
    // Open a shader, type into it: space is typed, Ctrl+S saves the code and not the scene.
    h.state_mut().open_code("shaders/post/fxaa.wgsl", Some(1));
    h.run_steps(6);
    let code = h.get_by_role(egui::accesskit::Role::MultilineTextInput);
    code.focus();
    code.type_text("// typed");
    h.run_steps(6);
    h.key_press(Key::Space);
    h.run_steps(6);
    assert!(
        h.state().panels.code.focused,
        "the code editor has the focus"
    );
    h.state_mut().doc.edit(
        toonbox::changes::Changes {
            objects: true,
            ..Default::default()
        },
        |s| {
            s.lights.ambient.intensity = 0.456;
            true
        },
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run_steps(6);
    let shader = std::fs::read_to_string(dir.join("shaders/post/fxaa.wgsl")).unwrap();
    assert!(
        shader.contains("// typed"),
        "Ctrl+S while typing did not save the code"
    );
    let scene_now = std::fs::read_to_string(&scene).unwrap();
    assert!(
        !scene_now.contains("0.456"),
        "Ctrl+S while typing saved the scene too"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
