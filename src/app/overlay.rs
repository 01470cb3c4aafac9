//! The error overlay: whenever a shader, the scene file or an asset has diagnostics, a translucent
//! panel over the last good image lists them (file:line:col, message, the source line with the span
//! marked). It disappears when the problems are fixed.

use eframe::egui;

use crate::diagnostic::Diagnostic;
use crate::text::terminal_safe;

/// Shows the overlay; returns the entry clicked (path and line), to open in the code editor.
pub fn show(
    ui: &mut egui::Ui,
    viewport: egui::Rect,
    diagnostics: &[&Diagnostic],
) -> Option<(String, u32)> {
    if diagnostics.is_empty() {
        return None;
    }
    let mut clicked = None;
    let frame = egui::Frame::new()
        .fill(egui::Color32::from_black_alpha(200))
        .inner_margin(8.0)
        .corner_radius(4.0);
    egui::Area::new(egui::Id::unique("error_overlay"))
        .fixed_pos(viewport.left_top() + egui::vec2(12.0, 12.0))
        .show(ui.ctx(), |ui| {
            frame.show(ui, |ui| {
                ui.set_max_width(viewport.width() - 40.0);
                ui.label(
                    egui::RichText::new(format!(
                        "{} problem(s) — the last good frame keeps drawing",
                        diagnostics.len()
                    ))
                    .strong()
                    .color(egui::Color32::from_rgb(255, 190, 90)),
                );
                egui::ScrollArea::vertical()
                    .max_height(viewport.height() * 0.6)
                    .show(ui, |ui| {
                        for d in diagnostics {
                            ui.separator();
                            let entry = ui.add(
                                egui::Button::new(
                                    egui::RichText::new(terminal_safe(&format!(
                                        "{}  {}",
                                        d.location(),
                                        d.message
                                    )))
                                    .color(egui::Color32::from_rgb(255, 150, 120)),
                                )
                                .frame(false),
                            );
                            if entry.on_hover_text("open in the code editor").clicked() {
                                clicked = Some((d.path.clone(), d.line.max(1)));
                            }
                            ui.label(
                                egui::RichText::new(terminal_safe(&d.render()))
                                    .monospace()
                                    .size(11.0)
                                    .color(egui::Color32::from_gray(220)),
                            );
                        }
                    });
            });
        });
    clicked
}
