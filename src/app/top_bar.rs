//! The top bar: undo, redo and save, play / pause / step and speed of scene time, the view, the
//! screenshot size, open and recent scenes, export, the frame's draw counts. Settings of the editor itself
//! change in place; everything that touches files comes back as actions.

use eframe::egui;

use super::ToonApp;
use super::actions::Action;
use crate::render::View;

impl ToonApp {
    pub(super) fn top_bar(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        ui.horizontal(|ui| {
            // Edits and the file first: they stay in sight however narrow the window.
            if ui
                .add_enabled(self.doc.can_undo(), egui::Button::new("undo"))
                .on_hover_text("undo the last edit (Ctrl+Z)")
                .clicked()
            {
                actions.push(Action::Undo);
            }
            if ui
                .add_enabled(self.doc.can_redo(), egui::Button::new("redo"))
                .on_hover_text("redo (Ctrl+Shift+Z)")
                .clicked()
            {
                actions.push(Action::Redo);
            }
            if self.doc.scene_file().is_some() {
                let label = if self.doc.is_dirty() { "Save*" } else { "Save" };
                if ui
                    .button(label)
                    .on_hover_text("write the scene file (Ctrl+S)")
                    .clicked()
                {
                    actions.push(Action::Save);
                }
            }
            ui.separator();
            let playing = !self.clock.is_paused();
            if ui.button(if playing { "Pause" } else { "Play" }).clicked() {
                if playing {
                    self.clock.pause()
                } else {
                    self.clock.play()
                }
            }
            if ui.button("Step").on_hover_text("advance 1/30 s").clicked() {
                self.clock.step(1.0 / 30.0);
            }
            ui.add(
                egui::DragValue::new(&mut self.clock.speed)
                    .speed(0.05)
                    .range(0.0..=8.0)
                    .prefix("speed "),
            );
            ui.label(format!("t = {:.2} s", self.clock.seconds()));
            ui.separator();
            let mut view = self.renderer.settings.view;
            egui::ComboBox::from_label("view")
                .selected_text(view.name())
                .show_ui(ui, |ui| {
                    for v in View::ALL {
                        ui.selectable_value(&mut view, v, v.name());
                    }
                });
            self.renderer.settings.view = view;
            ui.separator();
            let sizes = [
                (None, "viewport size"),
                (Some((1920, 1080)), "1920x1080"),
                (Some((3840, 2160)), "3840x2160 (4K)"),
            ];
            let current = sizes
                .iter()
                .find(|(s, _)| *s == self.shot_size)
                .map_or("viewport size", |(_, n)| n);
            egui::ComboBox::from_label("shot size")
                .selected_text(current)
                .show_ui(ui, |ui| {
                    for (s, name) in sizes {
                        ui.selectable_value(&mut self.shot_size, s, name);
                    }
                });
            if ui
                .button("Open…")
                .on_hover_text("open a scene file")
                .clicked()
                && let Some(path) = self.dialogs.open_scene()
            {
                actions.push(Action::Open(path));
            }
            ui.menu_button("Recent", |ui| {
                if self.persisted.recent.is_empty() {
                    ui.label("no recent scenes");
                }
                for r in &self.persisted.recent {
                    if ui.button(r.display().to_string()).clicked() {
                        actions.push(Action::Open(r.clone()));
                        ui.close();
                    }
                }
            });
            if ui
                .button("Export PNG…")
                .on_hover_text("a screenshot, where you choose")
                .clicked()
                && let Some(path) = self.dialogs.save_png("shot.png")
            {
                actions.push(Action::ExportPng(path));
            }
            if ui
                .button("Screenshot")
                .on_hover_text(
                    "PNG with the scene embedded; `toonbox render --from-png` reproduces it",
                )
                .clicked()
            {
                actions.push(Action::Screenshot);
            }
            self.status.show(ui);
            ui.separator();
            ui.label(format!(
                "{} drawn, {} culled",
                self.stats.drawn, self.stats.culled
            ));
            if self.doc.is_watched() {
                ui.label("· live reload on");
            }
        });
        actions
    }
}
