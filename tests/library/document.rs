//! The document and the renderer's `apply`: `Document::poll` reports the right `Changes` for each
//! kind of edit on disk (a shader, an import, the scene file, a texture, a mesh, unchanged content)
//! and for edits through the editor's road (`edit_chain`); `Renderer::apply` rebuilds exactly the
//! passes made of a changed file, counted, and a parameter edit builds nothing.

use crate::common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use toonbox::changes::Changes;
use toonbox::document::{ChainEdit, Document, SceneSource};
use toonbox::param::ParamValue;
use toonbox::render::Renderer;

const WAIT: Duration = Duration::from_secs(10);
const TOON: &str = "shaders/scene/toon.wgsl";

/// A fresh project from `init`, after `prepare`, opened and watched.
fn project(name: &str, prepare: impl FnOnce(&Path)) -> (PathBuf, Document) {
    let dir = common::temp("document", name);
    toonbox::document::scaffold::init(&dir, true).unwrap();
    prepare(&dir);
    let mut doc = Document::open(&SceneSource {
        scene: Some(dir.join("scenes/islands.ron")),
        ..Default::default()
    })
    .unwrap();
    doc.watch(|| {}).unwrap();
    (dir, doc)
}

/// Polls until `done` accepts what arrived (all polls merged), or fails after `WAIT`.
fn poll_until(doc: &mut Document, what: &str, done: impl Fn(&Changes) -> bool) -> Changes {
    let start = Instant::now();
    let mut all = Changes::default();
    loop {
        all.merge(doc.poll());
        if done(&all) {
            return all;
        }
        assert!(
            start.elapsed() < WAIT,
            "{what}: only {all:?} after {WAIT:?}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn files(changes: &Changes) -> Vec<&str> {
    changes.files.iter().map(String::as_str).collect()
}

#[test]
fn poll_reports_a_shader_edit_as_that_file_alone() {
    let (dir, mut doc) = project("shader", |_| {});
    let text = std::fs::read_to_string(dir.join(TOON)).unwrap();
    std::fs::write(dir.join(TOON), text + "\n// edited\n").unwrap();
    let changes = poll_until(&mut doc, "toon edit", |c| !c.files.is_empty());
    assert_eq!(files(&changes), [TOON]);
    assert!(
        !changes.scene && !changes.assets && changes.chain.is_none(),
        "{changes:?}"
    );
}

#[test]
fn poll_reports_an_import_edit_as_the_import() {
    let (dir, mut doc) = project("import", |_| {});
    let frame = "shaders/common/frame.wgsl";
    let text = std::fs::read_to_string(dir.join(frame)).unwrap();
    std::fs::write(dir.join(frame), text + "\n// edited\n").unwrap();
    let changes = poll_until(&mut doc, "import edit", |c| !c.files.is_empty());
    assert_eq!(files(&changes), [frame]);
    assert!(!changes.scene && !changes.assets, "{changes:?}");
}

#[test]
fn poll_reports_a_scene_file_edit_as_a_new_scene_and_its_assets() {
    let (dir, mut doc) = project("scene", |_| {});
    let path = dir.join("scenes/islands.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(
        &path,
        text.replacen("material: \"brick\"", "material: \"grass\"", 1),
    )
    .unwrap();
    let changes = poll_until(&mut doc, "scene edit", |c| c.scene);
    assert!(changes.assets, "{changes:?}");
    assert_eq!(files(&changes), ["scenes/islands.ron"]);
    let castle = doc.scene().objects.iter().find(|o| o.name == "castle");
    assert_eq!(castle.map(|o| o.material.as_str()), Some("grass"));
}

#[test]
fn poll_reports_texture_and_mesh_edits_as_assets() {
    let (dir, mut doc) = project("assets", |_| {});
    let texture = "assets/textures/brick_albedo.png";
    image::RgbaImage::from_pixel(8, 8, image::Rgba([0, 0, 255, 255]))
        .save(dir.join(texture))
        .unwrap();
    let changes = poll_until(&mut doc, "texture edit", |c| c.assets);
    assert!(!changes.scene, "{changes:?}");
    assert_eq!(files(&changes), [texture]);
    let mesh = "assets/meshes/castle.obj";
    let text = std::fs::read_to_string(dir.join(mesh)).unwrap();
    std::fs::write(dir.join(mesh), text + "\n# edited\n").unwrap();
    let changes = poll_until(&mut doc, "mesh edit", |c| c.assets);
    assert!(!changes.scene, "{changes:?}");
    assert_eq!(files(&changes), [mesh]);
}

#[test]
fn poll_drops_a_save_of_unchanged_content() {
    let (dir, mut doc) = project("unchanged", |_| {});
    // Unchanged means: the same as what toonbox read (building the renderer reads the shaders).
    let _renderer = Renderer::new(common::gpu(), doc.inputs(), 16, 16);
    let text = std::fs::read(dir.join(TOON)).unwrap();
    std::fs::write(dir.join(TOON), text).unwrap();
    let changes = poll_until(&mut doc, "unchanged save", |c| !c.unchanged.is_empty());
    assert!(!changes.any(), "{changes:?}");
    assert_eq!(changes.unchanged, [TOON]);
}

#[test]
fn edits_through_the_document_are_reported_once() {
    let (_, mut doc) = project("edits", |_| {});
    assert!(doc.edit_chain(ChainEdit::Toggle(0)));
    assert!(!doc.edit_chain(ChainEdit::Toggle(99)), "no node 99");
    let changes = doc.poll();
    assert!(
        changes.chain == Some(0) && changes.params.is_empty(),
        "{changes:?}"
    );
    assert!(doc.is_dirty());
    assert!(!doc.poll().any(), "reported twice");
    doc.edit_chain(ChainEdit::SetParam {
        node: 0,
        name: "width".into(),
        value: ParamValue::F32(0.5),
    });
    let changes = doc.poll();
    assert_eq!(changes.params, [(0, "width".to_string())]);
    assert!(changes.chain.is_none(), "{changes:?}");
}

/// A project where `tint.wgsl` is imported by the toon shader and by posterize, nothing else.
fn tinted(dir: &Path) {
    let tint = "#define_import_path toonbox::tint\n\nfn tint() -> vec3<f32> {\n    return vec3<f32>(1.0, 0.5, 0.0);\n}\n";
    std::fs::write(dir.join("shaders/common/tint.wgsl"), tint).unwrap();
    let import = |path: &str, anchor: &str, body: (&str, &str)| {
        let text = std::fs::read_to_string(dir.join(path)).unwrap();
        assert!(text.contains(anchor) && text.contains(body.0), "{path}");
        let text = text
            .replacen(anchor, &format!("{anchor}\n#import toonbox::tint::tint"), 1)
            .replacen(body.0, body.1, 1);
        std::fs::write(dir.join(path), text).unwrap();
    };
    import(
        TOON,
        "#import toonbox::frame::Frame",
        (
            toonbox::bench::TOON_COLOR_LINE,
            "out.color = vec4<f32>(color * tint(), 1.0);",
        ),
    );
    import(
        "shaders/post/posterize.wgsl",
        "#import toonbox::fullscreen::FullscreenVertex",
        (
            "let c = previous_here(in.clip.xy);",
            "let c = previous_here(in.clip.xy) * vec4<f32>(tint(), 1.0);",
        ),
    );
}

fn saved(files: &[&str]) -> Changes {
    Changes {
        files: files.iter().map(|f| f.to_string()).collect(),
        ..Default::default()
    }
}

#[test]
fn apply_rebuilds_exactly_the_passes_made_of_a_changed_file() {
    let (_, doc) = project("apply", tinted);
    let mut renderer = Renderer::new(common::gpu(), doc.inputs(), 32, 32);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    // The import: the two passes that import it, and nothing else.
    let started = renderer.compiles_started();
    let applied = renderer.apply(&saved(&["shaders/common/tint.wgsl"]), doc.inputs());
    assert_eq!(
        applied.rebuilt,
        [TOON, "shaders/post/posterize.wgsl"],
        "{applied:?}"
    );
    assert_eq!(renderer.compiles_started() - started, 2);
    // A post pass's own file: that pass alone.
    let started = renderer.compiles_started();
    let applied = renderer.apply(&saved(&["shaders/post/fxaa.wgsl"]), doc.inputs());
    assert_eq!(applied.rebuilt, ["shaders/post/fxaa.wgsl"]);
    assert_eq!(renderer.compiles_started() - started, 1);
    // An import every pass uses (the frame uniform): the scene and sky passes and every post pass
    // in the chain.
    let chain: Vec<String> = doc.scene().post.iter().map(|p| p.shader.clone()).collect();
    let started = renderer.compiles_started();
    let applied = renderer.apply(&saved(&["shaders/common/frame.wgsl"]), doc.inputs());
    let mut expected: Vec<String> = chain.clone();
    expected.extend([TOON.to_string(), "shaders/scene/sky.wgsl".to_string()]);
    expected.sort();
    let mut rebuilt = applied.rebuilt.clone();
    rebuilt.sort();
    assert_eq!(rebuilt, expected);
    assert_eq!(renderer.compiles_started() - started, chain.len() + 2);
    // A file no pass is made of: nothing.
    let started = renderer.compiles_started();
    let applied = renderer.apply(&saved(&["assets/ramps/notes.txt"]), doc.inputs());
    assert!(applied.rebuilt.is_empty() && renderer.compiles_started() == started);
}

#[test]
fn a_parameter_edit_through_the_document_creates_no_buffer_and_no_pipeline() {
    let (_, mut doc) = project("param", |_| {});
    let mut renderer = Renderer::new(common::gpu(), doc.inputs(), 64, 40);
    let camera = doc.scene().camera(Some("castle")).unwrap().clone();
    let before = renderer.render_rgba(&camera).unwrap();
    let (builds, buffers) = (renderer.post.builds, renderer.post.buffers);
    let started = renderer.compiles_started();
    // color_adjust is node 1 of the default chain.
    assert!(doc.scene().post[1].shader.ends_with("color_adjust.wgsl"));
    doc.edit_chain(ChainEdit::SetParam {
        node: 1,
        name: "brightness".into(),
        value: ParamValue::F32(0.4),
    });
    let changes = doc.poll();
    renderer.apply(&changes, doc.inputs());
    let after = renderer.render_rgba(&camera).unwrap();
    assert_eq!(
        (
            renderer.post.builds,
            renderer.post.buffers,
            renderer.compiles_started()
        ),
        (builds, buffers, started),
        "a parameter edit built something"
    );
    assert!(
        common::fraction_differing(&before, &after, 0.05) > 0.3,
        "the brighter value did not reach the shader"
    );
}

#[test]
fn the_code_editor_writes_through_the_document_only_inside_its_project() {
    let (dir, doc) = project("write-source", |_| {});
    let path = "shaders/post/posterize.wgsl";
    let text = "// edited in the code editor\n";
    let written = doc
        .write_source(path, text)
        .expect("a project file is written");
    assert_eq!(written, dir.join(path));
    assert_eq!(std::fs::read_to_string(&written).unwrap(), text);
    // A path that leads out of the project is refused, and nothing is written there.
    let outside = dir
        .parent()
        .unwrap()
        .join("toonbox-write-source-outside.wgsl");
    let _ = std::fs::remove_file(&outside);
    let err = doc
        .write_source("../toonbox-write-source-outside.wgsl", text)
        .expect_err("a path outside the project must be refused");
    assert!(err.contains("outside the project"), "{err}");
    assert!(!outside.exists(), "a file was written outside the project");
    // The built-in project is read-only.
    let builtin = Document::open(&SceneSource::default()).unwrap();
    let err = builtin
        .write_source(path, text)
        .expect_err("built-in is read-only");
    assert!(err.contains("read-only"), "{err}");
}
