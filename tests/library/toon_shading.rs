//! Toon shading beyond the reference, checked against geometry worked out by hand:
//! - cast shadows of a sphere on a plane (directional and spot light) and of six balls on the walls
//!   of a box around a point light (each through a different face of its cube map) lie where the
//!   analytic projection says, within 2 px of its boundary, and nowhere else;
//! - a shadowed pixel takes the ramp's first band times the light colour (not a darkened lit band);
//! - a rim ring starts at the analytic n·v threshold, and its mask keeps it where it was asked;
//! - a 2D ramp's band changes with depth where its second axis says (and the ramp-coords view
//!   carries that coordinate); PCF softens a shadow edge.

use crate::common;

use std::path::PathBuf;

use common::{assert_golden, gpu, test_scene};
use glam::{Vec3, Vec4Swizzles};
use image::RgbaImage;
use toonbox::document::{Document, SceneSource};
use toonbox::render::{Background, Renderer, View};
use toonbox::scene::Camera;

const SIZE: (u32, u32) = (320, 192);
const TOLERANCE_PX: i32 = 2;

fn render(doc: &Document, camera: &Camera, view: View) -> RgbaImage {
    let mut renderer = Renderer::new(gpu(), doc.inputs(), SIZE.0, SIZE.1);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    renderer.settings.view = view;
    renderer.settings.background = Some(Background::Color([0.0; 3]));
    renderer.render_rgba(camera).expect("render")
}

/// A linear value as the sRGB readback holds it, 0..255 (not rounded).
fn srgb_255(l: f32) -> f32 {
    255.0
        * if l <= 0.0031308 {
            l * 12.92
        } else {
            1.055 * l.powf(1.0 / 2.4) - 0.055
        }
}

/// The world-space ray through the centre of pixel (x, y).
fn pixel_ray(camera: &Camera, x: u32, y: u32) -> (Vec3, Vec3) {
    let aspect = SIZE.0 as f32 / SIZE.1 as f32;
    let inverse = (camera.projection(aspect) * camera.view()).inverse();
    let ndc_x = (x as f32 + 0.5) / SIZE.0 as f32 * 2.0 - 1.0;
    let ndc_y = 1.0 - (y as f32 + 0.5) / SIZE.1 as f32 * 2.0;
    let unproject = |z: f32| {
        let p = inverse * glam::Vec4::new(ndc_x, ndc_y, z, 1.0);
        p.xyz() / p.w
    };
    let near = unproject(0.0);
    (near, (unproject(1.0) - near).normalize())
}

/// The nearest t > 0 at which the ray hits the sphere, if it does.
fn hit_sphere(origin: Vec3, dir: Vec3, centre: Vec3, radius: f32) -> Option<f32> {
    let oc = origin - centre;
    let b = oc.dot(dir);
    let disc = b * b - (oc.length_squared() - radius * radius);
    (disc >= 0.0).then(|| -b - disc.sqrt()).filter(|t| *t > 0.0)
}

/// Whether the segment from `p` to `q` passes through the sphere.
fn segment_blocked(p: Vec3, q: Vec3, centre: Vec3, radius: f32) -> bool {
    let d = q - p;
    let t = ((centre - p).dot(d) / d.length_squared()).clamp(0.0, 1.0);
    (p + d * t).distance(centre) < radius
}

/// What the analytic model says a pixel shows.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Truth {
    /// A caster, or anything the test does not judge.
    Other,
    Lit,
    Shadowed,
}

