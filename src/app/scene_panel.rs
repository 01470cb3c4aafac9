//! The scene panels: lights (add, remove and edit every type, their shadow maps, and the global
//! shadows toggle), materials (ramp, normal mapping, ka/kd/ks/n, band shifts, feather, rim, and
//! the line options of `lines_panel`), objects (visibility, cast and receive shadows, outline
//! group), the geometry silhouettes, and frame statistics (fps, a plot of frame time per stage,
//! drawn and culled counts). Returns whether the scene changed.

use super::frame_plot::FrameHistory;
use std::collections::VecDeque;

use eframe::egui;
use glam::Vec3;

use super::actions::Action;
use super::interactive::InteractiveScale;
use super::lines_panel;
use crate::render::{FrameStats, StageTimes};
use crate::scene::{Attenuation, Directional, Point, Rim, RimMask, Scene, ShadowMap, Spot};

fn vec3(ui: &mut egui::Ui, label: &str, v: &mut Vec3) -> bool {
    ui.horizontal(|ui| {
        let name = ui.label(label).id;
        let mut changed = false;
        for c in [&mut v.x, &mut v.y, &mut v.z] {
            changed |= ui
                .add(egui::DragValue::new(c).speed(0.05))
                .labelled_by(name)
                .changed();
        }
        changed
    })
    .inner
}

pub(super) fn number(
    ui: &mut egui::Ui,
    label: &str,
    v: &mut f32,
    range: std::ops::RangeInclusive<f32>,
) -> bool {
    ui.horizontal(|ui| {
        let name = ui.label(label).id;
        ui.add(egui::DragValue::new(v).speed(0.01).range(range))
            .labelled_by(name)
            .changed()
    })
    .inner
}

fn attenuation(ui: &mut egui::Ui, a: &mut Attenuation) -> bool {
    number(ui, "kc", &mut a.kc, 0.0..=10.0)
        | number(ui, "kl", &mut a.kl, 0.0..=10.0)
        | number(ui, "kq", &mut a.kq, 0.0..=10.0)
}

/// A light's `shadows` switch and, when on, its map's resolution, bias and filter.
fn shadow(ui: &mut egui::Ui, on: &mut bool, map: &mut ShadowMap) -> bool {
    let mut changed = ui.checkbox(on, "casts shadows").changed();
    if *on {
        ui.horizontal(|ui| {
            egui::ComboBox::from_label("shadow map")
                .selected_text(format!("{}²", map.resolution))
                .show_ui(ui, |ui| {
                    for r in [256, 512, 1024, 2048, 4096] {
                        changed |= ui
                            .selectable_value(&mut map.resolution, r, format!("{r}²"))
                            .changed();
                    }
                });
            changed |= ui.checkbox(&mut map.pcf, "PCF").changed();
        });
        changed |= number(ui, "bias", &mut map.bias, 0.0..=1.0);
    }
    changed
}

