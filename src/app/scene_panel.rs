//! The scene panels: lights (add, remove and edit every type, their shadow maps, and the global
//! shadows toggle, linking), materials (ramp, normal mapping, ka/kd/ks/n, band shifts, feather,
//! rim, light colour per term, MatCap, and
//! the line options of `lines_panel`), objects (visibility, cast and receive shadows, outline
//! group, the selected one's transform), the geometry silhouettes. The panel edits the scene in
//! place through `Document::edit`; the shadows switch and what touches files are actions.

use crate::text::terminal_safe;
use eframe::egui;
use glam::Vec3;

use super::actions::Action;
use super::lines_panel;
use super::panel::{Editor, Panel};
use crate::changes::Changes;
use crate::scene::{
    Attenuation, Directional, LightColor, MatcapBlend, Point, Rim, RimMask, Scene, ShadowMap, Spot,
};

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

/// One link list as comma-separated names (object names or groups); empty: every object.
fn link_list(ui: &mut egui::Ui, label: &str, names: &mut Vec<String>) -> bool {
    let mut text = names.join(", ");
    let mut changed = false;
    ui.horizontal(|ui| {
        let label = ui.label(label);
        let edit = egui::TextEdit::singleline(&mut text).hint_text("every object");
        let response = ui.add(edit).labelled_by(label.id);
        if (response.on_hover_text("object names or groups, comma-separated")).changed() {
            *names = (text.split(','))
                .map(|n| n.trim().to_string())
                .filter(|n| !n.is_empty())
                .collect();
            changed = true;
        }
    });
    changed
}

/// A light's linking: the objects it lights and those its shadow falls on.
fn links(ui: &mut egui::Ui, lights_only: &mut Vec<String>, shadows_only: &mut Vec<String>) -> bool {
    link_list(ui, "lights only", lights_only) | link_list(ui, "shadows only on", shadows_only)
}

