//! The viewport camera: orbit (left drag), pan (right or middle drag), zoom (scroll) around a
//! target, as in Blender and most 3D tools, and fly with W/A/S/D (forward, left, back, right) and
//! Q/E (down, up) while the pointer is over the viewport.

use eframe::egui;
use glam::Vec3;

use crate::scene::Camera;

pub struct Orbit {
    target: Vec3,
    distance: f32,
    yaw: f32,
    pitch: f32,
    template: Camera,
}

impl Orbit {
    pub fn from_camera(camera: &Camera) -> Orbit {
        let offset = camera.eye - camera.target;
        let distance = offset.length().max(1e-3);
        Orbit {
            target: camera.target,
            distance,
            yaw: offset.x.atan2(offset.z),
            pitch: (offset.y / distance).clamp(-1.0, 1.0).asin(),
            template: camera.clone(),
        }
    }

    pub fn camera(&self) -> Camera {
        let dir = Vec3::new(
            self.pitch.cos() * self.yaw.sin(),
            self.pitch.sin(),
            self.pitch.cos() * self.yaw.cos(),
        );
        Camera {
            eye: self.target + dir * self.distance,
            target: self.target,
            ..self.template.clone()
        }
    }

    pub fn handle(&mut self, ui: &egui::Ui, response: &egui::Response) {
        let delta = response.drag_delta();
        if response.dragged_by(egui::PointerButton::Primary) {
            self.yaw -= delta.x * 0.01;
            self.pitch = (self.pitch + delta.y * 0.01).clamp(-1.5, 1.5);
        } else if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            let cam = self.camera();
            let forward = (cam.target - cam.eye).normalize();
            let right = forward.cross(Vec3::Y).normalize_or(Vec3::X);
            let up = right.cross(forward);
            let scale = self.distance * 0.002;
            self.target += (-right * delta.x + up * delta.y) * scale;
        }
        if response.hovered() {
            let cam = self.camera();
            let forward = (cam.target - cam.eye).normalize_or(Vec3::NEG_Z);
            let right = forward.cross(Vec3::Y).normalize_or(Vec3::X);
            let step = self.distance * 0.02;
            let keys = [
                (egui::Key::W, forward),
                (egui::Key::S, -forward),
                (egui::Key::D, right),
                (egui::Key::A, -right),
                (egui::Key::E, Vec3::Y),
                (egui::Key::Q, Vec3::NEG_Y),
            ];
            let mut moved = false;
            for (key, dir) in keys {
                if ui.input(|i| i.key_down(key)) {
                    self.target += dir * step;
                    moved = true;
                }
            }
            if moved {
                ui.ctx().request_repaint();
            }
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.distance = (self.distance * (-scroll * 0.002).exp()).clamp(0.05, 5000.0);
            }
        }
    }
}
