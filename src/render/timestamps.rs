//! GPU timestamps per stage and per post pass, read back without stalling: a frame writes a
//! timestamp before its first pass and after each one, resolves them into a free readback buffer
//! and maps it; a later frame (one or two on) picks up the result. Where the adapter has no
//! timestamp queries inside encoders (checked with `supported`), the editor's profile mode waits on
//! each pass alone instead (`Renderer::render_timed`).
//!
//! Both software adapters here have them: lavapipe (Vulkan) and llvmpipe through GL
//! (`GL_ARB_timer_query`).

use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};

use super::context::{Gpu, TIMESTAMP_FEATURES};
use crate::shader::passes::Stage;

/// Milliseconds per stage of a profiled frame (see `Renderer::render_timed`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StageTimes {
    /// The shadow maps (0 in frames that kept the last ones).
    pub shadows: f32,
    pub scene: f32,
    /// The inverted hulls.
    pub outlines: f32,
    pub sky: f32,
    /// Silhouettes and debug overlays.
    pub overlays: f32,
    /// Each post pass alone (0 when disabled), then ("chain", the whole chain).
    pub post: Vec<(String, f32)>,
}

/// At most this many timestamps a frame (start, three stages, the post passes).
const CAPACITY: u32 = 64;

/// Readback buffers in flight: a frame whose buffers are all still mapping is not timed.
const READBACKS: usize = 3;

/// What a span of the frame measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Span {
    Stage(Stage),
    /// Post node (by its index in the chain).
    Post(usize),
}

/// A readback buffer's state.
const FREE: u8 = 0;
const MAPPING: u8 = 1;
const READY: u8 = 2;
const FAILED: u8 = 3;

struct Readback {
    buffer: wgpu::Buffer,
    state: Arc<AtomicU8>,
    spans: Vec<Span>,
}

pub struct GpuTimer {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readbacks: Vec<Readback>,
    /// Nanoseconds per timestamp tick.
    period: f32,
    /// The spans written so far in the frame being recorded (timestamp i + 1 ends span i).
    spans: Vec<Span>,
    /// The frame being recorded wrote its first timestamp.
    started: bool,
    /// The latest times read back, merged stage by stage (an incremental frame measures only what
    /// it ran).
    latest: Option<StageTimes>,
    /// Results read back so far.
    pub results: u64,
}

/// Whether `gpu`'s device can write timestamps between passes.
pub fn supported(gpu: &Gpu) -> bool {
    gpu.device.features().contains(TIMESTAMP_FEATURES)
}

