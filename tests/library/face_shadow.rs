//! SDF face shadows end to end: masks of a face's lit area made analytically at four light
//! angles, baked by `toonbox bake-face-shadow`, drawn on the generated head (an ellipsoid with a
//! nose and brow ridges: `assets/meshes/head.obj`) as the light sweeps from behind the side to the
//! front in 1° steps. Every frame's shadow is one connected region, the lit area never shrinks as
//! the light comes round, and at each mask's own angle the lit area is that mask within 2 px.

use crate::common;

use std::path::Path;

use common::gpu;
use toonbox::changes::Changes;
use toonbox::document::{Document, SceneSource};
use toonbox::render::{Background, Renderer, View};

const SIZE: u32 = 256;
const MASK: u32 = 256;
const ANGLES: [f32; 4] = [20.0, 60.0, 100.0, 160.0];
/// The camera: far away and narrow, so the view is close to the front projection the head's UVs
/// are (u = 0.5 + x / 1.6, v = 0.5 − y / 2.1 in image terms).
const EYE: f32 = 200.0;
const HALF_HEIGHT: f32 = 1.1;

/// The analytic lit area at `deg`: right of a wavy line that moves right as the light goes round
/// (the whole face at 20°, a strip of its right side at 160°).
fn lit_in_mask(deg: f32, u: f32, v: f32) -> bool {
    let t = deg / 180.0;
    u > -0.15 + 1.2 * t + 0.06 * (std::f32::consts::TAU * v).sin() * t * (1.0 - t)
}

fn write_masks(dir: &Path) -> Vec<std::path::PathBuf> {
    ANGLES
        .iter()
        .map(|&deg| {
            let image = image::GrayImage::from_fn(MASK, MASK, |x, y| {
                let (u, v) = (
                    (x as f32 + 0.5) / MASK as f32,
                    (y as f32 + 0.5) / MASK as f32,
                );
                image::Luma([if lit_in_mask(deg, u, v) { 255 } else { 0 }])
            });
            let path = dir.join(format!("mask-{deg}.png"));
            image.save(&path).unwrap();
            path
        })
        .collect()
}

/// The world point a pixel looks at, in the head's front plane.
fn world_of(x: u32, y: u32) -> (f32, f32) {
    let s = HALF_HEIGHT / (SIZE as f32 / 2.0);
    (
        (x as f32 + 0.5 - SIZE as f32 / 2.0) * s,
        (SIZE as f32 / 2.0 - y as f32 - 0.5) * s,
    )
}