/// Compares `shadowed(pixel)` from a render with the analytic truth: every pixel where they differ
/// must lie within `TOLERANCE_PX` of a pixel of another class (the analytic boundary). Returns the
/// number of shadowed and lit pixels judged.
fn assert_matches(
    what: &str,
    truth: &[Truth],
    shadowed: impl Fn(u32, u32) -> bool,
) -> (usize, usize) {
    let (w, h) = (SIZE.0 as i32, SIZE.1 as i32);
    let at = |x: i32, y: i32| truth[(y * w + x) as usize];
    let near_boundary = |x: i32, y: i32| {
        let own = at(x, y);
        (-TOLERANCE_PX..=TOLERANCE_PX).any(|dy| {
            (-TOLERANCE_PX..=TOLERANCE_PX).any(|dx| {
                let (nx, ny) = (x + dx, y + dy);
                nx >= 0 && ny >= 0 && nx < w && ny < h && at(nx, ny) != own
            })
        })
    };
    let (mut shadow, mut lit, mut wrong) = (0, 0, Vec::new());
    for y in 0..h {
        for x in 0..w {
            let expected = match at(x, y) {
                Truth::Other => continue,
                Truth::Lit => false,
                Truth::Shadowed => true,
            };
            if expected {
                shadow += 1;
            } else {
                lit += 1;
            }
            if shadowed(x as u32, y as u32) != expected && !near_boundary(x, y) {
                wrong.push((x, y, expected));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "{what}: {} pixel(s) more than {TOLERANCE_PX} px from the analytic shadow boundary disagree \
         with it, e.g. {:?} (x, y, expected shadowed)",
        wrong.len(),
        &wrong[..wrong.len().min(8)]
    );
    (shadow, lit)
}

const BALL: (Vec3, f32) = (Vec3::new(0.0, 2.0, 0.0), 1.0);

/// The sphere-over-plane scene: per pixel, whether the plane point it shows is shadowed from a
/// light at `light(p)` (a point to test the segment to).
fn plane_truth(camera: &Camera, light: impl Fn(Vec3) -> Vec3) -> Vec<Truth> {
    let mut truth = Vec::new();
    for y in 0..SIZE.1 {
        for x in 0..SIZE.0 {
            let (o, d) = pixel_ray(camera, x, y);
            let t_plane = -o.y / d.y;
            let on_ball = hit_sphere(o, d, BALL.0, BALL.1).is_some();
            truth.push(if on_ball || d.y >= 0.0 || t_plane <= 0.0 {
                Truth::Other
            } else {
                let p = o + d * t_plane;
                if segment_blocked(p, light(p), BALL.0, BALL.1) {
                    Truth::Shadowed
                } else {
                    Truth::Lit
                }
            });
        }
    }
    truth
}

#[test]
fn directional_and_spot_shadows_lie_on_the_analytic_projection() {
    let doc = test_scene("shadow_sphere.ron");
    let camera = doc.scene().camera(None).unwrap().clone();
    let image = render(&doc, &camera, View::Shadows);
    assert_golden("sphere_shadows", &image);

    let sun = doc.scene().lights.directional[0].direction.normalize();
    let truth = plane_truth(&camera, |p| p - sun * 100.0);
    let (shadow, lit) = assert_matches("directional", &truth, |x, y| {
        image.get_pixel(x, y).0[0] < 128
    });
    assert!(shadow > 1000 && lit > 10000, "{shadow} shadowed, {lit} lit");

    let spot = &doc.scene().lights.spot[0];
    let cos_cone = spot.cone_deg.to_radians().cos();
    let inside_cone = |p: Vec3| (p - spot.position).normalize().dot(spot.direction) >= cos_cone;
    let mut truth = plane_truth(&camera, |_| spot.position);
    // The shadows view shows the spot's term inside its cone only.
    for (i, t) in truth.iter_mut().enumerate() {
        let (o, d) = pixel_ray(&camera, i as u32 % SIZE.0, i as u32 / SIZE.0);
        if *t == Truth::Shadowed && !inside_cone(o + d * (-o.y / d.y)) {
            *t = Truth::Other;
        }
    }
    let (shadow, lit) = assert_matches("spot", &truth, |x, y| image.get_pixel(x, y).0[2] < 128);
    assert!(shadow > 1000 && lit > 10000, "{shadow} shadowed, {lit} lit");
}

#[test]
fn a_shadowed_pixel_takes_the_first_band_of_the_ramp() {
    let doc = test_scene("shadow_sphere.ron");
    let camera = doc.scene().camera(None).unwrap().clone();
    let image = render(&doc, &camera, View::Directional);
    let sun = doc.scene().lights.directional[0].direction.normalize();
    let truth = plane_truth(&camera, |p| p - sun * 100.0);
    // The ramp's first band (0.2, 0.3, 0.5) times a white light, in the sRGB readback; the lit
    // plane (N·L = 0.83) takes the band of 1.0.
    let srgb = |l: f32| srgb_255(l).round();
    let first_band = [0.2, 0.3, 0.5].map(srgb);
    let (w, h) = (SIZE.0 as i32, SIZE.1 as i32);
    let interior = |x: i32, y: i32, class: Truth| {
        (-3..=3).all(|dy| {
            (-3..=3).all(|dx| {
                let (nx, ny) = (x + dx, y + dy);
                nx >= 0 && ny >= 0 && nx < w && ny < h && truth[(ny * w + nx) as usize] == class
            })
        })
    };
    let (mut shadowed, mut lit) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let p = image.get_pixel(x as u32, y as u32).0;
            let class = truth[(y * w + x) as usize];
            if class == Truth::Shadowed && interior(x, y, class) {
                shadowed += 1;
                for c in 0..3 {
                    assert!(
                        (p[c] as f32 - first_band[c]).abs() <= 2.0,
                        "shadowed pixel ({x}, {y}) is {p:?}, expected the first band {first_band:?}"
                    );
                }
            } else if class == Truth::Lit && interior(x, y, class) {
                lit += 1;
                assert!(
                    p[..3].iter().all(|&c| c >= 253),
                    "lit pixel ({x}, {y}) is {p:?}"
                );
            }
        }
    }
    assert!(
        shadowed > 500 && lit > 5000,
        "{shadowed} shadowed, {lit} lit"
    );
}