impl GpuTimer {
    /// A timer, when the device has timestamp queries.
    pub fn new(gpu: &Gpu) -> Option<GpuTimer> {
        if !supported(gpu) {
            return None;
        }
        let set = gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("GpuTimer::set"),
            ty: wgpu::QueryType::Timestamp,
            count: CAPACITY,
        });
        let size = CAPACITY as u64 * 8;
        let resolve = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("GpuTimer::resolve"),
            size,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readbacks = (0..READBACKS)
            .map(|_| Readback {
                buffer: gpu.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("GpuTimer::readback"),
                    size,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                }),
                state: Arc::default(),
                spans: Vec::new(),
            })
            .collect();
        Some(GpuTimer {
            set,
            resolve,
            readbacks,
            period: gpu.queue.get_timestamp_period(),
            spans: Vec::new(),
            started: false,
            latest: None,
            results: 0,
        })
    }

    fn free_readback(&self) -> Option<usize> {
        (self.readbacks.iter()).position(|r| r.state.load(Ordering::Acquire) == FREE)
    }

    /// Marks the start of the frame's first span in `encoder`.
    pub fn start(&mut self, encoder: &mut wgpu::CommandEncoder) {
        // No free buffer to read into: this frame is not timed.
        if self.free_readback().is_none() {
            return;
        }
        self.spans.clear();
        encoder.write_timestamp(&self.set, 0);
        self.started = true;
    }

    /// Marks the end of `span` (it began where the last span ended, or at `start`).
    pub fn mark(&mut self, encoder: &mut wgpu::CommandEncoder, span: Span) {
        if !self.started || self.spans.len() + 2 > CAPACITY as usize {
            return;
        }
        self.spans.push(span);
        encoder.write_timestamp(&self.set, self.spans.len() as u32);
    }

    /// Resolves the frame's timestamps into a free readback buffer (call before `finish`).
    pub fn resolve(&mut self, encoder: &mut wgpu::CommandEncoder) -> Option<usize> {
        let slot = self.free_readback().filter(|_| self.started)?;
        let count = self.spans.len() as u32 + 1;
        encoder.resolve_query_set(&self.set, 0..count, &self.resolve, 0);
        let readback = &mut self.readbacks[slot];
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &readback.buffer, 0, count as u64 * 8);
        readback.spans = std::mem::take(&mut self.spans);
        self.started = false;
        Some(slot)
    }

    /// After the frame's submission: starts mapping the buffer `resolve` filled.
    pub fn submitted(&mut self, slot: Option<usize>) {
        self.spans.clear();
        self.started = false;
        let Some(readback) = slot.and_then(|s| self.readbacks.get(s)) else {
            return;
        };
        readback.state.store(MAPPING, Ordering::Release);
        let state = readback.state.clone();
        let count = readback.spans.len() as u64 + 1;
        readback
            .buffer
            .slice(..count * 8)
            .map_async(wgpu::MapMode::Read, move |result| {
                state.store(
                    if result.is_ok() { READY } else { FAILED },
                    Ordering::Release,
                );
            });
    }

    /// Some frame's timestamps are still on their way back.
    pub fn pending(&self) -> bool {
        (self.readbacks.iter()).any(|r| r.state.load(Ordering::Acquire) == MAPPING)
    }

    /// Picks up every result that arrived (never waits) and returns the latest times.
    pub fn poll(&mut self, gpu: &Gpu) -> Option<&StageTimes> {
        let _ = gpu.device.poll(wgpu::PollType::Poll);
        for readback in &mut self.readbacks {
            match readback.state.load(Ordering::Acquire) {
                READY => {
                    let count = readback.spans.len() as u64 + 1;
                    let ticks: Vec<u64> =
                        match readback.buffer.slice(..count * 8).get_mapped_range() {
                            Ok(data) => bytemuck::pod_collect_to_vec(&data),
                            Err(_) => Vec::new(),
                        };
                    readback.buffer.unmap();
                    readback.state.store(FREE, Ordering::Release);
                    if ticks.len() == readback.spans.len() + 1 {
                        let latest = self.latest.get_or_insert_with(StageTimes::default);
                        merge(latest, &readback.spans, &ticks, self.period);
                        self.results += 1;
                    }
                }
                FAILED => readback.state.store(FREE, Ordering::Release),
                _ => {}
            }
        }
        self.latest.as_ref()
    }
}

/// Writes each span's milliseconds into `times` (spans not measured keep their last value).
/// The post entries are by node index, unnamed; `Renderer::gpu_times` names them and sums the
/// chain.
fn merge(times: &mut StageTimes, spans: &[Span], ticks: &[u64], period_ns: f32) {
    for (i, span) in spans.iter().enumerate() {
        let ms = ticks[i + 1].saturating_sub(ticks[i]) as f32 * period_ns / 1.0e6;
        match span {
            Span::Stage(Stage::Shadow) => times.shadows = ms,
            Span::Stage(Stage::Scene) => times.scene = ms,
            Span::Stage(Stage::Outline) => times.outlines = ms,
            Span::Stage(Stage::Sky) => times.sky = ms,
            Span::Stage(_) => times.overlays = ms,
            Span::Post(node) => {
                if times.post.len() <= *node {
                    times.post.resize(node + 1, (String::new(), 0.0));
                }
                times.post[*node].1 = ms;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_take_the_ticks_between_marks() {
        let mut times = StageTimes::default();
        let spans = [Span::Stage(Stage::Scene), Span::Post(1)];
        // 1 ns ticks: 2 ms of scene, 0.5 ms of node 1.
        merge(&mut times, &spans, &[0, 2_000_000, 2_500_000], 1.0);
        assert_eq!(times.scene, 2.0);
        assert_eq!(times.post[1].1, 0.5);
        // A frame that ran only node 1 again keeps the scene's last time.
        merge(&mut times, &[Span::Post(1)], &[10, 1_000_010], 1.0);
        assert_eq!((times.scene, times.post[1].1), (2.0, 1.0));
    }
}