/// The shadowed pixels' connected regions (8-connected: at the outline's bottom row a pixel may
/// touch the rest at a corner only).
fn regions(shadow: &[bool]) -> usize {
    let n = SIZE as usize;
    let mut seen = vec![false; shadow.len()];
    let mut count = 0;
    for start in 0..shadow.len() {
        if !shadow[start] || seen[start] {
            continue;
        }
        count += 1;
        let mut stack = vec![start];
        seen[start] = true;
        while let Some(i) = stack.pop() {
            let (x, y) = (i % n, i / n);
            let next = (-1..=1i64).flat_map(|dy| (-1..=1i64).map(move |dx| (dx, dy)));
            let inside = |(dx, dy): (i64, i64)| {
                let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                (0..n as i64).contains(&nx) && (0..n as i64).contains(&ny) && (dx, dy) != (0, 0)
            };
            let neighbours: Vec<usize> = (next.filter(|d| inside(*d)))
                .map(|(dx, dy)| ((y as i64 + dy) * n as i64 + x as i64 + dx) as usize)
                .collect();
            for j in neighbours {
                if shadow[j] && !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
    }
    count
}

#[test]
fn a_baked_face_shadow_sweeps_one_way_in_one_piece_and_matches_its_masks() {
    let dir = common::temp("face", "sweep");
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let masks = write_masks(&dir);
    let angles = ANGLES.map(|a| a.to_string()).join(",");
    let map = dir.join("assets/textures/face_shadow.png");
    let baked = common::toonbox("error")
        .arg("bake-face-shadow")
        .args(&masks)
        .args(["--angles", &angles, "-o"])
        .arg(&map)
        .output()
        .unwrap();
    assert!(
        baked.status.success(),
        "{}",
        String::from_utf8_lossy(&baked.stderr)
    );
    let fov = 2.0 * (HALF_HEIGHT / EYE).atan().to_degrees();
    let scene = format!(
        r#"Scene(
    cameras: [Camera(name: "front", eye: (0.0, 0.0, {EYE}), target: (0.0, 0.0, 0.0), fov_y_deg: {fov}, near: {near}, far: {far})],
    lights: Lights(ambient: Ambient(intensity: 0.0), directional: [Directional(direction: (-1.0, 0.0, 0.0))]),
    ramps: {{"two": Ramp(mode: Step, stops: [Stop(at: 0.0, value: (0.3, 0.3, 0.3)), Stop(at: 0.5, value: (1.0, 1.0, 1.0))])}},
    materials: {{"face": Material(albedo: Color((1.0, 1.0, 1.0)), ramp: "two", ka: 0.0, ks: 0.0,
        face_shadow: FaceShadow(map: "assets/textures/face_shadow.png", forward: (0.0, 0.0, 1.0), right: (1.0, 0.0, 0.0), feather: 0.002))}},
    objects: [Object(name: "head", mesh: "assets/meshes/head.obj", material: "face")],
)"#,
        near = EYE - 5.0,
        far = EYE + 5.0
    );
    std::fs::write(dir.join("scenes/face.ron"), scene).unwrap();
    let mut doc = Document::open(&SceneSource {
        scene: Some(dir.join("scenes/face.ron")),
        ..Default::default()
    })
    .unwrap();
    let camera = doc.scene().cameras[0].clone();
    let mut renderer = Renderer::new(gpu(), doc.inputs(), SIZE, SIZE);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    renderer.settings.view = View::Directional;
    renderer.settings.background = Some(Background::Color([0.0; 3]));

    let mut last_lit = 0;
    let mut checked_masks = 0;
    let mut at_60 = None;
    for deg in (0..=170).rev() {
        let a = (deg as f32).to_radians();
        doc.edit(
            Changes {
                objects: true,
                ..Default::default()
            },
            |s| {
                // The light travels toward the head from its right side round to its front.
                s.lights.directional[0].direction = -glam::Vec3::new(a.sin(), 0.0, a.cos());
                true
            },
        );
        let changes = doc.poll();
        renderer.apply(&changes, doc.inputs());
        let image = renderer.render_rgba(&camera).expect("render");
        // The face: every pixel the head covers, a margin in from its outline.
        let on_head = |x: u32, y: u32| image.get_pixel(x, y).0[..3] != [0, 0, 0];
        let inside = |x: u32, y: u32| {
            (x >= 2 && y >= 2 && x + 2 < SIZE && y + 2 < SIZE)
                && (0..5).all(|dy| (0..5).all(|dx| on_head(x + dx - 2, y + dy - 2)))
        };
        let lit = |x: u32, y: u32| image.get_pixel(x, y).0[0] > 200;
        let mut shadow = vec![false; (SIZE * SIZE) as usize];
        let mut lit_count = 0;
        for y in 0..SIZE {
            for x in 0..SIZE {
                if on_head(x, y) {
                    shadow[(y * SIZE + x) as usize] = !lit(x, y);
                    lit_count += lit(x, y) as usize;
                }
            }
        }
        assert!(
            regions(&shadow) <= 1,
            "{deg}°: the shadow is {} pieces",
            regions(&shadow)
        );
        assert!(
            lit_count >= last_lit,
            "{deg}°: the lit area shrank, {last_lit} to {lit_count} px"
        );
        last_lit = lit_count;
        if deg == 60 {
            at_60 = Some(image.clone());
        }
        if !ANGLES.contains(&(deg as f32)) {
            continue;
        }
        // At a mask's angle: each face pixel lit as the mask says at its UV, but within 2 px of
        // the mask's boundary (2 px here is 2.75 mask texels).
        let mask_lit = |u: f32, v: f32| lit_in_mask(deg as f32, u, v);
        let texel = 1.0 / MASK as f32;
        let mut wrong = Vec::new();
        for y in 0..SIZE {
            for x in 0..SIZE {
                if !inside(x, y) {
                    continue;
                }
                let (wx, wy) = world_of(x, y);
                let (u, v) = (0.5 + wx / 1.6, 0.5 - wy / 2.1);
                let near = (-3..=3).any(|du| {
                    (-3..=3).any(|dv| {
                        mask_lit(u + du as f32 * texel, v + dv as f32 * texel) == lit(x, y)
                    })
                });
                if !near {
                    wrong.push((x, y));
                }
            }
        }
        assert!(
            wrong.is_empty(),
            "{deg}°: {} pixels off the mask, e.g. {:?}",
            wrong.len(),
            &wrong[..wrong.len().min(5)]
        );
        // The inspector names the light's angle and the threshold at a pixel, and whether it is lit.
        let probed = renderer
            .probe_pixels(&camera, &[(SIZE / 2, SIZE / 2)])
            .unwrap();
        let report = toonbox::inspect::report(doc.scene(), &probed[0], (SIZE, SIZE));
        let face = &report["face_shadow"];
        let angle = face["light_angle_deg"].as_f64().unwrap();
        assert!(
            (angle - deg as f64).abs() < 0.1,
            "{deg}°: the inspector says {angle}"
        );
        let threshold = face["threshold_deg"].as_f64().unwrap();
        assert_eq!(face["lit"], threshold >= angle, "{report}");
        assert_eq!(
            face["lit"],
            lit(SIZE / 2, SIZE / 2),
            "{deg}°: {face} at the centre"
        );
        assert_eq!(face["mirrored"], false);
        checked_masks += 1;
    }
    assert_eq!(checked_masks, ANGLES.len());
    // The light on the face's left at 60°: the map read mirrored, the 60° frame mirrored.
    let a = 60f32.to_radians();
    doc.edit(
        Changes {
            objects: true,
            ..Default::default()
        },
        |s| {
            s.lights.directional[0].direction = -glam::Vec3::new(-a.sin(), 0.0, a.cos());
            true
        },
    );
    let changes = doc.poll();
    renderer.apply(&changes, doc.inputs());
    let left = renderer.render_rgba(&camera).expect("render");
    let right = at_60.expect("the 60° frame");
    let lit_in = |im: &image::RgbaImage, x: u32, y: u32| im.get_pixel(x, y).0[0] > 200;
    let mut differ = 0;
    for y in 0..SIZE {
        for x in 2..SIZE - 2 {
            let mirrored = SIZE - 1 - x;
            let same =
                (mirrored - 1..=mirrored + 1).any(|m| lit_in(&right, m, y) == lit_in(&left, x, y));
            differ += (!same && left.get_pixel(x, y).0[..3] != [0, 0, 0]) as usize;
        }
    }
    assert_eq!(
        differ, 0,
        "the light on the left is not the mirror of the right"
    );
    assert!(last_lit > 0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The face lab (`scenes/face_lab.ron`): each head through its own camera, a golden each (looked
/// at: the N·L blotches, the map's clean edge, the smoothed transfer, the band under the fringe,
/// the sheen, the authored colours, the linked light's tint on its head alone).
#[test]
fn the_face_lab_heads() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/face_lab.ron");
    let doc = Document::open(&SceneSource {
        scene: Some(path),
        ..Default::default()
    })
    .unwrap();
    assert!(
        doc.assets().warnings.is_empty(),
        "{:?}",
        doc.assets().warnings
    );
    let cameras: Vec<String> = (doc.scene().cameras.iter())
        .map(|c| c.name.clone())
        .filter(|n| n != "front")
        .collect();
    assert_eq!(cameras.len(), 7);
    for (i, camera) in cameras.iter().enumerate() {
        let image =
            toonbox::cli::render_image(gpu(), &doc, Some(camera), (160, 160), Default::default())
                .expect("render");
        common::assert_golden(&format!("face_lab_{}", i + 1), &image);
    }
}
