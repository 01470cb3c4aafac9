//! File dialogs behind an interface: the editor asks a `FileDialogs` for paths, the real one is a
//! native dialog (rfd, through the XDG desktop portal on Linux), and tests use `NoDialogs`, which
//! never opens anything.

use std::path::PathBuf;

pub trait FileDialogs {
    /// A scene file to open.
    fn open_scene(&self) -> Option<PathBuf>;
    /// Where to export a screenshot (`suggested`: the default file name).
    fn save_png(&self, suggested: &str) -> Option<PathBuf>;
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
}

/// For tests: answers with what it was given, never opens a window.
#[derive(Default)]
pub struct NoDialogs {
    pub open: Option<PathBuf>,
    pub save: Option<PathBuf>,
}

impl FileDialogs for NoDialogs {
    fn open_scene(&self) -> Option<PathBuf> {
        self.open.clone()
    }

    fn save_png(&self, _suggested: &str) -> Option<PathBuf> {
        self.save.clone()
    }
}
