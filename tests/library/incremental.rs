//! Frames that cost only what changed: a repaint with nothing changed submits nothing, a parameter
//! edit re-runs only the chain from its node and builds nothing, a ramp stroke rebuilds no pipeline
//! and no scene, and after each kind of change the incremental frame equals, byte for byte, the same
//! frame rendered from scratch by a fresh renderer. The tests of this file run one at a time: they
//! count the GPU objects created on the shared device.

use crate::common;

use image::RgbaImage;
use toonbox::changes::Changes;
use toonbox::document::{ChainEdit, Document, SceneSource};
use toonbox::param::ParamValue;
use toonbox::render::{Created, Renderer, View};
use toonbox::scene::Camera;

const SIZE: (u32, u32) = (96, 64);

struct Session {
    doc: Document,
    renderer: Renderer,
    camera: Camera,
    gpu: &'static toonbox::render::Gpu,
    _serial: std::sync::MutexGuard<'static, ()>,
}

fn session() -> Session {
    let (serial, gpu) = common::counting_gpu();
    let doc = Document::open(&SceneSource::default()).unwrap();
    let renderer = Renderer::new(gpu, doc.inputs(), SIZE.0, SIZE.1);
    let camera = doc.scene().camera(Some("castle")).unwrap().clone();
    let mut s = Session {
        doc,
        renderer,
        camera,
        gpu,
        _serial: serial,
    };
    s.frame();
    s
}

impl Session {
    /// One editor frame: the document's changes applied, then the frame rendered and read back.
    fn frame(&mut self) -> RgbaImage {
        self.step();
        self.renderer.render_rgba(&self.camera).unwrap()
    }

    /// The frame without its readback: what GPU objects it created.
    fn step(&mut self) -> Created {
        let before = self.renderer.created();
        let changes = self.doc.poll();
        self.renderer.apply(&changes, self.doc.inputs());
        self.renderer.render(&self.camera);
        self.renderer.created() - before
    }

    /// The same frame from a renderer built now, from scratch.
    fn rendered_from_scratch(&self) -> RgbaImage {
        let mut fresh = Renderer::new(self.gpu, self.doc.inputs(), SIZE.0, SIZE.1);
        fresh.settings = self.renderer.settings;
        fresh.time = self.renderer.time;
        fresh.solo = self.renderer.solo;
        fresh.render_rgba(&self.camera).unwrap()
    }

    fn assert_as_from_scratch(&self, image: &RgbaImage, after: &str) {
        assert!(
            *image == self.rendered_from_scratch(),
            "after {after}, the incremental frame differs from one rendered from scratch"
        );
    }

    fn set_param(&mut self, node: usize, name: &str, value: f32) {
        assert!(self.doc.edit_chain(ChainEdit::SetParam {
            node,
            name: name.into(),
            value: ParamValue::F32(value),
        }));
    }
}

#[test]
fn a_repaint_with_nothing_changed_submits_nothing() {
    let mut s = session();
    let before = s.frame();
    let submitted = s.renderer.submissions;
    for _ in 0..5 {
        assert_eq!(
            s.step(),
            Created::default(),
            "an unchanged frame created GPU objects"
        );
        assert!(s.frame() == before);
    }
    assert_eq!(
        s.renderer.submissions, submitted,
        "an unchanged frame was submitted"
    );
}

#[test]
fn a_parameter_edit_reruns_only_the_chain_from_its_node_and_builds_nothing() {
    let mut s = session();
    // The default chain runs edges, color_adjust, cross_aa: color_adjust (node 1) is the second of three.
    let shaders: Vec<String> = s
        .doc
        .scene()
        .post
        .iter()
        .map(|p| p.shader.clone())
        .collect();
    assert!(shaders[1].ends_with("color_adjust.wgsl"), "{shaders:?}");
    let enabled_from_1 = s.doc.scene().post[1..].iter().filter(|p| p.enabled).count();
    let (builds, buffers, drawn) = (
        s.renderer.post.builds,
        s.renderer.post.buffers,
        s.renderer.post.passes_drawn,
    );
    let (submitted, scenes) = (s.renderer.submissions, s.renderer.scene_builds);
    s.set_param(1, "brightness", 0.3);
    let created = s.step();
    assert_eq!(
        created,
        Created::default(),
        "a parameter edit created a buffer, bind group or pipeline"
    );
    let image = s.frame();
    assert_eq!(
        (s.renderer.post.builds, s.renderer.post.buffers),
        (builds, buffers),
        "a parameter edit built a pipeline or a buffer"
    );
    assert_eq!(
        s.renderer.post.passes_drawn - drawn,
        enabled_from_1,
        "only the passes from node 1 on run again"
    );
    // The step drew, the frame's render_rgba found nothing more to do.
    assert_eq!(s.renderer.submissions, submitted + 1);
    assert_eq!(s.renderer.scene_builds, scenes);
    s.assert_as_from_scratch(&image, "a parameter edit");
    // A second tick on the same node still reads the cached output of the node before it.
    s.set_param(1, "brightness", -0.2);
    let image = s.frame();
    s.assert_as_from_scratch(&image, "a second parameter edit");
}

