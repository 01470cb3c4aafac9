//! Undo and redo in the real editor, one test per kind of edit — a post parameter (a slider drag),
//! a light, a material, an object, the chain, a ramp (a brush stroke) — each made through the
//! panels as a user makes it, undone with Ctrl+Z and redone with Ctrl+Shift+Z: after the undo the
//! scene and the frame are, byte for byte, what they were before the edit; after the redo, what
//! they were after it.

use crate::common;

use common::editor::{Editor, harness};
use eframe::egui::{self, Key, Modifiers};
use egui_kittest::kittest::Queryable;

/// Makes `edit` in the editor, then checks undo and redo of it as one step.
fn undo_restores(h: &mut Editor, what: &str, edit: impl FnOnce(&mut Editor)) {
    h.run();
    let scene_before = h.state().scene().clone();
    let before = h.state_mut().frame_image().unwrap();
    edit(h);
    h.run();
    let scene_after = h.state().scene().clone();
    let after = h.state_mut().frame_image().unwrap();
    assert!(
        scene_after != scene_before,
        "{what}: the edit changed nothing"
    );
    assert!(after != before, "{what}: the edit did not change the frame");
    assert!(h.state().doc.can_undo(), "{what}: nothing to undo");
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert!(
        *h.state().scene() == scene_before,
        "{what}: one undo did not restore the scene"
    );
    let undone = h.state_mut().frame_image().unwrap();
    assert!(
        undone == before,
        "{what}: the frame after the undo is not the frame before the edit ({:?} vs {:?}, {:.4} of \
         the pixels differ)",
        undone.dimensions(),
        before.dimensions(),
        common::fraction_differing(&undone, &before, 0.0)
    );
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.run();
    assert!(
        *h.state().scene() == scene_after,
        "{what}: redo did not bring the edit back"
    );
    assert!(
        h.state_mut().frame_image().unwrap() == after,
        "{what}: the frame after the redo is not the frame after the edit"
    );
    // And the top bar's buttons do the same.
    h.get_by_label("undo").click();
    h.run();
    assert!(
        *h.state().scene() == scene_before,
        "{what}: the undo button"
    );
}

/// Drags the pointer from `from` to `to` over several frames: one gesture.
fn drag(h: &mut Editor, from: egui::Pos2, to: egui::Pos2) {
    h.hover_at(from);
    h.run();
    h.drag_at(from);
    h.run();
    for k in 1..=4 {
        h.hover_at(from + (to - from) * (k as f32 / 4.0));
        h.run();
    }
    h.drop_at(to);
    h.run();
}

#[test]
fn undo_of_a_post_parameter_drag_is_one_step() {
    let mut h = harness(None);
    let width = h.state().scene().post[0].params.get("width").cloned();
    // The first node's (edges') parameters.
    h.get_all_by_label("parameters").next().unwrap().click();
    undo_restores(&mut h, "a parameter drag", |h| {
        let rect = h
            .get_by_role_and_label(egui::accesskit::Role::Slider, "Line width (px)")
            .rect();
        drag(h, rect.left_center() + egui::vec2(4.0, 0.0), rect.center());
    });
    // The drag was one step: one undo went all the way back (checked above); the value is back.
    assert_eq!(
        h.state().scene().post[0].params.get("width").cloned(),
        width
    );
}

#[test]
fn undo_of_a_light_edit() {
    let mut h = harness(None);
    h.get_by_label("Frame").click();
    h.run();
    h.get_by_label("Lights").click();
    undo_restores(&mut h, "removing a light", |h| {
        let removes: Vec<_> = h.get_all_by_label("remove light").collect();
        removes[0].click();
    });
}

#[test]
fn undo_of_a_material_edit() {
    let mut h = harness(None);
    h.get_by_label("Frame").click();
    h.run();
    h.get_by_label("Materials").click();
    h.run();
    // The castle's material, which fills the default view.
    let material = {
        let scene = h.state().scene();
        let castle = scene.objects.iter().find(|o| o.name == "castle").unwrap();
        castle.material.clone()
    };
    h.get_by_label(&material).click();
    h.run();
    // Once on and off first, so the panel has grown to the width the rim's sliders need and the
    // viewport keeps one size through the test.
    let rim = format!("rim light on {material}");
    h.get_by_label(&rim).click();
    h.run();
    h.get_by_label(&rim).click();
    h.run();
    undo_restores(&mut h, "a material's rim light", |h| {
        h.get_by_label(&rim).click();
    });
}

#[test]
fn undo_of_an_object_edit() {
    let mut h = harness(None);
    h.get_by_label("Frame").click();
    h.run();
    h.get_by_label("Objects").click();
    undo_restores(&mut h, "hiding the castle", |h| {
        h.get_by_label("castle").click();
    });
}

#[test]
fn undo_of_a_chain_edit() {
    let mut h = harness(None);
    undo_restores(&mut h, "enabling posterize", |h| {
        h.get_by_label("posterize").click();
    });
}

#[test]
fn undo_of_a_brush_stroke_is_one_step() {
    let mut h = harness(None);
    h.get_by_label("Ramp painter").click();
    h.run();
    undo_restores(&mut h, "a brush stroke", |h| {
        let rect = h.get_by_label("ramp canvas").rect();
        drag(h, rect.left_center() + egui::vec2(8.0, 0.0), rect.center());
    });
    undo_restores(&mut h, "a preset", |h| {
        h.get_by_label("3 bands").click();
    });
}

/// Saving (Ctrl+S) is no edit from outside: the history stays and the edit before it undoes.
#[test]
fn undo_survives_a_save() {
    let dir = common::temp("undo", "save");
    toonbox::document::scaffold::init(&dir, true).unwrap();
    let mut h = harness(Some(dir.join("scenes/islands.ron")));
    h.run();
    let before = h.state().scene().post.clone();
    h.get_by_label("posterize").click();
    h.run();
    assert!(
        h.state().scene().post != before,
        "the toggle changed nothing"
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run();
    // Let the watcher report the save.
    for _ in 0..20 {
        std::thread::sleep(std::time::Duration::from_millis(25));
        h.run();
    }
    assert!(!h.state().doc.is_dirty(), "Ctrl+S did not save");
    assert!(h.state().doc.can_undo(), "nothing to undo after the save");
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(h.state().scene().post, before, "the save ended the history");
    std::fs::remove_dir_all(&dir).ok();
}
