//! The pixel inspector in the editor: a click in the viewport pins a probe (numbered markers), a
//! hover with Alt held probes the pixel under the cursor; the panel shows each probe's breakdown —
//! the same report `toonbox inspect` prints, from the toon shader's own `fs_probe` — and it stays
//! live: a probe is taken again whenever what the frame is made of changes (shaders, parameters,
//! ramps, lights, the camera), at most every `throttle`. The ramp painter shows the probes'
//! coordinates on its strip, and the band under its pointer masks the viewport's pixels whose
//! coordinate lies in it.

use std::time::{Duration, Instant};

use eframe::egui;
use serde_json::Value;

use super::actions::Action;
use super::panel::{Editor, Panel};
use super::ramp_panel::HoveredBand;
use crate::render::probe::Probed;
use crate::render::{FrameInputs, Renderer};
use crate::scene::{Camera, Scene};

/// A light of the probes' breakdown: its type (0 directional, 1 point, 2 spot) and index.
pub type LightRef = (usize, usize);

const KINDS: [&str; 3] = ["directional", "point", "spot"];

pub struct Inspector {
    /// Pinned probes, where they are in the viewport (0..1 across and down).
    pub pins: Vec<egui::Vec2>,
    /// The probe under the cursor while Alt is held.
    pub hover: Option<egui::Vec2>,
    /// The last probes' reports: the hover probe's first (if any), then each pin's.
    pub reports: Vec<Value>,
    /// Why the last probe failed (a project's toon.wgsl without `fs_probe`, ...).
    pub problem: Option<String>,
    /// The light whose coordinate the ramp strip marks and the band mask tests.
    pub light: LightRef,
    /// The least time between two live updates of the probes.
    pub throttle: Duration,
    /// What the last probes were taken of: the frame's inputs and the pixels.
    probed: Option<(FrameInputs, Vec<(u32, u32)>)>,
    last_probe: Option<Instant>,
    pub mask: Option<BandMask>,
}

/// The viewport's pixels whose ramp coordinate lies in the hovered band.
pub struct BandMask {
    pub band: HoveredBand,
    pub kind: usize,
    pub size: (u32, u32),
    /// Row by row, `size.0` a row.
    pub pixels: Vec<bool>,
    made_of: FrameInputs,
    made: Instant,
    texture: egui::TextureHandle,
}

/// Whether an update last made at `last` must wait for `throttle` to pass (then a repaint is
/// asked for when it has).
pub(super) fn throttled(last: Option<Instant>, throttle: Duration, ctx: &egui::Context) -> bool {
    let wait = last.map(|t| throttle.saturating_sub(t.elapsed()));
    match wait.filter(|w| !w.is_zero()) {
        Some(wait) => {
            ctx.request_repaint_after(wait);
            true
        }
        None => false,
    }
}

impl Default for Inspector {
    fn default() -> Self {
        Inspector {
            pins: vec![],
            hover: None,
            reports: vec![],
            problem: None,
            light: (0, 0),
            throttle: Duration::from_millis(200),
            probed: None,
            last_probe: None,
            mask: None,
        }
    }
}

/// The frame pixel at `at` (0..1) of a `size` frame.
fn pixel_at(at: egui::Vec2, (w, h): (u32, u32)) -> (u32, u32) {
    let x = (at.x * w as f32).floor().clamp(0.0, w as f32 - 1.0) as u32;
    let y = (at.y * h as f32).floor().clamp(0.0, h as f32 - 1.0) as u32;
    (x, y)
}

impl Panel for Inspector {
    /// Each probe's breakdown; wider breakdowns scroll, so the side panel (and so the viewport)
    /// keeps its size as the numbers change.
    fn ui(&mut self, ui: &mut egui::Ui, _editor: &mut Editor<'_>) -> Vec<Action> {
        egui::ScrollArea::horizontal()
            .id_salt("inspector")
            .show(ui, |ui| self.show(ui))
            .inner
    }
}

impl Inspector {
    /// Pins and hover from the viewport's pointer: a click (not a drag) pins, Alt shows the hover
    /// probe. `rect`: where the frame is drawn.
    pub fn handle(&mut self, ui: &egui::Ui, response: &egui::Response, rect: egui::Rect) {
        let at = |pos: egui::Pos2| (pos - rect.min) / rect.size();
        if response.clicked()
            && let Some(pos) = response.interact_pointer_pos()
        {
            self.pins.push(at(pos));
        }
        let alt = ui.input(|i| i.modifiers.alt);
        self.hover = response.hover_pos().filter(|_| alt).map(at);
    }

