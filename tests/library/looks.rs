//! Per-object looks: which terms a light's colour tints (the authored colours exact under a
//! coloured light); a MatCap looked up by the view-space normal (each pixel the texel at the
//! analytic sphere's normal); light and shadow linking (an unlinked object gets no light and casts
//! no shadow, one outside `shadows_only` receives none, against the geometry).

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
    let (image, _) = lit_view(&test_scene("light_color.ron"));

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

/// The lit view of `doc` through its first camera, on black, at `SIZE`.
fn lit_view(doc: &toonbox::document::Document) -> (image::RgbaImage, toonbox::scene::Camera) {
    let camera = doc.scene().cameras[0].clone();
    let mut renderer = Renderer::new(gpu(), doc.inputs(), SIZE.0, SIZE.1);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    renderer.settings.view = View::Lit;
    renderer.settings.background = Some(Background::Color([0.0; 3]));
    (renderer.render_rgba(&camera).expect("render"), camera)
}

/// A fresh project (the built-in one) named `name` with `scene` as `scenes/test.ron` and `files`
/// written beside it, opened.
fn project_with(name: &str, scene: &str, files: &[(&str, Vec<u8>)]) -> toonbox::document::Document {
    let dir = common::temp("looks", name);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    for (path, bytes) in files {
        std::fs::write(dir.join(path), bytes).unwrap();
    }
    std::fs::write(dir.join("scenes/test.ron"), scene).unwrap();
    toonbox::document::Document::open(&toonbox::document::SceneSource {
        scene: Some(dir.join("scenes/test.ron")),
        ..Default::default()
    })
    .unwrap()
}

