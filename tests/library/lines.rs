//! Lines beyond the post chain's edge passes, measured on a sphere whose outline can be worked out:
//! - the inverted hull in Screen space is `width` pixels wide all around (±1 px), and in World
//!   space its width in pixels halves when the camera's distance doubles;
//! - a vertex-colour channel scales the hull's width;
//! - the jump-flood wide outline is `width` pixels wide all around (±1 px) for 8 and 64, within a
//!   pixel of the exact dilation everywhere, its flood takes log2(width) steps, and the compute and
//!   fragment floods draw the same frame;
//! - the edge detector draws each object's lines in its material's colour;
//! - a wide outline of one outline group rings only that group's objects;
//! - goldens of the hull, the wide outline, the per-material lines, and the `hull` and `jfa`
//!   views.

use crate::common;

use common::{assert_golden, fresh_renderer, render_frame, test_scene};
use image::RgbaImage;
use toonbox::changes::Changes;
use toonbox::document::{Document, SceneSource};
use toonbox::render::View;
use toonbox::scene::{Outline, OutlineSpace, ParamValue, PostPass, WidthChannel};

const SIZE: (u32, u32) = (320, 192);

/// Renders `camera` (by name) of `doc` with every material's outline set by `outline`.
fn render(doc: &mut Document, camera: &str, view: View, outline: Option<Outline>) -> RgbaImage {
    doc.edit(Changes::default(), |scene| {
        for m in scene.materials.values_mut() {
            m.outline = outline.clone();
        }
        scene.post.clear();
        true
    });
    render_frame(doc, SIZE, Some(camera), view, [0.0; 3])
}

fn is_outline(p: &image::Rgba<u8>) -> bool {
    p.0[0] > 128 && p.0[1] < 100 && p.0[2] < 100
}

/// The ring's radial width in pixels in each of 72 angular bins around the sphere's centre, from
/// areas (so a pixel staircase does not count as width): with d disc and n ring pixels in a bin of
/// angle Δθ, the disc's radius there is √(2d/Δθ) and the ring's outer one √(2(d + n)/Δθ).
fn radial_widths(image: &RgbaImage, is_line: impl Fn(&image::Rgba<u8>) -> bool) -> Vec<f32> {
    let is_disc = |p: &image::Rgba<u8>| p.0[1] > 128;
    let covered: Vec<(f64, f64, bool)> = (image.enumerate_pixels())
        .filter(|(_, _, p)| is_disc(p) || is_line(p))
        .map(|(x, y, p)| (x as f64 + 0.5, y as f64 + 0.5, is_line(p)))
        .collect();
    let n = covered.len() as f64;
    let cx = covered.iter().map(|c| c.0).sum::<f64>() / n;
    let cy = covered.iter().map(|c| c.1).sum::<f64>() / n;
    let (mut disc, mut ring) = ([0f64; 72], [0f64; 72]);
    for (x, y, line) in covered {
        let angle = (y - cy).atan2(x - cx) + std::f64::consts::PI;
        let bin = (angle / std::f64::consts::TAU * 72.0) as usize % 72;
        if line {
            ring[bin] += 1.0;
        } else {
            disc[bin] += 1.0;
        }
    }
    let bin_angle = std::f64::consts::TAU / 72.0;
    (0..72)
        .map(|k| {
            let inner = (2.0 * disc[k] / bin_angle).sqrt();
            ((2.0 * (disc[k] + ring[k]) / bin_angle).sqrt() - inner) as f32
        })
        .collect()
}

fn screen(width: f32) -> Outline {
    Outline {
        width,
        color: [1.0, 0.0, 0.0],
        space: OutlineSpace::Screen,
        ..Default::default()
    }
}

#[test]
fn a_screen_space_hull_is_as_wide_as_asked_all_around_the_sphere() {
    let mut doc = test_scene("hull_sphere.ron");
    for width in [2.0, 8.0] {
        let image = render(&mut doc, "near", View::Final, Some(screen(width)));
        if width == 8.0 {
            assert_golden("hull_sphere_8px", &image);
        }
        let widths = radial_widths(&image, is_outline);
        for (k, w) in widths.iter().enumerate() {
            assert!(
                (w - width).abs() <= 1.0,
                "width {width}: the ring is {w} px wide at {}°",
                k * 5
            );
        }
    }
    // Without an outline there is no ring at all.
    let plain = render(&mut doc, "near", View::Final, None);
    assert!(plain.pixels().all(|p| !is_outline(p)));
}

