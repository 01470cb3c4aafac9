//! MikkTSpace tangents (bevy_mikktspace) for an unwelded triangle list, before welding, as the
//! technique notes advise; handedness goes in `tangent.w`.

use super::mesh::MeshVertex;

struct Triangles<'a>(&'a mut [MeshVertex]);

impl bevy_mikktspace::Geometry for Triangles<'_> {
    fn num_faces(&self) -> usize {
        self.0.len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.0[face * 3 + vert].position
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.0[face * 3 + vert].normal
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.0[face * 3 + vert].uv
    }
    fn set_tangent(
        &mut self,
        space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        // A vertex MikkTSpace could not give a frame to keeps the default (+X, right-handed).
        if let Some(space) = space {
            self.0[face * 3 + vert].tangent = space.tangent_encoded();
        }
    }
}

/// Writes a tangent into every vertex of `triangles` (three vertices per face).
pub(crate) fn generate(triangles: &mut [MeshVertex]) {
    // The error type has no variants: generation cannot fail.
    let _ = bevy_mikktspace::generate_tangents(&mut Triangles(triangles));
}
