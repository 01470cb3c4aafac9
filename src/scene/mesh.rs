//! Mesh geometry, whatever file it came from (`obj.rs`, `gltf/`): the scene pass's vertex layout,
//! angle-weighted smooth normals split where faces around a vertex differ by more than the crease
//! angle, degenerate triangles, welding identical corners into an indexed vertex buffer, bounds,
//! and a UV sphere for tests. MikkTSpace tangents are `tangents.rs`.

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use thiserror::Error;

/// One vertex of the scene pass's fixed layout (mirrors `VertexInput` in `shaders/scene/toon.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct MeshVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    /// Tangent xyz and handedness w (bitangent = w · cross(N, T)).
    pub tangent: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<MeshVertex>() == 48);

#[derive(Debug, Clone, Default)]
pub struct MeshData {
    pub vertices: Vec<MeshVertex>,
    pub indices: Vec<u32>,
    /// Tangent space exists (the file had UVs), so normal maps can apply.
    pub has_tangents: bool,
    /// Vertex colours as the file gives them (OBJ `v x y z r g b`), one per vertex; empty when it has
    /// none. They drive the inverted hull's width.
    pub colors: Vec<[f32; 3]>,
    /// The colours are colours (glTF's `COLOR_0`, linear): they multiply the albedo. OBJ's vertex
    /// colours only set the inverted hull's width.
    pub albedo_colors: bool,
    pub min: Vec3,
    pub max: Vec3,
}

