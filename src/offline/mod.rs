//! `toonbox render` beyond one PNG: image sequences at exact time steps (`--frames`, `--fps`,
//! `--orbit` for turntables), several views of each frame from one scene upload (`--view
//! final,edges`), images piped to standard output (`-o -`, `--raw`), and videos (`-o spin.mp4`,
//! through ffmpeg: `video`). One renderer draws every frame and view; a writer thread encodes
//! while the next frame renders (`sink`).

pub mod fits;
pub mod frames;
pub mod pattern;
pub mod progress;
pub mod resume;
pub mod sink;
pub mod ssaa;
pub mod video;

use std::path::PathBuf;

use glam::{Quat, Vec3};

use crate::document::Document;
use crate::error::HostError;
use crate::files;
use crate::render::{Background, Gpu, RenderSettings, Renderer, View};
use crate::scene::Camera;
use pattern::Destination;
use sink::{Format, Pixels, Sink, Target};

/// What one `toonbox render` run makes.
pub struct Plan {
    pub doc: Document,
    pub camera: Camera,
    /// Normal maps, shadows, background (the view is each of `views`).
    pub settings: RenderSettings,
    pub views: Vec<View>,
    pub size: (u32, u32),
    /// The sequence's frames (one frame: a single image), and the part of them this run renders.
    pub frames: frames::FrameSet,
    pub chunk: Option<frames::Chunk>,
    pub fps: f32,
    /// Degrees the camera turns about its target (around +Y) over the sequence.
    pub orbit_deg: f32,
    /// The frames the turn is spread over (`--orbit-frames`; default: the set's end).
    pub orbit_frames: Option<u32>,
    pub destination: Destination,
    /// Raw RGBA8 instead of PNG.
    pub raw: bool,
    /// Supersampling factor (1: none; see `ssaa`).
    pub ssaa: u32,
    /// PNG with 16 bits per channel.
    pub depth16: bool,
    /// The lit buffer before the post chain (its tone and colour passes) instead of the final
    /// frame.
    pub linear: bool,
    /// Files the render reads besides the project's (scene file, mesh, screenshot): never written.
    pub inputs: Vec<PathBuf>,
    /// `--progress json`: a JSON line on standard error per image written and one at the end,
    /// instead of the bar or the plain lines.
    pub progress_json: bool,
    /// `--resume`: keep each frame whose file is complete and stamped with these inputs.
    pub resume: bool,
}

/// Frame `i`'s camera: `camera` turned by `orbit_deg · i / frames` about its target (`frames`: the
/// sequence's end, so the turn does not depend on which part of it a process renders).
pub fn orbit_camera(camera: &Camera, orbit_deg: f32, i: u32, frames: u32) -> Camera {
    let angle = (orbit_deg * i as f32 / frames.max(1) as f32).to_radians();
    let offset = Quat::from_axis_angle(Vec3::Y, angle) * (camera.eye - camera.target);
    Camera {
        eye: camera.target + offset,
        ..camera.clone()
    }
}

/// Frame `i`'s scene time: exactly i / fps seconds.
pub fn frame_time(i: u32, fps: f32) -> f32 {
    (i as f64 / fps as f64) as f32
}

impl Plan {
    /// The number of frames the orbit's turn is spread over: `--orbit-frames`, else the set's end
    /// (so it does not depend on which part of the set a process renders).
    pub fn orbit_period(&self) -> u32 {
        self.orbit_frames.unwrap_or_else(|| self.frames.end())
    }

    /// The frames this run renders: its chunk of the set, or all of it.
    pub fn rendered(&self) -> frames::FrameSet {
        match self.chunk {
            Some(chunk) => self.frames.chunk(chunk),
            None => self.frames.clone(),
        }
    }

