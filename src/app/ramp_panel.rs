//! The ramp painter: the selected shade ramp shown large; paint on it with a brush (colour, size,
//! hard or soft edge), drag its stops (double-click adds one, right-click removes), presets (2, 3, 4
//! bands, soft), nearest (Step) or linear sampling (a stroke is one step of the editor's undo). Under it, a histogram of the ramp
//! coordinates the current frame actually uses, per light type. The scene updates live.
//!
//! A 2D ramp (one with a second axis) is edited row by row: pick the row, paint it as a 1D ramp;
//! the whole ramp is shown as an image above, rows top (first) to bottom (last). Painting a ramp
//! whose rows come from a PNG turns them into the scene's own rows.

use std::collections::BTreeMap;

use eframe::egui;

use super::actions::Action;
use super::panel::{Editor, Panel};
use crate::changes::Changes;
use crate::scene::ramp::{MAX_RAMP_ROWS, RAMP_WIDTH};
use crate::scene::{Ramp, RampAxis, RampMode, Scene, Stop};

/// Each ramp's baked rows by name (`SceneAssets::baked_ramps`): what the atlas holds.
pub type BakedRamps = BTreeMap<String, Vec<Vec<[u8; 4]>>>;

pub struct RampEditor {
    pub selected: Option<String>,
    /// Linear value painted (a light multiplier, as ramps hold).
    pub brush: [f32; 3],
    /// Brush width in texels.
    pub size: f32,
    pub soft: bool,
    dragging: Option<usize>,
    /// The row of a 2D ramp being painted.
    pub row: usize,
    /// Ramp coordinates in use, per light type (directional, point, spot), then the second
    /// coordinate of 2D ramps; 32 bins each.
    pub histogram: [[u32; 32]; 4],
    /// The histogram wants a new measurement (a small ramp-coordinates render, made where the
    /// frame renders).
    pub measure_due: bool,
    /// The pixel inspector's probes on this ramp, for its selected light: (label, coordinate u),
    /// drawn as markers on the strip (set by the editor before `show`).
    pub markers: Vec<(String, f32)>,
    /// The band under the pointer on the strip (the viewport masks the pixels in it).
    pub hovered_band: Option<HoveredBand>,
}

/// A band of a ramp the pointer is over.
#[derive(Debug, Clone, PartialEq)]
pub struct HoveredBand {
    pub ramp: String,
    pub band: usize,
    /// Its coordinates [from, to).
    pub range: (f32, f32),
}

impl Default for RampEditor {
    fn default() -> Self {
        RampEditor {
            selected: None,
            brush: [1.0; 3],
            size: 24.0,
            soft: false,
            dragging: None,
            row: 0,
            histogram: [[0; 32]; 4],
            measure_due: false,
            markers: vec![],
            hovered_band: None,
        }
    }
}

fn encode(v: f32) -> u8 {
    (crate::color::linear_to_srgb(v) * 255.0).round() as u8
}

/// Runs of equal texels become Step stops.
fn from_texels(texels: &[[f32; 3]]) -> Ramp {
    let mut stops: Vec<Stop> = Vec::new();
    for (i, t) in texels.iter().enumerate() {
        if stops.last().is_none_or(|s| s.value != *t) {
            stops.push(Stop {
                at: i as f32 / texels.len() as f32,
                value: *t,
            });
        }
    }
    Ramp::new(RampMode::Step, stops)
}

impl Panel for RampEditor {
    /// The painter over the scene's ramps (edited in place: cloning the scene every frame would
    /// cost a copy of every object), and "save ramp as PNG".
    fn ui(&mut self, ui: &mut egui::Ui, editor: &mut Editor<'_>) -> Vec<Action> {
        let mut actions = Vec::new();
        let what = Changes {
            ramps: true,
            ..Default::default()
        };
        let baked = editor.doc.assets().baked_ramps();
        editor.doc.edit(what, |scene| self.show(ui, scene, &baked));
        if let (Some(_), Some(name)) = (editor.doc.project().root(), self.selected.clone())
            && ui
                .button("save ramp as PNG")
                .on_hover_text("assets/ramps/NAME.png; the stops are saved with the scene")
                .clicked()
        {
            actions.push(Action::SaveRamp(name));
        }
        // Every 15 frames, the coordinates the frame uses: measured where the frame renders
        // (`viewport`), after the panels, not in the middle of laying them out.
        let never_measured = self.histogram.iter().all(|b| b.iter().all(|&c| c == 0));
        self.measure_due |= editor.frames.is_multiple_of(15) || never_measured;
        actions
    }
}

