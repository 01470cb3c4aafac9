//! Where shader sources come from: a project's `shaders/` on disk first, the built-in copies
//! embedded in the binary otherwise (`project::BUILTIN_FILES`).

use std::collections::BTreeSet;

use crate::diagnostic::{Diagnostic, Severity};
use crate::project::Project;
use crate::project::{AssetError, BUILTIN_FILES};

#[derive(Debug, Clone, Default)]
pub struct Library {
    project: Project,
}

impl Library {
    pub fn new(project: Project) -> Library {
        Library { project }
    }

    pub fn project(&self) -> &Project {
        &self.project
    }

    /// A shader's text by project-relative path. Non-UTF-8 bytes are a diagnostic at their position.
    pub fn read(&self, path: &str) -> Result<String, Diagnostic> {
        let bytes = self.project.read(path).map_err(|e| {
            let message = match &e {
                AssetError::Missing { .. } => "shader file not found".to_string(),
                AssetError::File(file) => file.reason(),
                other => other.to_string(),
            };
            Diagnostic::file(path, Severity::Error, message, vec![])
        })?;
        String::from_utf8(bytes)
            .map(|text| crate::files::strip_bom(&text).to_string())
            .map_err(|e| {
                let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
                let text = String::from_utf8_lossy(good);
                let at = text.len();
                Diagnostic::at(
                    path,
                    &text,
                    at..at,
                    Severity::Error,
                    "the file is not valid UTF-8 text",
                    "invalid byte here",
                    vec!["save the shader as UTF-8".into()],
                )
            })
    }

    /// A warning for each edited shader file in the project's `shaders/` that toonbox never
    /// reads, so that the edit would silently change nothing.
    pub fn unused_shaders(&self) -> Vec<Diagnostic> {
        let Some(root) = self.project.root() else {
            return Vec::new();
        };
        let mut found = Vec::new();
        let mut dirs = vec![root.join("shaders")];
        // A bound on the folders visited, so a huge tree cannot stall opening a project.
        let mut visited = 0;
        while let Some(dir) = dirs.pop().filter(|_| visited < 256) {
            visited += 1;
            let Ok(entries) = std::fs::read_dir(&dir) else {
                continue;
            };
            for entry in entries.flatten() {
                let path = entry.path();
                let Ok(kind) = entry.file_type() else {
                    continue;
                };
                if kind.is_dir() {
                    dirs.push(path);
                } else if let Ok(rel) = path.strip_prefix(root) {
                    let rel = rel.to_string_lossy().replace('\\', "/");
                    // An unchanged copy of a built-in one (older projects have them) changes
                    // nothing either, but nobody edited it: only an edited copy is reported.
                    let edited = || {
                        crate::files::read(&path, crate::files::FileKind::Shader)
                            .ok()
                            .as_deref()
                            != crate::project::builtin(&rel)
                    };
                    if is_shader(&rel) && !super::passes::is_editable(&rel) && edited() {
                        found.push(rel);
                    }
                }
            }
        }
        found.sort();
        found
            .into_iter()
            .map(|rel| {
                Diagnostic::file(
                    &rel,
                    Severity::Warning,
                    "toonbox does not read this shader from a project, so editing it changes nothing",
                    vec![
                        "project shaders are shaders/scene/toon.wgsl, shaders/scene/sky.wgsl, shaders/post/*.wgsl and shaders/common/*.wgsl; the present, silhouette and debug passes are built in".into(),
                    ],
                )
            })
            .collect()
    }

    /// Shader files directly in `dir` (e.g. `shaders/post`), on disk or built in, sorted.
    pub fn list(&self, dir: &str) -> Vec<String> {
        let dir = dir.trim_end_matches('/');
        let mut out: BTreeSet<String> = BUILTIN_FILES
            .iter()
            .map(|(p, _)| *p)
            .filter(|p| p.rsplit_once('/').is_some_and(|(d, _)| d == dir))
            .filter(|p| is_shader(p))
            .map(String::from)
            .collect();
        if let Some(root) = self.project.root()
            && let Ok(entries) = std::fs::read_dir(root.join(dir))
        {
            for entry in entries.flatten() {
                let name = entry.file_name().to_string_lossy().to_string();
                if is_shader(&name) && entry.path().is_file() {
                    out.insert(format!("{dir}/{name}"));
                }
            }
        }
        out.into_iter().collect()
    }
}

/// WGSL or GLSL fragment shaders; editor swap and backup files are not.
pub fn is_shader(path: &str) -> bool {
    let name = path.rsplit('/').next().unwrap_or(path);
    !name.starts_with('.') && (name.ends_with(".wgsl") || name.ends_with(".frag"))
}
