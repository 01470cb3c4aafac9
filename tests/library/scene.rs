//! Scene files: the built-in ones parse; broken ones fail with the exact position and what was
//! expected; missing assets load as placeholders with a warning naming the path; paths outside the
//! project are refused.

use toonbox::document::{Document, SceneSource};
use toonbox::scene::{Scene, SceneError};

const BUILTIN: &str = include_str!("../../scenes/islands.ron");

#[test]
fn builtin_scenes_parse_and_reference_what_they_use() {
    let scene = Scene::parse(BUILTIN, "scenes/islands.ron").expect("islands.ron parses");
    assert!(scene.cameras.len() >= 2);
    assert_eq!(scene.lights.directional.len(), 1);
    assert_eq!(scene.lights.point.len(), 1);
    assert_eq!(scene.lights.spot.len(), 1);
    assert!(scene.objects.iter().any(|o| o.name == "castle"));
    assert!(scene.materials["brick"].normal_map.is_some());
    assert!(scene.sky.is_some());
    Scene::parse(include_str!("../../scenes/banding.ron"), "banding.ron")
        .expect("banding.ron parses");
}

#[test]
fn scene_round_trips_through_ron() {
    let scene = Scene::builtin();
    let again = Scene::parse(&scene.to_ron(), "again.ron").expect("re-parse");
    assert_eq!(scene, again);
}

fn syntax_error(text: &str) -> (usize, usize, String) {
    match Scene::parse(text, "bad.ron") {
        Err(SceneError::Syntax {
            line,
            column,
            message,
            path,
        }) => {
            assert_eq!(path, "bad.ron");
            (line, column, message)
        }
        other => panic!("expected a syntax error, got {other:?}"),
    }
}

#[test]
fn malformed_scene_reports_line_column_and_what_was_expected() {
    // A missing comma between two fields on line 3.
    let text = "Scene(\n    cameras: [],\n    lights: Lights(ambient: Ambient(color: (1.0, 1.0, 1.0)) intensity: 1.0)),\n)";
    let (line, column, message) = syntax_error(text);
    assert_eq!((line, column), (3, 61), "{message}");
    assert!(message.contains("Expected"), "{message}");

    // A number where a string belongs.
    let text = BUILTIN.replacen("Camera(name: \"main\"", "Camera(name: 42", 1);
    let line_of_camera = BUILTIN
        .lines()
        .position(|l| l.contains("Camera(name: \"main\""))
        .unwrap()
        + 1;
    let (line, column, message) = syntax_error(&text);
    assert_eq!(line, line_of_camera, "{message}");
    assert_eq!(column, 22, "{message}"); // 8 spaces + `Camera(name: ` = 21 characters
    assert!(message.to_lowercase().contains("string"), "{message}");

    // An unknown field names the fields that are expected.
    let text = BUILTIN.replacen("fov_y_deg: 45.0", "fov: 45.0", 1);
    let (_, _, message) = syntax_error(&text);
    assert!(
        message.contains("fov") && message.contains("fov_y_deg"),
        "{message}"
    );

    // Truncated file.
    let (line, _, message) = syntax_error(&BUILTIN[..BUILTIN.len() / 2]);
    assert!(line > 1, "{message}");
}

#[test]
fn dangling_references_are_named() {
    let text = BUILTIN.replacen("material: \"brick\"", "material: \"marble\"", 1);
    let err = Scene::parse(&text, "s.ron").unwrap_err().to_string();
    assert!(
        err.contains("\"castle\"") && err.contains("\"marble\""),
        "{err}"
    );
    let text = BUILTIN.replacen("ramp: \"sea\"", "ramp: \"waves\"", 1);
    let err = Scene::parse(&text, "s.ron").unwrap_err().to_string();
    assert!(err.contains("\"waves\"") && err.contains("toon3"), "{err}");
    let text = BUILTIN.replacen("near: 0.5, far: 300.0", "near: 5.0, far: 1.0", 1);
    let err = Scene::parse(&text, "s.ron").unwrap_err().to_string();
    assert!(err.contains("near < far"), "{err}");
}