fn lights(ui: &mut egui::Ui, scene: &mut Scene, shadows: &mut bool) -> bool {
    ui.checkbox(shadows, "shadows")
        .on_hover_text("cast shadows from the lights that ask for them (--shadows on|off)");
    let l = &mut scene.lights;
    let mut changed = false;
    ui.label("ambient");
    changed |= ui.color_edit_button_rgb(&mut l.ambient.color).changed();
    changed |= number(ui, "intensity", &mut l.ambient.intensity, 0.0..=10.0);
    let mut remove = None;
    for (i, d) in l.directional.iter_mut().enumerate() {
        ui.separator();
        ui.horizontal(|ui| {
            ui.label(format!("directional {}", i + 1));
            if ui.button("remove light").clicked() {
                remove = Some(("directional", i));
            }
        });
        changed |= vec3(ui, "direction", &mut d.direction)
            | ui.color_edit_button_rgb(&mut d.color).changed();
        changed |= number(ui, "intensity", &mut d.intensity, 0.0..=10.0);
        changed |= ui
            .push_id(("directional shadow", i), |ui| {
                shadow(ui, &mut d.shadows, &mut d.shadow_map)
            })
            .inner;
    }
    for (i, p) in l.point.iter_mut().enumerate() {
        ui.separator();
        ui.horizontal(|ui| {
            ui.label(format!("point {}", i + 1));
            if ui.button("remove light").clicked() {
                remove = Some(("point", i));
            }
        });
        changed |= vec3(ui, "position", &mut p.position)
            | ui.color_edit_button_rgb(&mut p.color).changed();
        changed |= number(ui, "intensity", &mut p.intensity, 0.0..=10.0)
            | attenuation(ui, &mut p.attenuation);
        changed |= ui
            .push_id(("point shadow", i), |ui| {
                shadow(ui, &mut p.shadows, &mut p.shadow_map)
            })
            .inner;
    }
    for (i, s) in l.spot.iter_mut().enumerate() {
        ui.separator();
        ui.horizontal(|ui| {
            ui.label(format!("spot {}", i + 1));
            if ui.button("remove light").clicked() {
                remove = Some(("spot", i));
            }
        });
        changed |= vec3(ui, "position", &mut s.position) | vec3(ui, "direction", &mut s.direction);
        changed |= ui.color_edit_button_rgb(&mut s.color).changed()
            | number(ui, "intensity", &mut s.intensity, 0.0..=10.0);
        changed |= attenuation(ui, &mut s.attenuation)
            | number(ui, "exponent p", &mut s.exponent, 0.0..=128.0);
        changed |= number(ui, "cone (deg)", &mut s.cone_deg, 0.0..=90.0);
        changed |= ui
            .push_id(("spot shadow", i), |ui| {
                shadow(ui, &mut s.shadows, &mut s.shadow_map)
            })
            .inner;
    }
    match remove {
        Some(("directional", i)) => drop(l.directional.remove(i)),
        Some(("point", i)) => drop(l.point.remove(i)),
        Some((_, i)) => drop(l.spot.remove(i)),
        None => {}
    }
    changed |= remove.is_some();
    ui.separator();
    ui.horizontal(|ui| {
        let target = scene.cameras.first().map_or(Vec3::ZERO, |c| c.target);
        if ui.button("add directional").clicked() {
            l.directional.push(Directional {
                direction: Vec3::new(-0.5, -1.0, -0.3),
                color: [1.0; 3],
                intensity: 0.8,
                shadows: true,
                shadow_map: Default::default(),
            });
            changed = true;
        }
        if ui.button("add point").clicked() {
            l.point.push(Point {
                position: target + Vec3::Y * 2.0,
                color: [1.0; 3],
                intensity: 1.0,
                attenuation: Attenuation {
                    kc: 1.0,
                    kl: 0.2,
                    kq: 0.1,
                },
                shadows: false,
                shadow_map: Default::default(),
            });
            changed = true;
        }
        if ui.button("add spot").clicked() {
            l.spot.push(Spot {
                position: target + Vec3::Y * 5.0,
                direction: Vec3::NEG_Y,
                color: [1.0; 3],
                intensity: 1.0,
                attenuation: Attenuation::default(),
                exponent: 4.0,
                cone_deg: 25.0,
                shadows: false,
                shadow_map: Default::default(),
            });
            changed = true;
        }
    });
    changed
}

