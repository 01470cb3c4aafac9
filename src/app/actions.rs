//! What the panels ask for, as data: every panel returns `Action`s and `ToonApp::handle` applies
//! them in one place, so an edit reaches the document (and through `poll`/`apply` the renderer)
//! by one road.

use std::path::PathBuf;

use eframe::egui;

use super::ToonApp;
use super::status::Status;
use crate::document::ChainEdit;
use crate::render::View;

#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// An edit of the post chain (parameter, order, enabled flag, add, remove).
    Chain(ChainEdit),
    /// Show only this post pass's output (none: the whole chain).
    Solo(Option<usize>),
    /// Open another scene file.
    Open(PathBuf),
    /// Save the scene file.
    Save,
    /// Write the code editor's text to its file (through the document).
    SaveCode,
    /// Ask for a scene file, then `Open`.
    ChooseScene,
    /// Ask where, then `ExportPng`.
    ChoosePng,
    /// Play or pause scene time.
    PlayPause,
    /// Advance scene time by this many seconds.
    Step(f64),
    /// Scene time's speed.
    Speed(f64),
    /// What the viewport shows.
    View(View),
    /// The global shadows switch (a render setting, not part of the scene).
    Shadows(bool),
    /// Light gizmos over the frame (a render setting).
    Gizmos(bool),
    /// A screenshot under the project's `screenshots/`.
    Screenshot,
    /// A screenshot where the user chose.
    ExportPng(PathBuf),
    StartSequence,
    CancelSequence,
    /// Open a project file in the code editor at a line.
    OpenCode {
        path: String,
        line: Option<u32>,
    },
    /// Write the selected ramp as `assets/ramps/NAME.png`.
    SaveRamp(String),
    /// Bake these masks (one light angle each) into the face-shadow map `output` (in the project).
    BakeFaceShadow {
        masks: Vec<PathBuf>,
        angles: Vec<f32>,
        output: String,
    },
    RestoreAutosave,
    DiscardAutosave,
    /// Undo or redo the last edit of the scene (any kind: see `document::history`).
    Undo,
    Redo,
    /// Add a model file to the scene (copied into the project), or open it when there is no
    /// project to add it to.
    AddModel(PathBuf),
    /// Ask for a model file, then `AddModel`.
    ChooseModel,
    RemoveObject(usize),
    DuplicateObject(usize),
    /// Point the viewport's camera at the selected object (F).
    FrameSelected,
    /// Ask for an empty folder and write the scene opened from a model there as a project.
    SaveAsProject,
    /// Trace a pass at a pinned probe (by its index) in the debugger, its file in the code editor.
    Debug(crate::render::trace::TracedPass, usize),
}

impl ToonApp {
    /// Applies what the panels asked for.
    pub fn handle(&mut self, actions: Vec<Action>) {
        for action in actions {
            self.handle_one(action);
        }
    }