impl RampEditor {
    /// Paints the brush centred at `u` (0..1) into `ramp`.
    pub fn paint(&self, ramp: &mut Ramp, u: f32) {
        let mut texels: Vec<[f32; 3]> = (0..RAMP_WIDTH)
            .map(|i| ramp.evaluate((i as f32 + 0.5) / RAMP_WIDTH as f32))
            .collect();
        let centre = u * RAMP_WIDTH as f32;
        let half = self.size.max(1.0) * 0.5;
        for (i, t) in texels.iter_mut().enumerate() {
            let d = ((i as f32 + 0.5) - centre).abs();
            if d > half {
                continue;
            }
            let w = if self.soft { 1.0 - d / half } else { 1.0 };
            // Quantised so a soft stroke makes a few steps, not 256 stops.
            let w = (w * 8.0).round() / 8.0;
            *t = std::array::from_fn(|c| t[c] + (self.brush[c] - t[c]) * w);
        }
        *ramp = Ramp {
            mode: ramp.mode,
            ..from_texels(&texels)
        };
    }

    /// Draws the painter on `scene`; true when its ramps changed. `baked`: the atlas's rows (what an
    /// image ramp looks like).
    pub fn show(&mut self, ui: &mut egui::Ui, scene: &mut Scene, baked: &BakedRamps) -> bool {
        if scene.ramps.is_empty() {
            ui.label("the scene has no ramps");
            return false;
        }
        let default = scene
            .materials
            .values()
            .next()
            .map(|m| m.ramp.clone())
            .unwrap_or_default();
        let mut name = self
            .selected
            .clone()
            .filter(|n| scene.ramps.contains_key(n))
            .unwrap_or(default);
        egui::ComboBox::from_label("ramp")
            .selected_text(name.as_str())
            .show_ui(ui, |ui| {
                for n in scene.ramps.keys() {
                    ui.selectable_value(
                        &mut name,
                        n.clone(),
                        crate::text::terminal_safe(n).as_ref(),
                    );
                }
            });
        self.selected = Some(name.clone());
        let mut changed = false;
        let Some(before) = scene.ramps.get(&name).cloned() else {
            return false;
        };
        let rows = baked
            .get(&name)
            .cloned()
            .unwrap_or_else(|| before.bake_rows());
        let mut full = self.rows_ui(ui, &before, &rows);
        // An image ramp being edited: its rows become the scene's own.
        let owned = owned_rows(&before, &rows);
        self.row = self.row.min(rows.len().saturating_sub(1));
        let mut ramp = owned.row(self.row);
        let row_before = ramp.clone();

        // The ramp, large: paint on it.
        let width = ui.available_width().max(64.0);
        let (rect, response) =
            ui.allocate_exact_size(egui::vec2(width, 36.0), egui::Sense::click_and_drag());
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "ramp canvas"));
        let response = response.on_hover_text("paint with the brush");
        let painter = ui.painter_at(rect);
        painter.add(strip_mesh(&ramp.bake(), rect));
        self.hovered_band = response.hover_pos().map(|pos| {
            let u = ((pos.x - rect.left()) / rect.width()).clamp(0.0, 1.0);
            let band = crate::inspect::band_of(&ramp.stops, u);
            let range = crate::inspect::band_range(&ramp.stops, band);
            let x = |u: f32| rect.left() + rect.width() * u;
            let outline = egui::Rect::from_x_y_ranges(x(range.0)..=x(range.1), rect.y_range());
            let stroke = egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 0, 200));
            painter.rect_stroke(outline, 0.0, stroke, egui::StrokeKind::Inside);
            HoveredBand {
                ramp: name.clone(),
                band,
                range,
            }
        });
        for (label, u) in &self.markers {
            let x = rect.left() + rect.width() * u.clamp(0.0, 1.0);
            let tip = egui::pos2(x, rect.bottom() - 10.0);
            let marker = [
                tip,
                egui::pos2(x - 5.0, rect.bottom()),
                egui::pos2(x + 5.0, rect.bottom()),
            ];
            let stroke = egui::Stroke::new(1.0, egui::Color32::BLACK);
            painter.add(egui::Shape::convex_polygon(
                marker.to_vec(),
                egui::Color32::YELLOW,
                stroke,
            ));
            let font = egui::FontId::proportional(11.0);
            painter.text(
                tip,
                egui::Align2::CENTER_BOTTOM,
                label,
                font,
                egui::Color32::BLACK,
            );
        }
        if let Some(pos) = response
            .interact_pointer_pos()
            .filter(|_| response.clicked() || response.dragged())
        {
            self.paint(
                &mut ramp,
                ((pos.x - rect.left()) / rect.width()).clamp(0.0, 1.0),
            );
            changed = true;
        }

        // Stops: drag to move, double-click to add, right-click to remove.
        let (lane, lane_response) =
            ui.allocate_exact_size(egui::vec2(width, 14.0), egui::Sense::click());
        lane_response
            .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "ramp stops"));
        let lane_response = lane_response.on_hover_text("double-click: add a stop");
        if lane_response.double_clicked()
            && let Some(pos) = lane_response.interact_pointer_pos()
        {
            let at = ((pos.x - lane.left()) / lane.width()).clamp(0.0, 1.0);
            ramp.stops.push(Stop {
                at,
                value: ramp.evaluate(at),
            });
            changed = true;
        }
        let mut remove = None;
        for (i, stop) in ramp.stops.iter_mut().enumerate() {
            let x = lane.left() + lane.width() * stop.at;
            let handle =
                egui::Rect::from_center_size(egui::pos2(x, lane.center().y), egui::vec2(8.0, 12.0));
            let r = ui.interact(
                handle,
                ui.scope_id().with(("stop", i)),
                egui::Sense::click_and_drag(),
            );
            r.widget_info(|| {
                egui::WidgetInfo::labeled(egui::Role::Slider, true, format!("stop {}", i + 1))
            });
            ui.painter().rect_filled(
                handle,
                1.0,
                if r.hovered() {
                    egui::Color32::WHITE
                } else {
                    egui::Color32::LIGHT_GRAY
                },
            );
            if r.drag_started() {
                self.dragging = Some(i);
            }
            if r.dragged() {
                stop.at = (stop.at + r.drag_delta().x / lane.width()).clamp(0.0, 1.0);
                changed = true;
            }
            if r.secondary_clicked() {
                remove = Some(i);
            }
        }
        if let Some(i) = remove.filter(|_| ramp.stops.len() > 1) {
            ramp.stops.remove(i);
            changed = true;
        }

        ui.horizontal(|ui| {
            for (label, values) in [
                ("2 bands", &[0.3, 1.0][..]),
                ("3 bands", &[0.25, 0.6, 1.0][..]),
                ("4 bands", &[0.2, 0.45, 0.7, 1.0][..]),
            ] {
                if ui.button(label).clicked() {
                    ramp = Ramp::bands(values);
                    changed = true;
                }
            }
            if ui.button("soft").clicked() {
                ramp = Ramp::new(
                    RampMode::Linear,
                    vec![
                        Stop {
                            at: 0.0,
                            value: [0.2; 3],
                        },
                        Stop {
                            at: 1.0,
                            value: [1.0; 3],
                        },
                    ],
                );
                changed = true;
            }
        });
        ui.horizontal(|ui| {
            let mut linear = ramp.mode == RampMode::Linear;
            if ui.radio_value(&mut linear, false, "nearest").clicked()
                | ui.radio_value(&mut linear, true, "linear").clicked()
            {
                ramp.mode = if linear {
                    RampMode::Linear
                } else {
                    RampMode::Step
                };
                changed = true;
            }
        });
        ui.horizontal(|ui| {
            ui.label("brush");
            ui.color_edit_button_rgb(&mut self.brush);
            let size_label = ui.label("size").id;
            ui.add(egui::Slider::new(&mut self.size, 1.0..=128.0))
                .labelled_by(size_label);
            ui.checkbox(&mut self.soft, "soft edge");
        });
        if ramp != row_before {
            full = Ramp {
                axis: full.axis,
                ..owned
            };
            full.set_row(self.row, ramp);
        }
        if full != before && scene.ramps.get(&name) == Some(&before) {
            scene.ramps.insert(name, full);
            changed = true;
        }
        self.histogram_ui(ui, width);
        changed
    }

    /// The second axis, the row picker and the whole ramp as an image; returns the ramp with the
    /// axis and rows as set here (rows added or removed).
    fn rows_ui(&mut self, ui: &mut egui::Ui, ramp: &Ramp, rows: &[Vec<[u8; 4]>]) -> Ramp {
        let mut out = ramp.clone();
        ui.horizontal(|ui| {
            let mut kind = match ramp.axis {
                None => 0,
                Some(RampAxis::Depth { .. }) => 1,
                Some(RampAxis::Facing) => 2,
            };
            let before = kind;
            egui::ComboBox::from_label("second axis")
                .selected_text(["none (1D)", "depth", "facing n·v"][kind])
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut kind, 0, "none (1D)");
                    ui.selectable_value(&mut kind, 1, "depth");
                    ui.selectable_value(&mut kind, 2, "facing n·v");
                });
            if kind != before {
                out.axis = match kind {
                    1 => Some(RampAxis::Depth {
                        near: 5.0,
                        far: 50.0,
                    }),
                    2 => Some(RampAxis::Facing),
                    _ => None,
                };
                if out.axis.is_none() {
                    // Back to 1D: the first row stays.
                    out = Ramp::new(out.mode, owned_rows(ramp, rows).stops);
                    self.row = 0;
                } else if out.row_count() < 2 && out.image.is_none() {
                    out.rows.push(out.stops.clone());
                }
            }
            if let Some(RampAxis::Depth { near, far }) = &mut out.axis {
                let n = ui.label("near").id;
                ui.add(egui::DragValue::new(near).speed(0.1).range(0.0..=1.0e4))
                    .labelled_by(n);
                let f = ui.label("far").id;
                ui.add(egui::DragValue::new(far).speed(0.1).range(0.0..=1.0e4))
                    .labelled_by(f);
                *far = far.max(*near + 0.01);
            }
        });
        if out.axis.is_none() {
            return out;
        }
        // The whole ramp: rows top to bottom.
        let width = ui.available_width().max(64.0);
        let row_height = (48.0 / rows.len().max(1) as f32).clamp(3.0, 16.0);
        let (rect, response) = ui.allocate_exact_size(
            egui::vec2(width, row_height * rows.len() as f32),
            egui::Sense::click(),
        );
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Image, true, "whole ramp"));
        let painter = ui.painter_at(rect);
        for (k, row) in rows.iter().enumerate() {
            let top = rect.top() + row_height * k as f32;
            let r = egui::Rect::from_x_y_ranges(rect.x_range(), top..=top + row_height);
            painter.add(strip_mesh(row, r));
        }
        let top = rect.top() + row_height * self.row as f32;
        painter.rect_stroke(
            egui::Rect::from_x_y_ranges(rect.x_range(), top..=top + row_height),
            0.0,
            egui::Stroke::new(1.5, egui::Color32::WHITE),
            egui::StrokeKind::Inside,
        );
        if let Some(pos) = response
            .interact_pointer_pos()
            .filter(|_| response.clicked())
        {
            self.row = (((pos.y - rect.top()) / row_height) as usize).min(rows.len() - 1);
        }
        ui.horizontal(|ui| {
            let last = rows.len().saturating_sub(1);
            let label = ui.label("row").id;
            ui.add(egui::DragValue::new(&mut self.row).range(0..=last))
                .labelled_by(label);
            ui.label(format!(
                "of {} (first at {})",
                rows.len(),
                axis_start(out.axis)
            ));
            if ui.button("add row").clicked() && rows.len() < MAX_RAMP_ROWS {
                let mut owned = owned_rows(&out, rows);
                let copy = owned.row(self.row).stops;
                owned.rows.insert(self.row, copy);
                self.row += 1;
                out = owned;
            }
            if ui.button("remove row").clicked() && rows.len() > 1 {
                let mut owned = owned_rows(&out, rows);
                match self.row {
                    0 => owned.stops = owned.rows.remove(0),
                    k => drop(owned.rows.remove(k - 1)),
                }
                self.row = self.row.saturating_sub(1);
                out = owned;
            }
        });
        out
    }

    fn histogram_ui(&self, ui: &mut egui::Ui, width: f32) {
        ui.label(
            "ramp coordinates in this frame (directional, point, spot; second axis of 2D ramps)",
        );
        let colors = [
            egui::Color32::from_rgb(230, 90, 80),
            egui::Color32::from_rgb(90, 200, 90),
            egui::Color32::from_rgb(90, 140, 240),
            egui::Color32::from_rgb(220, 220, 220),
        ];
        for (kind, bins) in self.histogram.iter().enumerate() {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(width, 32.0), egui::Sense::hover());
            let painter = ui.painter_at(rect);
            painter.rect_filled(rect, 0.0, egui::Color32::from_gray(28));
            // Logarithmic: a bin of a few hundred pixels stays visible beside one of a million.
            let max = bins.iter().copied().max().unwrap_or(0).max(1);
            let scale = |count: u32| (1.0 + count as f32).ln() / (1.0 + max as f32).ln();
            painter.text(
                rect.right_top(),
                egui::Align2::RIGHT_TOP,
                format!("{max} px (log)"),
                egui::FontId::monospace(9.0),
                egui::Color32::GRAY,
            );
            for (b, &count) in bins.iter().enumerate() {
                let x0 = rect.left() + rect.width() * b as f32 / 32.0;
                let h = rect.height() * scale(count);
                painter.rect_filled(
                    egui::Rect::from_min_max(
                        egui::pos2(x0, rect.bottom() - h),
                        egui::pos2(x0 + rect.width() / 32.0 - 1.0, rect.bottom()),
                    ),
                    0.0,
                    colors[kind],
                );
            }
        }
    }

    /// Fills the histogram from a frame of the `ramp-coords` view (r, g, b = the three light
    /// types; alpha below 255 = a 2D ramp's second coordinate, scaled to 0..254).
    pub fn measure(&mut self, image: &image::RgbaImage) {
        self.histogram = [[0; 32]; 4];
        for p in image.pixels() {
            if p.0[3] < 255 {
                self.histogram[3][(p.0[3] as usize * 32 / 255).min(31)] += 1;
            }
            if p.0[..3] == [0, 0, 0] {
                continue;
            }
            for (kind, bins) in self.histogram.iter_mut().take(3).enumerate() {
                if p.0[kind] > 0 {
                    bins[(p.0[kind] as usize * 32 / 256).min(31)] += 1;
                }
            }
        }
    }
}