    /// Every image of the run: (frame, view, where it goes), in the order they are made.
    fn outputs(&self) -> Result<Vec<(u32, View, Target)>, String> {
        let mut out = Vec::new();
        if let Destination::Files(p) = &self.destination {
            // The whole set, not this chunk: another process's frames must not land there too.
            if self.frames.len() > 1 && !p.has_frame() {
                return Err(format!(
                    "{} frames would all go to {}: put {{frame}} or {{frame:04}} in the name",
                    self.frames.len(),
                    p.path(0, "").display()
                ));
            }
            if self.views.len() > 1 && !p.has_view() {
                return Err(format!(
                    "{} views would all go to {}: put {{view}} in the name",
                    self.views.len(),
                    p.path(0, "").display()
                ));
            }
        }
        if let Destination::Video(path, _) = &self.destination {
            if self.views.len() > 1 {
                return Err(format!(
                    "{}: a video shows one view, not {}: render each view to its own video",
                    crate::text::shown_path(path),
                    self.views.len()
                ));
            }
            if self.chunk.is_some() {
                return Err(format!(
                    "{}: a video is one file, made by one process: render the chunks as PNG \
                     frames (-o 'frame-{{frame:04}}.png') and encode them once they are all there",
                    crate::text::shown_path(path)
                ));
            }
        }
        for &frame in self.rendered().frames() {
            for &view in &self.views {
                let target = match &self.destination {
                    Destination::Files(p) => Target::File(p.path(frame, view.name())),
                    Destination::Stdout => Target::Stdout,
                    Destination::Video(..) => Target::Video,
                };
                out.push((frame, view, target));
            }
        }
        Ok(out)
    }

    /// How the images are encoded, by the output's extension: `.png` (16 bits with `depth16`),
    /// `.exr`, `.jpg`/`.jpeg` (opaque only); raw RGBA8 with `raw`, which only standard output
    /// takes. Any other extension is refused, naming the supported ones.
    fn format(&self) -> Result<Format, String> {
        let transparent = self.settings.effective_background() == Background::Transparent;
        let name = match &self.destination {
            Destination::Files(p) => p.path(0, "final"),
            Destination::Video(path, container) => {
                let shown = crate::text::shown_path(path);
                return match (self.raw, self.depth16) {
                    (true, _) => Err(format!(
                        "--raw writes to standard output only (-o -), not to the video {shown}"
                    )),
                    (_, true) => Err(format!(
                        "{shown}: a video is 8 bits deep: --depth 16 is for PNG"
                    )),
                    _ => container
                        .refuse(path, self.size, transparent)
                        .map(|()| Format::Raw),
                };
            }
            Destination::Stdout => {
                return match (self.raw, self.depth16) {
                    (true, true) => {
                        Err("--raw writes RGBA8 frames: it cannot be 16 bits deep".into())
                    }
                    (true, false) => Ok(Format::Raw),
                    (false, true) => Ok(Format::Png16),
                    (false, false) => Ok(Format::Png8),
                };
            }
        };
        if self.raw {
            return Err(format!(
                "--raw writes headerless RGBA8 frames to standard output only (-o -), not to {}",
                crate::text::shown_path(&name)
            ));
        }
        // A device or pipe named directly (`-o /dev/stdout`) has no extension: PNG.
        let extension = match files::written_in_place(&name) {
            true => "png".to_string(),
            false => (name.extension().and_then(|e| e.to_str()))
                .map(str::to_ascii_lowercase)
                .unwrap_or_default(),
        };
        match (extension.as_str(), self.depth16) {
            ("png", false) => Ok(Format::Png8),
            ("png", true) => Ok(Format::Png16),
            ("exr", false) => Ok(Format::Exr),
            ("jpg" | "jpeg", false) if transparent => Err(format!(
                "{}: JPEG has no alpha; --background transparent needs .png or .exr",
                crate::text::shown_path(&name)
            )),
            ("jpg" | "jpeg", false) => Ok(Format::Jpeg),
            ("exr" | "jpg" | "jpeg", true) => Err(format!(
                "{}: --depth 16 is for PNG (.exr is already float, JPEG is 8 bits)",
                crate::text::shown_path(&name)
            )),
            _ => Err(format!(
                "{}: refused, toonbox writes .png, .exr, .jpg or .jpeg (chosen by the output's \
                 extension), or - for standard output",
                crate::text::shown_path(&name)
            )),
        }
    }