#[test]
fn a_point_light_shadows_through_all_six_faces_of_its_cube_map() {
    let doc = test_scene("shadow_box.ron");
    let light = doc.scene().lights.point[0].position;
    let balls: Vec<(Vec3, f32)> = (doc.scene().objects.iter())
        .filter(|o| o.name.starts_with("ball"))
        .map(|o| (o.position, o.scale.x))
        .collect();
    assert_eq!(balls.len(), 6);
    let mut faces_seen = Vec::new();
    for ball in &balls {
        // Look at the wall behind this ball from the other side of the light, so the ball does
        // not hide its own shadow.
        let axis = ball.0.normalize();
        let major = Vec3::from(
            axis.to_array()
                .map(|c| if c.abs() > 0.9 { c.signum() } else { 0.0 }),
        );
        let offset = ball.0 - major * ball.0.dot(major);
        let target = major * 5.0 + offset * 2.0;
        let camera = Camera {
            name: "wall".into(),
            eye: major * -1.5 - offset * 5.0,
            target,
            fov_y_deg: 60.0,
            near: 0.05,
            far: 30.0,
        };
        let image = render(&doc, &camera, View::Shadows);
        let mut truth = Vec::new();
        for y in 0..SIZE.1 {
            for x in 0..SIZE.0 {
                let (o, d) = pixel_ray(&camera, x, y);
                // The box's walls: the first |coordinate| = 5 the ray reaches.
                let t_wall = (0..3)
                    .filter(|&k| d[k].abs() > 1e-6)
                    .map(|k| (5.0 * d[k].signum() - o[k]) / d[k])
                    .fold(f32::MAX, f32::min);
                let t_ball = (balls.iter())
                    .filter_map(|b| hit_sphere(o, d, b.0, b.1))
                    .fold(f32::MAX, f32::min);
                truth.push(if t_ball < t_wall {
                    Truth::Other
                } else {
                    let p = o + d * t_wall;
                    if balls.iter().any(|b| segment_blocked(p, light, b.0, b.1)) {
                        Truth::Shadowed
                    } else {
                        Truth::Lit
                    }
                });
            }
        }
        let (shadow, lit) =
            assert_matches(&format!("point light, wall {major}"), &truth, |x, y| {
                image.get_pixel(x, y).0[1] < 128
            });
        assert!(
            shadow > 300 && lit > 3000,
            "wall {major}: {shadow} shadowed, {lit} lit"
        );
        faces_seen.push(toonbox::render::shadow_fit::cube_face(target - light));
    }
    faces_seen.sort();
    assert_eq!(
        faces_seen,
        [0, 1, 2, 3, 4, 5],
        "every face of the cube map was judged"
    );
}

