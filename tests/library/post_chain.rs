//! The post chain: order matters and is undone by swapping back, disabled passes are skipped, a
//! broken pass is bypassed with its diagnostic published, chain edits rebuild no pipelines, and
//! golden images of the default chain and the edges view.

use crate::common;

use common::{assert_golden, gpu};
use image::RgbaImage;
use toonbox::changes::Changes;
use toonbox::document::{ChainEdit, Document};
use toonbox::render::{Renderer, View};
use toonbox::scene::{ParamValue, PostPass, Project, Scene, assets};

const SIZE: (u32, u32) = (320, 192);

fn pass(shader: &str, enabled: bool, params: &[(&str, ParamValue)]) -> PostPass {
    PostPass {
        shader: format!("shaders/post/{shader}.wgsl"),
        enabled,
        params: params
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect(),
    }
}

struct Setup {
    doc: Document,
    renderer: Renderer,
}

/// The built-in scene in `project` (whose `shaders/post/` may hold more passes).
fn setup(project: Project) -> Setup {
    let scene = Scene::builtin();
    let assets = assets::load(&scene, &project);
    let doc = Document::new(scene, project, assets);
    let renderer = Renderer::new(gpu(), doc.inputs(), SIZE.0, SIZE.1);
    Setup { doc, renderer }
}

impl Setup {
    /// Hands the document's changes to the renderer.
    fn sync(&mut self) {
        let changes = self.doc.poll();
        self.renderer.apply(&changes, self.doc.inputs());
    }

    fn camera(&self, name: &str) -> toonbox::scene::Camera {
        self.doc.scene().camera(Some(name)).unwrap().clone()
    }

    fn render_chain(&mut self, chain: Vec<PostPass>, camera: &str) -> RgbaImage {
        let what = Changes {
            chain: Some(0),
            ..Default::default()
        };
        self.doc.edit(what, |scene| {
            scene.post = chain;
            true
        });
        self.sync();
        let camera = self.camera(camera);
        self.renderer.render_rgba(&camera).unwrap()
    }
}

#[test]
fn default_chain_and_edges_view_goldens() {
    let mut s = setup(Project::builtin());
    assert!(
        s.renderer.diagnostics().is_empty(),
        "{:?}",
        s.renderer.diagnostics()
    );
    let main = s.doc.scene().camera(None).unwrap().clone();
    let castle = s.camera("castle");
    assert_golden("islands_final", &s.renderer.render_rgba(&main).unwrap());
    assert_golden("castle_final", &s.renderer.render_rgba(&castle).unwrap());
    s.renderer.settings.view = View::Edges;
    let edges = s.renderer.render_rgba(&castle).unwrap();
    // Black-on-white outlines: mostly white, with a real share of dark line pixels.
    let dark = edges.pixels().filter(|p| p.0[0] < 100).count() as f32 / (SIZE.0 * SIZE.1) as f32;
    let white = edges
        .pixels()
        .filter(|p| p.0[..3] == [255, 255, 255])
        .count() as f32
        / (SIZE.0 * SIZE.1) as f32;
    assert!(
        dark > 0.02 && white > 0.6,
        "dark {dark:.3}, white {white:.3}"
    );
    assert_golden("castle_edges", &edges);
    assert_golden("islands_edges", &{
        s.renderer.settings.view = View::Edges;
        s.renderer.render_rgba(&main).unwrap()
    });
}

#[test]
fn reordering_changes_the_output_and_swapping_back_restores_it() {
    let mut s = setup(Project::builtin());
    let adjust = pass(
        "color_adjust",
        true,
        &[
            ("contrast", ParamValue::F32(1.6)),
            ("brightness", ParamValue::F32(0.1)),
        ],
    );
    let posterize = pass("posterize", true, &[("levels", ParamValue::F32(3.0))]);
    let a = s.render_chain(vec![adjust.clone(), posterize.clone()], "castle");
    let builds = s.renderer.post.builds;
    let b = s.render_chain(vec![posterize.clone(), adjust.clone()], "castle");
    assert_eq!(
        s.renderer.post.builds, builds,
        "reordering must not rebuild pipelines"
    );
    let changed = common::fraction_differing(&a, &b, 0.02);
    assert!(
        changed > 0.05,
        "reordering changed only {:.1}% of the pixels",
        changed * 100.0
    );
    let again = s.render_chain(vec![adjust, posterize], "castle");
    assert!(again == a, "swapping back must restore the image exactly");
}

