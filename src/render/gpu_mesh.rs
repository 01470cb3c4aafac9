//! A mesh on the GPU: its vertex and index buffers, and the per-vertex data the inverted hull
//! (welded normals, colours) and the albedo tint draw with.

use glam::Vec3;

use super::context::Gpu;
use super::gpu_util::buffer;
use crate::scene::mesh::MeshData;

pub struct GpuMesh {
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    /// Per vertex: the welded smooth normal (xyz, 0) and the vertex colour (rgb, 1; white when
    /// the mesh has none), what the inverted hull pushes along and scales its width by.
    pub hull: wgpu::Buffer,
    /// Per vertex: the albedo tint (linear RGBA; see `gpu_util::tint_vertex_layout`).
    pub tint: wgpu::Buffer,
    pub index_count: u32,
    pub vertex_count: u32,
    pub has_tangents: bool,
    pub min: Vec3,
    pub max: Vec3,
}

impl GpuMesh {
    /// Uploads `data`'s vertices, indices, hull and tint buffers.
    pub fn upload(gpu: &Gpu, data: &MeshData) -> GpuMesh {
        let usage = wgpu::BufferUsages::COPY_DST;
        GpuMesh {
            vertices: buffer(
                gpu,
                "GpuMesh::vertices",
                bytemuck::cast_slice(&data.vertices),
                usage | wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::STORAGE,
            ),
            indices: buffer(
                gpu,
                "GpuMesh::indices",
                bytemuck::cast_slice(&data.indices),
                usage | wgpu::BufferUsages::INDEX | wgpu::BufferUsages::STORAGE,
            ),
            hull: buffer(
                gpu,
                "GpuMesh::hull",
                bytemuck::cast_slice(&hull_vertices(data)),
                usage | wgpu::BufferUsages::VERTEX,
            ),
            tint: buffer(
                gpu,
                "GpuMesh::tint",
                bytemuck::cast_slice(&tint_vertices(data)),
                usage | wgpu::BufferUsages::VERTEX,
            ),
            index_count: data.indices.len() as u32,
            vertex_count: data.vertices.len() as u32,
            has_tangents: data.has_tangents,
            min: data.min,
            max: data.max,
        }
    }

    /// Binds the mesh's buffers and draws all of it (one instance).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.index_count, 0, 0..1);
    }

    /// `draw` with the albedo tint bound as the second vertex buffer (the scene pass's layout).
    pub fn draw_tinted(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_vertex_buffer(1, self.tint.slice(..));
        self.draw(pass);
    }
}

/// The albedo tint of each vertex of `mesh`: its colour when its colours are albedo (glTF's
/// `COLOR_0`), else white.
fn tint_vertices(mesh: &MeshData) -> Vec<[f32; 4]> {
    let colors = mesh.albedo_colors && mesh.colors.len() == mesh.vertices.len();
    (0..mesh.vertices.len().max(1))
        .map(|i| match mesh.colors.get(i) {
            Some(&[r, g, b]) if colors => [r, g, b, 1.0],
            _ => [1.0; 4],
        })
        .collect()
}

/// The inverted hull's vertex data for `mesh` (see `GpuMesh::hull`).
fn hull_vertices(mesh: &MeshData) -> Vec<[f32; 4]> {
    let normals = crate::scene::edges::smooth_vertex_normals(mesh);
    (normals.iter().enumerate())
        .flat_map(|(i, n)| {
            let [r, g, b] = mesh.colors.get(i).copied().unwrap_or([1.0; 3]);
            [n.extend(0.0).to_array(), [r, g, b, 1.0]]
        })
        .collect()
}
