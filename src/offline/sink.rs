//! Where an offline render's images are encoded and written: a thread beside the render loop, so
//! the GPU draws frame i + 1 while frame i is compressed. Files are written atomically (a killed
//! run leaves complete frames only); standard output gets PNGs or raw RGBA8 frames one after
//! another, and nothing else.

use std::io::Write;
use std::path::PathBuf;
use std::sync::mpsc;
use std::thread::JoinHandle;

/// How an image is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// PNG, 8 bits per channel, sRGB.
    Png8,
    /// Tightly packed RGBA8 rows, no header (for `ffmpeg -f rawvideo -pix_fmt rgba`).
    Raw,
}

/// Where one image goes.
#[derive(Debug, Clone)]
pub enum Target {
    File(PathBuf),
    Stdout,
}

struct Job {
    target: Target,
    image: image::RgbaImage,
    format: Format,
}

/// The writer thread and its queue.
pub struct Sink {
    queue: Option<mpsc::SyncSender<Job>>,
    thread: Option<JoinHandle<Result<u32, String>>>,
}

/// Encodes `image` as `format`.
pub fn encode(image: &image::RgbaImage, format: Format) -> Result<Vec<u8>, String> {
    match format {
        Format::Raw => Ok(image.as_raw().clone()),
        Format::Png8 => {
            let mut bytes = Vec::new();
            let mut encoder = png::Encoder::new(&mut bytes, image.width(), image.height());
            encoder.set_color(png::ColorType::Rgba);
            encoder.set_depth(png::BitDepth::Eight);
            // Fast: a sequence's frames are many and large; the size grows by a few percent.
            encoder.set_compression(png::Compression::Fast);
            let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
            (writer.write_image_data(image.as_raw())).map_err(|e| e.to_string())?;
            writer.finish().map_err(|e| e.to_string())?;
            Ok(bytes)
        }
    }
}

fn write(job: Job) -> Result<(), String> {
    let bytes = encode(&job.image, job.format)?;
    match job.target {
        Target::File(path) => crate::files::write_output(&path, &bytes).map_err(|e| e.to_string()),
        Target::Stdout => {
            let mut out = std::io::stdout().lock();
            (out.write_all(&bytes).and_then(|()| out.flush()))
                .map_err(|e| format!("standard output: {e}"))
        }
    }
}

impl Sink {
    /// A writer with room for `queued` images waiting (each waits as a full frame in memory).
    pub fn spawn(queued: usize) -> Sink {
        let (queue, jobs) = mpsc::sync_channel::<Job>(queued);
        let thread = std::thread::spawn(move || {
            let mut written = 0;
            for job in jobs {
                write(job)?;
                written += 1;
            }
            Ok(written)
        });
        Sink {
            queue: Some(queue),
            thread: Some(thread),
        }
    }

    /// Queues an image (waits while the queue is full). An error is the writer's: it stopped.
    pub fn send(
        &mut self,
        target: Target,
        image: image::RgbaImage,
        format: Format,
    ) -> Result<(), String> {
        let job = Job {
            target,
            image,
            format,
        };
        let sent = self.queue.as_ref().is_some_and(|q| q.send(job).is_ok());
        if sent {
            Ok(())
        } else {
            // The writer hung up: its error says why.
            Err(self
                .finish()
                .err()
                .unwrap_or_else(|| "the writer stopped".into()))
        }
    }

    /// Waits for every queued image to be written; how many were, or the first error.
    pub fn finish(&mut self) -> Result<u32, String> {
        drop(self.queue.take());
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            Some(Err(_)) => Err("the writer thread panicked".into()),
            None => Ok(0),
        }
    }
}

impl Drop for Sink {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}
