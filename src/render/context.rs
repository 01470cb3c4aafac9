//! The GPU context: instance, adapter, device and queue, headless or borrowed from eframe.
//!
//! Works on hardware GPUs and on Mesa's software adapters (lavapipe for Vulkan, llvmpipe for GL);
//! `WGPU_BACKEND` picks the backend. wgpu's default uncaptured-error handler panics: every device
//! gets a handler that logs the error once and keeps it for whoever asks, so no wgpu error can take
//! the program down.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use thiserror::Error;

/// The formats of the frame's targets (`targets.rs`), here at the bottom of `render/` because
/// the context, the targets and every pass share them.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// The colour targets of a high-precision offline render (16-bit PNG, EXR): linear half floats.
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The id target: x each pixel's object id (0 = background), for outlines between objects and
/// the `ids` view; y, z, w what the edge detector needs beside it, so that one load per tap
/// fetches all of it: the view normal (three unorm10), the linear depth (f32 bits) and
/// the material's own line (see `uniforms::pack_line`). Written by `toon.wgsl`'s `pack_surface`,
/// read by `toonbox::post`'s `load_surface`.
pub const ID_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;

/// The features timestamps need.
pub const TIMESTAMP_FEATURES: wgpu::Features =
    wgpu::Features::TIMESTAMP_QUERY.union(wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS);

#[derive(Debug, Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter found ({0}); install a driver, or Mesa's software rasterisers (mesa-vulkan-drivers for lavapipe)"
    )]
    NoAdapter(String),
    #[error("the GPU adapter refused to create a device: {0}")]
    Device(String),
}

/// A host reports a missing or refusing adapter as "no GPU" (exit 2).
impl From<GpuError> for crate::error::HostError {
    fn from(e: GpuError) -> Self {
        crate::error::HostError::NoGpu(e.to_string())
    }
}

/// A device and queue, plus what the adapter is.
#[derive(Clone)]
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Errors that reached the uncaptured-error handler, oldest first (bounded).
    pub errors: Arc<Mutex<Vec<String>>>,
    /// How many GPU objects toonbox created on this device (every creation goes through the
    /// methods below, so a frame that creates nothing is seen to).
    created: Arc<Counters>,
    /// The format of the frame's colour targets for renderers made with this context:
    /// `targets::COLOR_FORMAT` (sRGB, 8 bits), or `targets::HDR_FORMAT` for offline renders that
    /// keep linear light beyond 1 and more than 8 bits (`with_color_format`).
    pub color_format: wgpu::TextureFormat,
}

/// Counts of GPU objects created, by kind.
#[derive(Debug, Default)]
struct Counters {
    buffers: AtomicU64,
    textures: AtomicU64,
    bind_groups: AtomicU64,
    pipelines: AtomicU64,
}

/// GPU objects created so far on a device (see [`Gpu::created`]); subtract two to get what a
/// stretch of frames created.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Created {
    pub buffers: u64,
    pub textures: u64,
    pub bind_groups: u64,
    /// Render and compute pipelines.
    pub pipelines: u64,
}

impl std::ops::Sub for Created {
    type Output = Created;
    fn sub(self, earlier: Created) -> Created {
        Created {
            buffers: self.buffers - earlier.buffers,
            textures: self.textures - earlier.textures,
            bind_groups: self.bind_groups - earlier.bind_groups,
            pipelines: self.pipelines - earlier.pipelines,
        }
    }
}

impl Created {
    pub fn total(&self) -> u64 {
        self.buffers + self.textures + self.bind_groups + self.pipelines
    }
}

impl Gpu {
    /// A headless context on the adapter `WGPU_BACKEND` (or the default order) gives.
    pub fn headless() -> Result<Gpu, GpuError> {
        Gpu::headless_within(None)
    }

