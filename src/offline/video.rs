//! `-o turntable.mp4` (`.webm`, `.gif`): a sequence encoded by `ffmpeg` as it renders. Each frame
//! goes to ffmpeg's standard input as raw RGBA8 at the sequence's frame rate; ffmpeg writes a
//! hidden file beside the output, which is renamed over the output name only when ffmpeg has
//! finished without error. A run that fails or is interrupted leaves no video, partial or
//! otherwise, and a missing ffmpeg is found before any frame is drawn.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::thread::JoinHandle;

/// A video container toonbox writes, by the output's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Container {
    /// H.264 in MP4 (yuv420p: plays everywhere; no alpha, even sizes only).
    Mp4,
    /// VP9 in WebM (alpha kept with a transparent background; even sizes only).
    Webm,
    /// An animated GIF (one palette for the whole sequence).
    Gif,
}

impl Container {
    /// The container a file name asks for, if it is a video name.
    pub fn of(path: &Path) -> Option<Container> {
        let extension = path.extension()?.to_str()?.to_ascii_lowercase();
        match extension.as_str() {
            "mp4" => Some(Container::Mp4),
            "webm" => Some(Container::Webm),
            "gif" => Some(Container::Gif),
            _ => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Container::Mp4 => "mp4",
            Container::Webm => "webm",
            Container::Gif => "gif",
        }
    }

    /// What this container cannot take, before anything is rendered.
    pub fn refuse(self, path: &Path, size: (u32, u32), transparent: bool) -> Result<(), String> {
        let shown = crate::text::shown_path(path);
        if self == Container::Mp4 && transparent {
            return Err(format!(
                "{shown}: H.264 video has no alpha; --background transparent needs .webm, .gif or \
                 a PNG sequence"
            ));
        }
        let subsampled = matches!(self, Container::Mp4 | Container::Webm);
        if subsampled && (!size.0.is_multiple_of(2) || !size.1.is_multiple_of(2)) {
            return Err(format!(
                "{shown}: --size {}x{}: {} video stores colour at half resolution, so its width \
                 and height must be even",
                size.0,
                size.1,
                self.name()
            ));
        }
        Ok(())
    }

    /// ffmpeg's output options for this container.
    fn options(self, transparent: bool) -> Vec<&'static str> {
        match self {
            Container::Mp4 => vec![
                "-c:v",
                "libx264",
                "-pix_fmt",
                "yuv420p",
                "-crf",
                "18",
                "-movflags",
                "+faststart",
            ],
            Container::Webm => vec![
                "-c:v",
                "libvpx-vp9",
                "-pix_fmt",
                if transparent { "yuva420p" } else { "yuv420p" },
                "-crf",
                "30",
                "-b:v",
                "0",
                "-row-mt",
                "1",
            ],
            // One palette made from every frame, then each frame mapped onto it.
            Container::Gif => vec![
                "-filter_complex",
                "[0:v]split[a][b];[a]palettegen=stats_mode=full[p];[b][p]paletteuse",
            ],
        }
    }
}

/// The message for a machine without ffmpeg.
fn missing(path: &Path) -> String {
    format!(
        "{}: writing a video needs ffmpeg, which is not installed (on Debian or Ubuntu: \
         apt-get install ffmpeg); or write PNG frames (-o 'frame-{{frame:04}}.png')",
        crate::text::shown_path(path)
    )
}

/// An ffmpeg process encoding one video.
pub struct Encoder {
    child: Child,
    stdin: Option<ChildStdin>,
    /// ffmpeg's standard error, read as it comes (so ffmpeg never blocks on it).
    messages: Option<JoinHandle<String>>,
    /// Where ffmpeg writes, beside `path`.
    partial: PathBuf,
    path: PathBuf,
    finished: bool,
}