fn temp_project(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("toonbox-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("shaders")).unwrap();
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    dir
}

#[test]
fn missing_assets_become_placeholders_with_warnings_naming_the_path() {
    let dir = temp_project("missing");
    let text = BUILTIN
        .replace(
            "assets/meshes/castle.obj",
            "assets/meshes/no_such_castle.obj",
        )
        .replace(
            "assets/textures/brick_albedo.png",
            "assets/textures/gone.png",
        );
    std::fs::write(dir.join("scenes/s.ron"), &text).unwrap();
    let loaded = Document::open(&SceneSource {
        scene: Some(dir.join("scenes/s.ron")),
        ..Default::default()
    })
    .expect("loads anyway");
    let warnings: String = loaded
        .assets()
        .warnings
        .iter()
        .map(|d| d.render())
        .collect();
    assert!(
        warnings.contains("assets/meshes/no_such_castle.obj") && warnings.contains("unit cube"),
        "{warnings}"
    );
    assert!(
        warnings.contains("assets/textures/gone.png") && warnings.contains("checker"),
        "{warnings}"
    );
    // The placeholder cube: 12 triangles.
    assert_eq!(
        loaded.assets().meshes["assets/meshes/no_such_castle.obj"]
            .indices
            .len(),
        36
    );
    // Everything the project lacks comes from the built-in copy.
    assert!(
        loaded.assets().meshes["assets/meshes/sea.obj"]
            .indices
            .len()
            > 36
    );
}

#[test]
fn unreadable_image_is_a_placeholder_too() {
    let dir = temp_project("broken-image");
    std::fs::create_dir_all(dir.join("assets/textures")).unwrap();
    std::fs::write(
        dir.join("assets/textures/brick_albedo.png"),
        b"\x89PNG but not really",
    )
    .unwrap();
    std::fs::write(dir.join("scenes/s.ron"), BUILTIN).unwrap();
    let loaded = Document::open(&SceneSource {
        scene: Some(dir.join("scenes/s.ron")),
        ..Default::default()
    })
    .unwrap();
    let warnings: String = loaded
        .assets()
        .warnings
        .iter()
        .map(|d| d.render())
        .collect();
    assert!(
        warnings.contains("--> assets/textures/brick_albedo.png")
            && warnings.contains("not a readable image"),
        "{warnings}"
    );
}

#[test]
fn scene_paths_outside_the_project_are_refused_unless_allowed() {
    let dir = temp_project("outside");
    let secret = dir
        .parent()
        .unwrap()
        .join(format!("toonbox-secret-{}.obj", std::process::id()));
    std::fs::write(&secret, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let rel = format!("../{}", secret.file_name().unwrap().to_string_lossy());
    let text = BUILTIN.replace("assets/meshes/castle.obj", &rel);
    std::fs::write(dir.join("scenes/s.ron"), &text).unwrap();
    let source = SceneSource {
        scene: Some(dir.join("scenes/s.ron")),
        ..Default::default()
    };
    let loaded = Document::open(&source).unwrap();
    let warnings: String = loaded
        .assets()
        .warnings
        .iter()
        .map(|d| d.render())
        .collect();
    assert!(
        warnings.contains(&rel) && warnings.contains("outside the project"),
        "{warnings}"
    );
    assert_eq!(
        loaded.assets().meshes[&rel].indices.len(),
        36,
        "refused mesh must be the placeholder"
    );

    let allowed = Document::open(&SceneSource {
        allow_outside: true,
        ..source
    })
    .unwrap();
    assert_eq!(
        allowed.assets().meshes[&rel].indices.len(),
        3,
        "allowed: the real file"
    );
}

#[test]
fn a_broken_mesh_is_a_placeholder_with_its_line() {
    let dir = temp_project("broken-mesh");
    std::fs::create_dir_all(dir.join("assets/meshes")).unwrap();
    std::fs::write(
        dir.join("assets/meshes/castle.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(dir.join("scenes/s.ron"), BUILTIN).unwrap();
    let loaded = Document::open(&SceneSource {
        scene: Some(dir.join("scenes/s.ron")),
        ..Default::default()
    })
    .unwrap();
    let d = loaded
        .assets()
        .warnings
        .iter()
        .find(|d| d.path == "assets/meshes/castle.obj")
        .expect("a diagnostic on the mesh");
    assert_eq!(d.line, 3, "{d}");
    assert!(
        d.message.contains("not a finite number") && d.render().contains("unit cube"),
        "{d}"
    );
    assert_eq!(
        loaded.assets().meshes["assets/meshes/castle.obj"]
            .indices
            .len(),
        36
    );
}
