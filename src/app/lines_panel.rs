//! The line and stylisation controls of the scene panel: a material's inverted-hull outline, its
//! own edge-detector line and its hatching, and the geometry silhouettes' method and style. Each
//! returns whether it changed anything.

use eframe::egui;

use super::scene_panel::number;
use crate::scene::shading::HATCH_TONES;
use crate::scene::{
    HatchSpace, Hatching, Line, Outline, OutlineSpace, SilhouetteMethod, Silhouettes, WidthChannel,
};

/// A material's inverted-hull outline: on or off, its colour, width and space, the distances it
/// thins between, and the vertex-colour channel that scales it.
pub fn outline(ui: &mut egui::Ui, material: &str, outline: &mut Option<Outline>) -> bool {
    let mut on = outline.is_some();
    let mut changed =
        (ui.checkbox(&mut on, format!("outline (inverted hull) on {material}"))).changed();
    if on != outline.is_some() {
        *outline = on.then(Outline::default);
    }
    let Some(o) = outline else { return changed };
    changed |= ui.color_edit_button_rgb(&mut o.color).changed();
    ui.horizontal(|ui| {
        ui.label("outline width in");
        for (space, label) in [
            (OutlineSpace::Screen, "pixels"),
            (OutlineSpace::World, "scene units"),
        ] {
            changed |= ui.selectable_value(&mut o.space, space, label).changed();
        }
    });
    let widest = match o.space {
        OutlineSpace::Screen => 32.0,
        OutlineSpace::World => 1.0,
    };
    changed |= number(ui, "outline width", &mut o.width, 0.0..=widest)
        | number(ui, "thins from", &mut o.near, 0.0..=1000.0)
        | number(ui, "to (far)", &mut o.far, 0.0..=2000.0)
        | number(ui, "thinnest scale", &mut o.min_scale, 0.0..=1.0);
    ui.horizontal(|ui| {
        ui.label("width × vertex colour");
        for (channel, label) in [
            (WidthChannel::Red, "red"),
            (WidthChannel::Green, "green"),
            (WidthChannel::Blue, "blue"),
            (WidthChannel::Off, "off"),
        ] {
            changed |= ui
                .selectable_value(&mut o.width_channel, channel, label)
                .changed();
        }
    });
    changed
}

/// A material's own line in the edge detector: on or off, its colour and width.
pub fn line(ui: &mut egui::Ui, material: &str, line: &mut Option<Line>) -> bool {
    let mut on = line.is_some();
    let label = format!("own edge-line colour on {material}");
    let mut changed = ui.checkbox(&mut on, label).changed();
    if on != line.is_some() {
        *line = on.then(Line::default);
    }
    if let Some(l) = line {
        changed |= ui.color_edit_button_rgb(&mut l.color).changed()
            | number(ui, "edge-line width (px)", &mut l.width, 0.0..=8.0);
    }
    changed
}

/// A material's hatching: on or off, its tones, spacing, stroke width, ink and space.
pub fn hatching(ui: &mut egui::Ui, material: &str, hatching: &mut Option<Hatching>) -> bool {
    let mut on = hatching.is_some();
    let mut changed = ui
        .checkbox(&mut on, format!("hatching on {material}"))
        .changed();
    if on != hatching.is_some() {
        *hatching = on.then(Hatching::default);
    }
    let Some(h) = hatching else { return changed };
    ui.horizontal(|ui| {
        ui.label("hatching tones");
        for tones in HATCH_TONES {
            changed |= ui
                .selectable_value(&mut h.tones, tones, tones.to_string())
                .changed();
        }
    });
    ui.horizontal(|ui| {
        ui.label("strokes on the");
        for (space, label) in [
            (HatchSpace::Screen, "screen (px)"),
            (HatchSpace::Object, "object (units)"),
        ] {
            changed |= ui.selectable_value(&mut h.space, space, label).changed();
        }
    });
    let widest = match h.space {
        HatchSpace::Screen => 32.0,
        HatchSpace::Object => 1.0,
    };
    changed |= number(ui, "stroke spacing", &mut h.spacing, 0.0..=widest)
        | number(ui, "stroke width (share)", &mut h.width, 0.0..=1.0)
        | number(ui, "ink", &mut h.ink, 0.0..=1.0);
    changed
}

/// The strokes from the meshes' edges: drawn in the final view or not, by edges or smooth
/// contour, their width, creases, colour, wobble and (when the scene names a line texture) its
/// length. (The texture itself is named in the scene file: a new path loads with the scene.)
pub fn silhouettes(ui: &mut egui::Ui, s: &mut Silhouettes) -> bool {
    let mut changed = ui
        .checkbox(&mut s.enabled, "draw silhouettes in the final view")
        .changed();
    ui.horizontal(|ui| {
        ui.label("silhouettes from");
        for (method, label) in [
            (SilhouetteMethod::Edges, "mesh edges"),
            (SilhouetteMethod::Smooth, "smooth contour"),
        ] {
            changed |= ui.selectable_value(&mut s.method, method, label).changed();
        }
    });
    changed |= number(ui, "stroke width (px)", &mut s.width_px, 0.0..=16.0);
    changed |= ui.checkbox(&mut s.creases, "creases").changed();
    if s.creases {
        changed |= number(ui, "crease angle (°)", &mut s.crease_deg, 0.0..=180.0);
    }
    changed |= ui.color_edit_button_rgb(&mut s.color).changed();
    changed |= number(ui, "wobble (px)", &mut s.wobble_px, 0.0..=16.0)
        | number(
            ui,
            "wobble wavelength (px)",
            &mut s.wobble_scale_px,
            1.0..=256.0,
        );
    if let Some(texture) = &s.texture {
        ui.label(format!("line texture: {texture}"));
        changed |= number(
            ui,
            "texture length (px)",
            &mut s.texture_length_px,
            1.0..=256.0,
        );
    }
    changed
}
