//! The post chain as a list of nodes: enable, solo, reorder (drag a row, or the up/down buttons),
//! remove, add any shader of `shaders/post/`, and each pass's reflected parameters as widgets.
//! Returns what the user asked for as actions; `ToonApp::handle` applies them in one place.

use eframe::egui;

use super::actions::Action;
use super::panel::{Editor, Panel};
use crate::changes::Source;
use crate::document::ChainEdit;
use crate::param::ParamValue;
use crate::shader::passes::POST_DIR;
use crate::shader::reflect::{Param, Widget};

fn stem(path: &str) -> String {
    path.rsplit('/')
        .next()
        .unwrap_or(path)
        .trim_end_matches(".wgsl")
        .trim_end_matches(".frag")
        .to_string()
}

/// One parameter's widget; true when the value changed.
fn param_widget(ui: &mut egui::Ui, p: &Param, value: &mut ParamValue) -> bool {
    let label = p.label.clone();
    let mut changed = false;
    ui.horizontal(|ui| {
        let name = ui.label(&label).id;
        let range = p.range.unwrap_or((-1000.0, 1000.0));
        let speed = p.step.unwrap_or(0.01);
        changed = match value {
            ParamValue::F32(v) if p.widget == Widget::Slider => ui
                .add(egui::Slider::new(v, range.0..=range.1))
                .labelled_by(name)
                .changed(),
            ParamValue::F32(v) => ui
                .add(egui::DragValue::new(v).speed(speed))
                .labelled_by(name)
                .changed(),
            ParamValue::I32(v) => ui.add(egui::DragValue::new(v)).labelled_by(name).changed(),
            ParamValue::U32(v) => ui.add(egui::DragValue::new(v)).labelled_by(name).changed(),
            ParamValue::Bool(v) => ui.checkbox(v, "").labelled_by(name).changed(),
            ParamValue::Vec2(v) => v.iter_mut().fold(false, |c, x| {
                ui.add(egui::DragValue::new(x).speed(speed))
                    .labelled_by(name)
                    .changed()
                    | c
            }),
            ParamValue::Vec3(v) => v.iter_mut().fold(false, |c, x| {
                ui.add(egui::DragValue::new(x).speed(speed))
                    .labelled_by(name)
                    .changed()
                    | c
            }),
            ParamValue::Vec4(v) => v.iter_mut().fold(false, |c, x| {
                ui.add(egui::DragValue::new(x).speed(speed))
                    .labelled_by(name)
                    .changed()
                    | c
            }),
            ParamValue::Color3(v) => ui.color_edit_button_rgb(v).changed(),
            ParamValue::Color4(v) => ui.color_edit_button_rgba_unmultiplied(v).changed(),
        };
    });
    changed
}

/// The chain panel. Its one piece of state, the pass shown alone, is the renderer's (`solo`):
/// `Action::Solo` sets it.
#[derive(Default)]
pub struct ChainPanel;

impl Panel for ChainPanel {
    /// Each node's row (enable, solo, move, remove, its measured milliseconds in profile mode,
    /// its errors) and parameters, and "add pass".
    fn ui(&mut self, ui: &mut egui::Ui, editor: &mut Editor<'_>) -> Vec<Action> {
        let entries = &editor.doc.scene().post;
        let chain = &editor.renderer.post;
        let problems = &editor.doc.problems;
        let solo = editor.renderer.solo;
        let last = editor.times.last_stages(editor.profiling);
        let times = last.map(|t| t.post.as_slice());
        // The inverted-hull outlines are drawn with the scene, before the chain: their cost is
        // set beside the chain's own line passes.
        let hull_ms = last.map(|t| t.outlines);
        let mut actions = Vec::new();
        ui.heading("Post chain");
        if let Some(ms) = hull_ms.filter(|ms| *ms > 0.0) {
            ui.label(format!(
                "inverted-hull outlines (before the chain): {ms:.1} ms"
            ));
        }
        let count = entries.len();
        for (i, entry) in entries.iter().enumerate() {
            let name = stem(&entry.shader);
            ui.group(|ui| {
                ui.horizontal(|ui| {
                    // A drag handle: dragging it onto the neighbouring row moves the pass.
                    let handle = ui
                        .add(egui::Label::new("::").sense(egui::Sense::drag()))
                        .on_hover_text("drag to reorder");
                    if handle.dragged() {
                        let dy = handle.drag_delta().y;
                        if dy > 12.0 && i + 1 < count {
                            actions.push(moved(i, i + 1));
                        } else if dy < -12.0 && i > 0 {
                            actions.push(moved(i, i - 1));
                        }
                    }
                    let mut enabled = entry.enabled;
                    if ui.checkbox(&mut enabled, &name).changed() {
                        actions.push(Action::Chain(ChainEdit::Toggle(i)));
                    }
                    let is_solo = solo == Some(i);
                    if ui
                        .selectable_label(is_solo, "solo")
                        .on_hover_text("view only this pass's output")
                        .clicked()
                    {
                        actions.push(Action::Solo((!is_solo).then_some(i)));
                    }
                    if ui.add_enabled(i > 0, egui::Button::new("up")).clicked() {
                        actions.push(moved(i, i - 1));
                    }
                    if ui
                        .add_enabled(i + 1 < count, egui::Button::new("down"))
                        .clicked()
                    {
                        actions.push(moved(i, i + 1));
                    }
                    if ui.button("remove").clicked() {
                        actions.push(Action::Chain(ChainEdit::Remove(i)));
                    }
                    if let Some((_, ms)) = times
                        .and_then(|t| t.get(i))
                        .filter(|(s, _)| *s == entry.shader)
                    {
                        ui.label(format!("{ms:.1} ms"));
                    }
                });
                for d in problems
                    .of(&Source::File(entry.shader.clone()))
                    .into_iter()
                    .filter(|d| d.is_error())
                {
                    ui.colored_label(
                        egui::Color32::from_rgb(240, 120, 80),
                        format!("{}: {}", d.location(), d.message),
                    );
                }
                if let Some(layout) = chain.params_layout(&entry.shader) {
                    egui::CollapsingHeader::new("parameters")
                        .id_salt(("params", i, &entry.shader))
                        .show(ui, |ui| {
                            for p in &layout.params {
                                let current = chain
                                    .nodes()
                                    .get(i)
                                    .filter(|n| n.shader == entry.shader)
                                    .and_then(|n| n.values.get(&p.name))
                                    .cloned()
                                    .unwrap_or_else(|| p.default.clone());
                                let mut value = entry
                                    .params
                                    .get(&p.name)
                                    .cloned()
                                    .filter(|v| {
                                        std::mem::discriminant(v)
                                            == std::mem::discriminant(&current)
                                    })
                                    .unwrap_or(current);
                                if param_widget(ui, p, &mut value) {
                                    actions.push(Action::Chain(ChainEdit::SetParam {
                                        node: i,
                                        name: p.name.clone(),
                                        value,
                                    }));
                                }
                            }
                        });
                }
            });
        }
        ui.menu_button("add pass", |ui| {
            // Listed only while the menu is open (it reads the project folder).
            for shader in &editor.doc.library().list(POST_DIR) {
                if ui.button(stem(shader)).clicked() {
                    actions.push(Action::Chain(ChainEdit::Add(shader.clone())));
                    ui.close();
                }
            }
        });
        actions
    }
}

fn moved(from: usize, to: usize) -> Action {
    Action::Chain(ChainEdit::Move { from, to })
}
