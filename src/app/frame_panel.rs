//! The frame panel: fps and draw counts, a plot of the rendered frames' milliseconds, the
//! interactive-resolution switch, in profile mode a plot of each stage's milliseconds, and the
//! light gizmos' switch.

use std::collections::VecDeque;

use eframe::egui;

use super::actions::Action;
use super::frame_plot::FrameHistory;
use super::interactive::InteractiveScale;
use super::panel::{Editor, Panel};
use crate::render::{FrameStats, StageTimes};

/// The frame panel's switches: the viewport reads them when it renders.
#[derive(Default)]
pub struct FramePanel {
    /// Profile mode: every stage timed.
    pub profile: bool,
    /// Lower resolution while interacting with a slow frame.
    pub interactive: InteractiveScale,
}

impl Panel for FramePanel {
    fn ui(&mut self, ui: &mut egui::Ui, editor: &mut Editor<'_>) -> Vec<Action> {
        let mut actions = Vec::new();
        egui::CollapsingHeader::new("Frame")
            .default_open(true)
            .show(ui, |ui| {
                stats(ui, &editor.times.plot, editor.times.stats);
                let memory = editor.renderer.memory();
                ui.label(format!(
                    "GPU memory: {:.0} MB",
                    crate::render::memory::mb(memory.total())
                ))
                .on_hover_text(memory.table());
                ui.horizontal(|ui| {
                    ui.checkbox(&mut self.interactive.enabled, "interactive resolution")
                        .on_hover_text(
                            "while the camera moves or a slider drags, and a full frame takes over 50 ms, render at 1/2 or 1/4 scale",
                        );
                    let full = match self.interactive.full_frame_ms() {
                        Some(ms) => format!("a full frame took {ms:.0} ms"),
                        None => "no interaction measured yet".into(),
                    };
                    ui.label(self.interactive.readout()).on_hover_text(full);
                });
                let hover = if editor.renderer.has_timestamps() {
                    "GPU timestamps per stage and per post pass (read a frame or two late)"
                } else {
                    "this adapter has no GPU timestamps: each stage is submitted and waited for alone (slower frames)"
                };
                ui.checkbox(&mut self.profile, "profile stages")
                    .on_hover_text(hover);
                if self.profile {
                    stage_plot(ui, &editor.times.stages);
                }
                // A render setting: the renderer's, set through an action.
                let gizmos = editor.renderer.settings.gizmos;
                let mut shown = gizmos;
                ui.checkbox(&mut shown, "light gizmos").on_hover_text(
                    "mark where the point and spot lights are, over the frame (a disc: point, a ring: spot)",
                );
                if shown != gizmos {
                    actions.push(Action::Gizmos(shown));
                }
            });
        actions
    }
}

/// Frame statistics: fps, drawn/culled, and a plot of the rendered frames' milliseconds.
fn stats(ui: &mut egui::Ui, plot: &FrameHistory, stats: FrameStats) {
    match plot.last_ms() {
        Some(last) => ui.label(format!(
            "{last:.1} ms a frame ({:.0} fps); {} drawn, {} culled",
            1000.0 / last.max(0.001),
            stats.drawn,
            stats.culled
        )),
        None => ui.label(format!("{} drawn, {} culled", stats.drawn, stats.culled)),
    };
    plot.show(ui);
}

/// One plotted stage: how to read it from a frame's times, and its colour.
type Series = (fn(&StageTimes) -> f32, egui::Color32);

/// Milliseconds per stage over the last profiled frames, one line per stage.
fn stage_plot(ui: &mut egui::Ui, history: &VecDeque<StageTimes>) {
    let Some(last) = history.back() else { return };
    let chain = last.post.last().map_or(0.0, |p| p.1);
    ui.label(format!(
        "scene {:.1} ms · hull outlines {:.1} · sky {:.1} · overlays {:.1} · post chain {:.1}",
        last.scene, last.outlines, last.sky, last.overlays, chain
    ));
    let (rect, _) =
        ui.allocate_exact_size(egui::vec2(ui.available_width(), 60.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, egui::Color32::from_gray(30));
    let series: [Series; 4] = [
        (|t| t.scene, egui::Color32::from_rgb(240, 140, 90)),
        (|t| t.sky, egui::Color32::from_rgb(120, 200, 255)),
        (|t| t.overlays, egui::Color32::from_rgb(200, 200, 120)),
        (
            |t| t.post.last().map_or(0.0, |p| p.1),
            egui::Color32::from_rgb(160, 230, 140),
        ),
    ];
    let max = history
        .iter()
        .flat_map(|t| series.iter().map(move |(f, _)| f(t)))
        .fold(1.0f32, f32::max);
    let n = history.len().max(2) as f32;
    for (f, color) in series {
        let points: Vec<egui::Pos2> = history
            .iter()
            .enumerate()
            .map(|(i, t)| {
                egui::pos2(
                    rect.left() + rect.width() * i as f32 / (n - 1.0),
                    rect.bottom() - rect.height() * f(t) / max,
                )
            })
            .collect();
        painter.add(egui::Shape::line(points, egui::Stroke::new(1.5, color)));
    }
}
