//! The editor's questions: file dialogs behind an interface (the editor asks a `FileDialogs` for
//! paths, the real one is a native dialog — rfd, through the XDG desktop portal on Linux — and
//! tests use `NoDialogs`, which never opens anything), and the two windows that ask before
//! anything is lost: restoring an autosave, and closing with unsaved edits.

use std::path::PathBuf;

use eframe::egui;

use super::ToonApp;
use super::actions::Action;
use super::status::Status;

/// A small fixed window asking the user `message`, with the answers `buttons` adds in a row.
fn question(ctx: &egui::Context, title: &str, message: &str, buttons: impl FnOnce(&mut egui::Ui)) {
    egui::Window::new(title)
        .collapsible(false)
        .resizable(false)
        .show(ctx, |ui| {
            ui.label(message);
            ui.horizontal(buttons);
        });
}

impl ToonApp {
    /// The restore offer and the unsaved-changes question, when they apply.
    pub(super) fn questions(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        if self.doc.restore_offer().is_some() {
            let message =
                "toonbox found unsaved edits from an earlier session that did not close cleanly.";
            question(ui.ctx(), "Restore autosave?", message, |ui| {
                if ui.button("Restore autosave").clicked() {
                    actions.push(Action::RestoreAutosave);
                }
                if ui.button("Discard autosave").clicked() {
                    actions.push(Action::DiscardAutosave);
                }
            });
        }
        if ui.ctx().input(|i| i.viewport().close_requested())
            && self.doc.is_dirty()
            && self.doc.scene_file().is_some()
            && !self.confirm_close
        {
            ui.ctx()
                .send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.confirm_close = true;
        }
        if self.confirm_close {
            let message = "The scene has edits that are not saved.";
            question(ui.ctx(), "Unsaved changes", message, |ui| {
                if ui.button("Save and close").clicked() {
                    let saved = self.save();
                    if saved.is_ok() {
                        ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
                    }
                    self.status = Status::from_write(saved);
                    self.confirm_close = false;
                }
                if ui.button("Close without saving").clicked() {
                    self.doc.mark_clean();
                    self.confirm_close = false;
                    ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
                }
                if ui.button("Cancel").clicked() {
                    self.confirm_close = false;
                }
            });
        }
        actions
    }
}

pub trait FileDialogs {
    /// A scene file to open.
    fn open_scene(&self) -> Option<PathBuf>;
    /// Where to export a screenshot (`suggested`: the default file name).
    fn save_png(&self, suggested: &str) -> Option<PathBuf>;
    /// A model file to add (OBJ, glTF, GLB, VRM).
    fn open_model(&self) -> Option<PathBuf>;
    /// An (empty) folder for a new project.
    fn new_project_folder(&self) -> Option<PathBuf>;
}

/// Native dialogs (rfd). Without a desktop portal they return nothing, and the editor carries on.
pub struct NativeDialogs;

impl FileDialogs for NativeDialogs {
    fn open_scene(&self) -> Option<PathBuf> {
        rfd::FileDialog::new()
            .set_title("Open a toonbox scene")
            .add_filter("toonbox scene", &["ron"])
            .pick_file()
    }

    fn save_png(&self, suggested: &str) -> Option<PathBuf> {
        rfd::FileDialog::new()
            .set_title("Export a screenshot")
            .add_filter("PNG image", &["png"])
            .set_file_name(suggested)
            .save_file()
    }

    fn open_model(&self) -> Option<PathBuf> {
        rfd::FileDialog::new()
            .set_title("Add a model")
            .add_filter("model", &["obj", "gltf", "glb", "vrm"])
            .pick_file()
    }

    fn new_project_folder(&self) -> Option<PathBuf> {
        rfd::FileDialog::new()
            .set_title("Save as a new project (an empty folder)")
            .pick_folder()
    }
}

/// For tests: answers with what it was given, never opens a window.
#[derive(Default)]
pub struct NoDialogs {
    pub open: Option<PathBuf>,
    pub save: Option<PathBuf>,
    pub model: Option<PathBuf>,
    pub folder: Option<PathBuf>,
}

impl FileDialogs for NoDialogs {
    fn open_scene(&self) -> Option<PathBuf> {
        self.open.clone()
    }

    fn save_png(&self, _suggested: &str) -> Option<PathBuf> {
        self.save.clone()
    }

    fn open_model(&self) -> Option<PathBuf> {
        self.model.clone()
    }

    fn new_project_folder(&self) -> Option<PathBuf> {
        self.folder.clone()
    }
}