fn lights(ui: &mut egui::Ui, scene: &mut Scene) -> bool {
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
                    | links(ui, &mut d.lights_only, &mut d.shadows_only)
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
                    | links(ui, &mut p.lights_only, &mut p.shadows_only)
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
                    | links(ui, &mut s.lights_only, &mut s.shadows_only)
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
                lights_only: Vec::new(),
                shadows_only: Vec::new(),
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
                lights_only: Vec::new(),
                shadows_only: Vec::new(),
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
                lights_only: Vec::new(),
                shadows_only: Vec::new(),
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
        egui::CollapsingHeader::new(terminal_safe(name).as_ref())
            .id_salt(("material", name.as_str()))
            .show(ui, |ui| {
                egui::ComboBox::from_label(format!("ramp of {}", terminal_safe(name)))
                    .selected_text(terminal_safe(&m.ramp).as_ref())
                    .show_ui(ui, |ui| {
                        for r in &ramps {
                            changed |= (ui.selectable_value(
                                &mut m.ramp,
                                r.clone(),
                                terminal_safe(r).as_ref(),
                            ))
                            .changed();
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
                changed |= light_color(ui, &mut m.light_color);
                if let Some(matcap) = &mut m.matcap {
                    changed |= number(ui, "MatCap strength", &mut matcap.strength, 0.0..=4.0);
                    ui.horizontal(|ui| {
                        ui.label("MatCap blend");
                        for (blend, label) in [
                            (MatcapBlend::Add, "add"),
                            (MatcapBlend::Multiply, "multiply"),
                            (MatcapBlend::Mix, "mix"),
                        ] {
                            changed |= ui.radio_value(&mut matcap.blend, blend, label).changed();
                        }
                    });
                }
                changed |= lines_panel::outline(ui, name, &mut m.outline);
                changed |= lines_panel::hatching(ui, name, &mut m.hatching);
                changed |= lines_panel::line(ui, name, &mut m.line);
            });
    }
    changed
}

/// Which terms the light's colour tints (off: the authored colour).
fn light_color(ui: &mut egui::Ui, t: &mut LightColor) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label("light colour on");
        changed |= ui.checkbox(&mut t.base, "base").changed()
            | ui.checkbox(&mut t.shade, "shade").changed()
            | ui.checkbox(&mut t.highlight, "highlight").changed()
            | ui.checkbox(&mut t.rim, "rim").changed();
    });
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
    egui::ComboBox::from_label(format!("rim ramp of {}", terminal_safe(material)))
        .selected_text(shown)
        .show_ui(ui, |ui| {
            changed |= ui.selectable_value(&mut r.ramp, None, "none").changed();
            for name in ramps {
                changed |= ui
                    .selectable_value(
                        &mut r.ramp,
                        Some(name.clone()),
                        terminal_safe(name).as_ref(),
                    )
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

/// What the Objects section knows of the editor beyond the scene.
struct ObjectsContext {
    /// Models added are copied into the scene's project.
    can_add_models: bool,
    /// The scene was opened from a model (it can be saved as a project).
    from_model: bool,
}

/// The Objects section: visibility, shadows and outline group of each object, the selected
/// one's transform; what it asks of the editor (add, remove, duplicate, frame, save as project)
/// goes to `requests`.
fn objects(
    ui: &mut egui::Ui,
    scene: &mut Scene,
    selected: &mut Option<usize>,
    context: &ObjectsContext,
    requests: &mut Vec<Action>,
) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let add = ui.button("Add model…").on_hover_text(if context.can_add_models {
            "an OBJ, glTF, GLB or VRM file, copied into the project's assets/meshes/ (or drop one on the window)"
        } else {
            "an OBJ, glTF, GLB or VRM file, opened as a new scene (this scene has no project to add it to)"
        });
        if add.clicked() {
            requests.push(Action::ChooseModel);
        }
        if ui.button("Frame selected").on_hover_text("F").clicked() {
            requests.push(Action::FrameSelected);
        }
        if context.from_model
            && (ui.button("Save as project…"))
                .on_hover_text("write this scene, its model and the shaders to a new project folder")
                .clicked()
        {
            requests.push(Action::SaveAsProject);
        }
    });
    for (i, o) in scene.objects.iter_mut().enumerate() {
        ui.push_id(("object", i), |ui| {
            ui.horizontal(|ui| {
                changed |= ui
                    .checkbox(&mut o.visible, terminal_safe(&o.name).as_ref())
                    .on_hover_text("visible")
                    .changed();
                let is_selected = *selected == Some(i);
                let edit = ui.selectable_label(is_selected, "edit");
                let edit =
                    edit.on_hover_text("select: its transform, duplicate, remove; F frames it");
                if edit.clicked() {
                    *selected = if is_selected { None } else { Some(i) };
                }
                changed |= ui.checkbox(&mut o.cast_shadows, "casts").changed()
                    | ui.checkbox(&mut o.receive_shadows, "receives").changed();
                changed |= (ui.add(egui::DragValue::new(&mut o.outline_group).range(0..=255)))
                    .on_hover_text("outline group (the wide outline pass's `group`)")
                    .changed();
            });
            if *selected == Some(i) {
                changed |= vec3(ui, "position", &mut o.position);
                changed |= vec3(ui, "rotation (deg)", &mut o.rotation_deg);
                changed |= vec3(ui, "scale", &mut o.scale);
                ui.horizontal(|ui| {
                    if ui.button("duplicate object").clicked() {
                        requests.push(Action::DuplicateObject(i));
                    }
                    if ui.button("remove object").clicked() {
                        requests.push(Action::RemoveObject(i));
                    }
                });
            }
        });
    }
    changed
}

/// The scene panel's own state: the object the Objects section and "Frame selected" (F) act on.
#[derive(Default)]
pub struct ScenePanel {
    pub selected: Option<usize>,
}

impl Panel for ScenePanel {
    fn ui(&mut self, ui: &mut egui::Ui, editor: &mut Editor<'_>) -> Vec<Action> {
        let mut requests = Vec::new();
        let doc = &mut *editor.doc;
        let context = ObjectsContext {
            can_add_models: doc.can_add_models(),
            from_model: doc.scene_file().is_none() && doc.project().root().is_some(),
        };
        // The global shadows switch is a render setting, not part of the scene.
        let shadows = editor.renderer.settings.shadows;
        // Objects, lights and materials changed, not the files: the loaded assets still hold.
        let what = Changes {
            objects: true,
            ..Default::default()
        };
        let selected = &mut self.selected;
        doc.edit(what, |scene| {
            let mut changed = false;
            egui::CollapsingHeader::new("Lights").show(ui, |ui| {
                let mut on = shadows;
                ui.checkbox(&mut on, "shadows").on_hover_text(
                    "cast shadows from the lights that ask for them (--shadows on|off)",
                );
                if on != shadows {
                    requests.push(Action::Shadows(on));
                }
                changed |= lights(ui, scene)
            });
            egui::CollapsingHeader::new("Materials").show(ui, |ui| changed |= materials(ui, scene));
            egui::CollapsingHeader::new("Objects").show(ui, |ui| {
                changed |= objects(ui, scene, selected, &context, &mut requests)
            });
            egui::CollapsingHeader::new("Silhouettes").show(ui, |ui| {
                changed |= lines_panel::silhouettes(ui, &mut scene.silhouettes)
            });
            changed
        });
        requests
    }
}