#[test]
fn a_disabled_pass_is_skipped() {
    let mut s = setup(Project::builtin());
    let none = s.render_chain(vec![], "castle");
    let disabled = s.render_chain(
        vec![pass(
            "posterize",
            false,
            &[("levels", ParamValue::F32(2.0))],
        )],
        "castle",
    );
    assert!(none == disabled, "a disabled pass changed the image");
    let enabled = s.render_chain(
        vec![pass("posterize", true, &[("levels", ParamValue::F32(2.0))])],
        "castle",
    );
    assert!(
        common::fraction_differing(&none, &enabled, 0.02) > 0.1,
        "the enabled pass did nothing"
    );
}

#[test]
fn a_broken_pass_is_bypassed_and_its_diagnostic_published() {
    let dir = std::env::temp_dir().join(format!("toonbox-chain-broken-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("shaders/post")).unwrap();
    let broken = "#import toonbox::fullscreen::FullscreenVertex\n\n@fragment\nfn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {\n    return vec4<f32>(1.0, 0.0, 0.0, 1.0) *;\n}\n";
    std::fs::write(dir.join("shaders/post/broken.wgsl"), broken).unwrap();
    let mut s = setup(Project::at(&dir));
    let edges_only = s.render_chain(vec![pass("edges", true, &[])], "castle");
    let with_broken = s.render_chain(
        vec![pass("edges", true, &[]), pass("broken", true, &[])],
        "castle",
    );
    assert!(
        edges_only == with_broken,
        "the broken pass was not bypassed"
    );
    let diagnostics = s.renderer.diagnostics();
    let d = diagnostics
        .iter()
        .find(|d| d.path == "shaders/post/broken.wgsl")
        .expect("the broken pass's diagnostic");
    assert_eq!((d.line, d.column), (5, 43), "{d}");
}

#[test]
fn parameters_reach_the_shader_and_wrong_types_fall_back_with_a_warning() {
    let mut s = setup(Project::builtin());
    let two = s.render_chain(
        vec![pass("posterize", true, &[("levels", ParamValue::F32(2.0))])],
        "castle",
    );
    let eight = s.render_chain(
        vec![pass("posterize", true, &[("levels", ParamValue::F32(8.0))])],
        "castle",
    );
    assert!(
        common::fraction_differing(&two, &eight, 0.02) > 0.1,
        "the parameter had no effect"
    );
    let wrong = s.render_chain(
        vec![pass(
            "posterize",
            true,
            &[("levels", ParamValue::Vec2([1.0, 2.0]))],
        )],
        "castle",
    );
    assert!(
        s.renderer
            .diagnostics()
            .iter()
            .any(|d| d.message.contains("`levels`")),
        "no warning for the dropped value"
    );
    // Dropped: what would be written back is the default.
    assert_eq!(
        s.renderer.post.entries()[0].params["levels"],
        ParamValue::F32(5.0)
    );
    let default = s.render_chain(vec![pass("posterize", true, &[])], "castle");
    assert!(
        wrong == default,
        "a wrong-typed value must fall back to the default"
    );
}

#[test]
fn a_profiled_frame_shows_the_same_image() {
    let mut s = setup(Project::builtin());
    let camera = s.camera("castle");
    let plain = s.renderer.render_rgba(&camera).unwrap();
    let (_, times) = s.renderer.render_timed(&camera);
    assert!(
        times.scene > 0.0 && times.post.len() == s.doc.scene().post.len() + 1,
        "{times:?}"
    );
    let rgba = toonbox::render::readback::read_rgba8(&s.renderer.gpu, s.renderer.output_texture())
        .unwrap();
    let profiled = RgbaImage::from_raw(SIZE.0, SIZE.1, rgba).unwrap();
    assert!(profiled == plain, "profiling changed the image");
}

#[test]
fn a_parameter_edit_writes_its_buffer_and_builds_nothing() {
    let mut s = setup(Project::builtin());
    let posterize = |levels| pass("posterize", true, &[("levels", ParamValue::F32(levels))]);
    let two = s.render_chain(vec![posterize(2.0)], "castle");
    let (builds, buffers) = (s.renderer.post.builds, s.renderer.post.buffers);
    // The edit as the node list makes it.
    s.doc.edit_chain(ChainEdit::SetParam {
        node: 0,
        name: "levels".into(),
        value: ParamValue::F32(8.0),
    });
    s.sync();
    let camera = s.camera("castle");
    let edited = s.renderer.render_rgba(&camera).unwrap();
    assert_eq!(
        (s.renderer.post.builds, s.renderer.post.buffers),
        (builds, buffers),
        "a parameter edit created a pipeline or a buffer"
    );
    assert!(
        common::fraction_differing(&two, &edited, 0.02) > 0.1,
        "the edited value did not reach the shader"
    );
    // Byte for byte what a chain built with that value from the start draws.
    let from_scratch = s.render_chain(vec![posterize(8.0)], "castle");
    assert!(
        edited == from_scratch,
        "the edited frame differs from a fresh one"
    );
}