fn materials(ui: &mut egui::Ui, scene: &mut Scene) -> bool {
    let ramps: Vec<String> = scene.ramps.keys().cloned().collect();
    let mut changed = false;
    for (name, m) in scene.materials.iter_mut() {
        egui::CollapsingHeader::new(name.as_str())
            .id_salt(("material", name.as_str()))
            .show(ui, |ui| {
                egui::ComboBox::from_label(format!("ramp of {name}"))
                    .selected_text(m.ramp.as_str())
                    .show_ui(ui, |ui| {
                        for r in &ramps {
                            changed |= ui.selectable_value(&mut m.ramp, r.clone(), r).changed();
                        }
                    });
                changed |= ui
                    .checkbox(&mut m.normal_mapping, format!("normal map on {name}"))
                    .changed();
                changed |=
                    number(ui, "ka", &mut m.ka, 0.0..=4.0) | number(ui, "kd", &mut m.kd, 0.0..=4.0);
                changed |= number(ui, "ks", &mut m.ks, 0.0..=4.0)
                    | number(ui, "n", &mut m.shininess, 0.0..=512.0);
                changed |= number(ui, "shading shift", &mut m.shading_shift, -1.0..=1.0)
                    | number(ui, "specular shift", &mut m.specular_shift, -1.0..=1.0)
                    | number(ui, "feather", &mut m.feather, 0.0..=1.0);
                changed |= rim(ui, name, &mut m.rim, &ramps);
                changed |= lines_panel::outline(ui, name, &mut m.outline);
                changed |= lines_panel::hatching(ui, name, &mut m.hatching);
                changed |= lines_panel::line(ui, name, &mut m.line);
            });
    }
    changed
}

/// A material's rim light: on or off, and its colour, shape, ramp and mask.
fn rim(ui: &mut egui::Ui, material: &str, rim: &mut Option<Rim>, ramps: &[String]) -> bool {
    let mut on = rim.is_some();
    let mut changed = ui
        .checkbox(&mut on, format!("rim light on {material}"))
        .changed();
    if on != rim.is_some() {
        *rim = on.then_some(Rim {
            color: [1.0; 3],
            power: 1.0,
            width: 0.3,
            ramp: None,
            mask: RimMask::None,
        });
    }
    let Some(r) = rim else { return changed };
    changed |= ui.color_edit_button_rgb(&mut r.color).changed();
    changed |= number(ui, "rim power", &mut r.power, 0.0..=16.0)
        | number(ui, "rim width", &mut r.width, 0.0..=1.0);
    let shown = r.ramp.clone().unwrap_or_else(|| "none".into());
    egui::ComboBox::from_label(format!("rim ramp of {material}"))
        .selected_text(shown)
        .show_ui(ui, |ui| {
            changed |= ui.selectable_value(&mut r.ramp, None, "none").changed();
            for name in ramps {
                changed |= ui
                    .selectable_value(&mut r.ramp, Some(name.clone()), name)
                    .changed();
            }
        });
    ui.horizontal(|ui| {
        ui.label("rim mask");
        for (mask, label) in [
            (RimMask::None, "none"),
            (RimMask::Light, "toward the light"),
            (RimMask::Up, "up"),
        ] {
            changed |= ui.selectable_value(&mut r.mask, mask, label).changed();
        }
    });
    changed
}

/// What the Objects panel acts on beyond the scene: the selection, and the requests it makes of
/// the editor (add, remove, duplicate, frame, save as project).
pub struct ObjectsPanel<'a> {
    pub selected: &'a mut Option<usize>,
    pub requests: &'a mut Vec<Action>,
    /// Models added are copied into the scene's project.
    pub can_add_models: bool,
    /// The scene was opened from a model (it can be saved as a project).
    pub from_model: bool,
}

