//! Silhouettes by geometry. On a sphere: the strokes form a closed ring (every angular bin around the
//! centre has stroke pixels), lie outside or on the rim of the filled disc, and are as wide as asked
//! within a pixel. On every shared model: the strokes cover the outer contour of the model's mask.
//! Styled strokes: a wobble moves them but keeps the ring closed and holds still between frames; a
//! dashed line texture leaves about half of each stroke.

use crate::common;

use std::collections::VecDeque;
use std::path::PathBuf;

use common::{assert_golden, assert_golden_lines, gpu};
use image::RgbaImage;
use toonbox::changes::Changes;
use toonbox::document::{Document, SceneSource};
use toonbox::render::{Background, Renderer, View};
use toonbox::scene::SilhouetteMethod;

const SIZE: (u32, u32) = (320, 192);

fn render(source: SceneSource, width_px: f32, view: View) -> RgbaImage {
    let mut loaded = Document::open(&source).unwrap();
    loaded.edit(Changes::default(), |scene| {
        scene.silhouettes.width_px = width_px;
        true
    });
    let mut renderer = Renderer::new(gpu(), loaded.inputs(), SIZE.0, SIZE.1);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    renderer.settings.view = view;
    renderer.settings.background = Some(Background::Color([0.0; 3]));
    let camera = loaded.scene().camera(None).unwrap().clone();
    renderer.render_rgba(&camera).unwrap()
}

