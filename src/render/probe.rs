//! The pixel inspector's probe: the scene pass drawn once more with the toon shader's `fs_probe`
//! entry point, which shades exactly as `fs_main` does (the same functions) and, at the probed
//! pixel, writes every term of its lighting into a storage buffer (group 3): no CPU copy of the
//! lighting that could drift from what is drawn. A project's toon.wgsl without `fs_probe` cannot
//! be probed, and says so.

use bytemuck::{Pod, Zeroable};

use super::context::Gpu;
use crate::shader::contract::PROBE;

/// Lights of each type the probe reports (the light uniform's capacity).
pub const PROBE_LIGHTS: [usize; 3] = [8, 16, 16];

/// One light's terms (mirrors `ProbeLight` in toon.wgsl).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct ProbeLightData {
    /// N·L, R·V (to the shininess), attenuation, spot term
    pub geometry: [f32; 4],
    /// shadow term, diffuse ramp coordinate u, specular coordinate, second coordinate v
    pub coords: [f32; 4],
    /// The diffuse ramp's value at u (rgb)
    pub ramp: [f32; 4],
    pub diffuse: [f32; 4],
    pub specular: [f32; 4],
}

/// Mirrors `Probe` in toon.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct ProbeData {
    /// x, y: the pixel (in); z: 1 once written, w: the object id (out)
    pub pixel: [u32; 4],
    /// world position, view depth
    pub position: [f32; 4],
    pub geometric_normal: [f32; 4],
    pub mapped_normal: [f32; 4],
    pub albedo: [f32; 4],
    pub ambient: [f32; 4],
    pub rim: [f32; 4],
    /// The scene pass's colour (linear), alpha
    pub lit: [f32; 4],
    /// directional, point, spot lights; w: the light slot this draw probes (in)
    pub counts: [u32; 4],
    pub lights: [ProbeLightData; 40],
}
const _: () = assert!(std::mem::size_of::<ProbeData>() == PROBE as usize);

/// The probe's storage buffer and its readback copy.
pub struct ProbeBuffers {
    pub buffer: wgpu::Buffer,
    readback: wgpu::Buffer,
}

impl ProbeBuffers {
    pub fn new(gpu: &Gpu) -> ProbeBuffers {
        let size = PROBE as u64;
        let buffer = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("Probe::buffer"),
            size,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("Probe::readback"),
            size,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        ProbeBuffers { buffer, readback }
    }

    /// Group 3 of a probe draw: the buffer, and the depth the frame kept (`depth_view`).
    pub fn bind_group(
        &self,
        gpu: &Gpu,
        layout: &wgpu::BindGroupLayout,
        depth_view: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("Probe::bind_group"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(depth_view),
                },
            ],
        })
    }

    /// Asks for pixel (x, y) and the light in `slot` (directional 0..8, point 8..24, spot
    /// 24..40; 40: none), every term zeroed (written by the next probe draw).
    pub fn ask(&self, gpu: &Gpu, (x, y): (u32, u32), slot: u32) {
        let mut data = ProbeData::zeroed();
        data.pixel = [x, y, 0, 0];
        data.counts[3] = slot;
        gpu.queue
            .write_buffer(&self.buffer, 0, bytemuck::bytes_of(&data));
    }

    /// Records the copy of the answer into the readback buffer.
    pub fn record_copy(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_buffer_to_buffer(&self.buffer, 0, &self.readback, 0, PROBE as u64);
    }

    /// Maps the readback buffer (after the submission holding `record_copy`) and reads it.
    pub fn read(&self, gpu: &Gpu) -> Result<ProbeData, String> {
        let bytes = super::readback::map_read(gpu, &self.readback, PROBE as u64)?;
        Ok(bytemuck::pod_read_unaligned::<ProbeData>(&bytes))
    }
}
