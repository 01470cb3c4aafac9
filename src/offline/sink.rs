//! Where an offline render's images are encoded and written: a thread beside the render loop, so
//! the GPU draws frame i + 1 while frame i is compressed. Files are written atomically (a killed
//! run leaves complete frames only); standard output gets PNGs or raw RGBA8 frames one after
//! another, and nothing else; a video's frames go to its ffmpeg (`video`), which is finished only
//! when the render is, and otherwise leaves nothing.

use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::thread::JoinHandle;

use super::video::Encoder;

/// How an image is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// PNG, 8 bits per channel, sRGB.
    Png8,
    /// PNG, 16 bits per channel, sRGB (from a half-float frame: more than 256 steps).
    Png16,
    /// OpenEXR, linear 32-bit float RGBA (values above 1 kept).
    Exr,
    /// JPEG, 8 bits sRGB, opaque (quality 90).
    Jpeg,
    /// Tightly packed RGBA8 rows, no header (for `ffmpeg -f rawvideo -pix_fmt rgba`).
    Raw,
}

impl Format {
    /// Whether the frame must be rendered with more than 8 bits (half floats).
    pub fn high_precision(self) -> bool {
        matches!(self, Format::Png16 | Format::Exr)
    }
}

/// A frame's pixels as read back.
pub enum Pixels {
    /// sRGB RGBA8.
    Srgb8(image::RgbaImage),
    /// Linear RGBA.
    Linear(image::Rgba32FImage),
}

impl Pixels {
    /// As sRGB RGBA8.
    pub fn to_srgb8(&self) -> image::RgbaImage {
        match self {
            Pixels::Srgb8(image) => image.clone(),
            Pixels::Linear(l) => {
                let mut out = image::RgbaImage::new(l.width(), l.height());
                for (o, p) in out.pixels_mut().zip(l.pixels()) {
                    o.0 = crate::color::srgb8_pixel(p.0);
                }
                out
            }
        }
    }

    /// Alpha 1 everywhere (every background but a transparent one).
    pub fn make_opaque(&mut self) {
        match self {
            Pixels::Srgb8(image) => image.pixels_mut().for_each(|p| p.0[3] = 255),
            Pixels::Linear(image) => image.pixels_mut().for_each(|p| p.0[3] = 1.0),
        }
    }
}

/// Where one image goes.
#[derive(Debug, Clone)]
pub enum Target {
    File(PathBuf),
    Stdout,
    /// The next frame of the video the sink was spawned with.
    Video,
}

struct Job {
    target: Target,
    image: Pixels,
    format: Format,
    /// A line for standard error once the image is written (`--progress json`).
    report: Option<String>,
}

/// The writer thread and its queue.
pub struct Sink {
    queue: Option<mpsc::SyncSender<Job>>,
    thread: Option<JoinHandle<Result<u32, String>>>,
    /// Set by [`Sink::finish`]: the video is put in place. A sink dropped or abandoned without it
    /// (the render failed or was interrupted) leaves no video.
    complete: Arc<AtomicBool>,
}

fn png(
    (width, height): (u32, u32),
    depth: png::BitDepth,
    data: &[u8],
    stamp: Option<&str>,
) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgba);
    if let Some(stamp) = stamp {
        (encoder.add_text_chunk(super::resume::KEY.into(), stamp.into()))
            .map_err(|e| e.to_string())?;
    }
    encoder.set_depth(depth);
    // Fast: a sequence's frames are many and large; the size grows by a few percent.
    encoder.set_compression(png::Compression::Fast);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(data).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(bytes)
}

/// An RGBA float EXR (lossless, fast compression), `stamp` in its header's `toonbox:inputs`
/// text attribute.
fn exr(l: &image::Rgba32FImage, stamp: Option<&str>) -> Result<Vec<u8>, String> {
    use exr::prelude::{AttributeValue, Image, SpecificChannels, Text, Vec2, WritableImage};
    let channels = SpecificChannels::rgba(|Vec2(x, y)| {
        let p = l.get_pixel(x as u32, y as u32).0;
        (p[0], p[1], p[2], p[3])
    });
    let mut image = Image::from_channels((l.width() as usize, l.height() as usize), channels);
    if let Some(stamp) = stamp {
        let text = Text::new_or_none(stamp).ok_or("the stamp is not EXR text")?;
        let key = Text::new_or_none(super::resume::KEY).ok_or("the stamp's key")?;
        (image.layer_data.attributes.other).insert(key, AttributeValue::Text(text));
    }
    let mut bytes = std::io::Cursor::new(Vec::new());
    (image.write().non_parallel().to_buffered(&mut bytes))
        .map_err(|e| format!("cannot encode the EXR: {e}"))?;
    Ok(bytes.into_inner())
}

/// Encodes `image` as `format`.
pub fn encode(image: &Pixels, format: Format) -> Result<Vec<u8>, String> {
    encode_stamped(image, format, None)
}

