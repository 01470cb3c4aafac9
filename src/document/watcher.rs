//! Watching a project for changes: its `shaders/`, `scenes/` and `assets/` directories (never
//! single files: editors replace files, and a watch on the old inode goes quiet), recursively,
//! through notify, at the leading edge: every event is passed on as it arrives, with no debounce.
//!
//! Editors save in many ways — in place, temp file + rename, vim's backup/remove/create, delete and
//! recreate, rename into place — and each shows up as some event on the final path; every event is
//! treated as "this path may have changed" and the reader decides by content (`Document::poll`
//! drops a read whose content hash is unchanged, which also coalesces a burst of saves). The last
//! event of a save always follows its last write, so the final content is always read. Reads
//! (open, close without writing) are not changes: toonbox's own reads would wake it forever. Swap,
//! backup and probe files (`.x.swp`, `x~`, `4913`, `#x#`, `.#x`) are ignored. The `wake` callback
//! runs on the watcher's thread after each event, e.g. to make the editor repaint.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

use notify::event::{AccessKind, AccessMode, EventKind};
use notify::{RecommendedWatcher, RecursiveMode, Watcher as _};

/// How long the watcher waits before passing an event on: none (the leading edge).
pub const DEBOUNCE: Duration = Duration::ZERO;

pub struct Watcher {
    _watcher: RecommendedWatcher,
    /// Behind a lock so a watched document can be shared (read) between threads.
    changes: std::sync::Mutex<Receiver<PathBuf>>,
    root: PathBuf,
}

/// Editor droppings that never hold content toonbox should load.
pub fn is_ignored(path: &Path) -> bool {
    let Some(name) = path.file_name().map(|n| n.to_string_lossy().to_string()) else {
        return true;
    };
    name.starts_with('.')
        || name.ends_with('~')
        || name.starts_with('#')
        || name == "4913"
        || [".swp", ".swx", ".swo", ".tmp", ".bak", ".kate-swp"]
            .iter()
            .any(|ext| name.ends_with(ext))
}

impl Watcher {
    /// Watches `root`'s `shaders/`, `scenes/` and `assets/` (those that exist) and `extra_dirs`
    /// (e.g. a scene file's own folder, not recursively).
    pub fn new(
        root: &Path,
        extra_dirs: &[PathBuf],
        wake: impl Fn() + Send + 'static,
    ) -> Result<Watcher, String> {
        let root = root
            .canonicalize()
            .map_err(|e| format!("{}: {e}", root.display()))?;
        let (tx, rx) = channel();
        let mut watcher =
            notify::recommended_watcher(move |result: notify::Result<notify::Event>| {
                let Ok(event) = result else {
                    return;
                };
                let changes = match event.kind {
                    EventKind::Access(AccessKind::Close(AccessMode::Write)) => true,
                    EventKind::Access(_) => false,
                    _ => true,
                };
                let mut sent = false;
                for path in event.paths.iter().filter(|p| changes && !is_ignored(p)) {
                    sent |= tx.send(path.clone()).is_ok();
                }
                if sent {
                    wake();
                }
            })
            .map_err(|e| format!("cannot start the file watcher: {e}"))?;
        let mut watched = 0;
        for dir in ["shaders", "scenes", "assets"] {
            let path = root.join(dir);
            if path.is_dir() {
                watcher
                    .watch(&path, RecursiveMode::Recursive)
                    .map_err(|e| format!("{}: cannot watch: {e}", path.display()))?;
                watched += 1;
            }
        }
        for dir in extra_dirs {
            if dir.is_dir() && watcher.watch(dir, RecursiveMode::NonRecursive).is_ok() {
                watched += 1;
            }
        }
        if watched == 0 {
            return Err(format!(
                "{}: nothing to watch (no shaders/, scenes/ or assets/)",
                root.display()
            ));
        }
        Ok(Watcher {
            _watcher: watcher,
            changes: std::sync::Mutex::new(rx),
            root,
        })
    }

    /// The project-relative paths (with `/`) reported since the last call, deduplicated.
    pub fn drain(&self) -> BTreeSet<String> {
        let mut out = BTreeSet::new();
        let Ok(changes) = self.changes.lock() else {
            return out;
        };
        while let Ok(path) = changes.try_recv() {
            let path = path.canonicalize().unwrap_or(path);
            let rel = path.strip_prefix(&self.root).unwrap_or(&path);
            out.insert(rel.to_string_lossy().replace('\\', "/"));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn editor_swap_and_backup_files_are_ignored() {
        for name in [
            ".toon.wgsl.swp",
            "toon.wgsl~",
            "4913",
            "#toon.wgsl#",
            ".#toon.wgsl",
            "toon.wgsl.swx",
            "x.tmp",
        ] {
            assert!(is_ignored(Path::new(name)), "{name}");
        }
        for name in ["toon.wgsl", "islands.ron", "brick.png", "post.frag"] {
            assert!(!is_ignored(Path::new(name)), "{name}");
        }
    }
}
