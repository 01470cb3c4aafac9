//! The top bar: undo, redo and save, play / pause / step and speed of scene time, the view, the
//! screenshot size, open and recent scenes, export, the frame's draw counts. The screenshot size
//! is the bar's own; the clock, the view and everything that touches files come back as actions.

use eframe::egui;

use super::actions::Action;
use super::panel::{Editor, Panel};
use crate::render::View;

/// The top bar's own state.
#[derive(Default)]
pub struct TopBar {
    /// Screenshot and sequence size: none = the viewport's.
    pub shot_size: Option<(u32, u32)>,
}

impl Panel for TopBar {
    fn ui(&mut self, ui: &mut egui::Ui, editor: &mut Editor<'_>) -> Vec<Action> {
        let mut actions = Vec::new();
        let doc = &*editor.doc;
        let clock = editor.clock;
        ui.horizontal(|ui| {
            // Edits and the file first: they stay in sight however narrow the window.
            if ui
                .add_enabled(doc.can_undo(), egui::Button::new("undo"))
                .on_hover_text("undo the last edit (Ctrl+Z)")
                .clicked()
            {
                actions.push(Action::Undo);
            }
            if ui
                .add_enabled(doc.can_redo(), egui::Button::new("redo"))
                .on_hover_text("redo (Ctrl+Shift+Z)")
                .clicked()
            {
                actions.push(Action::Redo);
            }
            if doc.scene_file().is_some() {
                let label = if doc.is_dirty() { "Save*" } else { "Save" };
                if ui
                    .button(label)
                    .on_hover_text("write the scene file (Ctrl+S)")
                    .clicked()
                {
                    actions.push(Action::Save);
                }
            }
            ui.separator();
            let playing = !clock.is_paused();
            if ui.button(if playing { "Pause" } else { "Play" }).clicked() {
                actions.push(Action::PlayPause);
            }
            if ui.button("Step").on_hover_text("advance 1/30 s").clicked() {
                actions.push(Action::Step(1.0 / 30.0));
            }
            let mut speed = clock.speed;
            ui.add(
                egui::DragValue::new(&mut speed)
                    .speed(0.05)
                    .range(0.0..=8.0)
                    .prefix("speed "),
            );
            if speed != clock.speed {
                actions.push(Action::Speed(speed));
            }
            ui.label(format!("t = {:.2} s", clock.seconds()));
            ui.separator();
            let shown = editor.renderer.settings.view;
            let mut view = shown;
            egui::ComboBox::from_label("view")
                .selected_text(view.name())
                .show_ui(ui, |ui| {
                    for v in View::ALL {
                        ui.selectable_value(&mut view, v, v.name());
                    }
                });
            if view != shown {
                actions.push(Action::View(view));
            }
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
            {
                actions.push(Action::ChooseScene);
            }
            ui.menu_button("Recent", |ui| {
                if editor.persisted.recent.is_empty() {
                    ui.label("no recent scenes");
                }
                for r in &editor.persisted.recent {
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
            {
                actions.push(Action::ChoosePng);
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
            editor.status.show(ui);
            ui.separator();
            ui.label(format!(
                "{} drawn, {} culled",
                editor.times.stats.drawn, editor.times.stats.culled
            ));
            if doc.is_watched() {
                ui.label("· live reload on");
            }
        });
        actions
    }
}
