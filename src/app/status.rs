//! The one status line, in the top bar: what the last thing the user did came to (a file
//! written, or why it failed).

use std::path::PathBuf;

use eframe::egui;

#[derive(Debug, Clone, Default, PartialEq)]
pub enum Status {
    #[default]
    Idle,
    /// A file was written.
    Wrote(PathBuf),
    /// What went wrong, in words that say what to do.
    Failed(String),
}

impl Status {
    pub fn failed(message: impl Into<String>) -> Status {
        Status::Failed(message.into())
    }

    pub fn from_write(written: Result<PathBuf, String>) -> Status {
        match written {
            Ok(path) => Status::Wrote(path),
            Err(e) => Status::Failed(e),
        }
    }

    /// The path written, if that is what happened last.
    pub fn written(&self) -> Option<&PathBuf> {
        match self {
            Status::Wrote(p) => Some(p),
            _ => None,
        }
    }

    pub fn show(&self, ui: &mut egui::Ui) {
        match self {
            Status::Idle => {
                ui.label("");
            }
            Status::Wrote(p) => {
                ui.label(format!("saved {}", p.display()));
            }
            Status::Failed(e) => {
                ui.colored_label(egui::Color32::from_rgb(240, 120, 80), e);
            }
        }
    }
}