    /// Pin `pin`'s pixel in a `size` frame.
    pub fn pin_pixel(&self, pin: usize, size: (u32, u32)) -> Option<[u32; 2]> {
        let (x, y) = pixel_at(*self.pins.get(pin)?, size);
        Some([x, y])
    }

    /// The frame pixels probed, in report order.
    fn pixels(&self, size: (u32, u32)) -> Vec<(u32, u32)> {
        (self.hover.iter().chain(&self.pins))
            .map(|at| pixel_at(*at, size))
            .collect()
    }

    /// Takes the probes again if the frame or the pixels changed since the last (the pixels at
    /// once; a changed frame after `throttle`: asks for a repaint then).
    pub fn update(
        &mut self,
        renderer: &mut Renderer,
        camera: &Camera,
        scene: &Scene,
        ctx: &egui::Context,
    ) {
        let size = (renderer.targets.width, renderer.targets.height);
        let pixels = self.pixels(size);
        if pixels.is_empty() {
            self.reports.clear();
            self.probed = None;
            return;
        }
        let inputs = renderer.frame_inputs(camera);
        let (same_frame, same_pixels) =
            (self.probed.as_ref()).map_or((false, false), |(f, p)| (*f == inputs, *p == pixels));
        if same_frame && same_pixels {
            return;
        }
        if same_pixels && throttled(self.last_probe, self.throttle, ctx) {
            return;
        }
        match renderer.probe_pixels(camera, &pixels) {
            Ok(probed) => {
                self.reports = (probed.iter())
                    .map(|p: &Probed| crate::inspect::report(scene, p, size))
                    .collect();
                self.problem = None;
            }
            Err(e) => {
                self.reports.clear();
                self.problem = Some(e);
            }
        }
        self.probed = Some((inputs, pixels));
        self.last_probe = Some(Instant::now());
    }

    /// The selected light's ramp coordinate in each report, labelled as the markers are (H for
    /// the hover probe, 1, 2, ... for the pins), where the probe is on `ramp`.
    pub fn markers(&self, ramp: &str) -> Vec<(String, f32)> {
        (self.labels().into_iter().zip(&self.reports))
            .filter(|(_, r)| r["ramp"] == ramp)
            .filter_map(|(label, r)| Some((label, light_of(r, self.light)?["u"].as_f64()?)))
            .map(|(label, u)| (label, u as f32))
            .collect()
    }

    fn labels(&self) -> Vec<String> {
        let hover = self.hover.map(|_| "H".to_string());
        let pins = (1..=self.pins.len()).map(|n| n.to_string());
        hover.into_iter().chain(pins).collect()
    }

    /// Makes the band mask again if the band or the frame changed (`band`: the one under the ramp
    /// painter's pointer, if any). Renders a `ramp-coords` frame: call before the frame shown.
    pub fn update_mask(
        &mut self,
        renderer: &mut Renderer,
        camera: &Camera,
        scene: &Scene,
        band: Option<&HoveredBand>,
        ctx: &egui::Context,
    ) {
        let Some(band) = band else {
            self.mask = None;
            return;
        };
        let inputs = renderer.frame_inputs(camera);
        let kind = self.light.0;
        let same_band = (self.mask.as_ref()).is_some_and(|m| m.band == *band && m.kind == kind);
        let same_frame = (self.mask.as_ref()).is_some_and(|m| m.made_of == inputs);
        if same_band
            && (same_frame || throttled(self.mask.as_ref().map(|m| m.made), self.throttle, ctx))
        {
            return;
        }
        let Ok((coords, ids)) = renderer.ramp_coords_and_ids(camera) else {
            self.mask = None;
            return;
        };
        let pixels = crate::inspect::band_mask(scene, &coords, &ids, &band.ramp, kind, band.range);
        let size = coords.dimensions();
        let highlight = egui::Color32::from_rgba_unmultiplied(255, 0, 200, 150);
        let image = egui::ColorImage::new(
            [size.0 as usize, size.1 as usize],
            (pixels.iter())
                .map(|&on| {
                    if on {
                        highlight
                    } else {
                        egui::Color32::TRANSPARENT
                    }
                })
                .collect(),
        );
        let texture = ctx.load_texture("band mask", image, egui::TextureOptions::NEAREST);
        self.mask = Some(BandMask {
            band: band.clone(),
            kind,
            size: (size.0, size.1),
            pixels,
            made_of: inputs,
            made: Instant::now(),
            texture,
        });
    }