/// Where a 2D ramp's first row is read.
fn axis_start(axis: Option<RampAxis>) -> String {
    match axis {
        Some(RampAxis::Depth { near, .. }) => format!("depth {near}"),
        Some(RampAxis::Facing) => "the silhouette".into(),
        None => "u".into(),
    }
}

/// `ramp` with its rows as stops: an image ramp's baked rows turned into the scene's own (runs
/// of equal texels become Step stops); any other ramp as it is.
fn owned_rows(ramp: &Ramp, baked: &[Vec<[u8; 4]>]) -> Ramp {
    if ramp.image.is_none() {
        return ramp.clone();
    }
    let mut rows = baked.iter().map(|row| {
        let texels: Vec<[f32; 3]> = (row.iter())
            .map(|t| [0, 1, 2].map(|c| t[c] as f32 / 255.0))
            .collect();
        from_texels(&texels).stops
    });
    Ramp {
        mode: RampMode::Step,
        stops: rows.next().unwrap_or_default(),
        axis: ramp.axis,
        rows: rows.collect(),
        image: None,
    }
}

/// The ramp's texels as one mesh of abutting quads: a clean gradient or clean steps (separate
/// anti-aliased rectangles left dark seams between texels).
fn strip_mesh(row: &[[u8; 4]], rect: egui::Rect) -> egui::Mesh {
    let mut mesh = egui::Mesh::default();
    let n = row.len().max(1) as f32;
    let c = |v: u8| encode(v as f32 / 255.0);
    for (i, t) in row.iter().enumerate() {
        let x0 = rect.left() + rect.width() * i as f32 / n;
        let x1 = rect.left() + rect.width() * (i + 1) as f32 / n;
        mesh.add_colored_rect(
            egui::Rect::from_x_y_ranges(x0..=x1, rect.y_range()),
            egui::Color32::from_rgb(c(t[0]), c(t[1]), c(t[2])),
        );
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_strip_is_abutting_quads_one_per_texel() {
        let row = Ramp::bands(&[0.2, 1.0]).bake();
        let rect = egui::Rect::from_min_size(egui::pos2(10.0, 0.0), egui::vec2(300.0, 20.0));
        let mesh = strip_mesh(&row, rect);
        assert_eq!(mesh.vertices.len(), 4 * RAMP_WIDTH as usize);
        // Each quad's right edge is the next one's left edge: no gaps, no overlaps, no seams.
        let xs: Vec<(f32, f32)> = mesh
            .vertices
            .chunks(4)
            .map(|q| {
                let (lo, hi) = q.iter().fold((f32::MAX, f32::MIN), |(lo, hi), v| {
                    (lo.min(v.pos.x), hi.max(v.pos.x))
                });
                (lo, hi)
            })
            .collect();
        assert_eq!(xs[0].0, rect.left());
        assert_eq!(xs[xs.len() - 1].1, rect.right());
        assert!(xs.windows(2).all(|w| w[0].1 == w[1].0));
    }
}
