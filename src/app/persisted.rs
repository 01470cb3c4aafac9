//! What the editor remembers between runs (through eframe's storage), kept apart from the state of
//! one run: the recently opened scene files.

use std::path::{Path, PathBuf};

/// The storage key of the recent-files list.
const RECENT_KEY: &str = "toonbox-recent-files";

/// How many recent files are kept.
const RECENT_COUNT: usize = 8;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Persisted {
    /// Recently opened scene files, newest first.
    pub recent: Vec<PathBuf>,
}

impl Persisted {
    pub fn load(storage: Option<&dyn eframe::Storage>) -> Persisted {
        Persisted {
            recent: storage
                .and_then(|s| eframe::get_value(s, RECENT_KEY))
                .unwrap_or_default(),
        }
    }

    pub fn store(&self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, RECENT_KEY, &self.recent);
    }

    /// Puts `file` first in the recent list (once).
    pub fn opened(&mut self, file: &Path) {
        let canonical = file.canonicalize().unwrap_or_else(|_| file.to_path_buf());
        self.recent.retain(|r| *r != canonical);
        self.recent.insert(0, canonical);
        self.recent.truncate(RECENT_COUNT);
    }
}
