//! The one door for the files toonbox reads and writes on the user's behalf.
//!
//! - **Reads** take regular files only (a FIFO would hang toonbox, a device like `/dev/zero` would
//!   fill memory) and never more than a limit per kind of file ([`FileKind::limit`], listed in the
//!   README). The file is opened without blocking and its type checked on the open handle.
//! - **Writes** are atomic: an unnamed temporary file in the target's folder (`O_TMPFILE` on Linux,
//!   so a kill leaves nothing behind), fsync, then a rename over the target and an fsync of the
//!   folder. A kill at any moment leaves the old file or the new one; a full disk or an I/O error
//!   leaves the old file and is an error naming the path. Only a device or pipe the user names as
//!   an output (`-o /dev/null`, `-o /dev/stdout`) is written in place, with every error checked;
//!   a symbolic link at an output is replaced, never written through.
//! - **Outputs never replace inputs**: [`refuse_overwriting_inputs`] compares the output with every
//!   file the work read, by identity (device and inode), so symlinks and hard links are caught.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use thiserror::Error;

/// What a file is, for its read limit and for messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    Scene,
    Shader,
    Mesh,
    Material,
    Image,
    Screenshot,
    Other,
}

const MIB: u64 = 1024 * 1024;

impl FileKind {
    /// The largest file of this kind toonbox reads.
    pub const fn limit(self) -> u64 {
        match self {
            FileKind::Scene => 16 * MIB,
            FileKind::Shader => 256 * 1024,
            FileKind::Mesh => 512 * MIB,
            FileKind::Material => 16 * MIB,
            FileKind::Image => 256 * MIB,
            FileKind::Screenshot => 512 * MIB,
            FileKind::Other => 16 * MIB,
        }
    }

    pub const fn noun(self) -> &'static str {
        match self {
            FileKind::Scene => "scene file",
            FileKind::Shader => "shader",
            FileKind::Mesh => "mesh",
            FileKind::Material => "material library",
            FileKind::Image => "image",
            FileKind::Screenshot => "screenshot",
            FileKind::Other => "file",
        }
    }

    /// The kind a project file is, by its extension.
    pub fn of(path: &str) -> FileKind {
        let ext = path.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("ron") => FileKind::Scene,
            Some("wgsl" | "frag" | "glsl" | "vert") => FileKind::Shader,
            Some("obj" | "gltf" | "glb" | "vrm" | "bin") => FileKind::Mesh,
            Some("mtl") => FileKind::Material,
            Some("png" | "jpg" | "jpeg" | "tga" | "bmp" | "hdr" | "exr") => FileKind::Image,
            _ => FileKind::Other,
        }
    }
}

#[derive(Debug, Error)]
pub enum FileError {
    #[error("the path is empty: expected a file name")]
    EmptyPath,
    #[error("{path}: is {what}, not a regular file")]
    NotRegular { path: String, what: &'static str },
    #[error("{path}: too large for a {noun} ({size}; the limit is {limit})", size = mib(*.size), limit = mib(*.limit))]
    TooLarge {
        path: String,
        noun: &'static str,
        size: u64,
        limit: u64,
    },
    #[error("{path}: {message}")]
    Io { path: String, message: String },
}

impl FileError {
    /// The message without the path (for a diagnostic that names the file itself).
    pub fn reason(&self) -> String {
        let text = self.to_string();
        match self {
            FileError::NotRegular { path, .. }
            | FileError::TooLarge { path, .. }
            | FileError::Io { path, .. } => text
                .strip_prefix(&format!("{path}: "))
                .map_or(text.clone(), str::to_string),
            FileError::EmptyPath => text,
        }
    }

    pub fn is_not_found(&self) -> bool {
        matches!(self, FileError::Io { message, .. } if message.starts_with(NOT_FOUND))
    }
}

const NOT_FOUND: &str = "file not found";

fn mib(bytes: u64) -> String {
    if bytes >= MIB {
        format!("{:.1} MiB", bytes as f64 / MIB as f64)
    } else if bytes >= 1024 && bytes.is_multiple_of(1024) {
        format!("{} KiB", bytes / 1024)
    } else {
        format!("{bytes} bytes")
    }
}

fn io_error(path: &Path, e: &std::io::Error) -> FileError {
    let message = match e.kind() {
        std::io::ErrorKind::NotFound => NOT_FOUND.to_string(),
        std::io::ErrorKind::StorageFull => "no space left on the device".to_string(),
        std::io::ErrorKind::BrokenPipe => {
            "the pipe was closed before everything was written".into()
        }
        _ => e.to_string(),
    };
    FileError::Io {
        path: path.display().to_string(),
        message,
    }
}

fn describe(kind: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "a FIFO";
        }
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    if kind.is_dir() {
        "a folder"
    } else {
        "not a plain file"
    }
}

/// Reads a regular file of `kind`, up to its limit.
pub fn read(path: &Path, kind: FileKind) -> Result<Vec<u8>, FileError> {
    read_limited(path, kind, kind.limit())
}