/// A project of its own with `scene` (RON) and a 256² MatCap whose texel (x, y) is (x, y, 64):
/// a pixel's colour then says where it looked the MatCap up.
fn matcap_project(name: &str, scene: &str) -> toonbox::document::Document {
    let gradient =
        image::RgbaImage::from_fn(256, 256, |x, y| image::Rgba([x as u8, y as u8, 64, 255]));
    let mut png = std::io::Cursor::new(Vec::new());
    gradient
        .write_to(&mut png, image::ImageFormat::Png)
        .unwrap();
    project_with(name, scene, &[("assets/matcap.png", png.into_inner())])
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
    let (image, camera) = lit_view(&doc);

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

/// Whether the segment from `p` toward the light (straight up, far) passes through the sphere.
fn blocked_upward(p: glam::Vec3, centre: glam::Vec3, radius: f32) -> bool {
    centre.y > p.y && glam::Vec2::new(p.x - centre.x, p.z - centre.z).length() < radius
}

#[test]
fn a_light_lights_and_shadows_only_what_it_links() {
    let doc = test_scene("linking.ron");
    let scene = doc.scene();
    let camera = scene.cameras[0].clone();
    let mut renderer = Renderer::new(gpu(), doc.inputs(), SIZE.0, SIZE.1);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    renderer.settings.background = Some(Background::Color([0.0; 3]));
    renderer.settings.view = View::Directional;
    let directional = renderer.render_rgba(&camera).expect("render");
    let (lit_ball, exempt, unlinked) = (
        glam::Vec3::new(-1.6, 2.4, 0.0),
        glam::Vec3::new(-1.6, 0.5, 0.0),
        glam::Vec3::new(1.6, 2.4, 0.0),
    );
    // World points to probe: rings on the floor under each ball, the balls' upper sides.
    let view_proj = camera.projection(SIZE.0 as f32 / SIZE.1 as f32) * camera.view();
    let pixel_of = |p: glam::Vec3| {
        let c = view_proj * p.extend(1.0);
        let (x, y) = (c.x / c.w, c.y / c.w);
        let px = ((x * 0.5 + 0.5) * SIZE.0 as f32) as u32;
        let py = ((0.5 - y * 0.5) * SIZE.1 as f32) as u32;
        (px.min(SIZE.0 - 1), py.min(SIZE.1 - 1))
    };
    let ring = |centre: glam::Vec3, radii: &[f32]| -> Vec<glam::Vec3> {
        (radii.iter())
            .flat_map(|&r| {
                (0..12).map(move |k| {
                    let a = k as f32 * std::f32::consts::TAU / 12.0;
                    glam::Vec3::new(centre.x + r * a.cos(), 0.0, centre.z + r * a.sin())
                })
            })
            .collect()
    };
    let upper = |centre: glam::Vec3, radius: f32| -> Vec<glam::Vec3> {
        (0..9)
            .map(|k| {
                let (dx, dz) = ((k % 3) as f32 - 1.0, (k / 3) as f32 - 0.5);
                centre + glam::Vec3::new(dx * 0.5, 1.0, dz * 0.5).normalize() * radius
            })
            .collect()
    };
    let points: Vec<glam::Vec3> = [
        ring(lit_ball, &[0.55, 0.8]),
        ring(unlinked, &[0.3, 0.6, 0.9]),
        upper(exempt, 0.4),
        upper(lit_ball, 1.0),
        upper(unlinked, 1.0),
    ]
    .concat();
    let pixels: Vec<(u32, u32)> = points.iter().map(|p| pixel_of(*p)).collect();
    let probed = renderer.probe_pixels(&camera, &pixels).unwrap();
    let mut counts = std::collections::BTreeMap::<&str, usize>::new();
    for p in &probed {
        let report = toonbox::inspect::report(scene, p, SIZE);
        let Some(object) = report["object"].as_str() else {
            continue;
        };
        let light = &report["lights"][0];
        let shadow = light["shadow"].as_f64().unwrap();
        let nl = light["n_dot_l"].as_f64().unwrap();
        let at = glam::Vec3::from_array(
            [0, 1, 2].map(|c| report["position"][c].as_f64().unwrap() as f32),
        );
        let (x, y) = p.pixel;
        let shown = directional.get_pixel(x, y).0;
        let flat = |c: glam::Vec3| glam::Vec2::new(at.x - c.x, at.z - c.z).length();
        match object {
            // No light from it: the inspector says so, and the directional view is black.
            "unlinked" => {
                assert_eq!(light["linked"], false, "{report}");
                assert_eq!(shown[..3], [0, 0, 0], "({x}, {y}) on the unlinked ball");
                *counts.entry("unlinked").or_default() += 1;
            }
            // Shadowed where the linked ball is above, never under the unlinked ball.
            "floor" if flat(lit_ball) < 0.9 => {
                assert_eq!(light["linked"], true);
                assert!(
                    shadow < 0.5,
                    "({x}, {y}) {at}: under the linked ball, lit ({shadow})"
                );
                *counts.entry("floor in its shadow").or_default() += 1;
            }
            "floor" if flat(unlinked) < 1.0 => {
                assert!(
                    shadow > 0.5,
                    "({x}, {y}) {at}: the unlinked ball cast a shadow"
                );
                assert!(shown[..3] != [0, 0, 0]);
                *counts.entry("floor under the unlinked ball").or_default() += 1;
            }
            // Lit by the light, in the linked ball's shadow, but not a receiver of it.
            "exempt" if nl > 0.05 => {
                assert!(
                    blocked_upward(at, lit_ball, 1.0),
                    "{at} is not below the ball"
                );
                assert!(
                    shadow > 0.99,
                    "({x}, {y}): the exempt ball took the shadow ({shadow})"
                );
                assert!(shown[..3] != [0, 0, 0]);
                *counts.entry("exempt, lit side").or_default() += 1;
            }
            "lit" if nl > 0.05 => {
                assert!(
                    shadow > 0.99 && shown[..3] != [0, 0, 0],
                    "({x}, {y}) {report}"
                );
                *counts.entry("lit, lit side").or_default() += 1;
            }
            _ => {}
        }
    }
    for (what, least) in [
        ("unlinked", 6),
        ("floor in its shadow", 6),
        ("floor under the unlinked ball", 12),
        ("exempt, lit side", 4),
        ("lit, lit side", 6),
    ] {
        let n = counts.get(what).copied().unwrap_or(0);
        assert!(n >= least, "{what}: {n} probed pixels ({counts:?})");
    }
}

/// A faceted unit UV sphere as OBJ text: `segments` around, `rings` down, one normal per face.
fn faceted_sphere(segments: u32, rings: u32) -> String {
    let mut text = String::from("# a faceted UV sphere made by tests/library/looks.rs\n");
    let point = |i: u32, j: u32| {
        let (theta, phi) = (
            i as f32 / segments as f32 * std::f32::consts::TAU,
            j as f32 / rings as f32 * std::f32::consts::PI,
        );
        glam::Vec3::new(phi.sin() * theta.cos(), phi.cos(), phi.sin() * theta.sin())
    };
    for j in 0..=rings {
        for i in 0..=segments {
            let p = point(i, j);
            text += &format!("v {} {} {}\n", p.x, p.y, p.z);
        }
    }
    let index = |i: u32, j: u32| j * (segments + 1) + i + 1;
    let mut normal = 0;
    for j in 0..rings {
        for i in 0..segments {
            // Counter-clockwise seen from outside.
            let quad = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let centre = quad.iter().map(|&(a, b)| point(a, b)).sum::<glam::Vec3>() / 4.0;
            let n = centre.normalize();
            text += &format!("vn {} {} {}\n", n.x, n.y, n.z);
            normal += 1;
            let corner = |(a, b): (u32, u32)| format!("{}//{normal}", index(a, b));
            text += &format!(
                "f {} {} {}\nf {} {} {}\n",
                corner(quad[0]),
                corner(quad[1]),
                corner(quad[2]),
                corner(quad[0]),
                corner(quad[2]),
                corner(quad[3])
            );
        }
    }
    text
}

/// The lit view of a faceted sphere under one light, its band edge at N·L = 0.5, with
/// `shading_normals` (RON, or none).
fn banded_sphere(name: &str, shading_normals: Option<&str>) -> image::RgbaImage {
    let normals = shading_normals.map_or(String::new(), |n| format!(", shading_normals: {n}"));
    let scene = format!(
        r#"Scene(
    cameras: [Camera(name: "front", eye: (0.0, 0.0, 4.0), target: (0.0, 0.0, 0.0), fov_y_deg: 45.0, near: 0.5, far: 20.0)],
    lights: Lights(ambient: Ambient(intensity: 0.0),
        directional: [Directional(direction: (-0.6, 0.0, -0.8))]),
    ramps: {{"edge": Ramp(mode: Step, stops: [Stop(at: 0.0, value: (0.3, 0.3, 0.3)), Stop(at: 0.5, value: (1.0, 1.0, 1.0))])}},
    materials: {{"white": Material(albedo: Color((1.0, 1.0, 1.0)), ramp: "edge", ka: 0.0, ks: 0.0)}},
    objects: [Object(name: "ball", mesh: "assets/meshes/faceted.obj", material: "white"{normals})],
)"#
    );
    let mesh = faceted_sphere(16, 8).into_bytes();
    lit_view(&project_with(
        name,
        &scene,
        &[("assets/meshes/faceted.obj", mesh)],
    ))
    .0
}