/// Encodes `image` as `format`, a PNG with `stamp` in its text chunk (see `resume`).
fn encode_stamped(image: &Pixels, format: Format, stamp: Option<&str>) -> Result<Vec<u8>, String> {
    match (format, image) {
        (Format::Raw, _) => Ok(image.to_srgb8().into_raw()),
        (Format::Png8, _) => {
            let image = image.to_srgb8();
            let size = (image.width(), image.height());
            png(size, png::BitDepth::Eight, image.as_raw(), stamp)
        }
        (Format::Png16, Pixels::Linear(l)) => {
            // PNG stores 16-bit samples big-endian.
            let data: Vec<u8> = (l.pixels())
                .flat_map(|p| {
                    let a = p.0[3];
                    let s = [0, 1, 2].map(|c| crate::color::linear_to_srgb(p.0[c]));
                    [
                        s[0],
                        s[1],
                        s[2],
                        if a.is_nan() { 1.0 } else { a.clamp(0.0, 1.0) },
                    ]
                })
                .flat_map(|v| ((v * 65535.0).round() as u16).to_be_bytes())
                .collect();
            png(
                (l.width(), l.height()),
                png::BitDepth::Sixteen,
                &data,
                stamp,
            )
        }
        (Format::Exr, Pixels::Linear(l)) => exr(l, stamp),
        (Format::Jpeg, _) => {
            let rgb = image::DynamicImage::ImageRgba8(image.to_srgb8()).into_rgb8();
            let mut bytes = Vec::new();
            image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 90)
                .encode_image(&rgb)
                .map_err(|e| format!("cannot encode the JPEG: {e}"))?;
            Ok(bytes)
        }
        (Format::Png16 | Format::Exr, Pixels::Srgb8(_)) => {
            Err("a 16-bit PNG or an EXR needs a high-precision frame".into())
        }
    }
}

fn write(job: Job, stamp: Option<&str>, video: Option<&mut Encoder>) -> Result<(), String> {
    match job.target {
        Target::Video => {
            let video = video.ok_or("a video frame without a video")?;
            video.push(job.image.to_srgb8().as_raw())
        }
        Target::File(path) => {
            let bytes = encode_stamped(&job.image, job.format, stamp)?;
            crate::files::write_output(&path, &bytes).map_err(|e| e.to_string())
        }
        Target::Stdout => {
            let bytes = encode_stamped(&job.image, job.format, stamp)?;
            let mut out = std::io::stdout().lock();
            (out.write_all(&bytes).and_then(|()| out.flush()))
                .map_err(|e| format!("standard output: {e}"))
        }
    }
}

impl Sink {
    /// A writer with room for `queued` images waiting (each waits as a full frame in memory),
    /// stamping each PNG with `stamp` (the render's inputs, for `--resume`), and encoding
    /// [`Target::Video`] frames with `video`.
    pub fn spawn(queued: usize, stamp: Option<String>, video: Option<Encoder>) -> Sink {
        let (queue, jobs) = mpsc::sync_channel::<Job>(queued);
        let complete = Arc::new(AtomicBool::new(false));
        let done = complete.clone();
        let thread = std::thread::spawn(move || {
            let mut video = video;
            let mut written = 0;
            for mut job in jobs {
                let report = job.report.take();
                write(job, stamp.as_deref(), video.as_mut())?;
                written += 1;
                if let Some(line) = report {
                    eprintln!("{line}");
                }
            }
            // The queue closed: by `finish` (put the video in place) or by a drop (discard it).
            match (video, done.load(Ordering::SeqCst)) {
                (Some(video), true) => video.finish()?,
                (Some(video), false) => drop(video),
                (None, _) => {}
            }
            Ok(written)
        });
        Sink {
            queue: Some(queue),
            thread: Some(thread),
            complete,
        }
    }

    /// Queues an image (waits while the queue is full), and `report` to print on standard error
    /// once it is written. An error is the writer's: it stopped.
    pub fn send(
        &mut self,
        (target, image, format): (Target, Pixels, Format),
        report: Option<String>,
    ) -> Result<(), String> {
        let job = Job {
            target,
            image,
            format,
            report,
        };
        let sent = self.queue.as_ref().is_some_and(|q| q.send(job).is_ok());
        if sent {
            Ok(())
        } else {
            // The writer hung up: its error says why.
            Err(self
                .close()
                .err()
                .unwrap_or_else(|| "the writer stopped".into()))
        }
    }

    /// Waits for every queued image to be written (and the video, if any, to be put in place);
    /// how many were, or the first error.
    pub fn finish(&mut self) -> Result<u32, String> {
        self.complete.store(true, Ordering::SeqCst);
        self.close()
    }

    /// Waits for the queued images, and discards the video, if any.
    pub fn abandon(&mut self) -> Result<u32, String> {
        self.close()
    }

    fn close(&mut self) -> Result<u32, String> {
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
        let _ = self.close();
    }
}
