//! Bringing one's own model into the editor: a model file dropped on the window or chosen with
//! "Add model…" is copied into the project's `assets/meshes/` and added as objects (or, with no
//! project to add it to, opened as a new scene); objects are removed, duplicated and framed (F);
//! a scene opened from a model is saved as a project of its own.
//!
//! Transform gizmo: `transform-gizmo-egui` was checked (0.11, the newest, builds on egui 0.36
//! and Rust 1.96; 0.9 on egui 0.34) and `egui-gizmo` (unmaintained, egui 0.2x): none supports
//! egui 0.37, so objects are placed with the position, rotation and scale fields of the Objects
//! panel.

use std::path::Path;

use glam::Vec3;

use super::ToonApp;
use super::orbit::Orbit;
use super::status::Status;
use crate::render::cull::transform_aabb;

impl ToonApp {
    /// Adds model `path` to the project's scene, or opens it when the scene has no project.
    pub(super) fn add_model(&mut self, path: &Path) {
        if !self.doc.can_add_models() {
            if let Err(e) = self.open_scene(path) {
                self.status = Status::failed(e);
            }
            return;
        }
        match self.doc.add_model(path) {
            Ok(added) => {
                let first = self
                    .doc
                    .scene()
                    .objects
                    .iter()
                    .position(|o| added.first() == Some(&o.name));
                self.panels.scene.selected = first;
                let copied = (first.and_then(|i| self.doc.scene().objects.get(i)))
                    .map(|o| o.mesh.split('#').next().unwrap_or_default().to_string());
                let root = self
                    .doc
                    .project()
                    .root()
                    .map(Path::to_path_buf)
                    .unwrap_or_default();
                self.status = match copied {
                    Some(file) => Status::Wrote(root.join(file)),
                    None => {
                        Status::failed(format!("{}: the model has nothing to draw", path.display()))
                    }
                };
            }
            Err(e) => self.status = Status::failed(e),
        }
    }

    pub(super) fn remove_object(&mut self, index: usize) {
        if self.doc.remove_object(index) {
            self.panels.scene.selected = match self.panels.scene.selected {
                Some(s) if s == index => None,
                Some(s) if s > index => Some(s - 1),
                s => s,
            };
        }
    }

    /// Points the viewport's camera, from where it looks now, at the selected object's world
    /// bounds (every object's, with none selected), near enough that they fill most of the view.
    pub(super) fn frame_selected(&mut self) {
        let scene = self.doc.scene();
        let meshes = &self.doc.assets().meshes;
        let picked: Vec<usize> = match self.panels.scene.selected {
            Some(i) if i < scene.objects.len() => vec![i],
            _ => (0..scene.objects.len()).collect(),
        };
        let mut bounds: Option<(Vec3, Vec3)> = None;
        for i in picked {
            let object = &scene.objects[i];
            let Some(mesh) = meshes.get(&object.mesh) else {
                continue;
            };
            let (lo, hi) = transform_aabb(object.transform(), mesh.min, mesh.max);
            bounds = Some(bounds.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
        }
        let Some((lo, hi)) = bounds.filter(|(lo, hi)| lo.is_finite() && hi.is_finite()) else {
            return;
        };
        let camera = self.orbit.camera();
        let centre = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        // The bounding sphere inside the narrower of the two fields of view.
        let aspect =
            self.renderer.targets.width as f32 / self.renderer.targets.height.max(1) as f32;
        let half_y = camera.fov_y_deg.to_radians() * 0.5;
        let half_x = (half_y.tan() * aspect).atan();
        let distance = radius / half_y.min(half_x).sin() * 1.1;
        let direction = (camera.eye - camera.target).normalize_or(Vec3::Z);
        let framed = crate::scene::Camera {
            eye: centre + direction * distance,
            target: centre,
            near: camera.near.min(distance * 0.05),
            far: camera.far.max(distance + radius * 4.0),
            ..camera
        };
        self.orbit = Orbit::from_camera(&framed);
    }

    /// Writes the scene as a new project in `dir` and opens it there.
    pub(super) fn save_as_project(&mut self, dir: &Path) {
        let camera = self.editor_camera();
        let saved = self.doc.save_as_project(dir, Some(&camera));
        match saved {
            Ok(file) => match self.open_scene(&file) {
                Ok(()) => self.status = Status::Wrote(file),
                Err(e) => self.status = Status::failed(e),
            },
            Err(e) => self.status = Status::failed(e),
        }
    }
}