    fn handle_one(&mut self, action: Action) {
        match action {
            Action::Chain(edit) => {
                // The solo view follows its pass when the chain moves under it.
                self.renderer.solo = match (&edit, self.renderer.solo) {
                    (ChainEdit::Move { from, to }, Some(s)) if s == *from => Some(*to),
                    (ChainEdit::Move { from, to }, Some(s)) if s == *to => Some(*from),
                    (ChainEdit::Remove(i), Some(s)) if s == *i => None,
                    (ChainEdit::Remove(i), Some(s)) if s > *i => Some(s - 1),
                    (_, solo) => solo,
                };
                self.doc.edit_chain(edit);
            }
            Action::Solo(solo) => self.renderer.solo = solo,
            Action::Debug(pass, pin) => {
                self.panels.debugger.start(pass, pin);
                if let Some(path) = self.panels.debugger.file(&self.renderer) {
                    self.handle_one(Action::OpenCode { path, line: None });
                }
            }
            Action::Open(path) => {
                if let Err(e) = self.open_scene(&path) {
                    self.status = Status::failed(e);
                }
            }
            Action::Save => self.status = Status::from_write(self.save()),
            Action::SaveCode => {
                let _ = self.save_code();
            }
            Action::ChooseScene => {
                if let Some(path) = self.dialogs.open_scene() {
                    self.handle_one(Action::Open(path));
                }
            }
            Action::ChoosePng => {
                if let Some(path) = self.dialogs.save_png("shot.png") {
                    self.handle_one(Action::ExportPng(path));
                }
            }
            Action::PlayPause if self.clock.is_paused() => self.clock.play(),
            Action::PlayPause => self.clock.pause(),
            Action::Step(seconds) => self.clock.step(seconds),
            Action::Speed(speed) => self.clock.speed = speed,
            Action::View(view) => self.renderer.settings.view = view,
            Action::Shadows(on) => self.renderer.settings.shadows = on,
            Action::Gizmos(on) => self.renderer.settings.gizmos = on,
            Action::Screenshot => {
                let size = self.panels.top.shot_size;
                self.status = Status::from_write(self.export_screenshot(size));
            }
            Action::ExportPng(path) => {
                let size = self.panels.top.shot_size;
                let written = self.export_screenshot_to(&path, size).map(|_| path);
                self.status = Status::from_write(written);
            }
            Action::StartSequence => {
                if let Err(e) = self.start_sequence() {
                    self.status = Status::failed(e);
                }
            }
            Action::CancelSequence => self.panels.sequence.run = None,
            Action::OpenCode { path, line } => self.open_code(&path, line),
            Action::SaveRamp(name) => {
                if let Some(written) = self.doc.save_ramp_png(&name) {
                    self.status = Status::from_write(written);
                }
            }
            Action::BakeFaceShadow {
                masks,
                angles,
                output,
            } => {
                let written = match self.doc.project().resolve(&output) {
                    Ok(Some(path)) => crate::bake::bake_files(&masks, &angles, &path).map(|_| path),
                    Ok(None) => {
                        Err("save the scene as a project first: the map goes in its folder".into())
                    }
                    Err(e) => Err(e.to_string()),
                };
                self.status = Status::from_write(written);
            }
            Action::Undo => {
                self.doc.undo();
            }
            Action::Redo => {
                self.doc.redo();
            }
            Action::RestoreAutosave => self.doc.restore(),
            Action::DiscardAutosave => self.doc.discard_restore(),
            Action::AddModel(path) => self.add_model(&path),
            Action::ChooseModel => {
                if let Some(path) = self.dialogs.open_model() {
                    self.add_model(&path);
                }
            }
            Action::RemoveObject(i) => self.remove_object(i),
            Action::DuplicateObject(i) => {
                if let Some(at) = self.doc.duplicate_object(i) {
                    self.panels.scene.selected = Some(at);
                }
            }
            Action::FrameSelected => self.frame_selected(),
            Action::SaveAsProject => {
                if let Some(dir) = self.dialogs.new_project_folder() {
                    self.save_as_project(&dir);
                }
            }
        }
    }

    /// Writes the code editor's text to its file through the document; its status line says how
    /// that went.
    pub fn save_code(&mut self) -> Result<PathBuf, String> {
        let code = &mut self.panels.code;
        let Some(path) = code.path.clone() else {
            return Err("no file is open in the code editor".into());
        };
        let written = self.doc.write_source(&path, &code.text);
        match &written {
            Ok(full) => {
                code.mark_saved();
                code.status = Some(format!("saved {}", full.display()));
            }
            Err(e) => code.status = Some(e.clone()),
        }
        written
    }

    /// Ctrl+S: the code while typing in the code editor, the scene everywhere else.
    pub(super) fn save_focused(&mut self) {
        if self.panels.code.focused {
            let _ = self.save_code();
        } else {
            self.status = Status::from_write(self.save());
        }
    }

    /// Keyboard shortcuts: Ctrl+S saves, Ctrl+Z / Ctrl+Shift+Z undo and redo, space plays or
    /// pauses, F12 takes a screenshot — wherever
    /// the focus is (the viewport, a panel's widget, nothing), before any widget sees the keys (a
    /// focused button would take space as a click); while typing in a text field, space and F12
    /// are the field's and Ctrl+S saves what is being typed (the code editor's file).
    pub(super) fn shortcuts(&mut self, ctx: &egui::Context) -> Vec<Action> {
        let save = egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::S);
        if ctx.input_mut(|i| i.consume_shortcut(&save)) {
            self.save_focused();
        }
        let typing = ctx.text_edit_focused();
        // Undo and redo of the scene's edits; while typing, the field's own (checked shifted
        // first: Ctrl+Z would also match Ctrl+Shift+Z).
        let mut actions = vec![];
        let redo = egui::KeyboardShortcut::new(
            egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
            egui::Key::Z,
        );
        let undo = egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::Z);
        if !typing && ctx.input_mut(|i| i.consume_shortcut(&redo)) {
            actions.push(Action::Redo);
        } else if !typing && ctx.input_mut(|i| i.consume_shortcut(&undo)) {
            actions.push(Action::Undo);
        }
        let pressed = |key| !typing && ctx.input_mut(|i| i.consume_key(egui::Modifiers::NONE, key));
        if pressed(egui::Key::Space) {
            actions.push(Action::PlayPause);
        }
        if pressed(egui::Key::F12) {
            actions.push(Action::Screenshot);
        }
        if pressed(egui::Key::F) {
            actions.push(Action::FrameSelected);
        }
        // Model files dropped on the window.
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            (i.raw.dropped_files.iter())
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        actions.extend(dropped.into_iter().map(Action::AddModel));
        actions
    }
}
