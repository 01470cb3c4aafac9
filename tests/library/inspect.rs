//! The pixel inspector's probe against geometry worked out by hand: on the banding sphere (one
//! directional light, a three-band step ramp, white, no ambient or specular) each probed pixel's
//! N·L is the analytic one at its position, its band is the one the ramp's stops give, its diffuse
//! term is that band's value times the light and the albedo, and its lit colour is the pixel of
//! the `lit` view. A pixel on the sky probes nothing.

use crate::common;

use std::path::PathBuf;

use common::gpu;
use glam::Vec3;
use toonbox::document::{Document, SceneSource};
use toonbox::render::{Background, Renderer, View};

const SIZE: (u32, u32) = (320, 192);

/// One test at a time: they share the binary's device, whose creation counters one of them reads.
fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

fn sphere() -> Document {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/banding.ron");
    Document::open(&SceneSource {
        scene: Some(path),
        ..Default::default()
    })
    .unwrap()
}

/// sRGB encoding of a linear value, 0..255.
fn srgb_255(l: f32) -> f32 {
    255.0
        * if l <= 0.0031308 {
            l * 12.92
        } else {
            1.055 * l.powf(1.0 / 2.4) - 0.055
        }
}

#[test]
fn probed_terms_match_the_analytic_sphere_and_the_lit_image() {
    let _serial = one_at_a_time();
    let doc = sphere();
    let mut renderer = Renderer::new(gpu(), doc.inputs(), SIZE.0, SIZE.1);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    renderer.settings.background = Some(Background::Color([0.0; 3]));
    renderer.settings.view = View::Lit;
    let camera = doc.scene().camera(None).unwrap().clone();
    let lit = renderer.render_rgba(&camera).unwrap();
    let light = doc.scene().lights.directional[0].clone();
    let l = -light.direction.normalize();
    // The ramp "three": 0.2 from 0, 0.6 from 0.3, 1.0 from 0.7.
    let stops = [(0.0, 0.2), (0.3, 0.6), (0.7, 1.0)];
    let mut bands_seen = std::collections::BTreeSet::new();
    for (x, y) in [
        (160, 96),
        (140, 80),
        (185, 110),
        (130, 120),
        (175, 70),
        (150, 130),
        (200, 96),
    ] {
        let (p, final_color) = renderer.probe(&camera, (x, y)).unwrap();
        assert_eq!(p.pixel[2], 1, "({x}, {y}) is on the sphere");
        let position = Vec3::from_slice(&p.position[..3]);
        // Vertex normals of the unit sphere are its positions: interpolated, they point where the
        // interpolated position does.
        let analytic = position.normalize().dot(l);
        let t = p.lights[0];
        assert!(
            (t.geometry[0] - analytic).abs() < 1e-3,
            "({x}, {y}): N·L {} vs {analytic}",
            t.geometry[0]
        );
        let u = analytic.clamp(0.0, 1.0);
        assert!((t.coords[1] - u).abs() < 1e-3, "u {} vs {u}", t.coords[1]);
        let band = stops.iter().rposition(|(at, _)| u >= *at).unwrap();
        bands_seen.insert(band);
        let value = stops[band].1;
        // Away from a band edge the texel is the band's value.
        if stops.iter().all(|(at, _)| (u - at).abs() > 0.01) {
            assert!(
                (t.ramp[0] - value).abs() < 1e-3,
                "ramp {} vs {value} at u {u}",
                t.ramp[0]
            );
            let contribution = value * light.intensity * light.color[0];
            assert!(
                (t.diffuse[0] - contribution).abs() < 1e-3,
                "diffuse {:?}",
                t.diffuse
            );
        }
        assert_eq!(t.specular[..3], [0.0; 3]);
        // The lit colour is the sum of the terms, and it is the `lit` view's pixel.
        let sum = p.ambient[0] + t.diffuse[0] + t.specular[0] + p.rim[0];
        assert!(
            (p.lit[0] - sum).abs() < 1e-4,
            "lit {} vs sum {sum}",
            p.lit[0]
        );
        let shown = lit.get_pixel(x, y).0[0] as f32;
        assert!(
            (srgb_255(p.lit[0]) - shown).abs() <= 1.0,
            "lit {} vs pixel {shown}",
            srgb_255(p.lit[0])
        );
        assert_eq!(final_color, lit.get_pixel(x, y).0);
    }
    assert!(bands_seen.len() >= 2, "the probes saw bands {bands_seen:?}");
    // The corner is sky: nothing there.
    let (p, _) = renderer.probe(&camera, (2, 2)).unwrap();
    assert_eq!(p.pixel[2], 0);
}

