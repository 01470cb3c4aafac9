//! The pixel inspector in the editor, driven through its UI with egui_kittest: a click in the
//! viewport pins a probe and the panel shows its terms; a pinned probe follows a ramp edit; Alt
//! held over the viewport probes under the cursor; hovering a band of the ramp strip masks the
//! viewport's pixels whose coordinate lies in the band — exactly those, by the test's own reading
//! of a `ramp-coords` frame.

use crate::common;

use std::time::Duration;

use common::editor::harness;
use eframe::egui;
use egui_kittest::kittest::Queryable;
use serde_json::Value;
use toonbox::render::View;

/// The first light's report in probe `report`.
fn first_light(report: &Value) -> &Value {
    &report["lights"][0]
}

#[test]
fn clicking_the_viewport_pins_a_probe_and_the_panel_shows_its_terms() {
    let mut h = harness(None);
    h.state_mut().panels.inspector.throttle = Duration::ZERO;
    // The default scene's castle is in the middle of the viewport.
    h.get_by_label("viewport").click();
    // The breakdown's grids take a few frames to size themselves.
    h.run_steps(10);
    let app = h.state();
    assert_eq!(
        app.panels.inspector.pins.len(),
        1,
        "the click pinned no probe"
    );
    assert!(
        app.panels.inspector.problem.is_none(),
        "{:?}",
        app.panels.inspector.problem
    );
    let report = &app.panels.inspector.reports[0];
    assert_eq!(report["hit"], true, "{report}");
    assert!(report["object"].is_string(), "{report}");
    let n_dot_l = first_light(report)["n_dot_l"].as_f64().unwrap();
    assert!((-1.0..=1.0).contains(&n_dot_l), "{report}");
    // The breakdown is on screen: the probe's header, its terms, the trace to the final pixel.
    let object = report["object"].as_str().unwrap().to_string();
    let lights = report["lights"].as_array().unwrap().len();
    h.get_by_label_contains("probe 1 at");
    assert_eq!(h.query_all_by_label("n dot l").count(), lights);
    assert!(h.query_all_by_label(&object).count() >= 1);
    h.get_by_label("final");
    // Removing it empties the panel.
    h.get_by_label("remove probe").click();
    h.run();
    assert!(h.state().panels.inspector.pins.is_empty());
    assert!(h.query_by_label_contains("probe 1 at").is_none());
}

#[test]
fn a_pinned_probe_follows_a_ramp_edit_and_alt_probes_under_the_cursor() {
    let mut h = harness(None);
    h.state_mut().panels.inspector.throttle = Duration::ZERO;
    h.get_by_label("viewport").click();
    // The breakdown's grids take a few frames to size themselves.
    h.run_steps(10);
    let before = h.state().panels.inspector.reports[0].clone();
    let ramp = before["ramp"].as_str().unwrap().to_string();
    // Paint that probe's ramp: the 2-band preset (greys 0.3 and 1.0).
    h.state_mut().panels.ramps.selected = Some(ramp.clone());
    h.get_by_label("Ramp painter").click();
    h.run();
    h.get_by_label("2 bands").click();
    h.run_steps(10);
    let after = h.state().panels.inspector.reports[0].clone();
    let (was, now) = (
        &first_light(&before)["ramp_value"],
        &first_light(&after)["ramp_value"],
    );
    assert_ne!(was, now, "the pinned probe did not follow the ramp edit");
    // It reads what the scene's ramp now holds at its coordinate.
    let u = first_light(&after)["u"].as_f64().unwrap() as f32;
    let expected = h.state().scene().ramps[&ramp].evaluate(u);
    for c in 0..3 {
        let value = now[c].as_f64().unwrap() as f32;
        assert!(
            (value - expected[c]).abs() < 1.5 / 255.0,
            "ramp value {now} at u {u}, the ramp says {expected:?}"
        );
    }
    assert_ne!(before["final"], after["final"], "the pixel did not change");
    // The ramp strip marks the probe's coordinate.
    assert_eq!(h.state().panels.ramps.markers, vec![("1".to_string(), u)]);
    // Alt over the viewport: a second, unpinned probe (reported first).
    let rect = h.state().viewport_rect;
    let at = rect.min + egui::vec2(rect.width() * 0.2, rect.height() * 0.8);
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::ALT));
    h.hover_at(at);
    h.run_steps(10);
    let app = h.state();
    assert!(app.panels.inspector.hover.is_some(), "Alt did not probe");
    assert_eq!(app.panels.inspector.reports.len(), 2);
    assert_eq!(
        app.panels.inspector.pins.len(),
        1,
        "hovering pinned a probe"
    );
    h.get_by_label_contains("probe H at");
}