#[test]
fn chain_edits_match_a_frame_from_scratch() {
    let mut s = session();
    assert!(s.doc.edit_chain(ChainEdit::Toggle(0)));
    let image = s.frame();
    s.assert_as_from_scratch(&image, "disabling the first pass");
    assert!(s.doc.edit_chain(ChainEdit::Move { from: 2, to: 0 }));
    let image = s.frame();
    s.assert_as_from_scratch(&image, "moving a pass");
    s.renderer.solo = Some(1);
    let image = s.frame();
    s.assert_as_from_scratch(&image, "soloing a pass");
}

#[test]
fn a_ramp_stroke_rebuilds_no_pipeline_and_no_scene() {
    let mut s = session();
    let (builds, compiles, scenes) = (
        s.renderer.post.builds,
        s.renderer.compiles_started(),
        s.renderer.scene_builds,
    );
    let what = Changes {
        ramps: true,
        ..Default::default()
    };
    let before = s.frame();
    assert!(s.doc.edit(what, |scene| {
        // The ramp the castle's material shades with (the castle fills this camera's view).
        let castle = scene.objects.iter().find(|o| o.name == "castle").unwrap();
        let name = scene.materials[&castle.material].ramp.clone();
        let ramp = scene.ramps.get_mut(&name).unwrap();
        for stop in &mut ramp.stops {
            stop.value = [1.0, 0.2, 0.2];
        }
        true
    }));
    let created = s.step();
    assert_eq!(
        (created.pipelines, created.bind_groups, created.buffers),
        (0, 0, 0),
        "a ramp stroke created a pipeline, bind group or buffer"
    );
    let image = s.frame();
    assert!(image != before, "the stroke changed nothing");
    assert_eq!(
        (
            s.renderer.post.builds,
            s.renderer.compiles_started(),
            s.renderer.scene_builds
        ),
        (builds, compiles, scenes),
        "a ramp stroke rebuilt a pipeline or the scene"
    );
    s.assert_as_from_scratch(&image, "a ramp stroke");
}

#[test]
fn camera_time_and_view_changes_match_a_frame_from_scratch() {
    let mut s = session();
    s.camera.eye += glam::Vec3::new(0.5, 0.2, 0.0);
    assert_eq!(
        s.step(),
        Created::default(),
        "a camera move created GPU objects"
    );
    let image = s.frame();
    s.assert_as_from_scratch(&image, "moving the camera");
    s.renderer.time = 1.25;
    assert_eq!(
        s.step(),
        Created::default(),
        "a time step created GPU objects"
    );
    let image = s.frame();
    s.assert_as_from_scratch(&image, "a time step");
    s.renderer.settings.view = View::Edges;
    let image = s.frame();
    s.assert_as_from_scratch(&image, "switching to the edges view");
    s.set_param(0, "width", 3.0);
    let image = s.frame();
    s.assert_as_from_scratch(&image, "a parameter edit in the edges view");
    s.renderer.settings.view = View::Final;
    let image = s.frame();
    s.assert_as_from_scratch(&image, "switching back to the final view");
}

#[test]
fn a_toggle_reruns_the_chain_from_that_node_and_nothing_else() {
    let mut s = session();
    let drawn = s.renderer.post.passes_drawn;
    let scenes = s.renderer.scene_builds;
    // The anti-aliasing is node 2 of the default chain, the last enabled one.
    assert!(s.doc.scene().post[2].shader.ends_with("cross_aa.wgsl"));
    assert!(s.doc.edit_chain(ChainEdit::Toggle(2)));
    let image = s.frame();
    assert_eq!(
        s.renderer.post.passes_drawn - drawn,
        0,
        "disabling the last pass re-runs nothing before it"
    );
    s.assert_as_from_scratch(&image, "disabling the last pass");
    let drawn = s.renderer.post.passes_drawn;
    assert!(s.doc.edit_chain(ChainEdit::Toggle(2)));
    let image = s.frame();
    assert_eq!(
        s.renderer.post.passes_drawn - drawn,
        1,
        "enabling the last pass again runs it alone"
    );
    assert_eq!(
        s.renderer.scene_builds, scenes,
        "a toggle rebuilt the scene"
    );
    s.assert_as_from_scratch(&image, "enabling it again");
}