    /// The mask over the frame and a numbered marker at each probe.
    pub fn paint(&self, ui: &egui::Ui, rect: egui::Rect) {
        let painter = ui.painter_at(rect);
        if let Some(mask) = &self.mask {
            let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
            painter.image(mask.texture.id(), rect, uv, egui::Color32::WHITE);
        }
        let places = self.hover.iter().chain(&self.pins);
        for (label, at) in self.labels().into_iter().zip(places) {
            let centre = rect.min + *at * rect.size();
            let ring = egui::Stroke::new(2.0, egui::Color32::BLACK);
            painter.circle(centre, 4.0, egui::Color32::YELLOW, ring);
            let font = egui::FontId::proportional(13.0);
            let corner = centre + egui::vec2(6.0, -6.0);
            painter.text(
                corner,
                egui::Align2::LEFT_BOTTOM,
                &label,
                font,
                egui::Color32::YELLOW,
            );
        }
    }

    /// The inspector panel: each probe's breakdown.
    fn show(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        // Long vectors wrap rather than widen the side panel.
        ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Wrap);
        ui.label("click the viewport to pin a probe; hold Alt to probe under the cursor");
        if let Some(problem) = &self.problem {
            ui.colored_label(ui.visuals().warn_fg_color, problem);
        }
        if self.pins.is_empty() && self.hover.is_none() {
            return actions;
        }
        // The lights the probes see: the one chosen is marked on the ramp strip and masked.
        let lights: Vec<LightRef> = (self.reports.first())
            .and_then(|r| r["lights"].as_array())
            .map(|ls| {
                (ls.iter())
                    .filter_map(|l| {
                        let kind = KINDS.iter().position(|k| l["type"] == *k)?;
                        Some((kind, l["index"].as_u64()? as usize))
                    })
                    .collect()
            })
            .unwrap_or_default();
        let name = |(kind, index): LightRef| format!("{} {index}", KINDS[kind.min(2)]);
        egui::ComboBox::from_label("light on the ramp")
            .selected_text(name(self.light))
            .show_ui(ui, |ui| {
                for l in lights {
                    ui.selectable_value(&mut self.light, l, name(l));
                }
            });
        let mut remove = None;
        if ui.button("clear probes").clicked() {
            self.pins.clear();
        }
        let labels = self.labels();
        for (i, (label, report)) in labels.iter().zip(&self.reports).enumerate() {
            let pinned = i + usize::from(self.hover.is_none());
            let title = format!("probe {label} at {}", report["pixel"]);
            egui::CollapsingHeader::new(title)
                .id_salt(("probe", label))
                .default_open(true)
                .show(ui, |ui| {
                    if label != "H" && ui.small_button("remove probe").clicked() {
                        remove = Some(pinned - 1);
                    }
                    // The WGSL debugger at this probe, for the scene pass or a post pass.
                    if label != "H" {
                        debug_buttons(ui, report, pinned - 1, &mut actions);
                    }
                    breakdown(ui, report, label);
                });
        }
        if let Some(i) = remove.filter(|i| *i < self.pins.len()) {
            self.pins.remove(i);
        }
        actions
    }
}

/// "debug" buttons for the passes that drew on probe `pin` (its `report`).
fn debug_buttons(ui: &mut egui::Ui, report: &Value, pin: usize, actions: &mut Vec<Action>) {
    use crate::render::trace::TracedPass;
    ui.horizontal_wrapped(|ui| {
        if report["hit"] == true && ui.small_button("debug the scene pass").clicked() {
            actions.push(Action::Debug(TracedPass::Scene, pin));
        }
        if report["hit"] == false && ui.small_button("debug the sky").clicked() {
            actions.push(Action::Debug(TracedPass::Sky, pin));
        }
        let hull =
            (report["outlines"].as_array()).is_some_and(|o| o.iter().any(|x| x == "inverted hull"));
        if hull && ui.small_button("debug the inverted hull").clicked() {
            actions.push(Action::Debug(TracedPass::Hull, pin));
        }
        for step in report["post"].as_array().into_iter().flatten() {
            let (Some(node), Some(shader)) = (step["node"].as_u64(), step["shader"].as_str())
            else {
                continue;
            };
            let name = shader.rsplit('/').next().unwrap_or(shader);
            if ui.small_button(format!("debug {name}")).clicked() {
                actions.push(Action::Debug(TracedPass::Post(node as usize), pin));
            }
        }
    });
}