impl MeshData {
    /// The triangles `keep` says (by triangle index) as a mesh of their own: only the vertices
    /// they use, the bounds theirs.
    pub fn subset(&self, keep: impl Fn(usize) -> bool) -> MeshData {
        let mut out = MeshData {
            has_tangents: self.has_tangents,
            albedo_colors: self.albedo_colors,
            min: Vec3::splat(f32::MAX),
            max: Vec3::splat(f32::MIN),
            ..Default::default()
        };
        let mut index_of: HashMap<u32, u32> = HashMap::new();
        for (t, triangle) in self.indices.chunks_exact(3).enumerate() {
            if !keep(t) {
                continue;
            }
            for &i in triangle {
                let next = out.vertices.len() as u32;
                let j = *index_of.entry(i).or_insert_with(|| {
                    let v = self.vertices[i as usize];
                    out.vertices.push(v);
                    out.colors.extend(self.colors.get(i as usize));
                    let p = Vec3::from(v.position);
                    out.min = out.min.min(p);
                    out.max = out.max.max(p);
                    next
                });
                out.indices.push(j);
            }
        }
        out
    }
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum MeshError {
    #[error("{path}:{line}: {message}")]
    AtLine {
        path: String,
        line: usize,
        message: String,
    },
    #[error("{path}: {message}")]
    File { path: String, message: String },
}

#[derive(Debug, Clone, Copy)]
pub struct MeshOptions {
    /// Faces meeting at more than this angle get split normals (when normals are computed).
    pub crease_angle_deg: f32,
    /// Make MikkTSpace tangents (when the file has UVs): a normal map needs them, and on a million
    /// triangles they cost seconds, so loaders ask only when a material has one.
    pub tangents: bool,
}

impl Default for MeshOptions {
    fn default() -> Self {
        MeshOptions {
            crease_angle_deg: 50.0,
            tangents: true,
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Corner {
    /// The material (`usemtl`) of the face the corner belongs to.
    pub(super) material: Option<usize>,
    pub(super) position: Vec3,
    pub(super) normal: Option<Vec3>,
    pub(super) uv: Option<[f32; 2]>,
    pub(super) color: Option<[f32; 3]>,
}

pub(super) fn degenerate(t: &[Corner; 3]) -> bool {
    let n = (t[1].position - t[0].position).cross(t[2].position - t[0].position);
    n.length_squared() <= 1e-20 || n.is_nan()
}

/// Angle-weighted vertex normals over welded positions, split at creases: a corner's normal sums
/// the faces around its position whose normals are within the crease angle of its own face's.
///
/// Faces around a position are first merged by identical normal (a flat fan is one class), so the
/// pairwise test costs the square of the *distinct* normals there. Where even those exceed
/// `EXACT_CLASSES` (the apex of a 160k-triangle cone), the corners there are grouped across smooth
/// edges instead (a union-find over the mesh's edges): linear, and the same on ordinary surfaces.
pub(super) fn smooth_normals(triangles: &mut [[Corner; 3]], crease_angle_deg: f32) {
    const EXACT_CLASSES: usize = 64;
    // `+ 0.0` turns −0.0 into 0.0, so both weld together.
    let bits = |v: Vec3| v.to_array().map(|x| (x + 0.0).to_bits());
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let vertex: Vec<[u32; 3]> = triangles
        .iter()
        .map(|t| {
            t.map(|c| {
                let next = ids.len() as u32;
                *ids.entry(bits(c.position)).or_insert(next)
            })
        })
        .collect();
    let face_normals: Vec<Vec3> = triangles
        .iter()
        .map(|t| {
            (t[1].position - t[0].position)
                .cross(t[2].position - t[0].position)
                .normalize_or_zero()
        })
        .collect();
    let angle_at = |t: &[Corner; 3], k: usize| {
        let p = t[k].position;
        let a = (t[(k + 1) % 3].position - p).normalize_or_zero();
        let b = (t[(k + 2) % 3].position - p).normalize_or_zero();
        a.dot(b).clamp(-1.0, 1.0).acos()
    };
    let cos_crease = crease_angle_deg.to_radians().cos();
    // Corners (`3 * face + k`) in order of their welded position.
    let mut corners: Vec<usize> = (0..triangles.len() * 3).collect();
    corners.sort_unstable_by_key(|&c| vertex[c / 3][c % 3]);
    let mut result = vec![Vec3::ZERO; corners.len()];
    let mut edge_groups: Option<UnionFind> = None;
    // Reused for every position: its distinct face normals (bits, normal, angle-weighted sum),
    // which of them each corner's face has, and each one's sum over the classes within the angle.
    let mut classes: Vec<([u32; 3], Vec3, Vec3)> = Vec::new();
    let mut class_of: Vec<usize> = Vec::new();
    let mut sums: Vec<Vec3> = Vec::new();
    for run in corners.chunk_by(|&a, &b| vertex[a / 3][a % 3] == vertex[b / 3][b % 3]) {
        classes.clear();
        class_of.clear();
        let mut exact = true;
        for &c in run {
            let n = face_normals[c / 3];
            let key = bits(n);
            let i = match classes.iter().position(|(k, _, _)| *k == key) {
                Some(i) => i,
                None if classes.len() == EXACT_CLASSES => {
                    exact = false;
                    break;
                }
                None => {
                    classes.push((key, n, Vec3::ZERO));
                    classes.len() - 1
                }
            };
            classes[i].2 += n * angle_at(&triangles[c / 3], c % 3);
            class_of.push(i);
        }
        if exact {
            sums.clear();
            sums.extend(classes.iter().map(|(_, own, _)| {
                classes
                    .iter()
                    .filter(|(_, n, _)| n.dot(*own) >= cos_crease)
                    .map(|(_, _, weighted)| *weighted)
                    .sum::<Vec3>()
            }));
            for (&c, &i) in run.iter().zip(&class_of) {
                result[c] = sums[i].normalize_or(face_normals[c / 3]);
            }
        } else {
            let groups = edge_groups
                .get_or_insert_with(|| smooth_edge_groups(&vertex, &face_normals, cos_crease));
            let mut group_sums: HashMap<usize, Vec3> = HashMap::new();
            for &c in run {
                *group_sums.entry(groups.find(c)).or_default() +=
                    face_normals[c / 3] * angle_at(&triangles[c / 3], c % 3);
            }
            for &c in run {
                result[c] = group_sums[&groups.find(c)].normalize_or(face_normals[c / 3]);
            }
        }
    }
    for (f, t) in triangles.iter_mut().enumerate() {
        for (k, corner) in t.iter_mut().enumerate() {
            corner.normal = Some(result[3 * f + k]);
        }
    }
}

/// Corners (`3 * face + k`) joined across every edge whose two faces are within the crease angle.
fn smooth_edge_groups(vertex: &[[u32; 3]], face_normals: &[Vec3], cos_crease: f32) -> UnionFind {
    let mut groups = UnionFind::new(vertex.len() * 3);
    // The first face seen on each undirected edge, with its corners at the edge's two ends.
    let mut first_side: HashMap<(u32, u32), (usize, usize, usize)> = HashMap::new();
    for (f, v) in vertex.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (v[k], v[(k + 1) % 3]);
            if a == b {
                continue;
            }
            let (ca, cb) = (3 * f + k, 3 * f + (k + 1) % 3);
            let (lo, hi) = if a < b { (ca, cb) } else { (cb, ca) };
            match first_side.get(&(a.min(b), a.max(b))) {
                None => {
                    first_side.insert((a.min(b), a.max(b)), (f, lo, hi));
                }
                Some(&(g, g_lo, g_hi)) => {
                    if face_normals[f].dot(face_normals[g]) >= cos_crease {
                        groups.union(lo, g_lo);
                        groups.union(hi, g_hi);
                    }
                }
            }
        }
    }
    groups
}

/// Disjoint sets of indices (path halving, union by size).
struct UnionFind {
    parent: Vec<usize>,
    size: Vec<u32>,
}

impl UnionFind {
    fn new(n: usize) -> UnionFind {
        UnionFind {
            parent: (0..n).collect(),
            size: vec![1; n],
        }
    }

    fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    fn union(&mut self, a: usize, b: usize) {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return;
        }
        if self.size[a] < self.size[b] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b] = a;
        self.size[a] += self.size[b];
    }
}

/// Merges bit-identical corners into an indexed mesh and computes its bounds.
/// Merges identical vertices (and colours, when `colors` has one per vertex) into an indexed mesh.
pub(crate) fn weld(flat: Vec<MeshVertex>, colors: &[[f32; 3]], has_tangents: bool) -> MeshData {
    let mut index_of: HashMap<[u32; 15], u32> = HashMap::new();
    let mut mesh = MeshData {
        has_tangents,
        min: Vec3::splat(f32::MAX),
        max: Vec3::splat(f32::MIN),
        ..Default::default()
    };
    for (k, v) in flat.into_iter().enumerate() {
        let color = colors.get(k).copied();
        let mut bits = [0u32; 15];
        bits[..12].copy_from_slice(&bytemuck::cast::<MeshVertex, [u32; 12]>(v));
        bits[12..].copy_from_slice(&color.unwrap_or_default().map(f32::to_bits));
        let next = mesh.vertices.len() as u32;
        let i = *index_of.entry(bits).or_insert_with(|| {
            mesh.vertices.push(v);
            mesh.colors.extend(color);
            next
        });
        mesh.indices.push(i);
        let p = Vec3::from(v.position);
        mesh.min = mesh.min.min(p);
        mesh.max = mesh.max.max(p);
    }
    mesh
}

/// A UV sphere (for tests and the banding check): `rings` × `segments`, with UVs and normals.
pub fn uv_sphere(radius: f32, rings: u32, segments: u32) -> MeshData {
    let mut flat = Vec::new();
    let point = |r: u32, s: u32| {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        // The seam (s = segments) reuses s = 0's position exactly, so the sphere is closed.
        let phi = std::f32::consts::TAU * (s % segments) as f32 / segments as f32;
        // Poles exactly on the axis (sin π is not 0 in f32).
        let ring = if r == 0 || r == rings {
            0.0
        } else {
            theta.sin()
        };
        let n = Vec3::new(ring * phi.cos(), theta.cos(), ring * phi.sin());
        MeshVertex {
            position: (n * radius).to_array(),
            normal: n.to_array(),
            uv: [s as f32 / segments as f32, r as f32 / rings as f32],
            tangent: [1.0, 0.0, 0.0, 1.0],
        }
    };
    for r in 0..rings {
        for s in 0..segments {
            let (a, b, c, d) = (
                point(r, s),
                point(r + 1, s),
                point(r + 1, s + 1),
                point(r, s + 1),
            );
            // Counter-clockwise seen from outside.
            if r != 0 {
                flat.extend([a, d, c]);
            }
            if r + 1 != rings {
                flat.extend([a, c, b]);
            }
        }
    }
    super::tangents::generate(&mut flat);
    weld(flat, &[], true)
}