#[test]
fn the_rim_starts_at_the_analytic_threshold_and_follows_its_mask() {
    let doc = test_scene("rim_spheres.ron");
    let camera = doc.scene().camera(None).unwrap().clone();
    let image = render(&doc, &camera, View::Rim);
    assert_golden("sphere_rims", &image);
    let spheres = [Vec3::new(-1.3, 0.0, 0.0), Vec3::new(1.3, 0.0, 0.0)];
    let width = 0.7;
    let mut truth = Vec::new();
    for y in 0..SIZE.1 {
        for x in 0..SIZE.0 {
            let (o, d) = pixel_ray(&camera, x, y);
            let hit = (spheres.iter().enumerate())
                .filter_map(|(i, c)| hit_sphere(o, d, *c, 1.0).map(|t| (t, i)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            truth.push(match hit {
                None => Truth::Other,
                Some((t, i)) => {
                    let p = o + d * t;
                    let n = (p - spheres[i]).normalize();
                    let nv = n.dot(-d).max(0.0);
                    // u = (width − n·v) / width, masked by n·up on the right; the ramp steps at 0.01.
                    let mask = if i == 1 { n.y.max(0.0) } else { 1.0 };
                    let u = ((width - nv) / width).clamp(0.0, 1.0) * mask;
                    if u >= 0.01 {
                        Truth::Shadowed
                    } else {
                        Truth::Lit
                    }
                }
            });
        }
    }
    let (rim, inner) = assert_matches("rim", &truth, |x, y| image.get_pixel(x, y).0[0] > 128);
    assert!(rim > 1000 && inner > 3000, "{rim} rim, {inner} inside");
    // The mask: no rim on the lower half of the right sphere, a full ring on the left one.
    let centre_y = |c: Vec3| {
        let clip = camera.projection(SIZE.0 as f32 / SIZE.1 as f32) * camera.view() * c.extend(1.0);
        ((1.0 - clip.y / clip.w) * 0.5 * SIZE.1 as f32) as u32
    };
    let rim_below = |range: std::ops::Range<u32>| {
        (centre_y(spheres[1]) + 3..SIZE.1)
            .flat_map(|y| range.clone().map(move |x| (x, y)))
            .filter(|&(x, y)| image.get_pixel(x, y).0[0] > 128)
            .count()
    };
    assert_eq!(
        rim_below(SIZE.0 / 2..SIZE.0),
        0,
        "the upward mask left rim below the centre"
    );
    assert!(
        rim_below(0..SIZE.0 / 2) > 200,
        "the unmasked ring goes all around"
    );
}

#[test]
fn pcf_softens_the_shadow_edge_and_hard_maps_do_not() {
    let mut doc = test_scene("shadow_sphere.ron");
    let camera = doc.scene().camera(None).unwrap().clone();
    // Pixels of the directional term strictly between shadowed and lit (the edge's penumbra).
    let between = |image: &RgbaImage| {
        image
            .pixels()
            .filter(|p| p.0[0] > 30 && p.0[0] < 225 && p.0[1] > 225)
            .count()
    };
    // A coarse map, so the 3×3-texel filter spans several pixels.
    doc.edit(toonbox::changes::Changes::default(), |scene| {
        scene.lights.directional[0].shadow_map.resolution = 128;
        true
    });
    let hard = render(&doc, &camera, View::Shadows);
    doc.edit(toonbox::changes::Changes::default(), |scene| {
        scene.lights.directional[0].shadow_map.pcf = true;
        true
    });
    let soft = render(&doc, &camera, View::Shadows);
    assert_eq!(between(&hard), 0, "a hard map has no penumbra");
    assert!(
        between(&soft) > 40,
        "PCF left {} penumbra pixels",
        between(&soft)
    );
}

#[test]
fn a_2d_ramp_picks_its_row_by_depth() {
    let doc = test_scene("depth_ramp.ron");
    let camera = doc.scene().camera(None).unwrap().clone();
    let image = render(&doc, &camera, View::Directional);
    assert_golden("depth_ramp", &image);
    let coords = render(&doc, &camera, View::RampCoords);
    let view = camera.view();
    let srgb = |l: f32| srgb_255(l).round();
    let bands = [1.0, 0.75, 0.5, 0.25].map(srgb);
    // Per pixel: the row its depth picks (None off the floor).
    let mut row_of = Vec::new();
    for y in 0..SIZE.1 {
        for x in 0..SIZE.0 {
            let (o, d) = pixel_ray(&camera, x, y);
            let t = -o.y / d.y;
            let p = o + d * t;
            // The floor is 80 units square.
            let on_floor = d.y < 0.0 && t > 0.0 && p.x.abs() < 39.5 && p.z.abs() < 39.5;
            row_of.push(on_floor.then(|| {
                let depth = -view.transform_point3(p).z;
                let w = ((depth - 4.0) / 12.0).clamp(0.0, 1.0);
                ((w * 4.0).floor() as usize).min(3)
            }));
        }
    }
    let (w, h) = (SIZE.0 as i32, SIZE.1 as i32);
    let mut seen = [0usize; 4];
    for y in 0..h {
        for x in 0..w {
            let Some(row) = row_of[(y * w + x) as usize] else {
                continue;
            };
            let near_edge = (-2..=2).any(|dy: i32| {
                let ny = (y + dy).clamp(0, h - 1);
                row_of[(ny * w + x) as usize] != Some(row)
            });
            let p = image.get_pixel(x as u32, y as u32).0;
            let alpha = coords.get_pixel(x as u32, y as u32).0[3];
            if near_edge {
                continue;
            }
            seen[row] += 1;
            assert!(
                (p[0] as f32 - bands[row]).abs() <= 2.0,
                "pixel ({x}, {y}) at row {row} is {p:?}, expected {}",
                bands[row]
            );
            // The ramp-coords view's alpha carries the second coordinate (2D ramps below 255).
            let expected = (row as f32 + 0.5) / 4.0 * 254.0;
            assert!(
                alpha < 255 && (alpha as f32 - expected).abs() <= 32.0,
                "pixel ({x}, {y}): alpha {alpha}, expected about {expected}"
            );
        }
    }
    assert!(seen.iter().all(|n| *n > 200), "rows seen: {seen:?}");
}

#[test]
fn a_ramp_with_rows_but_no_axis_is_refused_with_its_name() {
    let text = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/tests/depth_ramp.ron"),
    )
    .unwrap()
    .replace("axis: Depth(near: 4.0, far: 16.0),", "");
    let e = toonbox::scene::Scene::parse(&text, "depth_ramp.ron")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("depth_ramp.ron:") && e.contains("\"by_depth\"") && e.contains("axis"),
        "{e}"
    );
    let flipped = text.replace(
        "Ramp(mode: Step,",
        "Ramp(mode: Step, axis: Depth(near: 9.0, far: 2.0),",
    );
    let e = toonbox::scene::Scene::parse(&flipped, "depth_ramp.ron")
        .unwrap_err()
        .to_string();
    assert!(e.contains("near < far"), "{e}");
}

