//! Edge adjacency for silhouettes and creases, built once per mesh on load.
//!
//! Positions are welded first (bit-identical positions are one vertex), or every UV or normal seam
//! would look like an open boundary. Each undirected edge keeps its two vertices and the vertex
//! opposite it in each adjacent triangle, oriented so that the first triangle winds v0 → v1 (its
//! front side is then to the left of the edge seen from outside — the orientation the silhouette
//! pass needs so every stroke lands outside the shape). An edge with one triangle is a boundary;
//! one with three or more is non-manifold and kept as a boundary too (drawn, never indexed out of
//! range). Smooth per-vertex normals give the stroke offsets that both segments meeting at a vertex
//! share, so joins leave no gaps.

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use super::mesh::MeshData;

/// `opposite1` of an edge with a single triangle.
pub const NO_VERTEX: u32 = u32::MAX;

/// One edge as the silhouette compute shader reads it (mirrors `Edge` in
/// `shaders/scene/silhouette_extract.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct Edge {
    pub v0: u32,
    pub v1: u32,
    /// The third vertex of the triangle that winds v0 → v1.
    pub opposite0: u32,
    /// The third vertex of the other triangle, or `NO_VERTEX` (boundary or non-manifold).
    pub opposite1: u32,
}

/// One triangle's view of an edge: (from, to, opposite vertex), in the triangle's winding.
type Side = (u32, u32, u32);

#[derive(Debug, Clone, Default)]
pub struct EdgeMesh {
    /// Welded positions (xyz, w = 1).
    pub positions: Vec<[f32; 4]>,
    /// Angle-weighted smooth normals of the welded vertices (xyz, w = 0).
    pub normals: Vec<[f32; 4]>,
    pub edges: Vec<Edge>,
    pub boundary_edges: usize,
    pub non_manifold_edges: usize,
}

impl EdgeMesh {
    pub fn build(mesh: &MeshData) -> EdgeMesh {
        let (positions, welded) = weld_positions(mesh);
        let normals = angle_weighted_normals(&positions, &welded);
        // For each undirected edge: (v0, v1, opposite) per triangle, in triangle order.
        let mut sides: HashMap<(u32, u32), Vec<Side>> = HashMap::new();
        for t in welded.chunks_exact(3) {
            let (a, b, c) = (t[0], t[1], t[2]);
            if a == b || b == c || a == c {
                continue;
            }
            for (from, to, other) in [(a, b, c), (b, c, a), (c, a, b)] {
                sides
                    .entry((from.min(to), from.max(to)))
                    .or_default()
                    .push((from, to, other));
            }
        }
        let mut out = EdgeMesh {
            positions: positions.iter().map(|p| p.extend(1.0).to_array()).collect(),
            normals: normals.iter().map(|n| n.extend(0.0).to_array()).collect(),
            ..Default::default()
        };
        let mut keys: Vec<&(u32, u32)> = sides.keys().collect();
        keys.sort();
        for key in keys {
            let list = &sides[key];
            let (v0, v1, opposite0) = list[0];
            let opposite1 = match list.len() {
                2 => list[1].2,
                1 => {
                    out.boundary_edges += 1;
                    NO_VERTEX
                }
                _ => {
                    out.non_manifold_edges += 1;
                    NO_VERTEX
                }
            };
            out.edges.push(Edge {
                v0,
                v1,
                opposite0,
                opposite1,
            });
        }
        out
    }
}

/// The smooth normal of each of the mesh's vertices: the angle-weighted normal of its welded
/// position, shared by every split copy of it (what the inverted hull pushes along, so a hard
/// edge's two sides move together and the hull does not crack).
pub fn smooth_vertex_normals(mesh: &MeshData) -> Vec<Vec3> {
    let (positions, welded) = weld_positions(mesh);
    let normals = angle_weighted_normals(&positions, &welded);
    let mut out = vec![Vec3::Y; mesh.vertices.len()];
    for (&vertex, &w) in mesh.indices.iter().zip(&welded) {
        out[vertex as usize] = normals[w as usize];
    }
    out
}

/// The distinct positions (bit-identical ones are one) and, per index, which of them it is.
fn weld_positions(mesh: &MeshData) -> (Vec<Vec3>, Vec<u32>) {
    let mut index_of: HashMap<[u32; 3], u32> = HashMap::new();
    let mut positions: Vec<Vec3> = Vec::new();
    let welded = (mesh.indices.iter())
        .map(|&i| {
            let p = Vec3::from(mesh.vertices[i as usize].position);
            // `+ 0.0` turns −0.0 into 0.0, so both weld together.
            *index_of
                .entry(p.to_array().map(|x| (x + 0.0).to_bits()))
                .or_insert_with(|| {
                    positions.push(p);
                    positions.len() as u32 - 1
                })
        })
        .collect();
    (positions, welded)
}

/// Unit normals of the welded positions: each face's normal weighted by its angle there.
fn angle_weighted_normals(positions: &[Vec3], welded: &[u32]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for t in welded.chunks_exact(3) {
        let (a, b, c) = (t[0], t[1], t[2]);
        if a == b || b == c || a == c {
            continue;
        }
        let (pa, pb, pc) = (
            positions[a as usize],
            positions[b as usize],
            positions[c as usize],
        );
        let n = (pb - pa).cross(pc - pa).normalize_or_zero();
        for (v, p, q) in [
            (a, pb - pa, pc - pa),
            (b, pc - pb, pa - pb),
            (c, pa - pc, pb - pc),
        ] {
            let angle = (p.normalize_or_zero().dot(q.normalize_or_zero()))
                .clamp(-1.0, 1.0)
                .acos();
            normals[v as usize] += n * angle;
        }
    }
    normals.iter().map(|n| n.normalize_or(Vec3::Y)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::mesh::uv_sphere;

    #[test]
    fn a_closed_sphere_has_no_boundary_and_edges_are_oriented_by_their_first_triangle() {
        let sphere = uv_sphere(1.0, 8, 16);
        let e = EdgeMesh::build(&sphere);
        assert_eq!(e.boundary_edges, 0);
        assert_eq!(e.non_manifold_edges, 0);
        // Euler: V − E + F = 2 for a closed sphere.
        let faces = sphere.indices.len() / 3;
        assert_eq!(
            e.positions.len() as i64 - e.edges.len() as i64 + faces as i64,
            2
        );
        for edge in &e.edges {
            let p = |i: u32| Vec3::from_slice(&e.positions[i as usize][..3]);
            // The first triangle (v0, v1, opposite0) faces outward on a sphere.
            let n = (p(edge.v1) - p(edge.v0)).cross(p(edge.opposite0) - p(edge.v0));
            assert!(
                n.dot(p(edge.v0)) > 0.0,
                "{edge:?} is not oriented by its front triangle"
            );
            assert_ne!(edge.opposite1, NO_VERTEX);
        }
    }
}
