//! Stylised post passes (`halftone`, `hatching`) over a frame of eight known tones
//! (`scenes/tests/tone_steps.ron`): the share of each tone's pixels that takes ink falls as the
//! tone brightens — monotonic in luminance — from nearly all of the darkest to none of white.

mod common;

use std::collections::BTreeMap;
use std::path::PathBuf;

use common::{assert_golden, gpu};
use image::RgbaImage;
use toonbox::changes::Changes;
use toonbox::document::{Document, SceneSource};
use toonbox::render::{Background, Renderer, View};
use toonbox::scene::PostPass;

const SIZE: (u32, u32) = (320, 192);

fn render(pass: Option<&str>) -> RgbaImage {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/tests/tone_steps.ron");
    let mut doc = Document::open(&SceneSource {
        scene: Some(path),
        ..Default::default()
    })
    .unwrap();
    doc.edit(Changes::default(), |scene| {
        scene.post = pass
            .map(|p| PostPass {
                shader: format!("shaders/post/{p}.wgsl"),
                enabled: true,
                params: Default::default(),
            })
            .into_iter()
            .collect();
        true
    });
    let mut renderer = Renderer::new(gpu(), doc.inputs(), SIZE.0, SIZE.1);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    renderer.settings.view = View::Final;
    renderer.settings.background = Some(Background::Color([0.0; 3]));
    let camera = doc.scene().camera(None).unwrap().clone();
    renderer.render_rgba(&camera).unwrap()
}

/// Per tone of the plain frame (its red value, background excluded): the share of its pixels that
/// the pass darkened by more than a fifth.
fn ink_by_tone(plain: &RgbaImage, styled: &RgbaImage) -> Vec<(u8, f32)> {
    let mut counts: BTreeMap<u8, (usize, usize)> = BTreeMap::new();
    for (p, s) in plain.pixels().zip(styled.pixels()) {
        let tone = p.0[0];
        if tone == 0 {
            continue;
        }
        let entry = counts.entry(tone).or_default();
        entry.0 += 1;
        entry.1 += ((s.0[0] as f32) < 0.8 * tone as f32) as usize;
    }
    (counts.into_iter())
        .filter(|(_, (n, _))| *n >= 400)
        .map(|(tone, (n, inked))| (tone, inked as f32 / n as f32))
        .collect()
}

fn assert_monotonic(pass: &str) {
    let plain = render(None);
    let styled = render(Some(pass));
    assert_golden(&format!("tone_steps_{pass}"), &styled);
    let ink = ink_by_tone(&plain, &styled);
    assert!(
        ink.len() >= 6,
        "{pass}: only {} tones large enough to judge: {ink:?}",
        ink.len()
    );
    // Darkest first: ink never grows as the tone brightens (a pixel's worth of slack).
    for w in ink.windows(2) {
        assert!(
            w[1].1 <= w[0].1 + 0.02,
            "{pass}: tone {} takes more ink ({:.2}) than the darker tone {} ({:.2}); all: {ink:?}",
            w[1].0,
            w[1].1,
            w[0].0,
            w[0].1
        );
    }
    let (darkest, lightest) = (ink[0].1, ink[ink.len() - 1].1);
    assert!(darkest > lightest + 0.3, "{pass}: {ink:?}");
    assert!(lightest < 0.02, "{pass}: white takes ink: {ink:?}");
}

#[test]
fn halftone_dot_coverage_falls_with_luminance() {
    assert_monotonic("halftone");
}

#[test]
fn hatching_tone_falls_with_luminance() {
    assert_monotonic("hatching");
}