/// The banding sphere (`scenes/banding.ron`: one directional light, a three-band ramp, no ambient)
/// rendered in the directional view with `edit` applied to its material.
fn banding_sphere(edit: impl FnOnce(&mut toonbox::scene::Scene)) -> (RgbaImage, Document) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/banding.ron");
    let mut doc = Document::open(&SceneSource {
        scene: Some(path),
        ..Default::default()
    })
    .unwrap();
    // `ramps`: the edit may add a ramp, and the atlas is baked from the scene's ramps.
    let what = toonbox::changes::Changes {
        ramps: true,
        ..Default::default()
    };
    doc.edit(what, |scene| {
        edit(scene);
        true
    });
    let camera = doc.scene().camera(None).unwrap().clone();
    (render(&doc, &camera, View::Directional), doc)
}

#[test]
fn shading_shift_moves_the_bands_and_feather_softens_their_edges() {
    let (shift, feather) = (0.15, 0.2);
    let (image, doc) = banding_sphere(|scene| {
        let m = scene.materials.get_mut("white").unwrap();
        m.shading_shift = shift;
        m.feather = feather;
    });
    let scene = doc.scene();
    let camera = scene.camera(None).unwrap().clone();
    let ramp = &scene.ramps["three"];
    let l = -scene.lights.directional[0].direction.normalize();
    let srgb = srgb_255;
    // The box average of the ramp over [u - f/2, u + f/2], as the shader's feather defines it.
    let averaged = |u: f32| {
        let n = 400;
        (0..n)
            .map(|i| ramp.evaluate(u - feather / 2.0 + feather * (i as f32 + 0.5) / n as f32)[0])
            .sum::<f32>()
            / n as f32
    };
    let (mut judged, mut close, mut between, mut worst) = (0, 0, 0, 0.0f32);
    for y in 0..SIZE.1 {
        for x in 0..SIZE.0 {
            let (o, d) = pixel_ray(&camera, x, y);
            let Some(t) = hit_sphere(o, d, Vec3::ZERO, 1.0) else {
                continue;
            };
            let p = o + d * t;
            // Off the rim, where the mesh's facets and the analytic sphere part.
            if p.normalize().dot(-d) < 0.3 {
                continue;
            }
            let u = (p.normalize().dot(l) + shift).clamp(0.0, 1.0);
            let expected = srgb(averaged(u));
            let got = image.get_pixel(x, y).0[0] as f32;
            judged += 1;
            worst = worst.max((got - expected).abs());
            if (got - expected).abs() <= 6.0 {
                close += 1;
            }
            // Strictly between two bands: only a feathered edge gives such values.
            if [0.2, 0.6, 1.0]
                .map(srgb)
                .iter()
                .all(|b| (got - b).abs() > 6.0)
            {
                between += 1;
            }
        }
    }
    assert!(judged > 5000, "{judged} pixels judged");
    assert!(
        close as f32 >= 0.97 * judged as f32 && worst <= 40.0,
        "{close} of {judged} pixels within 6 of the feathered, shifted ramp; worst {worst}"
    );
    assert!(
        between > 300,
        "only {between} pixels between bands: the edges are not feathered"
    );
}