/// The report's light `light`.
fn light_of(report: &Value, (kind, index): LightRef) -> Option<&Value> {
    (report["lights"].as_array()?)
        .iter()
        .find(|l| l["type"] == KINDS[kind.min(2)] && l["index"] == index)
}

fn number(v: &Value) -> String {
    match v {
        Value::Array(items) => {
            let parts: Vec<String> = items.iter().map(number).collect();
            format!("({})", parts.join(", "))
        }
        Value::Number(n) if n.is_f64() => format!("{:.3}", n.as_f64().unwrap_or(0.0)),
        Value::Null => "-".into(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A term's name, on one line (the values beside it wrap instead).
fn key_label(ui: &mut egui::Ui, key: &str) {
    ui.add(egui::Label::new(key.replace('_', " ")).wrap_mode(egui::TextWrapMode::Extend));
}

/// A colour swatch and its sRGB bytes.
fn swatch(ui: &mut egui::Ui, color: &Value) {
    let c = |i: usize| color[i].as_u64().unwrap_or(0).min(255) as u8;
    let (rect, _) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
    ui.painter()
        .rect_filled(rect, 2.0, egui::Color32::from_rgb(c(0), c(1), c(2)));
    ui.label(number(color));
}

/// One probe's report, term by term.
fn breakdown(ui: &mut egui::Ui, r: &Value, label: &str) {
    if r["hit"] != true {
        ui.label("no object here (the sky)");
    }
    egui::Grid::new(("probe terms", label))
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            let rows = [
                "object",
                "mesh",
                "material",
                "ramp",
                "position",
                "depth",
                "geometric_normal",
                "mapped_normal",
                "albedo",
                "ambient",
                "specular",
                "rim",
                "lit",
            ];
            for key in rows.iter().filter(|k| !r[**k].is_null()) {
                key_label(ui, key);
                ui.label(number(&r[*key]));
                ui.end_row();
            }
        });
    for l in r["lights"].as_array().into_iter().flatten() {
        let title = format!("{} {}", number(&l["type"]), l["index"]);
        egui::CollapsingHeader::new(title)
            .id_salt(("light", label, number(&l["type"]), l["index"].as_u64()))
            .default_open(true)
            .show(ui, |ui| {
                egui::Grid::new((
                    "light terms",
                    label,
                    number(&l["type"]),
                    l["index"].as_u64(),
                ))
                .num_columns(2)
                .show(ui, |ui| {
                    for key in [
                        "n_dot_l",
                        "r_dot_v",
                        "attenuation",
                        "spot",
                        "shadow",
                        "u",
                        "v",
                        "band",
                        "ramp_value",
                        "diffuse",
                        "specular",
                        "contribution",
                    ] {
                        key_label(ui, key);
                        ui.label(number(&l[key]));
                        ui.end_row();
                    }
                });
            });
    }
    ui.label("through the frame:");
    egui::Grid::new(("probe trace", label))
        .num_columns(3)
        .show(ui, |ui| {
            for s in r["stages"].as_array().into_iter().flatten() {
                ui.label(number(&s["stage"]));
                swatch(ui, &s["color"]);
                ui.end_row();
            }
            for p in r["post"].as_array().into_iter().flatten() {
                let shader = number(&p["shader"]);
                ui.label(shader.rsplit('/').next().unwrap_or(&shader).to_string());
                ui.horizontal(|ui| {
                    swatch(ui, &p["before"]);
                    ui.label("->");
                    swatch(ui, &p["after"]);
                });
                ui.end_row();
            }
            ui.label("final");
            swatch(ui, &r["final"]);
            ui.end_row();
        });
    let outlines: Vec<String> = (r["outlines"].as_array().into_iter().flatten())
        .map(number)
        .collect();
    ui.label(if outlines.is_empty() {
        "no outline drew here".to_string()
    } else {
        format!("outlined by: {}", outlines.join(", "))
    });
}