/// Like [`read`] with an explicit limit (tests inject small ones).
pub fn read_limited(path: &Path, kind: FileKind, limit: u64) -> Result<Vec<u8>, FileError> {
    if path.as_os_str().is_empty() {
        return Err(FileError::EmptyPath);
    }
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    // Opening a FIFO for reading blocks until a writer appears: open without blocking, then look
    // at what was opened (regular files ignore the flag).
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut options, libc::O_NONBLOCK);
    let file = options.open(path).map_err(|e| io_error(path, &e))?;
    let meta = file.metadata().map_err(|e| io_error(path, &e))?;
    if !meta.is_file() {
        return Err(FileError::NotRegular {
            path: path.display().to_string(),
            what: describe(meta.file_type()),
        });
    }
    let too_large = |size| FileError::TooLarge {
        path: path.display().to_string(),
        noun: kind.noun(),
        size,
        limit,
    };
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // The file may grow while it is read: never take more than the limit.
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| io_error(path, &e))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Reads a UTF-8 text file (a leading byte-order mark is dropped).
pub fn read_text(path: &Path, kind: FileKind) -> Result<String, FileError> {
    let bytes = read(path, kind)?;
    String::from_utf8(bytes)
        .map(|s| strip_bom(&s).to_string())
        .map_err(|e| FileError::Io {
            path: path.display().to_string(),
            message: format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        })
}

/// A hash of a file's bytes, to tell a real change from a touch (live reload, the code editor).
pub fn content_hash(bytes: &[u8]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    bytes.hash(&mut h);
    h.finish()
}

/// Text without a leading UTF-8 byte-order mark (some Windows editors write one).
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// Writes `bytes` to `path` atomically (see the module docs). Missing folders are created. A
/// symlink at `path` is replaced by the new file, never written through.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let staged = stage(path, bytes)?;
    staged.commit()
}

/// An RGBA image encoded as PNG.
pub fn png_bytes(image: &image::RgbaImage) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| format!("cannot encode the PNG: {e}"))?;
    Ok(bytes)
}

/// Encodes `image` as PNG and writes it atomically.
pub fn write_png_atomically(path: &Path, image: &image::RgbaImage) -> Result<(), String> {
    write_atomically(path, &png_bytes(image)?).map_err(|e| e.to_string())
}

/// The names the system gives this process's own streams (`/dev/stdout`, `/dev/fd/1`,
/// `/proc/self/fd/1`): links by nature, written through as the user means them.
fn is_own_stream(path: &Path) -> bool {
    let text = path.to_string_lossy();
    matches!(text.as_ref(), "/dev/stdout" | "/dev/stderr")
        || (["/dev/fd/", "/proc/self/fd/"].iter()).any(|dir| {
            text.strip_prefix(dir)
                .is_some_and(|n| n.parse::<u32>().is_ok())
        })
}

/// Whether an output at `path` is written in place rather than replaced: a device or pipe named
/// directly (`/dev/null`, a FIFO), or one of the process's own streams (`/dev/stdout`). Such an
/// output has no extension to go by: it gets PNG.
pub fn written_in_place(path: &Path) -> bool {
    match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.is_symlink() => is_own_stream(path),
        Ok(meta) => !meta.is_file() && !meta.is_dir(),
        Err(_) => false,
    }
}

/// Writes an output the user named: atomically, unless it is a device or a pipe named directly
/// (`/dev/null`, a FIFO) or one of the process's own streams (`/dev/stdout`), which is written in
/// place with every error checked. A symbolic link at `path` is replaced by the new file, never
/// written through, whatever it points at (a FIFO would hang the render, a device would swallow
/// it).
pub fn write_output(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    if path.as_os_str().is_empty() {
        return Err(FileError::EmptyPath);
    }
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.is_dir()) {
        return Err(FileError::NotRegular {
            path: path.display().to_string(),
            what: "a folder",
        });
    }
    if !written_in_place(path) {
        return write_atomically(path, bytes);
    }
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(|e| io_error(path, &e))?;
    file.write_all(bytes)
        .and_then(|()| file.flush())
        .map_err(|e| io_error(path, &e))
}

/// A file written to a temporary in its folder, not yet in place: [`Staged::commit`] renames it
/// over its target; dropping it leaves the target untouched and no temporary behind.
pub struct Staged {
    file: atomic_write_file::AtomicWriteFile,
    path: PathBuf,
}

/// Writes and fsyncs `bytes` as the next version of `path`, without touching `path` yet.
pub fn stage(path: &Path, bytes: &[u8]) -> Result<Staged, FileError> {
    if path.as_os_str().is_empty() {
        return Err(FileError::EmptyPath);
    }
    let placed = placed(path);
    let path = placed.as_path();
    // A regular file or a symlink is replaced; a folder, device or pipe never is.
    let existing = std::fs::symlink_metadata(path).ok();
    if let Some(meta) = &existing
        && !meta.is_file()
        && !meta.is_symlink()
    {
        return Err(FileError::NotRegular {
            path: path.display().to_string(),
            what: describe(meta.file_type()),
        });
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| io_error(dir, &e))?;
    }
    let mut options = atomic_write_file::OpenOptions::new();
    // A file that replaces a link gets the default mode and owner, not the link's 0777 or what
    // it pointed at (a device's, say); a file that replaces a file keeps its mode.
    #[cfg(unix)]
    if existing.as_ref().is_some_and(|m| m.is_symlink()) {
        use atomic_write_file::unix::OpenOptionsExt;
        options.preserve_mode(false).preserve_owner(false);
    }
    let mut file = options.open(path).map_err(|e| io_error(path, &e))?;
    file.write_all(bytes)
        .and_then(|()| file.flush())
        .map_err(|e| io_error(path, &e))?;
    Ok(Staged {
        file,
        path: path.to_path_buf(),
    })
}