#[test]
fn a_specular_shift_grows_the_highlight() {
    let render_with = |ks: f32, shift: f32| {
        banding_sphere(|scene| {
            // A hard highlight ramp (nothing below 0.6) on a half-bright diffuse.
            scene.ramps.insert(
                "spot".into(),
                toonbox::scene::Ramp::bands(&[0.0, 0.0, 0.0, 1.0]),
            );
            let m = scene.materials.get_mut("white").unwrap();
            m.kd = 0.5;
            m.ks = ks;
            m.shininess = 32.0;
            m.specular_ramp = Some("spot".into());
            m.specular_shift = shift;
        })
        .0
    };
    let diffuse = render_with(0.0, 0.0);
    let highlight = |shift: f32| {
        let image = render_with(0.5, shift);
        (image.pixels().zip(diffuse.pixels()))
            .filter(|(a, b)| a.0[0] as i32 > b.0[0] as i32 + 20)
            .count()
    };
    let (plain, grown) = (highlight(0.0), highlight(0.3));
    assert!(
        plain > 10 && grown > plain * 2,
        "{plain} highlight pixels, {grown} with the shift"
    );
}

#[test]
fn an_object_that_casts_nothing_or_receives_nothing_has_no_shadow() {
    let camera = test_scene("shadow_sphere.ron")
        .scene()
        .camera(None)
        .unwrap()
        .clone();
    let shadowed_floor = |edit: fn(&mut toonbox::scene::Object)| {
        let mut doc = test_scene("shadow_sphere.ron");
        doc.edit(toonbox::changes::Changes::default(), |scene| {
            scene.objects.iter_mut().for_each(edit);
            true
        });
        let image = render(&doc, &camera, View::Shadows);
        // Floor pixels whose directional or spot term is 0 (the ball's own pixels excluded).
        let mut n = 0;
        for y in 0..SIZE.1 {
            for x in 0..SIZE.0 {
                let (o, d) = pixel_ray(&camera, x, y);
                if hit_sphere(o, d, BALL.0, BALL.1).is_none() {
                    let p = image.get_pixel(x, y).0;
                    n += (p[0] < 128 || p[2] < 128) as usize;
                }
            }
        }
        n
    };
    assert!(shadowed_floor(|_| {}) > 1000);
    assert_eq!(
        shadowed_floor(|o| o.cast_shadows = o.name != "ball"),
        0,
        "the ball casts"
    );
    assert_eq!(
        shadowed_floor(|o| o.receive_shadows = o.name != "floor"),
        0,
        "the floor receives"
    );
}