    /// Like [`Gpu::headless`], on a device that allows textures of at most `max_texture_side`
    /// (when given): tests reach the device-limit paths with it without allocating gigabytes.
    pub fn headless_within(max_texture_side: Option<u32>) -> Result<Gpu, GpuError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("Gpu::device"),
            // Timestamps where the adapter has them (the editor's per-pass GPU times).
            required_features: adapter.features() & TIMESTAMP_FEATURES,
            required_limits: {
                let mut limits =
                    wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
                if let Some(max) = max_texture_side {
                    limits.max_texture_dimension_1d = limits.max_texture_dimension_1d.min(max);
                    limits.max_texture_dimension_2d = limits.max_texture_dimension_2d.min(max);
                }
                limits
            },
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Gpu::from_parts(device, queue, adapter.get_info()))
    }

    /// Wraps a device someone else created (eframe) and installs the error handler on it.
    pub fn from_parts(device: wgpu::Device, queue: wgpu::Queue, info: wgpu::AdapterInfo) -> Gpu {
        let errors: Arc<Mutex<Vec<String>>> = Arc::default();
        let sink = errors.clone();
        // A lost device says so among the errors (a render then exits "retry elsewhere").
        let lost = errors.clone();
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut list) = lost.lock() {
                list.push(format!("{DEVICE_LOST}: {reason:?}: {message}"));
            }
        });
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            let text = error.to_string();
            if let Ok(mut list) = sink.lock()
                && !list.contains(&text)
            {
                log::error!("wgpu: {text}");
                if list.len() >= 64 {
                    list.remove(0);
                }
                list.push(text);
            }
        }));
        Gpu {
            device,
            queue,
            info,
            errors,
            created: Arc::default(),
            color_format: COLOR_FORMAT,
        }
    }

    /// The same device, its renderers drawing into colour targets of `format` (see
    /// `color_format`).
    pub fn with_color_format(&self, format: wgpu::TextureFormat) -> Gpu {
        Gpu {
            color_format: format,
            ..self.clone()
        }
    }

    /// GPU objects created on this device so far.
    pub fn created(&self) -> Created {
        let c = &self.created;
        let read = |n: &AtomicU64| n.load(Ordering::Relaxed);
        Created {
            buffers: read(&c.buffers),
            textures: read(&c.textures),
            bind_groups: read(&c.bind_groups),
            pipelines: read(&c.pipelines),
        }
    }

    pub fn create_buffer(&self, desc: &wgpu::BufferDescriptor) -> wgpu::Buffer {
        self.created.buffers.fetch_add(1, Ordering::Relaxed);
        self.device.create_buffer(desc)
    }

    pub fn create_buffer_init(&self, desc: &wgpu::util::BufferInitDescriptor) -> wgpu::Buffer {
        use wgpu::util::DeviceExt;
        self.created.buffers.fetch_add(1, Ordering::Relaxed);
        self.device.create_buffer_init(desc)
    }

    pub fn create_texture(&self, desc: &wgpu::TextureDescriptor) -> wgpu::Texture {
        self.created.textures.fetch_add(1, Ordering::Relaxed);
        self.device.create_texture(desc)
    }

    pub fn create_bind_group(&self, desc: &wgpu::BindGroupDescriptor) -> wgpu::BindGroup {
        self.created.bind_groups.fetch_add(1, Ordering::Relaxed);
        self.device.create_bind_group(desc)
    }

    pub fn create_render_pipeline(
        &self,
        desc: &wgpu::RenderPipelineDescriptor,
    ) -> wgpu::RenderPipeline {
        self.created.pipelines.fetch_add(1, Ordering::Relaxed);
        self.device.create_render_pipeline(desc)
    }

    pub fn create_compute_pipeline(
        &self,
        desc: &wgpu::ComputePipelineDescriptor,
    ) -> wgpu::ComputePipeline {
        self.created.pipelines.fetch_add(1, Ordering::Relaxed);
        self.device.create_compute_pipeline(desc)
    }

    /// Runs `create` inside Validation and Internal error scopes (pipeline failures from the driver
    /// arrive as Internal): any error comes back as `Err` instead of reaching the uncaptured handler.
    /// Scopes are per thread: call this on the thread that owns the device's work.
    pub fn scoped<T>(&self, create: impl FnOnce(&wgpu::Device) -> T) -> Result<T, String> {
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let internal = self.device.push_error_scope(wgpu::ErrorFilter::Internal);
        let value = create(&self.device);
        let internal_error = pollster::block_on(internal.pop());
        let validation_error = pollster::block_on(validation.pop());
        match internal_error.or(validation_error) {
            Some(e) => Err(e.to_string()),
            None => Ok(value),
        }
    }

    /// Records with `record`, submits, waits for the GPU, and returns the milliseconds it all took
    /// (stage timing for the benchmark and the editor's profile mode).
    pub fn submit_timed(&self, label: &str, record: impl FnOnce(&mut wgpu::CommandEncoder)) -> f64 {
        let start = std::time::Instant::now();
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) });
        record(&mut encoder);
        self.queue.submit([encoder.finish()]);
        self.wait();
        start.elapsed().as_secs_f64() * 1000.0
    }

    /// "the GPU reported N error(s); the first: …" when the error handler caught any (one line).
    /// Whether the device was lost or ran out of memory (not an error of toonbox's input).
    pub fn device_failed(&self) -> bool {
        let errors = self.errors.lock().map(|e| e.clone()).unwrap_or_default();
        (errors.iter())
            .any(|e| e.starts_with(DEVICE_LOST) || e.to_lowercase().contains("out of memory"))
    }

    pub fn error_summary(&self) -> Option<String> {
        summarize_errors(&self.errors.lock().map(|e| e.clone()).unwrap_or_default())
    }

    /// Waits until the GPU has finished all submitted work.
    pub fn wait(&self) {
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
    }

    /// Adapter, backend, driver and features, as `toonbox info` prints them.
    pub fn describe(&self) -> String {
        let i = &self.info;
        format!(
            "adapter:  {} ({:?})\nbackend:  {:?}\ndriver:   {} {}\nfeatures: {:?}\nlimits:   max texture {}px, max uniform buffer {} bytes",
            i.name,
            i.device_type,
            i.backend,
            i.driver,
            i.driver_info,
            self.device.features(),
            self.device.limits().max_texture_dimension_2d,
            self.device.limits().max_uniform_buffer_binding_size,
        )
    }

    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
            || self.info.name.contains("llvmpipe")
            || self.info.name.contains("lavapipe")
    }
}

/// How a lost device's error begins.
const DEVICE_LOST: &str = "the GPU device was lost";

/// The one-line summary of caught GPU errors (see [`Gpu::error_summary`]).
pub fn summarize_errors(errors: &[String]) -> Option<String> {
    let first = errors.first()?;
    Some(format!(
        "the GPU reported {} error(s); the first: {}",
        errors.len(),
        first.lines().collect::<Vec<_>>().join(" ")
    ))
}
