//! Per-object looks: which terms a light's colour tints (the authored colours exact under a
//! coloured light); a MatCap looked up by the view-space normal (each pixel the texel at the
//! analytic sphere's normal).

use crate::common;

use std::collections::BTreeSet;

use common::{gpu, test_scene};
use toonbox::render::{Background, Renderer, View};

const SIZE: (u32, u32) = (320, 192);

/// A linear value as an 8-bit sRGB level.
fn srgb8(l: f64) -> u8 {
    let s = if l <= 0.0031308 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round().clamp(0.0, 255.0) as u8
}

fn linear(s: f64) -> f64 {
    if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

#[test]
fn with_light_colour_off_the_authored_base_and_shade_come_out_exactly() {
    let doc = test_scene("light_color.ron");
    let camera = doc.scene().cameras[0].clone();
    let mut renderer = Renderer::new(gpu(), doc.inputs(), SIZE.0, SIZE.1);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    renderer.settings.view = View::Lit;
    renderer.settings.background = Some(Background::Color([0.0; 3]));
    let image = renderer.render_rgba(&camera).expect("render");

    let authored = [0.8, 0.4, 0.6];
    let base: [u8; 3] = authored.map(|c: f64| (c * 255.0).round() as u8);
    let shade: [u8; 3] = authored.map(|c| srgb8(linear(c) * 0.35));
    let colours = |x0: u32, x1: u32| -> BTreeSet<[u8; 3]> {
        (image.enumerate_pixels())
            .filter(|(x, _, p)| (x0..x1).contains(x) && p.0[..3] != [0, 0, 0])
            .map(|(_, _, p)| [p.0[0], p.0[1], p.0[2]])
            .collect()
    };
    // The right sphere: only the authored base and the authored shade, both present.
    let right = colours(SIZE.0 / 2, SIZE.0);
    assert_eq!(
        right,
        BTreeSet::from([base, shade]),
        "base {base:?}, shade {shade:?}"
    );
    // The left sphere, the light's colour on: neither authored colour anywhere, both bands tinted.
    let left = colours(0, SIZE.0 / 2);
    assert!(left.len() >= 2, "{left:?}");
    assert!(!left.contains(&base) && !left.contains(&shade), "{left:?}");
}

/// A project of its own with `scene` (RON) and a 256² MatCap whose texel (x, y) is (x, y, 64):
/// a pixel's colour then says where it looked the MatCap up.
fn matcap_project(name: &str, scene: &str) -> toonbox::document::Document {
    let dir = common::temp("looks", name);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let gradient =
        image::RgbaImage::from_fn(256, 256, |x, y| image::Rgba([x as u8, y as u8, 64, 255]));
    gradient.save(dir.join("assets/matcap.png")).unwrap();
    std::fs::write(dir.join("scenes/matcap.ron"), scene).unwrap();
    toonbox::document::Document::open(&toonbox::document::SceneSource {
        scene: Some(dir.join("scenes/matcap.ron")),
        ..Default::default()
    })
    .unwrap()
}

#[test]
fn a_matcap_pixel_is_the_texel_at_its_view_space_normal() {
    let doc = matcap_project(
        "matcap",
        r#"Scene(
    cameras: [Camera(name: "front", eye: (0.0, 0.0, 4.0), target: (0.0, 0.0, 0.0), fov_y_deg: 45.0, near: 0.5, far: 20.0)],
    lights: Lights(ambient: Ambient(intensity: 0.0)),
    ramps: {"flat": Ramp(stops: [Stop(at: 0.0, value: (0.0, 0.0, 0.0))])},
    materials: {
        "chrome": Material(albedo: Color((1.0, 1.0, 1.0)), ramp: "flat", ka: 0.0, kd: 0.0, ks: 0.0,
            matcap: Matcap(texture: "assets/matcap.png")),
    },
    objects: [Object(name: "ball", mesh: "assets/meshes/sphere.obj", material: "chrome")],
)"#,
    );
    let camera = doc.scene().cameras[0].clone();
    let mut renderer = Renderer::new(gpu(), doc.inputs(), SIZE.0, SIZE.1);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    renderer.settings.view = View::Lit;
    renderer.settings.background = Some(Background::Color([0.0; 3]));
    let image = renderer.render_rgba(&camera).expect("render");

    // Each pixel on the ball: the analytic sphere's normal there, in view space, and the texel
    // a bilinear lookup at its MatCap coordinate gives.
    let aspect = SIZE.0 as f32 / SIZE.1 as f32;
    let (view, projection) = (camera.view(), camera.projection(aspect));
    let inverse = (projection * view).inverse();
    let (mut checked, mut worst, mut sum) = (0, 0.0f32, 0.0f32);
    for (x, y, p) in image.enumerate_pixels() {
        let ndc = glam::Vec2::new(
            (x as f32 + 0.5) / SIZE.0 as f32 * 2.0 - 1.0,
            1.0 - (y as f32 + 0.5) / SIZE.1 as f32 * 2.0,
        );
        let unproject = |z: f32| {
            let q = inverse * glam::Vec4::new(ndc.x, ndc.y, z, 1.0);
            q.truncate() / q.w
        };
        let (origin, far) = (unproject(0.0), unproject(1.0));
        let dir = (far - origin).normalize();
        let b = origin.dot(dir);
        let disc = b * b - (origin.length_squared() - 1.0);
        // Inside the silhouette by a margin (the mesh is a polygon: its rim is not the sphere's).
        if disc < 0.05 {
            continue;
        }
        let hit = origin + dir * (-b - disc.sqrt());
        let n = (view * hit.normalize().extend(0.0)).truncate().normalize();
        let uv = glam::Vec2::new(n.x * 0.5 + 0.5, 0.5 - n.y * 0.5);
        let expected = (uv * 256.0 - 0.5).clamp(glam::Vec2::ZERO, glam::Vec2::splat(255.0));
        let got = glam::Vec2::new(p.0[0] as f32, p.0[1] as f32);
        let error = (got - expected).abs().max_element();
        worst = worst.max(error);
        sum += error;
        checked += 1;
        assert_eq!(p.0[2], 64, "({x}, {y}): blue is the texture's");
    }
    assert!(checked > 5000, "{checked} pixels on the ball");
    let mean = sum / checked as f32;
    // A level or two from the mesh's interpolated normals against the analytic sphere's.
    assert!(
        mean < 2.0 && worst < 8.0,
        "mean {mean:.2}, worst {worst:.2} levels"
    );
}