/// The pixels whose band differs from the analytic unit sphere's (lit where N·L ≥ 0.5) by more
/// than `tolerance` px: a pixel counts only if no pixel within `tolerance` of it has its band in
/// the analytic image.
fn band_errors(image: &image::RgbaImage, tolerance: i32) -> usize {
    let camera = toonbox::scene::Camera {
        name: "front".into(),
        eye: glam::Vec3::new(0.0, 0.0, 4.0),
        target: glam::Vec3::ZERO,
        fov_y_deg: 45.0,
        near: 0.5,
        far: 20.0,
    };
    let inverse = (camera.projection(SIZE.0 as f32 / SIZE.1 as f32) * camera.view()).inverse();
    let l = glam::Vec3::new(0.6, 0.0, 0.8);
    // The analytic band at each pixel: None off the sphere.
    let truth = |x: i32, y: i32| -> Option<bool> {
        let ndc = glam::Vec2::new(
            (x as f32 + 0.5) / SIZE.0 as f32 * 2.0 - 1.0,
            1.0 - (y as f32 + 0.5) / SIZE.1 as f32 * 2.0,
        );
        let unproject = |z: f32| {
            let q = inverse * glam::Vec4::new(ndc.x, ndc.y, z, 1.0);
            q.truncate() / q.w
        };
        let origin = unproject(0.0);
        let dir = (unproject(1.0) - origin).normalize();
        let b = origin.dot(dir);
        let disc = b * b - (origin.length_squared() - 1.0);
        (disc >= 0.0).then(|| (origin + dir * (-b - disc.sqrt())).normalize().dot(l) >= 0.5)
    };
    // Well inside the silhouette: there the polygon's surface and the sphere's are far apart.
    let inside =
        |x: i32, y: i32| (-4..=4).all(|dy| (-4..=4).all(|dx| truth(x + dx, y + dy).is_some()));
    let mut errors = 0;
    for (x, y, p) in image.enumerate_pixels() {
        let (x, y) = (x as i32, y as i32);
        if p.0[..3] == [0, 0, 0] || !inside(x, y) {
            continue;
        }
        let lit = p.0[0] > 200;
        let near = (-tolerance..=tolerance)
            .flat_map(|dy| (-tolerance..=tolerance).map(move |dx| (dx, dy)))
            .any(|(dx, dy)| truth(x + dx, y + dy) == Some(lit));
        errors += (!near) as usize;
    }
    errors
}

