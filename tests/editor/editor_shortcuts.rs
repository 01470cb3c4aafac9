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

#[test]
fn the_face_shadow_baker_previews_masks_at_a_scrubbed_angle_and_bakes_them() {
    let dir = project("face-baker");
    // Two nested masks: lit right of x = 16 at 30°, right of x = 48 at 120°.
    for (name, edge) in [("side", 48), ("front", 16)] {
        let mask = image::GrayImage::from_fn(64, 64, |x, _| {
            image::Luma([if x >= edge { 255 } else { 0 }])
        });
        mask.save(dir.join(format!("assets/textures/{name}.png")))
            .unwrap();
    }
    let mut h = harness(Some(dir.join("scenes/islands.ron")));
    h.get_by_label("Frame").click();
    h.run();
    h.get_by_label("Face shadow baker").click();
    h.run();
    {
        let face = &mut h.state_mut().panels.face;
        face.masks = vec![
            toonbox::app::face_panel::MaskRow {
                path: "assets/textures/front.png".into(),
                angle: 30.0,
            },
            toonbox::app::face_panel::MaskRow {
                path: "assets/textures/side.png".into(),
                angle: 120.0,
            },
        ];
    }
    h.run();
    h.get_by_label("preview the masks").click();
    h.run_steps(3);
    // The preview: three quarters lit at 30°, a quarter at 120°, about half halfway.
    let share = |h: &mut common::editor::Editor, angle: f32| {
        h.state_mut().panels.face.angle = angle;
        h.run_steps(2);
        h.state().panels.face.lit_share().expect("a preview")
    };
    assert!((share(&mut h, 30.0) - 0.75).abs() < 0.02);
    assert!((share(&mut h, 120.0) - 0.25).abs() < 0.02);
    assert!(
        (share(&mut h, 75.0) - 0.5).abs() < 0.06,
        "{}",
        share(&mut h, 75.0)
    );
    h.get_by_label("bake the map").click();
    h.run_steps(3);
    let map = image::open(dir.join("assets/textures/face_shadow.png"))
        .unwrap()
        .to_luma8();
    assert_eq!(map.dimensions(), (64, 64));
    assert_eq!(
        map.get_pixel(63, 10).0[0],
        255,
        "lit in every mask: up to 180°"
    );
    assert_eq!(map.get_pixel(0, 10).0[0], 0, "lit in none");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn with_the_key_light_following_the_baker_turns_it_round_the_face() {
    let scene = common::root().join("scenes/face_lab.ron");
    let mut h = harness(Some(scene));
    h.get_by_label("Frame").click();
    h.run();
    h.get_by_label("Face shadow baker").click();
    h.run();
    for angle in [30.0f32, 90.0, 150.0] {
        {
            let face = &mut h.state_mut().panels.face;
            face.light_follows = true;
            face.angle = angle;
        }
        h.run_steps(3);
        // The face lab's heads look along +Z with their right along +X.
        let to_light = -h.state().scene().lights.directional[0].direction;
        let round = to_light.x.abs().atan2(to_light.z).to_degrees();
        assert!(
            (round - angle).abs() < 0.5,
            "asked {angle}°, the key light is at {round}°"
        );
        assert!(to_light.x > 0.0, "the light is on the face's right");
    }
    assert!(
        h.state().doc.is_dirty(),
        "turning the light is an edit of the scene"
    );
}