/// Editor frames' `apply` until the watcher's report of a save of `shader` has rebuilt its pass.
fn reload(doc: &mut Document, renderer: &mut Renderer, shader: &str) {
    let waited = std::time::Instant::now();
    loop {
        let changes = doc.poll();
        let applied = renderer.apply(&changes, doc.inputs());
        if applied.rebuilt.iter().any(|p| p == shader) {
            return;
        }
        assert!(
            waited.elapsed() < std::time::Duration::from_secs(10),
            "no reload of {shader}: {:?}",
            renderer.diagnostics()
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// Saving a post shader (`edges.wgsl`, through the real watcher) rebuilds its pipeline and
/// re-runs the chain from its node: no scene pass, one pipeline, no buffer or bind group, and the
/// frame a renderer built from scratch draws.
#[test]
fn a_post_shader_save_costs_only_its_chain() {
    let (_serial, gpu) = common::counting_gpu();
    let dir = common::temp("incremental", "post-save");
    toonbox::document::scaffold::init(&dir, true).unwrap();
    let mut doc = Document::open(&SceneSource {
        scene: Some(dir.join("scenes/islands.ron")),
        ..Default::default()
    })
    .unwrap();
    doc.watch(|| {}).unwrap();
    let mut renderer = Renderer::new(gpu, doc.inputs(), SIZE.0, SIZE.1);
    let camera = doc.scene().camera(Some("castle")).unwrap().clone();
    let before = renderer.render_rgba(&camera).unwrap();
    let edges = dir.join("shaders/post/edges.wgsl");
    let line = "return vec4<f32>(mix(color.rgb, line_color, e), max(color.a, e));";
    let text = std::fs::read_to_string(&edges).unwrap();
    assert!(text.contains(line), "edges.wgsl has no `{line}`");
    let pale = "return vec4<f32>(mix(color.rgb, vec3<f32>(1.0, 0.0, 1.0), e), max(color.a, e));";
    let (scene_frames, builds, buffers) = (
        renderer.scene_frames,
        renderer.post.builds,
        renderer.post.buffers,
    );
    let created_before = renderer.created();
    std::fs::write(&edges, text.replacen(line, pale, 1)).unwrap();
    reload(&mut doc, &mut renderer, "shaders/post/edges.wgsl");
    renderer.render(&camera);
    let created = renderer.created() - created_before;
    assert_eq!(
        renderer.scene_frames, scene_frames,
        "saving a post shader drew the scene pass"
    );
    assert_eq!(
        (created.pipelines, created.buffers, created.bind_groups),
        (1, 0, 0),
        "saving edges.wgsl created more than its one pipeline"
    );
    assert_eq!(
        (renderer.post.builds, renderer.post.buffers),
        (builds + 1, buffers)
    );
    let image = renderer.render_rgba(&camera).unwrap();
    assert!(image != before, "the saved shader changed nothing");
    let mut fresh = Renderer::new(gpu, doc.inputs(), SIZE.0, SIZE.1);
    assert!(
        fresh.render_rgba(&camera).unwrap() == image,
        "the frame after the save differs from one rendered from scratch"
    );
    // A scene-side shader still redraws the scene.
    let toon = dir.join("shaders/scene/toon.wgsl");
    let toon_text = std::fs::read_to_string(&toon).unwrap();
    std::fs::write(&toon, format!("{toon_text}\n// saved again\n")).unwrap();
    reload(&mut doc, &mut renderer, "shaders/scene/toon.wgsl");
    let frames = renderer.scene_frames;
    renderer.render(&camera);
    assert_eq!(
        renderer.scene_frames,
        frames + 1,
        "saving toon.wgsl did not redraw the scene"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Enabling, disabling or moving a node creates no buffer or bind group for the others: at most
/// the one input binding of a node that now reads a ping-pong target no node read before.
#[test]
fn chain_edits_create_nothing_for_untouched_nodes() {
    let mut s = session();
    for (edit, what, bindings) in [
        (ChainEdit::Toggle(3), "enabling a node", 1),
        (ChainEdit::Toggle(3), "disabling it again", 0),
        (ChainEdit::Move { from: 0, to: 1 }, "moving a node", 0),
        (ChainEdit::Toggle(3), "enabling it again", 0),
    ] {
        assert!(s.doc.edit_chain(edit), "{what}");
        let created = s.step();
        assert_eq!(
            (created.buffers, created.pipelines),
            (0, 0),
            "{what} created a buffer or pipeline"
        );
        assert!(
            created.bind_groups <= bindings,
            "{what} created {} bind groups",
            created.bind_groups
        );
        let image = s.renderer.render_rgba(&s.camera).unwrap();
        s.assert_as_from_scratch(&image, what);
    }
}