#[test]
fn transferred_normals_shade_a_faceted_sphere_as_the_sphere() {
    let faceted = banded_sphere("faceted", None);
    let none = banded_sphere("amount-0", Some("Transfer(proxy: Sphere, amount: 0.0)"));
    assert!(faceted == none, "amount 0 changed the image");
    // The facets' flat normals put the band edge off the sphere's by more than 2 px: the test
    // can tell them apart.
    assert!(
        band_errors(&faceted, 2) > 50,
        "{} off",
        band_errors(&faceted, 2)
    );
    for (name, normals, tolerance) in [
        ("sphere", "Transfer(proxy: Sphere, amount: 1.0)", 2),
        (
            "ellipsoid",
            "Transfer(proxy: Ellipsoid(center: (0.0, 0.0, 0.0), radii: (1.0, 1.0, 1.0)), amount: 1.0)",
            2,
        ),
        // The nearest vertex of the built-in sphere (4,512 vertices): a few degrees coarser.
        (
            "mesh",
            "Transfer(proxy: Mesh(\"assets/meshes/sphere.obj\"), amount: 1.0)",
            3,
        ),
    ] {
        let image = banded_sphere(name, Some(normals));
        let errors = band_errors(&image, tolerance);
        assert_eq!(
            errors, 0,
            "{name}: {errors} pixels beyond {tolerance} px of the sphere's band"
        );
    }
}

/// The face-and-fringe scene of the hair-shadow test, the face receiving it or not.
fn fringe(name: &str, receives: bool) -> (image::RgbaImage, toonbox::scene::Camera) {
    let receiver = if receives {
        ", hair_shadow: HairShadow(width: 14.0, color: (0.5, 0.5, 0.5))"
    } else {
        ""
    };
    let scene = format!(
        r#"Scene(
    cameras: [Camera(name: "front", eye: (0.0, 0.3, 6.0), target: (0.0, 0.2, 0.0), fov_y_deg: 30.0, near: 0.5, far: 20.0)],
    lights: Lights(ambient: Ambient(intensity: 0.2), directional: [Directional(direction: (-0.3, -0.8, -0.5))]),
    ramps: {{"two": Ramp(mode: Step, stops: [Stop(at: 0.0, value: (0.45, 0.45, 0.5)), Stop(at: 0.3, value: (1.0, 1.0, 1.0))])}},
    materials: {{
        "skin": Material(albedo: Color((1.0, 0.85, 0.75)), ramp: "two", ks: 0.0{receiver}),
        "hair": Material(albedo: Color((0.25, 0.2, 0.45)), ramp: "two", ks: 0.0, casts_hair_shadow: true),
    }},
    objects: [
        Object(name: "head", mesh: "assets/meshes/head.obj", material: "skin"),
        Object(name: "fringe", mesh: "assets/meshes/sphere.obj", material: "hair", position: (0.0, 0.95, 0.25), scale: (0.85, 0.35, 0.75)),
    ],
)"#
    );
    lit_view(&project_with(name, &scene, &[]))
}

#[test]
fn the_hair_shadow_darkens_the_face_only_beside_the_hair_toward_the_light() {
    let (with, camera) = fringe("hair-on", true);
    let (without, _) = fringe("hair-off", false);
    let hair = |p: &image::Rgba<u8>| p.0[2] > p.0[0] && p.0[..3] != [0, 0, 0];
    // The direction toward the light on the screen, as the pass finds it.
    let view_proj = camera.projection(SIZE.0 as f32 / SIZE.1 as f32) * camera.view();
    let toward = view_proj * glam::Vec4::new(0.3, 0.8, 0.5, 0.0);
    let d = glam::Vec2::new(toward.x * SIZE.0 as f32, -toward.y * SIZE.1 as f32).normalize();
    let mut darkened = 0;
    for (x, y, p) in with.enumerate_pixels() {
        let q = without.get_pixel(x, y);
        if p == q {
            continue;
        }
        darkened += 1;
        // Only the face changes, multiplied by the receiver's colour (8-bit rounding).
        assert!(
            !hair(q) && q.0[..3] != [0, 0, 0],
            "({x}, {y}) changed off the face"
        );
        for c in 0..3 {
            // The colour is sRGB as authored: half grey is 0.214 in linear light.
            let factor = toonbox::color::srgb_to_linear(0.5);
            let linear = toonbox::color::srgb_to_linear(q.0[c] as f32 / 255.0) * factor;
            let half = toonbox::color::linear_to_srgb(linear) * 255.0;
            assert!(
                (p.0[c] as f32 - half).abs() <= 1.5,
                "({x}, {y}): {p:?} from {q:?}"
            );
        }
        // Hair lies 14 px from it toward the light (a pixel either way for the rounding).
        let at = glam::Vec2::new(x as f32 + 0.5, y as f32 + 0.5) + d * 14.0;
        let near_hair = (-1..=1).any(|dy| {
            (-1..=1).any(|dx| {
                let (hx, hy) = (at.x as i32 + dx, at.y as i32 + dy);
                (0..SIZE.0 as i32).contains(&hx)
                    && (0..SIZE.1 as i32).contains(&hy)
                    && hair(without.get_pixel(hx as u32, hy as u32))
            })
        });
        assert!(
            near_hair,
            "({x}, {y}) darkened with no hair toward the light"
        );
    }
    assert!(darkened > 100, "{darkened} pixels darkened");
}
