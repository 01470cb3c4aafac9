//! Where a scene's files come from: a project folder on disk, falling back to the built-in copy.
//!
//! A *project* is a folder holding `scenes/`, `shaders/` and `assets/`. A scene file belongs to the
//! nearest ancestor folder that holds `shaders/` (else to its own folder). Paths inside a scene are
//! relative to that root. A path that leads outside it — absolute, `..` past the root, or a symlink
//! out — is refused unless the user allowed it (`--allow-outside`), so a shared scene file cannot read
//! arbitrary files. What a project lacks falls back to the built-in files embedded in the binary.

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};
use std::sync::{Arc, Mutex};

use thiserror::Error;

use crate::files::{self, FileError, FileKind};

macro_rules! builtin_files {
    ($($path:literal),* $(,)?) => {
        &[$(($path, include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/", $path)) as &[u8])),*]
    };
}

/// Every file of the built-in project, embedded so toonbox runs from any directory.
/// `tests/library/builtin.rs` checks this table against the files in the repository.
pub const BUILTIN_FILES: &[(&str, &[u8])] = builtin_files![
    "scenes/islands.ron",
    "scenes/banding.ron",
    "scenes/forest.ron",
    "scenes/outline_lab.ron",
    "scenes/face_lab.ron",
    "scenes/tests/shadow_sphere.ron",
    "scenes/tests/shadow_box.ron",
    "scenes/tests/rim_spheres.ron",
    "scenes/tests/depth_ramp.ron",
    "scenes/tests/tone_steps.ron",
    "scenes/tests/hull_sphere.ron",
    "scenes/tests/light_color.ron",
    "scenes/tests/light_gizmos.ron",
    "scenes/tests/line_colours.ron",
    "scenes/tests/linking.ron",
    "scenes/tests/hatched_sphere.ron",
    "shaders/common/frame.wgsl",
    "shaders/common/fullscreen.wgsl",
    "shaders/common/post.wgsl",
    "shaders/common/scene.wgsl",
    "shaders/post/edges.wgsl",
    "shaders/post/edges_box.wgsl",
    "shaders/post/mask_multiply.wgsl",
    "shaders/post/color_adjust.wgsl",
    "shaders/post/posterize.wgsl",
    "shaders/post/fxaa.wgsl",
    "shaders/post/cross_aa.wgsl",
    "shaders/post/halftone.wgsl",
    "shaders/post/hatching.wgsl",
    "shaders/post/wide_outline.wgsl",
    "shaders/scene/toon.wgsl",
    "shaders/scene/shadow.wgsl",
    "shaders/scene/hull.wgsl",
    "shaders/scene/flood.wgsl",
    "shaders/scene/hair_shadow.wgsl",
    "shaders/scene/sky.wgsl",
    "shaders/scene/present.wgsl",
    "shaders/scene/silhouette_extract.wgsl",
    "shaders/scene/silhouette_draw.wgsl",
    "shaders/debug/wireframe.wgsl",
    "shaders/debug/normals.wgsl",
    "shaders/debug/light_gizmos.wgsl",
    "assets/meshes/island_top.obj",
    "assets/meshes/island_rock.obj",
    "assets/meshes/sea.obj",
    "assets/meshes/tree_trunk.obj",
    "assets/meshes/tree_crown.obj",
    "assets/meshes/castle.obj",
    "assets/meshes/sphere.obj",
    "assets/meshes/cloud.obj",
    "assets/meshes/head.obj",
    "assets/textures/brick_albedo.png",
    "assets/textures/brick_normal.png",
    "assets/textures/grass_normal.png",
    "assets/textures/dashes.png",
    "assets/textures/face_shadow.png",
    "assets/textures/matcap.png",
    "assets/sky/px.png",
    "assets/sky/nx.png",
    "assets/sky/py.png",
    "assets/sky/ny.png",
    "assets/sky/pz.png",
    "assets/sky/nz.png",
];

/// The built-in default scene's path inside the built-in project.
pub const DEFAULT_SCENE: &str = "scenes/islands.ron";

/// Looks up a built-in file by its project-relative path.
pub fn builtin(path: &str) -> Option<&'static [u8]> {
    let wanted = normalise(Path::new(path))?;
    BUILTIN_FILES
        .iter()
        .find(|(p, _)| Path::new(p) == wanted)
        .map(|(_, bytes)| *bytes)
}

#[derive(Debug, Error)]
pub enum AssetError {
    #[error(
        "{path}: refused, the path leads outside the project folder {root} (pass --allow-outside to permit it)"
    )]
    OutsideProject { path: String, root: String },
    #[error("{path}: file not found (looked in {looked})")]
    Missing { path: String, looked: String },
    #[error("{0}")]
    File(FileError),
}

