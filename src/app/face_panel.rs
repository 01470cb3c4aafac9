//! The face-shadow baker in the editor: masks of the face's lit area (project-relative image
//! paths, one light angle each) previewed as the map they bake into — a slider scrubs the light's
//! angle round the head and shows the map lit and shadowed at that angle, optionally turning the
//! scene's key light (the first directional light) round the first face-shadow material's head to
//! match — and baked into a map file (`toonbox bake-face-shadow`, through an `Action`).

use std::path::PathBuf;

use eframe::egui;

use super::actions::Action;
use super::panel::{Editor, Panel};
use crate::changes::Changes;
use crate::scene::face_shadow;

/// One mask row: its path in the project and its light angle in degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct MaskRow {
    pub path: String,
    pub angle: f32,
}

/// A map baked for the preview: its size and each texel's threshold.
type Baked = ((u32, u32), Vec<f32>);

pub struct FacePanel {
    pub masks: Vec<MaskRow>,
    /// Where the map is baked (project-relative).
    pub output: String,
    /// The previewed light angle, degrees round the head (0 in front).
    pub angle: f32,
    /// Turn the scene's key light to `angle` round the face's head while scrubbing.
    pub light_follows: bool,
    /// The masks last baked for the preview, and what came of it.
    preview: Option<(Vec<MaskRow>, Result<Baked, String>)>,
    texture: Option<egui::TextureHandle>,
    /// The angle the texture shows.
    shown: Option<f32>,
    /// The angle the key light was last turned to.
    followed: Option<f32>,
}

impl Default for FacePanel {
    fn default() -> Self {
        FacePanel {
            masks: Vec::new(),
            output: "assets/textures/face_shadow.png".into(),
            angle: 60.0,
            light_follows: false,
            preview: None,
            texture: None,
            shown: None,
            followed: None,
        }
    }
}

impl FacePanel {
    /// The masks' files, in the project of `editor`.
    fn paths(&self, editor: &Editor<'_>) -> Result<Vec<PathBuf>, String> {
        let project = editor.doc.project();
        (self.masks.iter())
            .map(|m| match project.resolve(&m.path) {
                Ok(Some(p)) => Ok(p),
                Ok(None) => {
                    Err("save the scene as a project first: masks live in its folder".into())
                }
                Err(e) => Err(e.to_string()),
            })
            .collect()
    }

    /// Bakes the masks in memory for the preview (again only when the rows changed).
    fn bake_preview(&mut self, editor: &Editor<'_>) {
        if self
            .preview
            .as_ref()
            .is_some_and(|(rows, _)| *rows == self.masks)
        {
            return;
        }
        let baked = self.paths(editor).and_then(|paths| {
            let masks = (paths.iter().zip(&self.masks))
                .map(|(p, row)| crate::bake::read_mask(p, row.angle))
                .collect::<Result<Vec<_>, _>>()?;
            let size = masks.first().map_or((0, 0), |m| (m.width, m.height));
            let map = face_shadow::bake(masks).map_err(|e| e.to_string())?;
            Ok((size, map))
        });
        self.preview = Some((self.masks.clone(), baked));
        self.shown = None;
    }

    /// The share of the map lit at the previewed angle (what the preview shows white).
    pub fn lit_share(&self) -> Option<f32> {
        let (_, Ok((_, map))) = self.preview.as_ref()? else {
            return None;
        };
        let lit = map.iter().filter(|t| **t * 180.0 >= self.angle).count();
        Some(lit as f32 / map.len().max(1) as f32)
    }

    /// The preview texture at the current angle (made again when the angle or the map changed).
    fn preview_texture(&mut self, ctx: &egui::Context) -> Option<egui::TextureHandle> {
        let (_, Ok(((w, h), map))) = self.preview.as_ref()? else {
            return None;
        };
        if self.shown != Some(self.angle) || self.texture.is_none() {
            let pixels: Vec<egui::Color32> = (map.iter())
                .map(|t| match *t * 180.0 >= self.angle {
                    true => egui::Color32::from_rgb(250, 236, 220),
                    false => egui::Color32::from_rgb(120, 96, 120),
                })
                .collect();
            let image = egui::ColorImage::new([*w as usize, *h as usize], pixels);
            self.texture = Some(ctx.load_texture("face shadow preview", image, Default::default()));
            self.shown = Some(self.angle);
        }
        self.texture.clone()
    }

    /// Turns the first directional light to `angle` round the first face-shadow material's head
    /// (on its right side), keeping the light's height.
    fn follow(&self, editor: &mut Editor<'_>) {
        let scene = editor.doc.scene();
        let Some(face) = scene.materials.values().find_map(|m| m.face_shadow.clone()) else {
            return;
        };
        let a = self.angle.to_radians();
        let what = Changes {
            objects: true,
            ..Default::default()
        };
        editor.doc.edit(what, |s| {
            let Some(light) = s.lights.directional.first_mut() else {
                return false;
            };
            let up = face.forward.cross(face.right).normalize_or_zero();
            let height = (-light.direction).dot(up);
            let round = (face.forward * a.cos() + face.right * a.sin())
                * (1.0 - height * height).max(0.0).sqrt();
            light.direction = -(round + up * height);
            true
        });
    }
}

impl Panel for FacePanel {
    fn ui(&mut self, ui: &mut egui::Ui, editor: &mut Editor<'_>) -> Vec<Action> {
        let mut actions = Vec::new();
        let mut remove = None;
        for (i, row) in self.masks.iter_mut().enumerate() {
            ui.horizontal(|ui| {
                ui.add(
                    egui::DragValue::new(&mut row.angle)
                        .range(0.0..=180.0)
                        .suffix("°"),
                );
                let label = ui.label("mask");
                ui.add(egui::TextEdit::singleline(&mut row.path).desired_width(140.0))
                    .labelled_by(label.id);
                if ui.button("remove mask").clicked() {
                    remove = Some(i);
                }
            });
        }
        if let Some(i) = remove {
            self.masks.remove(i);
        }
        if ui.button("add a mask").clicked() {
            let angle = self
                .masks
                .last()
                .map_or(20.0, |m| (m.angle + 40.0).min(180.0));
            self.masks.push(MaskRow {
                path: String::new(),
                angle,
            });
        }
        if ui.button("preview the masks").clicked() {
            self.preview = None;
            self.bake_preview(editor);
        }
        if let Some((_, Err(why))) = &self.preview {
            ui.colored_label(egui::Color32::from_rgb(240, 120, 80), why);
        }
        ui.add(egui::Slider::new(&mut self.angle, 0.0..=180.0).text("light angle"));
        ui.checkbox(&mut self.light_follows, "the key light follows");
        if self.light_follows && self.followed != Some(self.angle) {
            self.follow(editor);
            self.followed = Some(self.angle);
        }
        if !self.light_follows {
            self.followed = None;
        }
        if let Some(texture) = self.preview_texture(ui.ctx()) {
            let side = 160.0;
            ui.image((texture.id(), egui::vec2(side, side)));
        }
        ui.horizontal(|ui| {
            let label = ui.label("bake to");
            ui.text_edit_singleline(&mut self.output)
                .labelled_by(label.id);
        });
        if ui.button("bake the map").clicked() {
            match self.paths(editor) {
                Ok(masks) => actions.push(Action::BakeFaceShadow {
                    masks,
                    angles: self.masks.iter().map(|m| m.angle).collect(),
                    output: self.output.clone(),
                }),
                Err(why) => self.preview = Some((self.masks.clone(), Err(why))),
            }
        }
        actions
    }
}