    /// Refuses any output that is one of the files the render reads.
    fn refuse_inputs(&self, outputs: &[(u32, View, Target)]) -> Result<(), HostError> {
        let read = self.doc.project().files_read();
        let inputs: Vec<&std::path::Path> = (self.inputs.iter().chain(read.iter()))
            .map(PathBuf::as_path)
            .collect();
        let video = match &self.destination {
            Destination::Video(path, _) => Some(path),
            _ => None,
        };
        let files = outputs.iter().filter_map(|(_, _, target)| match target {
            Target::File(path) => Some(path),
            _ => None,
        });
        for path in files.chain(video) {
            files::refuse_overwriting_inputs(path, inputs.iter().copied())
                .map_err(|e| HostError::User(e.to_string()))?;
        }
        Ok(())
    }
}

/// The frame just rendered, read back: the final frame (or with `linear` the lit buffer before the
/// post chain), averaged k×k when supersampled. Half-float frames come back linear.
fn read_frame(
    gpu: &Gpu,
    renderer: &Renderer,
    linear: bool,
    k: u32,
    size: (u32, u32),
) -> Result<Pixels, String> {
    use crate::render::readback;
    let texture = match linear {
        true => &renderer.targets.color,
        false => renderer.output_texture(),
    };
    if k > 1 {
        let mut down = ssaa::Downsample::new(k, size, texture.format());
        let stripe = readback::STRIPE_BYTES.min(gpu.device.limits().max_buffer_size);
        readback::read_rows(gpu, texture, stripe, |y, rows| down.push(y, rows))?;
        return Ok(Pixels::Linear(down.finish()));
    }
    if texture.format() == crate::render::targets::HDR_FORMAT {
        return Ok(Pixels::Linear(readback::read_rgba32f(gpu, texture)?));
    }
    let bytes = readback::read_rgba8(gpu, texture)?;
    image::RgbaImage::from_raw(texture.width(), texture.height(), bytes)
        .map(Pixels::Srgb8)
        .ok_or_else(|| "the readback has the wrong size".to_string())
}

/// A renderer for `doc` at `size`, every problem printed as a warning; a size beyond the device
/// is an error before any work.
pub fn renderer(gpu: &Gpu, doc: &Document, size: (u32, u32)) -> Result<Renderer, HostError> {
    renderer_of(gpu, doc, doc.inputs(), size)
}

/// Like [`renderer`], of `inputs` (the document's, with its scene possibly replaced).
fn renderer_of(
    gpu: &Gpu,
    doc: &Document,
    inputs: crate::changes::Inputs,
    size: (u32, u32),
) -> Result<Renderer, HostError> {
    let max = gpu.device.limits().max_texture_dimension_2d;
    if size.0 > max || size.1 > max {
        return Err(HostError::User(format!(
            "--size {}x{}: this GPU renders at most {max}x{max}",
            size.0, size.1
        )));
    }
    let renderer = Renderer::new(gpu, inputs, size.0, size.1);
    for d in doc.problems.all() {
        crate::report::diagnostic(d);
    }
    for d in renderer.diagnostics() {
        crate::report::diagnostic(&d);
    }
    Ok(renderer)
}

/// What a run did (for the benchmark): images written, and what the renderer rebuilt or created
/// after its first frame (a sequence reloads nothing and rebuilds nothing per frame).
#[derive(Debug, Clone, Copy)]
pub struct Ran {
    pub written: u32,
    /// Milliseconds per image after the first (start-up, shader builds and the first frame's
    /// shadow maps excluded), up to the last one written.
    pub steady_ms: f64,
    pub scene_builds: u64,
    pub created_after_first: crate::render::Created,
}

