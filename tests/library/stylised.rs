//! Stylised post passes (`halftone`, `hatching`) over a frame of eight known tones
//! (`scenes/tests/tone_steps.ron`): the share of each tone's pixels that takes ink falls as the
//! tone brightens — monotonic in luminance — from nearly all of the darkest to none of white.
//! A material's own hatching (screen and object space) over a sphere of every ramp coordinate:
//! the share of inked pixels falls as the coordinate rises.

use crate::common;

use std::collections::BTreeMap;

use common::{assert_golden, render_frame, test_scene};
use image::RgbaImage;
use toonbox::changes::Changes;
use toonbox::render::View;
use toonbox::scene::{HatchSpace, Hatching, PostPass};

const SIZE: (u32, u32) = (320, 192);

fn render(pass: Option<&str>) -> RgbaImage {
    let mut doc = test_scene("tone_steps.ron");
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
    render_frame(&doc, SIZE, None, View::Final, [0.0; 3])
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

/// The hatched sphere (`scenes/tests/hatched_sphere.ron`) on blue, hatched in `space` or not.
fn hatched_sphere(space: Option<HatchSpace>) -> RgbaImage {
    let mut doc = test_scene("hatched_sphere.ron");
    doc.edit(Changes::default(), |scene| {
        for m in scene.materials.values_mut() {
            m.hatching = space.map(|space| Hatching {
                spacing: if space == HatchSpace::Object {
                    0.09
                } else {
                    6.0
                },
                space,
                ..m.hatching.clone().unwrap_or_default()
            });
        }
        true
    });
    render_frame(&doc, SIZE, None, View::Final, [0.0, 0.0, 1.0])
}

/// The share of inked pixels in each tenth of the ramp coordinate (read back from the plain
/// frame: with the linear ramp its colour is the coordinate), from dark to light; tenths with too
/// few pixels to judge, and the unlit first, are left out.
fn ink_by_ramp_coordinate(plain: &RgbaImage, hatched: &RgbaImage) -> Vec<(usize, f32)> {
    let linear = |c: u8| ((c as f32 / 255.0 + 0.055) / 1.055).powf(2.4);
    let mut bins = [(0usize, 0usize); 10];
    for (p, h) in plain.pixels().zip(hatched.pixels()) {
        if p.0[2] > p.0[0] + 20 {
            continue; // the blue background
        }
        let u = linear(p.0[0]);
        let bin = ((u * 10.0) as usize).min(9);
        bins[bin].0 += 1;
        bins[bin].1 += ((h.0[0] as f32) < 0.8 * p.0[0] as f32) as usize;
    }
    (bins.iter().enumerate())
        .skip(1)
        .filter(|(_, (n, _))| *n >= 150)
        .map(|(i, (n, inked))| (i, *inked as f32 / *n as f32))
        .collect()
}

#[test]
fn material_hatching_takes_less_ink_as_the_ramp_coordinate_rises() {
    let plain = hatched_sphere(None);
    for space in [HatchSpace::Screen, HatchSpace::Object] {
        let hatched = hatched_sphere(Some(space));
        assert_golden(
            &format!("hatched_sphere_{space:?}").to_lowercase(),
            &hatched,
        );
        let ink = ink_by_ramp_coordinate(&plain, &hatched);
        assert!(ink.len() >= 6, "{space:?}: {ink:?}");
        for w in ink.windows(2) {
            assert!(
                w[1].1 <= w[0].1 + 0.05,
                "{space:?}: more ink at a higher coordinate: {ink:?}"
            );
        }
        let (darkest, lightest) = (ink[0].1, ink[ink.len() - 1].1);
        assert!(
            darkest > lightest + 0.25 && lightest < 0.02,
            "{space:?}: {ink:?}"
        );
    }
}
