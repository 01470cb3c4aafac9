//! The project scaffold: `toonbox init DIR` (and "Save as project" in the editor) write the
//! built-in project — its scene, the shaders a project may replace, its assets — into a folder,
//! all or nothing and never through a link.

use std::path::{Path, PathBuf};

use crate::error::HostError;
use crate::files;
use crate::project::BUILTIN_FILES;
use crate::shader::library::is_shader;
use crate::shader::passes;

fn user(e: impl ToString) -> HostError {
    HostError::user(e)
}

/// `toonbox init DIR`: writes the built-in project; refuses to overwrite unless `force`. Nothing
/// is written through a symlink inside DIR (a link in the way is replaced with `force`, a linked
/// folder refuses), and it is all or nothing: every file is staged beside its target first and
/// only then renamed into place.
pub fn init(dir: &Path, force: bool) -> Result<Vec<PathBuf>, HostError> {
    // Built-in-only shaders are not copied: editing them in a project would change nothing.
    let targets: Vec<(PathBuf, &[u8])> = BUILTIN_FILES
        .iter()
        .filter(|(p, _)| !is_shader(p) || passes::is_editable(p))
        .map(|(p, b)| (dir.join(p), *b))
        .collect();
    let mut existing = Vec::new();
    for (path, _) in &targets {
        // Every folder between DIR and the file must be a real folder (or not exist yet).
        let rel = path.strip_prefix(dir).unwrap_or(path);
        let mut at = dir.to_path_buf();
        for part in rel.parent().into_iter().flat_map(Path::components) {
            at.push(part);
            match std::fs::symlink_metadata(&at) {
                Ok(m) if m.is_symlink() => {
                    return Err(user(format!(
                        "{}: is a symbolic link; init never writes through links. Nothing was written",
                        at.display()
                    )));
                }
                Ok(m) if !m.is_dir() => {
                    return Err(user(format!(
                        "{}: is a file where init needs a folder. Nothing was written",
                        at.display()
                    )));
                }
                _ => {}
            }
        }
        match std::fs::symlink_metadata(path) {
            Ok(m) if m.is_file() || m.is_symlink() => existing.push(path.display().to_string()),
            Ok(_) => {
                return Err(user(format!(
                    "{}: is not a regular file; init replaces only files. Nothing was written",
                    path.display()
                )));
            }
            Err(_) => {}
        }
    }
    if !force && !existing.is_empty() {
        return Err(user(format!(
            "{} file(s) already exist (e.g. {}); nothing was written. Pass --force to overwrite them",
            existing.len(),
            existing[0]
        )));
    }
    let mut staged = Vec::with_capacity(targets.len());
    for (path, bytes) in &targets {
        // On failure the staged files are dropped: no target changes, no temporary stays.
        staged.push(files::stage(path, bytes).map_err(user)?);
    }
    for file in staged {
        file.commit().map_err(user)?;
    }
    for sub in [
        "shaders/common",
        "shaders/post",
        "shaders/debug",
        "assets/ramps",
    ] {
        let _ = std::fs::create_dir_all(dir.join(sub));
    }
    Ok(targets.into_iter().map(|(p, _)| p).collect())
}