fn sphere() -> SceneSource {
    SceneSource {
        scene: Some(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/banding.ron")),
        ..Default::default()
    }
}

fn is_stroke(p: &image::Rgba<u8>) -> bool {
    p.0[0] < 128
}

#[test]
fn sphere_strokes_form_a_closed_ring_outside_the_disc_at_the_set_width() {
    let width = 3.0;
    let mask_img = render(sphere(), width, View::Albedo);
    let strokes = render(sphere(), width, View::SilhouetteWireframe);
    assert_golden("sphere_silhouette", &strokes);
    let (w, h) = SIZE;
    let inside = |x: i32, y: i32| {
        x >= 0
            && y >= 0
            && x < w as i32
            && y < h as i32
            && mask_img.get_pixel(x as u32, y as u32).0[0] > 128
    };
    let (mut cx, mut cy, mut n) = (0.0f64, 0.0f64, 0.0f64);
    for y in 0..h as i32 {
        for x in 0..w as i32 {
            if inside(x, y) {
                cx += x as f64 + 0.5;
                cy += y as f64 + 0.5;
                n += 1.0;
            }
        }
    }
    assert!(n > 1000.0, "the sphere covers only {n} pixels");
    let (cx, cy) = (cx / n, cy / n);
    let radius = (n / std::f64::consts::PI).sqrt();

    // Every stroke pixel lies outside the disc or on its rim (a disc pixel touching the outside).
    let mut bins = [0u32; 72];
    let mut misplaced = Vec::new();
    for (x, y, p) in strokes.enumerate_pixels() {
        if !is_stroke(p) {
            continue;
        }
        let (x, y) = (x as i32, y as i32);
        let on_rim = (-1..=1).any(|dy| (-1..=1).any(|dx| !inside(x + dx, y + dy)));
        if inside(x, y) && !on_rim {
            misplaced.push((x, y));
        }
        let angle = (y as f64 + 0.5 - cy).atan2(x as f64 + 0.5 - cx);
        let bin = (((angle + std::f64::consts::PI) / std::f64::consts::TAU) * 72.0) as usize % 72;
        bins[bin] += 1;
    }
    assert!(
        misplaced.is_empty(),
        "{} stroke pixels inside the disc, e.g. {:?}",
        misplaced.len(),
        &misplaced[..misplaced.len().min(5)]
    );
    let empty: Vec<usize> = (0..72).filter(|&b| bins[b] == 0).collect();
    assert!(
        empty.is_empty(),
        "the ring has gaps at angular bins {empty:?}"
    );

    // Width: along 72 rays from the centre, the run of stroke pixels just outside the rim.
    let mut widths = Vec::new();
    for k in 0..72 {
        let a = k as f64 / 72.0 * std::f64::consts::TAU;
        let (dx, dy) = (a.cos(), a.sin());
        let mut run = 0;
        let mut t = radius - 3.0;
        while t < radius + width as f64 + 6.0 {
            let (x, y) = ((cx + dx * t).floor() as i32, (cy + dy * t).floor() as i32);
            if x >= 0
                && y >= 0
                && x < w as i32
                && y < h as i32
                && is_stroke(strokes.get_pixel(x as u32, y as u32))
                && !inside(x, y)
            {
                run += 1;
            }
            t += 1.0;
        }
        widths.push(run);
    }
    widths.sort();
    let median = widths[widths.len() / 2] as f32;
    assert!(
        (median - width).abs() <= 1.0,
        "stroke width {median} px, asked for {width} (all: {widths:?})"
    );
}

#[test]
fn strokes_cover_the_outer_contour_of_every_shared_model() {
    for model in ["suzanne", "teapot", "spot", "cow", "fandisk"] {
        let path =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("tests/models/{model}.obj"));
        let source = || SceneSource {
            mesh: Some(path.clone()),
            ..Default::default()
        };
        let mask_img = render(source(), 2.0, View::Albedo);
        let strokes = render(source(), 2.0, View::SilhouetteWireframe);
        assert_golden(&format!("silhouette_{model}"), &strokes);
        let (w, h) = (SIZE.0 as i32, SIZE.1 as i32);
        let covered = |x: i32, y: i32| mask_img.get_pixel(x as u32, y as u32).0[..3] != [0, 0, 0];
        // The outside: background reachable from the image border.
        let mut outside = vec![false; (w * h) as usize];
        let mut queue: VecDeque<(i32, i32)> = VecDeque::new();
        for x in 0..w {
            queue.extend([(x, 0), (x, h - 1)]);
        }
        for y in 0..h {
            queue.extend([(0, y), (w - 1, y)]);
        }
        while let Some((x, y)) = queue.pop_front() {
            if x < 0 || y < 0 || x >= w || y >= h || outside[(y * w + x) as usize] || covered(x, y)
            {
                continue;
            }
            outside[(y * w + x) as usize] = true;
            queue.extend([(x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)]);
        }
        let is_outside =
            |x: i32, y: i32| x < 0 || y < 0 || x >= w || y >= h || outside[(y * w + x) as usize];
        let (mut contour, mut missed) = (0, Vec::new());
        for y in 0..h {
            for x in 0..w {
                let on_contour = covered(x, y)
                    && [(1, 0), (-1, 0), (0, 1), (0, -1)]
                        .iter()
                        .any(|(dx, dy)| is_outside(x + dx, y + dy));
                if !on_contour {
                    continue;
                }
                contour += 1;
                let near_stroke = (-1..=1).any(|dy| {
                    (-1..=1).any(|dx| {
                        let (sx, sy) = (x + dx, y + dy);
                        sx >= 0
                            && sy >= 0
                            && sx < w
                            && sy < h
                            && is_stroke(strokes.get_pixel(sx as u32, sy as u32))
                    })
                });
                if !near_stroke {
                    missed.push((x, y));
                }
            }
        }
        assert!(contour > 100, "{model}: contour of only {contour} pixels");
        let share = missed.len() as f32 / contour as f32;
        assert!(
            share <= 0.01,
            "{model}: {} of {contour} contour pixels have no stroke next to them, e.g. {:?}",
            missed.len(),
            &missed[..missed.len().min(5)]
        );
    }
}

#[test]
fn silhouettes_view_of_the_castle() {
    let loaded = Document::open(&SceneSource::default()).unwrap();
    let mut renderer = Renderer::new(gpu(), loaded.inputs(), SIZE.0, SIZE.1);
    renderer.settings.view = View::Silhouettes;
    let camera = loaded.scene().camera(Some("castle")).unwrap().clone();
    let with = renderer.render_rgba(&camera).unwrap();
    renderer.settings.view = View::Lit;
    renderer.settings.background = Some(Background::Color([0.0; 3]));
    let without = renderer.render_rgba(&camera).unwrap();
    let changed = common::fraction_differing(&with, &without, 0.1);
    assert!(
        changed > 0.02,
        "strokes changed only {:.1}% of the pixels",
        changed * 100.0
    );
    assert_golden("castle_silhouettes", &with);
}