#[test]
fn a_world_space_hull_halves_in_pixels_when_the_distance_doubles() {
    let mut doc = test_scene("hull_sphere.ron");
    let world = Outline {
        width: 0.16,
        color: [1.0, 0.0, 0.0],
        space: OutlineSpace::World,
        ..Default::default()
    };
    let mean = |v: Vec<f32>| v.iter().sum::<f32>() / v.len() as f32;
    let near = mean(radial_widths(
        &render(&mut doc, "near", View::Final, Some(world.clone())),
        is_outline,
    ));
    let far = mean(radial_widths(
        &render(&mut doc, "far", View::Final, Some(world)),
        is_outline,
    ));
    assert!(near > 6.0, "the near ring is {near} px wide");
    assert!(
        (far / near - 0.5).abs() < 0.08,
        "near {near} px, far {far} px: expected half"
    );
    // Screen space at the same two distances: the same width.
    let screen_near = mean(radial_widths(
        &render(&mut doc, "near", View::Final, Some(screen(6.0))),
        is_outline,
    ));
    let screen_far = mean(radial_widths(
        &render(&mut doc, "far", View::Final, Some(screen(6.0))),
        is_outline,
    ));
    assert!(
        (screen_near - screen_far).abs() < 0.5,
        "{screen_near} vs {screen_far}"
    );
}

#[test]
fn the_width_falls_off_with_distance_between_near_and_far() {
    let mut doc = test_scene("hull_sphere.ron");
    // The sphere's silhouette is about 4 units from the near camera, 8.3 from the far one.
    let fading = Outline {
        near: 5.0,
        far: 12.0,
        min_scale: 0.0,
        ..screen(8.0)
    };
    let mean = |v: Vec<f32>| v.iter().sum::<f32>() / v.len() as f32;
    let near = mean(radial_widths(
        &render(&mut doc, "near", View::Final, Some(fading.clone())),
        is_outline,
    ));
    let far = mean(radial_widths(
        &render(&mut doc, "far", View::Final, Some(fading.clone())),
        is_outline,
    ));
    assert!((near - 8.0).abs() <= 1.0, "before near: {near} px");
    let expected = 8.0 * fading.distance_scale(8.3);
    assert!(
        (far - expected).abs() <= 1.0,
        "far: {far} px, expected {expected}"
    );
    // The hull view shows the thinned hull in false colour (not black: its scale is below 1).
    let heat = render(&mut doc, "far", View::Hull, Some(fading));
    assert_golden("hull_sphere_heat", &heat);
    let orange = |p: &image::Rgba<u8>| p.0[0] > 60 && p.0[2] < 40 && p.0[0] > p.0[1];
    assert!(heat.pixels().filter(|p| orange(p)).count() > 200);
}

