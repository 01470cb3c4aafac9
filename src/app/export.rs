//! Getting images out of the editor: screenshots (PNG with the scene, chain, camera and view
//! embedded, so `toonbox render --from-png` reproduces them) and image sequences, rendered one
//! frame per editor frame so the window stays responsive. Nothing is written over a file the user
//! has unless they chose that path.

use std::path::{Path, PathBuf};

use eframe::egui;

use super::ToonApp;
use super::actions::Action;
use super::panel::{Editor, Panel};

/// What an image sequence renders: `frames` frames, `fps` apart in scene time.
#[derive(Debug, Clone)]
pub struct SequenceSettings {
    pub frames: u32,
    pub fps: f32,
}

impl Default for SequenceSettings {
    fn default() -> Self {
        SequenceSettings {
            frames: 48,
            fps: 24.0,
        }
    }
}

/// The sequence controls: what to render, and the run in progress.
#[derive(Default)]
pub struct SequencePanel {
    pub settings: SequenceSettings,
    pub run: Option<SequenceRun>,
}

/// A sequence being written, one frame per editor frame.
#[derive(Debug, Clone)]
pub struct SequenceRun {
    pub dir: PathBuf,
    pub next: u32,
    pub total: u32,
    pub start_time: f32,
    pub dt: f32,
    pub size: (u32, u32),
    pub error: Option<String>,
}

impl SequenceRun {
    pub fn running(&self) -> bool {
        self.next < self.total && self.error.is_none()
    }
}

/// The first numbered path `name(n)` (n = 1, 2, …) that does not exist yet, so toonbox never
/// writes over a file the user has.
fn first_free(name: impl Fn(u32) -> PathBuf) -> Option<PathBuf> {
    (1..100_000).map(name).find(|p| !p.exists())
}

impl ToonApp {
    fn viewport_size(&self) -> (u32, u32) {
        (self.renderer.targets.width, self.renderer.targets.height)
    }

    /// Renders the current view from the viewport camera and reads it back (for tests and export).
    pub fn frame_image(&mut self) -> Result<image::RgbaImage, String> {
        let camera = self.orbit.camera();
        self.renderer
            .render_rgba(&camera)
            .map_err(|e| e.to_string())
    }

    /// Writes a screenshot of the current view (at `size`, or the viewport's) under the project's
    /// `screenshots/` (the current folder's for the built-in scene), never over an existing file.
    pub fn export_screenshot(&mut self, size: Option<(u32, u32)>) -> Result<PathBuf, String> {
        let dir = self.doc.project().output_root().join("screenshots");
        let path = first_free(|n| dir.join(format!("shot-{n:04}.png")))
            .ok_or("no free file name in screenshots/")?;
        self.export_screenshot_to(&path, size)?;
        Ok(path)
    }

    /// Writes a screenshot to `path` (the user chose it, so an existing file is replaced).
    pub fn export_screenshot_to(
        &mut self,
        path: &Path,
        size: Option<(u32, u32)>,
    ) -> Result<(), String> {
        let camera = self.orbit.camera();
        let (view, time) = (self.renderer.settings.view, self.renderer.time);
        let size = size.unwrap_or(self.viewport_size());
        let mut image = self
            .renderer
            .render_image(&camera, size, view, time)
            .map_err(|e| e.to_string())?;
        image.pixels_mut().for_each(|p| p.0[3] = 255);
        let shot = crate::screenshot::Shot {
            scene: self.doc.scene().clone(),
            camera,
            view,
            project: self
                .doc
                .project()
                .root()
                .map(|r| r.canonicalize().unwrap_or_else(|_| r.to_path_buf())),
            shaders: crate::screenshot::shader_hashes(self.doc.library(), self.doc.scene()),
        };
        crate::screenshot::save(path, &image, &shot, true)
    }

    /// Starts writing an image sequence under the project's `sequences/` (a new numbered folder).
    pub fn start_sequence(&mut self) -> Result<PathBuf, String> {
        let root = self.doc.project().output_root();
        let dir = first_free(|n| root.join("sequences").join(format!("seq-{n:04}")))
            .ok_or("no free folder name in sequences/")?;
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let settings = &self.panels.sequence.settings;
        let run = SequenceRun {
            dir: dir.clone(),
            next: 0,
            total: settings.frames.max(1),
            start_time: self.clock.seconds(),
            dt: 1.0 / settings.fps.max(0.001),
            size: self.panels.top.shot_size.unwrap_or(self.viewport_size()),
            error: None,
        };
        self.panels.sequence.run = Some(run);
        Ok(dir)
    }

    /// Writes the next frame of the running sequence (scene time = start + i·dt; the clock itself
    /// does not move). Returns false when the sequence is done, cancelled or failed.
    pub fn sequence_step(&mut self) -> bool {
        let Some(run) = (self.panels.sequence.run.clone()).filter(SequenceRun::running) else {
            return false;
        };
        let camera = self.orbit.camera();
        let time = run.start_time + run.dt * run.next as f32;
        let view = self.renderer.settings.view;
        let image = self.renderer.render_image(&camera, run.size, view, time);
        let path = run.dir.join(format!("frame-{:05}.png", run.next + 1));
        let result = image.map_err(|e| e.to_string()).and_then(|mut img| {
            img.pixels_mut().for_each(|p| p.0[3] = 255);
            crate::files::write_png_atomically(&path, &img)
        });
        let sequence = &mut self.panels.sequence.run;
        if let Some(r) = sequence {
            r.next += 1;
            if let Err(e) = result {
                r.error = Some(e);
            }
        }
        sequence.as_ref().is_some_and(SequenceRun::running)
    }
}

impl Panel for SequencePanel {
    /// The sequence controls and progress.
    fn ui(&mut self, ui: &mut egui::Ui, _editor: &mut Editor<'_>) -> Vec<Action> {
        let mut actions = Vec::new();
        ui.horizontal(|ui| {
            let frames_label = ui.label("frames").id;
            ui.add(egui::DragValue::new(&mut self.settings.frames).range(1..=100_000))
                .labelled_by(frames_label);
            let fps_label = ui.label("fps").id;
            ui.add(egui::DragValue::new(&mut self.settings.fps).range(1.0..=240.0))
                .labelled_by(fps_label);
            let running = self.run.as_ref().is_some_and(SequenceRun::running);
            if !running && ui.button("Render sequence").clicked() {
                actions.push(Action::StartSequence);
            }
            if running && ui.button("Cancel").clicked() {
                actions.push(Action::CancelSequence);
            }
            if let Some(run) = &self.run {
                let progress = run.next as f32 / run.total as f32;
                ui.add(
                    egui::ProgressBar::new(progress)
                        .desired_width(160.0)
                        .text(format!(
                            "{}/{} -> {}",
                            run.next,
                            run.total,
                            run.dir.display()
                        )),
                );
                if let Some(e) = &run.error {
                    ui.colored_label(egui::Color32::from_rgb(240, 120, 80), e);
                }
            }
        });
        actions
    }
}