/// The sphere's strokes alone (on white) with `style` applied to the scene's silhouettes.
fn styled_strokes(style: impl Fn(&mut toonbox::scene::Silhouettes)) -> RgbaImage {
    let mut doc = Document::open(&sphere()).unwrap();
    // The edit may name a texture: its assets load with it.
    let names_files = Changes {
        assets: true,
        ..Default::default()
    };
    doc.edit(names_files, |scene| {
        scene.silhouettes.width_px = 3.0;
        style(&mut scene.silhouettes);
        true
    });
    let mut renderer = Renderer::new(gpu(), doc.inputs(), SIZE.0, SIZE.1);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    renderer.settings.view = View::SilhouetteWireframe;
    let camera = doc.scene().camera(None).unwrap().clone();
    let first = renderer.render_rgba(&camera).unwrap();
    // Nothing moved: the next frame (drawn from scratch) is the same, wobble and all.
    renderer.invalidate();
    let again = renderer.render_rgba(&camera).unwrap();
    assert!(
        first == again,
        "the strokes changed between two frames of the same view"
    );
    first
}

/// Stroke pixels in each of `N` angular bins around the image centre (the sphere's).
fn angular_bins<const N: usize>(image: &RgbaImage) -> [u32; N] {
    let mut bins = [0u32; N];
    let (cx, cy) = (SIZE.0 as f64 / 2.0, SIZE.1 as f64 / 2.0);
    for (x, y, p) in image.enumerate_pixels() {
        if is_stroke(p) {
            let angle = (y as f64 + 0.5 - cy).atan2(x as f64 + 0.5 - cx) + std::f64::consts::PI;
            bins[(angle / std::f64::consts::TAU * N as f64) as usize % N] += 1;
        }
    }
    bins
}

#[test]
fn a_wobble_moves_strokes_smoothly_and_holds_still_between_frames() {
    let plain = styled_strokes(|_| {});
    let wobbly = styled_strokes(|s| {
        s.wobble_px = 3.0;
        s.wobble_scale_px = 30.0;
    });
    assert_golden_lines("sphere_silhouette_wobble", &wobbly);
    let moved = (plain.pixels().zip(wobbly.pixels()))
        .filter(|(a, b)| is_stroke(a) != is_stroke(b))
        .count();
    let strokes = plain.pixels().filter(|p| is_stroke(p)).count();
    assert!(
        moved * 4 > strokes,
        "the wobble moved only {moved} of {strokes} stroke pixels"
    );
    // Still one closed line: every angular bin has stroke pixels.
    let bins: [u32; 72] = angular_bins(&wobbly);
    let empty: Vec<usize> = (0..72).filter(|&b| bins[b] == 0).collect();
    assert!(
        empty.is_empty(),
        "the wobbly ring has gaps at bins {empty:?}"
    );
}

#[test]
fn a_dashed_line_texture_leaves_gaps_along_the_stroke() {
    let plain = styled_strokes(|_| {});
    let dashed = styled_strokes(|s| {
        s.texture = Some("assets/textures/dashes.png".into());
        s.texture_length_px = 12.0;
    });
    assert_golden_lines("sphere_silhouette_dashed", &dashed);
    let count = |img: &RgbaImage| img.pixels().filter(|p| is_stroke(p)).count() as f32;
    // The strip is half opaque: about half the stroke stays.
    let share = count(&dashed) / count(&plain);
    assert!(
        (0.3..0.7).contains(&share),
        "dashes keep {share:.2} of the stroke"
    );
    // Dashes, not a thinner line: around the ring (bins about 1.5 px of arc) the gaps take about
    // half of it, where the plain ring has none.
    let gaps = |img: &RgbaImage| {
        let bins: [u32; 240] = angular_bins(img);
        bins.iter().filter(|b| **b == 0).count()
    };
    assert_eq!(gaps(&plain), 0);
    let empty = gaps(&dashed);
    assert!((50..170).contains(&empty), "{empty} of 240 bins empty");
}