/// Renders `plan`: every frame, every view, written as they come.
pub fn render(plan: Plan) -> Result<Ran, HostError> {
    let user = |e: String| HostError::User(e);
    if !(plan.fps.is_finite() && plan.fps > 0.0) {
        return Err(user(format!("--fps {}: must be above 0", plan.fps)));
    }
    if !plan.orbit_deg.is_finite() {
        return Err(user("--orbit must be a number of degrees".into()));
    }
    let outputs = plan.outputs().map_err(user)?;
    plan.refuse_inputs(&outputs)?;
    let format = plan.format().map_err(user)?;
    let (color, readback) = match format.high_precision() {
        true => (crate::render::targets::HDR_FORMAT, 16),
        false => (crate::render::targets::COLOR_FORMAT, 4),
    };
    let need = fits::frame_need(plan.size, plan.ssaa, color, readback);
    let what = match plan.ssaa {
        1 => format!("a {}x{} render", plan.size.0, plan.size.1),
        k => format!(
            "a {}x{} render at --ssaa {k} ({}x{} drawn)",
            plan.size.0,
            plan.size.1,
            plan.size.0 as u64 * k as u64,
            plan.size.1 as u64 * k as u64
        ),
    };
    fits::check(need, &what).map_err(user)?;
    // ffmpeg is started before the GPU: a machine without it learns so before any frame.
    let video = match &plan.destination {
        Destination::Video(path, container) => {
            let transparent = plan.settings.effective_background() == Background::Transparent;
            Some(
                video::Encoder::start(path, *container, plan.size, plan.fps, transparent)
                    .map_err(user)?,
            )
        }
        _ => None,
    };
    let is_video = video.is_some();
    // 16-bit PNG and EXR are rendered in half floats: linear light beyond 1, no 8-bit steps.
    let gpu = match format.high_precision() {
        true => Gpu::headless()?.with_color_format(crate::render::targets::HDR_FORMAT),
        false => Gpu::headless()?,
    };
    let k = plan.ssaa.max(1);
    let max = gpu.device.limits().max_texture_dimension_2d;
    let (big_w, big_h) = (plan.size.0 as u64 * k as u64, plan.size.1 as u64 * k as u64);
    if k > 1 && (big_w > max as u64 || big_h > max as u64) {
        return Err(user(format!(
            "--size {}x{} with --ssaa {k} renders {big_w}x{big_h}: this GPU renders at most {max}x{max}",
            plan.size.0, plan.size.1
        )));
    }
    let scaled = ssaa::scaled_scene(plan.doc.scene(), k as f32);
    let inputs = crate::changes::Inputs {
        scene: if k > 1 { &scaled } else { plan.doc.scene() },
        ..plan.doc.inputs()
    };
    let mut renderer = renderer_of(&gpu, &plan.doc, inputs, (big_w as u32, big_h as u32))?;
    if k > 1 {
        renderer.post.set_pixel_scale(&gpu, k as f32);
    }
    // The shaders are read now: check again before anything is written.
    plan.refuse_inputs(&outputs)?;
    let stamp = resume::stamp(&plan);
    if plan.resume {
        if !matches!(format, Format::Png8 | Format::Png16 | Format::Exr)
            || plan.destination == Destination::Stdout
        {
            return Err(user(
                "--resume keeps PNG and EXR frames written to files (they carry the stamp of their \
                 inputs); JPEG, videos and standard output do not"
                    .into(),
            ));
        }
        if let Some((_, _, Target::File(folder))) =
            (outputs.iter()).find(|(_, _, t)| matches!(t, Target::File(p) if p.is_dir()))
        {
            return Err(user(format!(
                "--resume: {} is a folder, not a frame",
                crate::text::shown_path(folder)
            )));
        }
    }
    let total = outputs.len() as u64;
    let progress = match plan.progress_json {
        true => progress::Progress::Silent,
        false => progress::Progress::new((outputs.len() / plan.views.len().max(1)) as u64),
    };
    let started = std::time::Instant::now();
    if plan.frames.len() > 1 {
        progress::catch_interrupts();
    }
    let mut sink = Sink::spawn(2, Some(stamp.clone()), video);
    let mut sent = 0u64;
    let mut kept = 0u64;
    let mut after_first = None;
    let mut first_sent = None;
    for (frame, view, target) in outputs {
        if progress::interrupted() {
            break;
        }
        if plan.resume
            && let Target::File(path) = &target
            && resume::done(path, &stamp)
        {
            if plan.progress_json {
                let line = serde_json::json!({
                    "event": "kept", "frame": frame, "view": view.name(),
                    "path": path.to_string_lossy(),
                });
                eprintln!("{line}");
            }
            kept += 1;
            continue;
        }
        let camera = orbit_camera(&plan.camera, plan.orbit_deg, frame, plan.orbit_period());
        renderer.settings = RenderSettings {
            view,
            ..plan.settings
        };
        renderer.time = frame_time(frame, plan.fps);
        let frame_started = std::time::Instant::now();
        renderer.render(&camera);
        let mut image = read_frame(&gpu, &renderer, plan.linear, k, plan.size).map_err(user)?;
        if let Some(summary) = gpu.error_summary() {
            return Err(match gpu.device_failed() {
                true => HostError::Device(summary),
                false => user(summary),
            });
        }
        if renderer.settings.effective_background() != Background::Transparent {
            image.make_opaque();
        }
        let report = plan.progress_json.then(|| {
            let path = match &target {
                Target::File(p) => p.to_string_lossy().into_owned(),
                Target::Stdout => "-".into(),
                Target::Video => match &plan.destination {
                    Destination::Video(path, _) => path.to_string_lossy().into_owned(),
                    _ => String::new(),
                },
            };
            serde_json::json!({
                "event": "frame", "frame": frame, "view": view.name(), "index": sent,
                "total": total, "ms": frame_started.elapsed().as_secs_f64() * 1000.0, "path": path,
            })
            .to_string()
        });
        sink.send((target, image, format), report).map_err(user)?;
        sent += 1;
        after_first.get_or_insert_with(|| renderer.created());
        first_sent.get_or_insert_with(std::time::Instant::now);
        if sent.is_multiple_of(plan.views.len() as u64) {
            progress.set(sent / plan.views.len() as u64);
        }
    }
    // An interrupted video is discarded: a video cut short is not the sequence.
    let written = match is_video && progress::interrupted() {
        true => sink.abandon(),
        false => sink.finish(),
    }
    .map_err(user)?;
    let steady_ms = first_sent.map_or(0.0, |t| {
        t.elapsed().as_secs_f64() * 1000.0 / (written.max(2) - 1) as f64
    });
    progress.finish();
    if plan.progress_json {
        let event = if progress::interrupted() {
            "interrupted"
        } else {
            "done"
        };
        let ms = started.elapsed().as_secs_f64() * 1000.0;
        let line = serde_json::json!({
            "event": event, "written": written, "kept": kept, "total": total, "ms": ms,
        });
        eprintln!("{line}");
    }
    if progress::interrupted() && is_video {
        return Err(HostError::Interrupted(
            "interrupted: no video written (a video cut short is not kept)".into(),
        ));
    }
    if progress::interrupted() {
        return Err(HostError::Interrupted(format!(
            "interrupted: {written} of {total} images written, each complete"
        )));
    }
    Ok(Ran {
        written,
        steady_ms,
        scene_builds: renderer.scene_builds,
        created_after_first: renderer.created() - after_first.unwrap_or_else(|| renderer.created()),
    })
}