impl Encoder {
    /// Starts ffmpeg for a `size` video at `fps` into `path`; an error if ffmpeg is not there.
    pub fn start(
        path: &Path,
        container: Container,
        size: (u32, u32),
        fps: f32,
        transparent: bool,
    ) -> Result<Encoder, String> {
        if std::fs::symlink_metadata(path).is_ok_and(|m| m.is_dir()) {
            return Err(format!(
                "{}: is a folder, not a video",
                crate::text::shown_path(path)
            ));
        }
        let probe = Command::new("ffmpeg")
            .arg("-version")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status();
        match probe {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(missing(path)),
            Err(e) => return Err(format!("{}: cannot run ffmpeg: {e}", path.display())),
            Ok(_) => {}
        }
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        let partial = dir.join(format!(
            ".{}.partial-{}.{}",
            name.unwrap_or_default(),
            std::process::id(),
            container.name()
        ));
        let mut child = Command::new("ffmpeg")
            .args(["-hide_banner", "-loglevel", "error", "-y"])
            .args(["-f", "rawvideo", "-pix_fmt", "rgba"])
            .args(["-video_size", &format!("{}x{}", size.0, size.1)])
            .args(["-framerate", &fps.to_string(), "-i", "-", "-an"])
            .args(container.options(transparent))
            .args(["-f", container.name()])
            .arg(&partial)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::NotFound => missing(path),
                _ => format!("{}: cannot run ffmpeg: {e}", path.display()),
            })?;
        let stdin = child.stdin.take();
        let messages = child.stderr.take().map(|mut err| {
            std::thread::spawn(move || {
                let mut text = String::new();
                let _ = err.read_to_string(&mut text);
                text
            })
        });
        Ok(Encoder {
            child,
            stdin,
            messages,
            partial,
            path: path.to_path_buf(),
            finished: false,
        })
    }

    /// Sends one frame (tightly packed RGBA8 rows). An error is ffmpeg's: it stopped.
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), String> {
        let sent = match self.stdin.as_mut() {
            Some(stdin) => stdin.write_all(rgba),
            None => Err(std::io::ErrorKind::BrokenPipe.into()),
        };
        sent.map_err(|_| self.failure("stopped taking frames"))
    }

    /// ffmpeg's failure: it is stopped, its partial file removed, and its message returned.
    fn failure(&mut self, what: &str) -> String {
        drop(self.stdin.take());
        let _ = self.child.kill();
        let status = self.child.wait();
        self.discard();
        let said = self.messages.take().and_then(|t| t.join().ok());
        let said = said.unwrap_or_default();
        let code = match status.ok().and_then(|s| s.code()) {
            Some(c) => format!(" (exit {c})"),
            None => String::new(),
        };
        format!(
            "{}: ffmpeg {what}{code}, no video written: {}",
            crate::text::shown_path(&self.path),
            said.trim()
        )
    }

    fn discard(&mut self) {
        self.finished = true;
        let _ = std::fs::remove_file(&self.partial);
    }

    /// Closes ffmpeg's input, waits for it, and puts the video in place; on failure nothing is
    /// left under the output's name and ffmpeg's message is the error.
    pub fn finish(mut self) -> Result<(), String> {
        drop(self.stdin.take());
        let status = self.child.wait().map_err(|e| e.to_string());
        let said = self.messages.take().and_then(|t| t.join().ok());
        if !status.as_ref().is_ok_and(|s| s.success()) {
            self.discard();
            let code = match status.ok().and_then(|s| s.code()) {
                Some(c) => format!(" (exit {c})"),
                None => String::new(),
            };
            return Err(format!(
                "{}: ffmpeg failed{code}, no video written: {}",
                crate::text::shown_path(&self.path),
                said.unwrap_or_default().trim()
            ));
        }
        let placed = std::fs::File::open(&self.partial)
            .and_then(|f| f.sync_all())
            .and_then(|()| std::fs::rename(&self.partial, &self.path));
        self.discard();
        placed.map_err(|e| format!("{}: {e}", crate::text::shown_path(&self.path)))
    }
}

impl Drop for Encoder {
    /// An encoder not finished (the run failed or was interrupted) leaves nothing behind.
    fn drop(&mut self) {
        if !self.finished {
            drop(self.stdin.take());
            let _ = self.child.kill();
            let _ = self.child.wait();
            self.discard();
        }
    }
}