/// A coarse UV sphere (10 rings × 20 segments: 360 triangles) as OBJ text: positions and faces
/// only, so toonbox computes its smooth normals.
fn coarse_sphere_obj() -> String {
    let sphere = toonbox::scene::mesh::uv_sphere(1.0, 10, 20);
    let mut text = String::new();
    for v in &sphere.vertices {
        let [x, y, z] = v.position;
        text += &format!("v {x} {y} {z}\n");
    }
    for t in sphere.indices.chunks_exact(3) {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    text
}

/// For the coarse sphere's strokes by `method`: the mean distance (px) of the stroked curve from
/// the analytic silhouette circle over 72 angular bins, and how many of the bins have strokes. A
/// stroke runs from the curve `width` pixels outward, so in each bin the curve is the stroke
/// pixels' mean radius less half the width.
fn contour_error(method: SilhouetteMethod) -> (f64, usize) {
    let dir = std::env::temp_dir().join(format!("toonbox-smooth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("coarse.obj");
    std::fs::write(&obj, coarse_sphere_obj()).unwrap();
    let mut doc = Document::open(&SceneSource {
        mesh: Some(obj),
        ..Default::default()
    })
    .unwrap();
    doc.edit(Changes::default(), |scene| {
        scene.silhouettes.method = method;
        scene.silhouettes.width_px = 1.5;
        true
    });
    let mut renderer = Renderer::new(gpu(), doc.inputs(), SIZE.0, SIZE.1);
    renderer.settings.view = View::SilhouetteWireframe;
    let camera = doc.scene().camera(None).unwrap().clone();
    let image = renderer.render_rgba(&camera).unwrap();
    assert_golden_lines(&format!("coarse_sphere_{method:?}").to_lowercase(), &image);
    // The sphere (radius 1 at the origin, where the framing camera looks) seen from `distance`:
    // a circle of angular radius asin(1 / distance) around the image centre.
    let distance = camera.eye.length() as f64;
    let half_fov = (camera.fov_y_deg as f64).to_radians() / 2.0;
    let radius = (1.0 / distance).asin().tan() / half_fov.tan() * SIZE.1 as f64 / 2.0;
    let (cx, cy) = (SIZE.0 as f64 / 2.0, SIZE.1 as f64 / 2.0);
    let width = 1.5;
    let mut sums = [(0.0f64, 0usize); 72];
    for (x, y, p) in image.enumerate_pixels() {
        if is_stroke(p) {
            let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
            let angle = dy.atan2(dx) + std::f64::consts::PI;
            let bin = (angle / std::f64::consts::TAU * 72.0) as usize % 72;
            sums[bin].0 += (dx * dx + dy * dy).sqrt();
            sums[bin].1 += 1;
        }
    }
    let curve: Vec<f64> = (sums.iter())
        .filter(|(_, n)| *n > 0)
        .map(|(sum, n)| sum / *n as f64 - width / 2.0)
        .collect();
    let mean = curve.iter().map(|r| (r - radius).abs()).sum::<f64>() / curve.len() as f64;
    let bins = curve.len();
    std::fs::remove_dir_all(&dir).ok();
    (mean, bins)
}

#[test]
fn smooth_silhouettes_follow_the_true_circle_closer_than_edges_on_a_coarse_sphere() {
    let (edges, edges_bins) = contour_error(SilhouetteMethod::Edges);
    let (smooth, smooth_bins) = contour_error(SilhouetteMethod::Smooth);
    eprintln!("mean distance to the analytic circle: edges {edges:.3} px, smooth {smooth:.3} px");
    assert_eq!(edges_bins, 72);
    assert_eq!(smooth_bins, 72, "the smooth ring has gaps");
    assert!(
        smooth < edges,
        "smooth {smooth:.3} px vs edges {edges:.3} px"
    );
}