/// A unit sphere as OBJ text whose every vertex has the colour `rgb`.
fn coloured_sphere_obj(rgb: [f32; 3]) -> String {
    let sphere = toonbox::scene::mesh::uv_sphere(1.0, 16, 32);
    let mut text = String::new();
    for v in &sphere.vertices {
        let [x, y, z] = v.position;
        text += &format!("v {x} {y} {z} {} {} {}\n", rgb[0], rgb[1], rgb[2]);
    }
    for t in sphere.indices.chunks_exact(3) {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    text
}

#[test]
fn a_vertex_colour_channel_scales_the_hull_width() {
    let dir = std::env::temp_dir().join(format!("toonbox-lines-colour-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("coloured.obj");
    std::fs::write(&obj, coloured_sphere_obj([0.5, 0.25, 1.0])).unwrap();
    let mut doc = Document::open(&SceneSource {
        mesh: Some(obj),
        ..Default::default()
    })
    .unwrap();
    let loaded = doc.assets().meshes.values().next().unwrap();
    assert_eq!(loaded.colors.len(), loaded.vertices.len());
    assert!(loaded.colors.iter().all(|c| *c == [0.5, 0.25, 1.0]));
    let camera = doc.scene().camera(None).unwrap().name.clone();
    let ring = |doc: &mut Document, channel| {
        let outline = Outline {
            width_channel: channel,
            ..screen(8.0)
        };
        let image = render(doc, &camera, View::Final, Some(outline));
        // Strictly the outline's red: the model's dark orange band is not it.
        let red = |p: &&image::Rgba<u8>| p.0[0] > 200 && p.0[1] < 60 && p.0[2] < 60;
        image.pixels().filter(red).count() as f32
    };
    let full = ring(&mut doc, WidthChannel::Off);
    let red = ring(&mut doc, WidthChannel::Red);
    let green = ring(&mut doc, WidthChannel::Green);
    // A ring of width w around a disc of radius r ≫ w covers about 2πrw pixels.
    assert!(full > 500.0, "{full} ring pixels");
    assert!((red / full - 0.5).abs() < 0.1, "red {red} vs full {full}");
    assert!(
        (green / full - 0.25).abs() < 0.08,
        "green {green} vs full {full}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The chain with one wide outline pass, red, `width` px wide, hard-edged.
fn wide_outline(width: f32) -> Vec<PostPass> {
    vec![PostPass {
        shader: "shaders/post/wide_outline.wgsl".into(),
        enabled: true,
        params: [
            ("width".to_string(), ParamValue::F32(width)),
            ("softness".to_string(), ParamValue::F32(0.0)),
            ("color".to_string(), ParamValue::Color3([1.0, 0.0, 0.0])),
        ]
        .into(),
    }]
}

#[test]
fn a_jump_flood_outline_is_as_wide_as_asked_all_around_the_sphere() {
    let mut doc = test_scene("hull_sphere.ron");
    for width in [8.0, 64.0] {
        doc.edit(Changes::default(), |scene| {
            scene.post = wide_outline(width);
            for m in scene.materials.values_mut() {
                m.outline = None;
            }
            true
        });
        let mut renderer = fresh_renderer(&doc, SIZE, [0.0; 3]);
        let camera = doc.scene().camera(Some("distant")).unwrap().clone();
        let image = renderer.render_rgba(&camera).expect("render");
        if width == 64.0 {
            assert_golden("jfa_sphere_64px", &image);
        }
        // 8 px: the seed and four steps (8, 4, 2, 1 px). 64 px: the seed, six half-resolution
        // steps (64 … 2 px), the way down and up, and two full-resolution steps (2, 1 px).
        let passes = renderer.post.flood.passes_drawn;
        let expected = if width == 8.0 { 5 } else { 11 };
        assert_eq!(passes, expected, "flood passes for {width} px");
        // Both software adapters flood with compute dispatches; the fragment passes (what an
        // adapter without compute runs) give the very same frame.
        assert!(
            renderer.post.flood.has_compute(),
            "no compute flood on this adapter"
        );
        renderer.post.flood.use_compute = false;
        renderer.invalidate();
        let by_fragments = renderer.render_rgba(&camera).expect("render");
        assert!(
            by_fragments == image,
            "{width} px: the fragment flood differs from compute"
        );
        // Against the exact dilation: every ring pixel is within width + 1 px of the disc, and
        // every pixel within width − 1 px of it is ring (or disc).
        let disc: Vec<(f32, f32)> = (image.enumerate_pixels())
            .filter(|(_, _, p)| p.0[1] > 128)
            .map(|(x, y, _)| (x as f32, y as f32))
            .collect();
        let mut wrong = Vec::new();
        for (x, y, p) in image.enumerate_pixels() {
            let (x, y) = (x as f32, y as f32);
            let d2 = (disc.iter().map(|(a, b)| (a - x).powi(2) + (b - y).powi(2)))
                .fold(f32::MAX, f32::min);
            let d = d2.sqrt();
            if d > 0.0
                && ((is_outline(p) && d > width + 1.0) || (!is_outline(p) && d < width - 1.0))
            {
                wrong.push((x, y, d));
            }
        }
        assert!(
            wrong.is_empty(),
            "width {width}: {} pixels off, e.g. {:?}",
            wrong.len(),
            &wrong[..wrong.len().min(8)]
        );
        for (k, w) in radial_widths(&image, is_outline).iter().enumerate() {
            assert!(
                (w - width).abs() <= 1.0,
                "width {width}: the ring is {w} px wide at {}°",
                k * 5
            );
        }
    }
}

/// The sphere (left, middle, right) a pixel column belongs to, in line_colours.ron's frame: the
/// spheres' centres are 2.6 units apart at 9 units away, about 76 px.
fn third(x: u32) -> usize {
    match x {
        0..122 => 0,
        122..198 => 1,
        _ => 2,
    }
}

#[test]
fn edge_lines_take_the_colour_of_the_material_they_outline() {
    let doc = test_scene("line_colours.ron");
    let image = render_frame(&doc, SIZE, None, View::Final, [0.0; 3]);
    assert_golden("line_colours", &image);
    // The materials' line colours are sRGB like every scene colour: brown (128, 64, 0), pale
    // blue (153, 204, 255); the pass's green (0, 1, 0).
    let brown = |p: &image::Rgba<u8>| {
        (100..160).contains(&p.0[0]) && (40..90).contains(&p.0[1]) && p.0[2] < 30
    };
    let pale = |p: &image::Rgba<u8>| {
        (130..180).contains(&p.0[0]) && (185..225).contains(&p.0[1]) && p.0[2] > 240
    };
    let green = |p: &image::Rgba<u8>| p.0[0] < 40 && p.0[1] > 200 && p.0[2] < 40;
    let mut counts = [[0usize; 3]; 3];
    for (x, _, p) in image.enumerate_pixels() {
        for (c, is) in [brown as fn(&image::Rgba<u8>) -> bool, pale, green]
            .iter()
            .enumerate()
        {
            counts[third(x)][c] += is(p) as usize;
        }
    }
    // Each sphere's outline (about 2π · 30 px · 3 px) in its own colour, and no other's.
    for (sphere, own) in [(0, 0), (1, 1), (2, 2)] {
        assert!(
            counts[sphere][own] > 300,
            "sphere {sphere}: {:?}",
            counts[sphere]
        );
        for other in (0..3).filter(|c| *c != own) {
            assert!(
                counts[sphere][other] < 10,
                "sphere {sphere} has {} pixels of colour {other}",
                counts[sphere][other]
            );
        }
    }
}

#[test]
fn a_wide_outline_of_one_group_rings_only_its_objects() {
    let mut doc = test_scene("line_colours.ron");
    doc.edit(Changes::default(), |scene| {
        let mut pass = wide_outline(8.0).remove(0);
        pass.params.insert("group".into(), ParamValue::U32(1));
        scene.post = vec![pass];
        true
    });
    let mut renderer = fresh_renderer(&doc, SIZE, [0.0; 3]);
    let camera = doc.scene().camera(None).unwrap().clone();
    let image = renderer.render_rgba(&camera).expect("render");
    let mut ring = [0usize; 3];
    for (x, _, p) in image.enumerate_pixels() {
        ring[third(x)] += is_outline(p) as usize;
    }
    assert!(ring[1] > 1000, "{ring:?}");
    assert_eq!((ring[0], ring[2]), (0, 0), "{ring:?}");
    // The jfa view shows that field: white on the middle sphere only, black out of reach.
    renderer.settings.view = View::Jfa;
    let field = renderer.render_rgba(&camera).expect("render");
    assert_golden("line_colours_jfa", &field);
    let white = |p: &image::Rgba<u8>| p.0.iter().take(3).all(|c| *c > 240);
    let mut seeds = [0usize; 3];
    for (x, _, p) in field.enumerate_pixels() {
        seeds[third(x)] += white(p) as usize;
    }
    assert!(
        seeds[1] > 1000 && seeds[0] == 0 && seeds[2] == 0,
        "{seeds:?}"
    );
}
