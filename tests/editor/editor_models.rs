//! Bringing one's own model into the editor (egui_kittest on the real editor): files dropped on the
//! window are copied into the project and added as objects; "Add model…", the transform fields,
//! duplicate and remove act on the scene; "Save as project…" writes a project that renders the
//! same image as the model it came from.

use crate::common;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use common::editor::harness;
use eframe::egui::{self, Key};
use egui_kittest::kittest::Queryable;
use toonbox::app::dialogs::NoDialogs;
use toonbox::document::{Document, SceneSource};

fn project(name: &str) -> PathBuf {
    let dir = common::temp("editor-models", name);
    toonbox::document::scaffold::init(&dir, true).unwrap();
    dir
}

fn sample(name: &str) -> PathBuf {
    common::root().join("tests/models/gltf").join(name)
}

/// A file dropped on the window, as the windowing layer hands it to egui.
#[derive(Debug)]
struct Dropped(PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn dropped_models_are_copied_into_the_project_and_added_as_objects() {
    let dir = project("drop");
    let mut h = harness(Some(dir.join("scenes/islands.ron")));
    let before = h.state().doc.scene().objects.len();
    for file in [
        sample("BoxTextured.gltf"),
        common::root().join("tests/models/suzanne.obj"),
    ] {
        h.input_mut().dropped_files.push(Arc::new(Dropped(file)));
        h.run_steps(4);
    }
    let scene = h.state().doc.scene().clone();
    assert_eq!(
        scene.objects.len(),
        before + 2,
        "two models dropped, two objects added"
    );
    let copied = dir.join("assets/meshes/BoxTextured/BoxTextured.gltf");
    assert!(copied.is_file(), "{} was not copied", copied.display());
    assert!(dir.join("assets/meshes/suzanne/suzanne.obj").is_file());
    let boxed = scene
        .objects
        .iter()
        .find(|o| o.mesh.contains("BoxTextured"))
        .expect("the box");
    assert_eq!(
        boxed.mesh,
        "assets/meshes/BoxTextured/BoxTextured.gltf#meshes[0].primitives[0]"
    );
    // Loaded from the copy (24 vertices), not a placeholder cube; its texture too.
    let mesh = &h.state().doc.assets().meshes[&boxed.mesh];
    assert_eq!(mesh.vertices.len(), 24);
    let warnings = &h.state().doc.assets().warnings;
    let about_the_box: Vec<_> = warnings
        .iter()
        .filter(|w| w.path.contains("BoxTextured"))
        .collect();
    assert!(about_the_box.is_empty(), "{about_the_box:?}");
    // Dropped again: a second copy beside the first, the first never overwritten.
    h.input_mut()
        .dropped_files
        .push(Arc::new(Dropped(sample("BoxTextured.gltf"))));
    h.run_steps(4);
    assert!(
        dir.join("assets/meshes/BoxTextured-2/BoxTextured.gltf")
            .is_file()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Focuses the button `label` and presses Enter on it.
fn press(h: &mut common::editor::Editor, label: &str) {
    h.get_by_label(label).focus();
    h.run_steps(2);
    h.key_press(Key::Enter);
    h.run_steps(4);
}

#[test]
fn add_transform_duplicate_and_remove_objects_from_the_panel() {
    let dir = project("panel");
    let mut h = harness(Some(dir.join("scenes/islands.ron")));
    h.state_mut().dialogs = Box::new(NoDialogs {
        model: Some(sample("Box.gltf")),
        ..Default::default()
    });
    let before = h.state().doc.scene().objects.len();
    h.get_by_label("Objects").click();
    h.run_steps(4);
    h.get_by_label("Add model…").click();
    h.run_steps(4);
    let scene = h.state().doc.scene().clone();
    assert_eq!(scene.objects.len(), before + 1);
    let added = scene.objects.len() - 1;
    assert_eq!(
        h.state().panels.scene.selected,
        Some(added),
        "the added object is selected"
    );
    // Its transform fields: the x position's field, focused, steps up with the arrow key.
    h.get_all_by_label("position")
        .next()
        .expect("the position fields")
        .focus();
    h.run_steps(2);
    for _ in 0..4 {
        h.key_press(Key::ArrowUp);
        h.run_steps(1);
    }
    h.run_steps(3);
    let x = h.state().doc.scene().objects[added].position.x;
    assert!(x > 0.01, "position x is {x} after stepping it up");
    // The panel's last rows may be scrolled out of view: the buttons are pressed from the keyboard.
    press(&mut h, "duplicate object");
    let scene = h.state().doc.scene().clone();
    assert_eq!(scene.objects.len(), before + 2);
    assert_eq!(scene.objects[added + 1].mesh, scene.objects[added].mesh);
    assert_ne!(scene.objects[added + 1].name, scene.objects[added].name);
    press(&mut h, "remove object");
    assert_eq!(h.state().doc.scene().objects.len(), before + 1);
    // F frames the selection: the camera now looks at the selected object.
    h.get_all_by_label("edit")
        .nth(added)
        .expect("the object's edit toggle")
        .focus();
    h.run_steps(2);
    h.key_press(Key::Enter);
    h.run_steps(4);
    assert_eq!(h.state().panels.scene.selected, Some(added));
    h.key_press(Key::F);
    h.run_steps(4);
    let camera = h.state().editor_camera();
    let target = h.state().doc.scene().objects[added].position;
    assert!(
        camera.target.distance(target) < 1.0,
        "the camera looks at {:?}, the object is at {target:?}",
        camera.target
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn save_as_project_writes_a_project_that_renders_the_same_image() {
    let dir = common::temp("editor-models", "save-as");
    let model_dir = dir.join("model");
    std::fs::create_dir_all(&model_dir).unwrap();
    std::fs::copy(
        sample("BoxTextured.gltf"),
        model_dir.join("BoxTextured.gltf"),
    )
    .unwrap();
    let new_project = dir.join("new project");
    let mut h = harness(Some(model_dir.join("BoxTextured.gltf")));
    h.state_mut().dialogs = Box::new(NoDialogs {
        folder: Some(new_project.clone()),
        ..Default::default()
    });
    h.get_by_label("Objects").click();
    h.run_steps(4);
    h.get_by_label("Save as project…").click();
    h.run_steps(4);
    let scene_file = new_project.join("scenes/BoxTextured.ron");
    assert!(scene_file.is_file(), "no {}", scene_file.display());
    assert_eq!(
        h.state().doc.scene_file(),
        Some(scene_file.as_path()),
        "the editor opened it"
    );
    drop(h);
    // The new project against the model, from the same camera.
    let saved = Document::open(&SceneSource {
        scene: Some(scene_file),
        ..Default::default()
    })
    .expect("the saved project opens");
    assert!(
        saved.assets().warnings.is_empty(),
        "{:?}",
        saved.assets().warnings
    );
    let model = Document::open(&SceneSource {
        mesh: Some(model_dir.join("BoxTextured.gltf")),
        ..Default::default()
    })
    .unwrap();
    let camera = saved.scene().cameras[0].clone();
    let render = |doc: &Document| {
        let mut r = common::fresh_renderer(doc, (320, 192), [0.0; 3]);
        r.render_rgba(&camera).expect("render")
    };
    let diff = common::difference(&render(&saved), &render(&model));
    assert!(
        diff.max < 0.02,
        "the saved project renders differently: max {}",
        diff.max
    );
    let _ = std::fs::remove_dir_all(&dir);
}