#[test]
fn hovering_a_band_masks_exactly_the_pixels_in_it() {
    let mut h = harness(None);
    h.get_by_label("Ramp painter").click();
    h.run();
    let rect = h.state().viewport_rect;
    let shot = |h: &mut common::editor::Editor| {
        let image = h.render().expect("the window renders");
        let ppp = h.ctx.pixels_per_point();
        let crop = |v: f32| (v * ppp) as u32;
        image::imageops::crop_imm(
            &image,
            crop(rect.min.x),
            crop(rect.min.y),
            crop(rect.width()),
            crop(rect.height()),
        )
        .to_image()
    };
    let plain = shot(&mut h);
    // The middle of the strip: the band holding u = 0.5.
    h.get_by_label("ramp canvas").hover();
    h.run();
    let masked = shot(&mut h);
    let app = h.state_mut();
    let mask = app
        .panels
        .inspector
        .mask
        .as_ref()
        .expect("hovering a band made no mask");
    let band = mask.band.clone();
    assert!(band.range.0 <= 0.5 && 0.5 < band.range.1, "{band:?}");
    let mask_pixels = mask.pixels.clone();
    // The test's own reading of the frame: the ramp-coords view's red channel is the first
    // directional light's coordinate c, written as the linear colour c^2.2 into an sRGB target.
    let camera = app.camera();
    let size = (app.renderer.targets.width, app.renderer.targets.height);
    let time = app.renderer.time;
    let (coords, ids) = app.renderer.ramp_coords_and_ids(&camera).unwrap();
    let view = (app.renderer)
        .render_image(&camera, size, View::RampCoords, time)
        .unwrap();
    assert!(
        view == coords,
        "the mask's frame is not the ramp-coords view"
    );
    let scene = app.scene();
    let mut expected = Vec::new();
    for (p, id) in coords.pixels().zip(&ids) {
        let on_ramp = (*id as usize)
            .checked_sub(1)
            .map(|i| &scene.objects[i])
            .is_some_and(|o| scene.materials[&o.material].ramp == band.ramp);
        let srgb = p.0[0] as f32 / 255.0;
        let linear = if srgb <= 0.04045 {
            srgb / 12.92
        } else {
            ((srgb + 0.055) / 1.055).powf(2.4)
        };
        let u = linear.powf(1.0 / 2.2);
        let (from, to) = band.range;
        expected.push(on_ramp && u >= from && (u < to || (to == 1.0 && u <= 1.0)));
    }
    let on = expected.iter().filter(|m| **m).count();
    assert!(on > 100, "the band covers {on} pixels: too few to test");
    assert!(
        expected == mask_pixels,
        "{} pixels differ from the band's",
        expected
            .iter()
            .zip(&mask_pixels)
            .filter(|(a, b)| a != b)
            .count()
    );
    // And it shows: the viewport's pixels change, about as many as are masked.
    let changed = common::fraction_differing(&plain, &masked, 0.05);
    let share = on as f32 / expected.len() as f32;
    assert!(
        changed > share * 0.5,
        "the viewport changed on {changed} of its pixels; the mask covers {share}"
    );
    // Off the strip, the mask goes.
    h.hover_at(rect.center());
    h.run();
    assert!(h.state().panels.inspector.mask.is_none());
}

#[test]
fn a_toon_shader_without_the_probe_says_so_in_the_panel_and_still_draws() {
    let dir = std::env::temp_dir().join(format!("toonbox-inspector-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let toon = dir.join("shaders/scene/toon.wgsl");
    let good = std::fs::read_to_string(&toon).unwrap();
    assert!(good.contains("fn fs_probe("));
    // A project's edit that renames the probe's entry point away.
    std::fs::write(&toon, good.replace("fn fs_probe(", "fn fs_probe_renamed(")).unwrap();
    let mut h = harness(Some(dir.join("scenes/islands.ron")));
    h.state_mut().panels.inspector.throttle = Duration::ZERO;
    h.get_by_label("viewport").click();
    h.run_steps(10);
    let problem = h
        .state()
        .panels
        .inspector
        .problem
        .clone()
        .expect("no message");
    assert!(problem.contains("fs_probe"), "{problem}");
    h.get_by_label_contains("has no `fs_probe` entry point");
    assert!(h.state().panels.inspector.reports.is_empty());
    // The frame still draws.
    let frame = h.state_mut().frame_image().unwrap();
    assert!(frame.pixels().any(|p| p.0 != frame.get_pixel(0, 0).0));
    // Put it back: the pinned probe comes back to life.
    std::fs::write(&toon, &good).unwrap();
    let start = std::time::Instant::now();
    while h.state().panels.inspector.reports.is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the probe did not come back: {:?}",
            h.state().panels.inspector.problem
        );
        std::thread::sleep(Duration::from_millis(30));
        h.step();
    }
    assert!(h.state().panels.inspector.problem.is_none());
    let _ = std::fs::remove_dir_all(&dir);
}