#[test]
fn a_facing_axis_picks_the_row_by_n_dot_v() {
    // Four rows of one value each; the row by n·v: the first at the silhouette.
    let values = [0.25, 0.5, 0.75, 1.0];
    let (image, doc) = banding_sphere(|scene| {
        let row = |v: f32| {
            vec![toonbox::scene::Stop {
                at: 0.0,
                value: [v; 3],
            }]
        };
        let mut ramp = toonbox::scene::Ramp::new(toonbox::scene::RampMode::Step, row(values[0]));
        ramp.axis = Some(toonbox::scene::RampAxis::Facing);
        ramp.rows = values[1..].iter().map(|v| row(*v)).collect();
        scene.ramps.insert("facing".into(), ramp);
        scene.materials.get_mut("white").unwrap().ramp = "facing".into();
    });
    let camera = doc.scene().camera(None).unwrap().clone();
    let srgb = |l: f32| srgb_255(l).round();
    let mut row_of = Vec::new();
    for y in 0..SIZE.1 {
        for x in 0..SIZE.0 {
            let (o, d) = pixel_ray(&camera, x, y);
            row_of.push(hit_sphere(o, d, Vec3::ZERO, 1.0).map(|t| {
                let p = o + d * t;
                let nv = p
                    .normalize()
                    .dot((camera.eye - p).normalize())
                    .clamp(0.0, 1.0);
                ((nv * 4.0).floor() as usize).min(3)
            }));
        }
    }
    let (w, h) = (SIZE.0 as i32, SIZE.1 as i32);
    let mut seen = [0usize; 4];
    for y in 0..h {
        for x in 0..w {
            let Some(row) = row_of[(y * w + x) as usize] else {
                continue;
            };
            let steady = (-2..=2).all(|dy: i32| {
                (-2..=2).all(|dx: i32| {
                    let (nx, ny) = ((x + dx).clamp(0, w - 1), (y + dy).clamp(0, h - 1));
                    row_of[(ny * w + nx) as usize] == Some(row)
                })
            });
            if !steady {
                continue;
            }
            seen[row] += 1;
            let got = image.get_pixel(x as u32, y as u32).0[0] as f32;
            assert!(
                (got - srgb(values[row])).abs() <= 2.0,
                "pixel ({x}, {y}) in row {row} is {got}, expected {}",
                srgb(values[row])
            );
        }
    }
    // Row 0 (n·v < 0.25) is a ring under 2 px wide at the silhouette: the others are judged.
    assert!(seen[1..].iter().all(|n| *n > 50), "rows seen: {seen:?}");
}

#[test]
fn bad_shadow_and_rim_settings_are_refused_with_where_and_what() {
    let text = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/tests/shadow_sphere.ron"),
    )
    .unwrap();
    let parse = |t: &str| toonbox::scene::Scene::parse(t, "shadow_sphere.ron");
    let tiny = text.replace(
        "directional: [Directional(direction: (0.6, -1.0, 0.3), shadows: true)]",
        "directional: [Directional(direction: (0.6, -1.0, 0.3), shadows: true,\n  shadow_map: ShadowMap(resolution: 4))]",
    );
    let e = parse(&tiny).unwrap_err().to_string();
    assert!(
        e.starts_with("shadow_sphere.ron:") && e.contains("16..=8192") && e.contains("found 4"),
        "{e}"
    );
    let rim = text.replace(
        "ka: 0.0, ks: 0.0)",
        "ka: 0.0, ks: 0.0, rim: Rim(ramp: \"nowhere\"))",
    );
    let e = parse(&rim).unwrap_err().to_string();
    assert!(
        e.contains("rim of material \"white\"") && e.contains("nowhere"),
        "{e}"
    );
    let wide = text.replace("ka: 0.0, ks: 0.0)", "ka: 0.0, ks: 0.0, feather: 2.0)");
    let e = parse(&wide).unwrap_err().to_string();
    assert!(
        e.contains("shadow_sphere.ron:") && e.contains("[0, 1]"),
        "{e}"
    );
}