fn objects(ui: &mut egui::Ui, scene: &mut Scene, panel: ObjectsPanel<'_>) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let add = ui.button("Add model…").on_hover_text(if panel.can_add_models {
            "an OBJ, glTF, GLB or VRM file, copied into the project's assets/meshes/ (or drop one on the window)"
        } else {
            "an OBJ, glTF, GLB or VRM file, opened as a new scene (this scene has no project to add it to)"
        });
        if add.clicked() {
            panel.requests.push(Action::ChooseModel);
        }
        if ui.button("Frame selected").on_hover_text("F").clicked() {
            panel.requests.push(Action::FrameSelected);
        }
        if panel.from_model
            && (ui.button("Save as project…"))
                .on_hover_text("write this scene, its model and the shaders to a new project folder")
                .clicked()
        {
            panel.requests.push(Action::SaveAsProject);
        }
    });
    for (i, o) in scene.objects.iter_mut().enumerate() {
        ui.push_id(("object", i), |ui| {
            ui.horizontal(|ui| {
                changed |= ui
                    .checkbox(&mut o.visible, o.name.as_str())
                    .on_hover_text("visible")
                    .changed();
                let selected = *panel.selected == Some(i);
                let edit = ui.selectable_label(selected, "edit");
                let edit =
                    edit.on_hover_text("select: its transform, duplicate, remove; F frames it");
                if edit.clicked() {
                    *panel.selected = if selected { None } else { Some(i) };
                }
                changed |= ui.checkbox(&mut o.cast_shadows, "casts").changed()
                    | ui.checkbox(&mut o.receive_shadows, "receives").changed();
                changed |= (ui.add(egui::DragValue::new(&mut o.outline_group).range(0..=255)))
                    .on_hover_text("outline group (the wide outline pass's `group`)")
                    .changed();
            });
            if *panel.selected == Some(i) {
                changed |= vec3(ui, "position", &mut o.position);
                changed |= vec3(ui, "rotation (deg)", &mut o.rotation_deg);
                changed |= vec3(ui, "scale", &mut o.scale);
                ui.horizontal(|ui| {
                    if ui.button("duplicate object").clicked() {
                        panel.requests.push(Action::DuplicateObject(i));
                    }
                    if ui.button("remove object").clicked() {
                        panel.requests.push(Action::RemoveObject(i));
                    }
                });
            }
        });
    }
    changed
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

/// What the frame panel shows and the toggles it holds.
pub struct FramePanel<'a> {
    pub plot: &'a FrameHistory,
    pub stats: FrameStats,
    pub profile: &'a mut bool,
    /// The adapter writes GPU timestamps (else profiling waits on each stage).
    pub timestamps: bool,
    pub stages: &'a VecDeque<StageTimes>,
    pub interactive: &'a mut InteractiveScale,
    /// The global shadows switch (a render setting, not part of the scene).
    pub shadows: &'a mut bool,
    pub objects: ObjectsPanel<'a>,
}

/// The panels; true when the scene changed.
pub fn show(ui: &mut egui::Ui, scene: &mut Scene, frame: FramePanel<'_>) -> bool {
    let mut changed = false;
    egui::CollapsingHeader::new("Frame")
        .default_open(true)
        .show(ui, |ui| {
            stats(ui, frame.plot, frame.stats);
            ui.horizontal(|ui| {
                ui.checkbox(&mut frame.interactive.enabled, "interactive resolution")
                    .on_hover_text(
                        "while the camera moves or a slider drags, and a full frame takes over 50 ms, render at 1/2 or 1/4 scale",
                    );
                let full = match frame.interactive.full_frame_ms() {
                    Some(ms) => format!("a full frame took {ms:.0} ms"),
                    None => "no interaction measured yet".into(),
                };
                ui.label(frame.interactive.readout()).on_hover_text(full);
            });
            ui.checkbox(frame.profile, "profile stages").on_hover_text(if frame.timestamps {
                "GPU timestamps per stage and per post pass (read a frame or two late)"
            } else {
                "this adapter has no GPU timestamps: each stage is submitted and waited for alone (slower frames)"
            });
            if *frame.profile {
                stage_plot(ui, frame.stages);
            }
        });
    egui::CollapsingHeader::new("Lights")
        .show(ui, |ui| changed |= lights(ui, scene, frame.shadows));
    egui::CollapsingHeader::new("Materials").show(ui, |ui| changed |= materials(ui, scene));
    egui::CollapsingHeader::new("Objects")
        .show(ui, |ui| changed |= objects(ui, scene, frame.objects));
    egui::CollapsingHeader::new("Silhouettes").show(ui, |ui| {
        changed |= lines_panel::silhouettes(ui, &mut scene.silhouettes)
    });
    changed
}