/// Where a write to `path` lands: its folder as [`folder_to_create`] resolves it.
fn placed(path: &Path) -> PathBuf {
    match (path.parent(), path.file_name()) {
        (Some(dir), Some(name)) if !dir.as_os_str().is_empty() => folder_to_create(dir).join(name),
        _ => path.to_path_buf(),
    }
}

/// The folder `dir` names, with its `..` taken lexically in the part that does not exist yet:
/// `a/b/../../out` (no `a` here) is `out`, so writing there leaves no `a/b` behind. The part
/// that exists is left to the system, which follows its links as any program would.
fn folder_to_create(dir: &Path) -> PathBuf {
    use std::path::Component;
    let mut existing = PathBuf::new();
    let mut missing: Vec<std::ffi::OsString> = Vec::new();
    for component in dir.components() {
        match component {
            Component::ParentDir if !missing.is_empty() => {
                missing.pop();
            }
            Component::CurDir if !missing.is_empty() => {}
            c if missing.is_empty() && std::fs::symlink_metadata(existing.join(c)).is_ok() => {
                existing.push(c)
            }
            Component::ParentDir => existing.push(".."),
            c => missing.push(c.as_os_str().to_owned()),
        }
    }
    missing.iter().fold(existing, |p, c| p.join(c))
}

impl Staged {
    /// fsyncs the file, renames it over its target and fsyncs the folder.
    pub fn commit(self) -> Result<(), FileError> {
        let Staged { file, path } = self;
        file.commit().map_err(|e| io_error(&path, &e))
    }
}

/// Refuses an output path that is (by identity: symlinks and hard links included) one of
/// `inputs`, the files the work read.
pub fn refuse_overwriting_inputs<'a>(
    output: &Path,
    inputs: impl IntoIterator<Item = &'a Path>,
) -> Result<(), String> {
    let Ok(out) = std::fs::metadata(placed(output)) else {
        // Nothing there yet, so it cannot be an input.
        return Ok(());
    };
    for input in inputs {
        if std::fs::metadata(input).is_ok_and(|m| same_file(&m, &out)) {
            return Err(format!(
                "{}: refused, this output would replace {}, which this render reads; choose another output path",
                output.display(),
                input.display()
            ));
        }
    }
    Ok(())
}

#[cfg(unix)]
fn same_file(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    a.dev() == b.dev() && a.ino() == b.ino()
}

#[cfg(not(unix))]
fn same_file(_: &std::fs::Metadata, _: &std::fs::Metadata) -> bool {
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("toonbox-files-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn reads_are_bounded_and_name_the_limit() {
        let dir = temp("bounded");
        let f = dir.join("big.ron");
        std::fs::write(&f, vec![b' '; 100]).unwrap();
        let err = read_limited(&f, FileKind::Scene, 10).unwrap_err();
        assert!(err.to_string().contains("the limit is 10 bytes"), "{err}");
        assert_eq!(read_limited(&f, FileKind::Scene, 100).unwrap().len(), 100);
    }

    #[test]
    fn folders_devices_and_empty_paths_are_not_read() {
        let dir = temp("kinds");
        let err = read(&dir, FileKind::Scene).unwrap_err();
        assert!(err.to_string().contains("a folder"), "{err}");
        let err = read(Path::new("/dev/zero"), FileKind::Image).unwrap_err();
        assert!(err.to_string().contains("character device"), "{err}");
        assert!(matches!(
            read(Path::new(""), FileKind::Scene),
            Err(FileError::EmptyPath)
        ));
    }

    #[test]
    fn atomic_writes_replace_and_leave_no_temporaries() {
        let dir = temp("atomic");
        let f = dir.join("a/b/out.txt");
        write_atomically(&f, b"one").unwrap();
        write_atomically(&f, b"two").unwrap();
        assert_eq!(std::fs::read(&f).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(f.parent().unwrap()).unwrap().collect();
        assert_eq!(names.len(), 1, "only the file itself: {names:?}");
        // A staged file that is dropped changes nothing.
        drop(stage(&f, b"three").unwrap());
        assert_eq!(std::fs::read(&f).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(f.parent().unwrap()).unwrap().count(), 1);
    }

    #[test]
    fn a_bom_is_dropped() {
        assert_eq!(strip_bom("\u{feff}Scene("), "Scene(");
        assert_eq!(strip_bom("Scene("), "Scene(");
    }
}