impl AssetError {
    /// The message for a diagnostic that already names the project path (the disk path of a
    /// file that could not be read is left out).
    pub fn reason(&self) -> String {
        match self {
            AssetError::File(e) => e.reason(),
            other => other.to_string(),
        }
    }
}

/// A project root (or none: the built-in project) and the user's permission to leave it.
#[derive(Debug, Clone, Default)]
pub struct Project {
    root: Option<PathBuf>,
    allow_outside: bool,
    /// Every file on disk read through this project (shared by its clones), so that an output
    /// path can be checked against all of them.
    /// Files read from disk, with the content hash of what was read, by project-relative path.
    reads: Arc<Mutex<BTreeMap<String, (PathBuf, u64)>>>,
}

impl Project {
    /// The built-in project: every path is looked up in the embedded table.
    pub fn builtin() -> Self {
        Project::default()
    }

    /// A project rooted at `root` on disk.
    pub fn at(root: impl Into<PathBuf>) -> Self {
        Project {
            root: Some(root.into()),
            ..Project::default()
        }
    }

    /// The project a scene file on disk belongs to: the nearest ancestor holding `shaders/`.
    pub fn for_file(file: &Path) -> Self {
        let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
        let dir = if dir.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            dir
        };
        let root = Project::enclosing(&dir).unwrap_or_else(|| dir.canonicalize().unwrap_or(dir));
        Project::at(root)
    }

    /// The nearest folder at or above `dir` that holds `shaders/` (a project folder), if any.
    pub fn enclosing(dir: &Path) -> Option<PathBuf> {
        // Absolute, so that the search can climb above the current directory.
        let dir = dir.canonicalize().ok()?;
        dir.ancestors()
            .find(|a| a.join("shaders").is_dir())
            .map(Path::to_path_buf)
    }

    pub fn allow_outside(mut self, allow: bool) -> Self {
        self.allow_outside = allow;
        self
    }

    pub fn allows_outside(&self) -> bool {
        self.allow_outside
    }

    pub fn root(&self) -> Option<&Path> {
        self.root.as_deref()
    }

    /// `path` relative to the project root, with `/` separators (canonical paths compared, so
    /// links and `..` do not matter); the path as given when it is outside the project.
    pub fn relative(&self, path: &Path) -> String {
        let canonical = |p: &Path| p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
        let full = canonical(path);
        let relative = self
            .root()
            .and_then(|root| {
                full.strip_prefix(canonical(root))
                    .ok()
                    .map(Path::to_path_buf)
            })
            .unwrap_or(full);
        relative.to_string_lossy().replace('\\', "/")
    }

    /// Where files toonbox writes for this project go (screenshots, sequences, autosaves): its
    /// root, or the current folder for the built-in scene.
    pub fn output_root(&self) -> PathBuf {
        self.root.clone().unwrap_or_else(|| PathBuf::from("."))
    }

    /// Where `path` would be read from on disk, after the outside-the-project check.
    pub fn resolve(&self, path: &str) -> Result<Option<PathBuf>, AssetError> {
        let Some(root) = &self.root else {
            return Ok(None);
        };
        let p = Path::new(path);
        let inside = normalise(p).filter(|_| !p.is_absolute());
        let full = match inside {
            Some(rel) => root.join(rel),
            None if self.allow_outside => root.join(p),
            None => return Err(self.outside(path)),
        };
        // A symlink inside the project may still point out of it.
        if !self.allow_outside
            && let (Ok(real), Ok(real_root)) = (full.canonicalize(), root.canonicalize())
            && !real.starts_with(&real_root)
        {
            return Err(self.outside(path));
        }
        Ok(Some(full))
    }

    /// Reads a project file: from disk if the project has it, else the built-in copy.
    pub fn read(&self, path: &str) -> Result<Vec<u8>, AssetError> {
        let disk = self.resolve(path)?;
        if let Some(full) = &disk {
            match files::read(full, FileKind::of(path)) {
                Ok(bytes) => {
                    if let Ok(mut reads) = self.reads.lock() {
                        let hash = files::content_hash(&bytes);
                        reads.insert(
                            path.trim_start_matches("./").to_string(),
                            (full.clone(), hash),
                        );
                    }
                    return Ok(bytes);
                }
                Err(e) if e.is_not_found() => {}
                Err(e) => return Err(AssetError::File(e)),
            }
        }
        builtin(path)
            .map(<[u8]>::to_vec)
            .ok_or_else(|| AssetError::Missing {
                path: path.into(),
                looked: match disk {
                    Some(full) => format!("{} and the built-in files", full.display()),
                    None => "the built-in files".into(),
                },
            })
    }

    /// Whether a read of `path` gives toonbox's built-in copy although this project is a project
    /// folder on disk (one with `shaders/` or `assets/` of its own, as `toonbox init` makes) that
    /// lacks the file: deleted, or `assets/` pointing elsewhere. A scene that names such a file
    /// gets a warning saying so (`scene::assets`), never a silent substitute. A lone scene file
    /// in a folder of neither draws the built-in assets as its library, without a word.
    pub fn falls_back_to_builtin(&self, path: &str) -> bool {
        let Some(root) = &self.root else {
            return false;
        };
        let own_folders = ["shaders", "assets"].iter().any(|d| root.join(d).exists());
        own_folders
            && builtin(path).is_some()
            && matches!(self.resolve(path), Ok(Some(full)) if std::fs::symlink_metadata(&full).is_err())
    }

    /// The files on disk this project (and its clones) has read so far.
    pub fn files_read(&self) -> Vec<PathBuf> {
        self.reads
            .lock()
            .map(|r| r.values().map(|(full, _)| full.clone()).collect())
            .unwrap_or_default()
    }

    /// The content hash of what was last read from disk at project-relative `path`, if it was.
    pub fn read_hash(&self, path: &str) -> Option<u64> {
        self.reads
            .lock()
            .ok()
            .and_then(|r| r.get(path).map(|(_, hash)| *hash))
    }

    fn outside(&self, path: &str) -> AssetError {
        AssetError::OutsideProject {
            path: path.into(),
            root: self
                .root
                .as_deref()
                .unwrap_or(Path::new("<built-in>"))
                .display()
                .to_string(),
        }
    }
}

