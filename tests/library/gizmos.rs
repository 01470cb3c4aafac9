//! Light gizmos, the pass added by following the README's "Adding a fixed pass" recipe (its file,
//! its WGSL, one registry row): with the switch on, a disc in the point light's colour where the
//! light projects and a hollow ring in the spot light's; nothing else of the frame changes; with
//! the switch off again the frame is byte-identical to the one before.

use crate::common;

use common::{fresh_renderer, test_scene};
use glam::{Vec3, Vec4Swizzles};
use image::RgbaImage;

const SIZE: (u32, u32) = (320, 192);

/// Where `p` lands in the frame, in pixels.
fn pixel_of(camera: &toonbox::scene::Camera, p: Vec3) -> (f32, f32) {
    let aspect = SIZE.0 as f32 / SIZE.1 as f32;
    let clip = camera.projection(aspect) * camera.view() * p.extend(1.0);
    let ndc = clip.xyz() / clip.w;
    (
        (ndc.x * 0.5 + 0.5) * SIZE.0 as f32,
        (0.5 - ndc.y * 0.5) * SIZE.1 as f32,
    )
}

fn at(image: &RgbaImage, (x, y): (f32, f32)) -> [u8; 4] {
    image.get_pixel(x as u32, y as u32).0
}

#[test]
fn light_gizmos_mark_the_point_and_spot_lights_only_when_switched_on() {
    let doc = test_scene("light_gizmos.ron");
    let mut renderer = fresh_renderer(&doc, SIZE, [0.3, 0.3, 0.35]);
    let camera = doc.scene().camera(None).unwrap().clone();
    let off = renderer.render_rgba(&camera).unwrap();
    renderer.settings.gizmos = true;
    let on = renderer.render_rgba(&camera).unwrap();
    let lights = &doc.scene().lights;
    let point = pixel_of(&camera, lights.point[0].position);
    let spot = pixel_of(&camera, lights.spot[0].position);

    // The point light: a red disc (its hue at full brightness), outlined.
    let [r, g, b, _] = at(&on, point);
    assert!(
        r > 200 && g < 90 && b < 90,
        "no red disc at the point light {point:?}: {:?}",
        [r, g, b]
    );
    // The spot light: a green ring, hollow (the frame shows through at its centre).
    let ring = (spot.0 + 5.5, spot.1);
    let [r, g, b, _] = at(&on, ring);
    assert!(
        g > 200 && r < 90 && b < 90,
        "no green ring around the spot light {spot:?}: {:?}",
        [r, g, b]
    );
    assert_eq!(at(&on, spot), at(&off, spot), "the spot ring is not hollow");

    // Nothing but the two markers (9 px in radius) changed.
    let near = |x: u32, y: u32, c: (f32, f32)| {
        let (dx, dy) = (x as f32 + 0.5 - c.0, y as f32 + 0.5 - c.1);
        dx * dx + dy * dy <= 10.5 * 10.5
    };
    let mut changed = 0;
    for (x, y, p) in on.enumerate_pixels() {
        if p != off.get_pixel(x, y) {
            changed += 1;
            assert!(
                near(x, y, point) || near(x, y, spot),
                "pixel ({x}, {y}) changed away from the markers"
            );
        }
    }
    assert!(changed > 150, "only {changed} pixels show the markers");

    // Off again: the frame without them, byte for byte.
    renderer.settings.gizmos = false;
    let again = renderer.render_rgba(&camera).unwrap();
    assert!(again == off, "switching the gizmos off left a trace");
}