/// The outline lab without its post chain, with its materials' inverted hulls or without.
fn outline_lab(hulls: bool) -> Document {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/outline_lab.ron");
    let mut doc = Document::open(&SceneSource {
        scene: Some(path),
        ..Default::default()
    })
    .unwrap();
    let what = toonbox::changes::Changes {
        scene: true,
        ..Default::default()
    };
    doc.edit(what, |scene| {
        scene.post.clear();
        for m in scene.materials.values_mut().filter(|_| !hulls) {
            m.outline = None;
        }
        true
    });
    doc
}

#[test]
fn the_trace_names_the_inverted_hull_exactly_where_it_drew() {
    let _serial = one_at_a_time();
    // Where the hulls drew: the pixels that differ between the lab with hulls and without.
    let frame = |hulls: bool| {
        let doc = outline_lab(hulls);
        let mut renderer = Renderer::new(gpu(), doc.inputs(), SIZE.0, SIZE.1);
        let camera = doc.scene().camera(None).unwrap().clone();
        let image = renderer.render_rgba(&camera).unwrap();
        (doc, renderer, camera, image)
    };
    let (_, _, _, without) = frame(false);
    let (doc, mut renderer, camera, with) = frame(true);
    let (mut drawn, mut untouched) = (Vec::new(), Vec::new());
    for (x, y, p) in with.enumerate_pixels() {
        let list = if p.0 != without.get_pixel(x, y).0 {
            &mut drawn
        } else {
            &mut untouched
        };
        // Every 7th of each, on both sides of the frame.
        if (x * 31 + y * 17) % 7 == 0 {
            list.push((x, y));
        }
    }
    assert!(
        drawn.len() > 30,
        "the hulls drew {} sampled pixels",
        drawn.len()
    );
    let picked: Vec<(u32, u32)> = (drawn.iter().step_by(drawn.len() / 30))
        .chain(untouched.iter().step_by(untouched.len() / 30))
        .copied()
        .collect();
    // Probed together (as the editor probes its pins).
    let probed = renderer.probe_pixels(&camera, &picked).unwrap();
    assert_eq!(probed.len(), picked.len());
    for p in &probed {
        let hull = p.trace.outlines().contains(&"inverted hull".to_string());
        let expected = drawn.contains(&p.pixel);
        assert_eq!(hull, expected, "{:?}: {:?}", p.pixel, p.trace);
        assert_eq!(p.trace.final_color, with.get_pixel(p.pixel.0, p.pixel.1).0);
        // No post chain: the last stage is the final pixel.
        assert!(p.trace.post.is_empty());
        assert_eq!(p.trace.stages.last().unwrap().1, p.trace.final_color);
    }
    // Each probe reports its own pixel: several objects among them.
    let objects: std::collections::BTreeSet<u32> = (probed.iter())
        .filter(|p| p.data.pixel[2] == 1)
        .map(|p| p.data.pixel[3])
        .collect();
    assert!(objects.len() >= 3, "objects {objects:?}");
    let _ = doc;
}

#[test]
fn probing_again_creates_nothing_and_leaves_the_frame_as_it_was() {
    let (_serial, gpu) = common::counting_gpu();
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/islands.ron");
    let doc = Document::open(&SceneSource {
        scene: Some(path),
        ..Default::default()
    })
    .unwrap();
    let mut renderer = Renderer::new(gpu, doc.inputs(), SIZE.0, SIZE.1);
    let camera = doc.scene().camera(None).unwrap().clone();
    let frame = renderer.render_rgba(&camera).unwrap();
    let pixels = [(160, 96), (60, 170), (10, 5), (200, 120)];
    renderer.probe_pixels(&camera, &pixels).unwrap();
    let created = renderer.created();
    let submissions = renderer.submissions;
    let again = renderer.probe_pixels(&camera, &pixels).unwrap();
    let made = renderer.created() - created;
    assert_eq!(made.total(), 0, "a second probe created {made:?}");
    // The frame in the targets is the one rendered before, and the renderer knows it: rendering
    // it again submits nothing.
    renderer.render(&camera);
    assert_eq!(
        renderer.submissions,
        submissions + 1,
        "only the probe submitted"
    );
    let after = toonbox::render::readback::read_rgba8(&renderer.gpu, renderer.output_texture());
    assert!(
        after.unwrap() == frame.into_raw(),
        "the probe changed the frame"
    );
    for p in &again {
        assert_eq!(p.trace.final_color, {
            let f = renderer.render_rgba(&camera).unwrap();
            f.get_pixel(p.pixel.0, p.pixel.1).0
        });
    }
}