/// Lexically normalises a relative path; `None` if it climbs above its start or is absolute.
fn normalise(path: &Path) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::Normal(part) => out.push(part),
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    return None;
                }
            }
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_that_leave_the_project_are_refused() {
        let dir = std::env::temp_dir().join(format!("toonbox-project-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("assets")).unwrap();
        let project = Project::at(&dir);
        for bad in ["../secret.txt", "assets/../../etc/passwd", "/etc/passwd"] {
            let err = project.read(bad).unwrap_err();
            assert!(
                matches!(err, AssetError::OutsideProject { .. }),
                "{bad}: {err}"
            );
            assert!(err.to_string().contains("--allow-outside"));
        }
        // Inside paths that climb and come back are fine.
        std::fs::write(dir.join("assets/a.txt"), b"hi").unwrap();
        assert_eq!(project.read("assets/../assets/./a.txt").unwrap(), b"hi");
        // With permission, outside paths are read.
        std::fs::write(dir.join("../toonbox-outside.txt"), b"out").unwrap();
        let allowed = Project::at(&dir).allow_outside(true);
        assert_eq!(allowed.read("../toonbox-outside.txt").unwrap(), b"out");
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_out_of_the_project_is_refused() {
        let dir = std::env::temp_dir().join(format!("toonbox-symlink-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let link = dir.join("passwd");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink("/etc/passwd", &link).unwrap();
        let err = Project::at(&dir).read("passwd").unwrap_err();
        assert!(matches!(err, AssetError::OutsideProject { .. }), "{err}");
    }

    #[test]
    fn missing_files_fall_back_to_builtin_then_name_the_path() {
        let project = Project::at(std::env::temp_dir().join("toonbox-empty-project"));
        assert!(project.read(DEFAULT_SCENE).is_ok());
        let err = project.read("assets/nope.png").unwrap_err();
        assert!(err.to_string().contains("assets/nope.png"), "{err}");
    }
}
