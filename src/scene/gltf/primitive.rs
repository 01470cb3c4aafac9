//! One glTF mesh primitive into a toonbox `MeshData`: triangles, strips and fans as a triangle list
//! (points and lines skipped), POSITION, NORMAL (flat normals when absent, as the spec says), UV0,
//! COLOR_0 and TANGENT (MikkTSpace, as for OBJ, when absent and the primitive has UVs). Attribute
//! types and counts and every index are checked first, each error naming its JSON path.

use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;

use super::GltfError;
use crate::scene::mesh::{MeshData, MeshVertex, weld};

/// A primitive read, or why it was skipped.
pub(super) enum Read {
    /// The mesh, whether it wants MikkTSpace tangents for a normal map (it has UVs and the file
    /// gives no tangents), and notes (warnings) about it.
    Mesh(MeshData, bool, Vec<String>),
    Skipped(String),
}

/// Checks that attribute `name`'s accessor has one of `dimensions` and one of `types`.
fn check_type(
    accessor: &gltf::Accessor,
    path: &str,
    dimensions: &[Dimensions],
    types: &[DataType],
    expected: &str,
) -> Result<(), GltfError> {
    // Integer vertex attributes must be normalized (0..1); indices are plain integers.
    let normalized_ok = accessor.data_type() == DataType::F32
        || accessor.normalized()
        || dimensions == [Dimensions::Scalar];
    if dimensions.contains(&accessor.dimensions())
        && types.contains(&accessor.data_type())
        && normalized_ok
    {
        Ok(())
    } else {
        Err(GltfError::at(
            path,
            format!(
                "expected {expected}, found {:?} of {:?}{}",
                accessor.dimensions(),
                accessor.data_type(),
                if accessor.normalized() {
                    " (normalized)"
                } else {
                    ""
                }
            ),
        ))
    }
}

/// Reads primitive `key` (`meshes[i].primitives[j]`).
pub(super) fn read(
    primitive: &gltf::Primitive,
    key: &str,
    buffers: &[std::borrow::Cow<[u8]>],
) -> Result<Read, GltfError> {
    let mode = primitive.mode();
    if matches!(
        mode,
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
    ) {
        return Ok(Read::Skipped(format!(
            "{key}: a primitive of {mode:?} is skipped (toonbox draws triangles)"
        )));
    }
    let mut vertex_count = None;
    for (semantic, accessor) in primitive.attributes() {
        let name = semantic.to_string();
        let path = format!("{key}.attributes.{name}");
        match semantic {
            gltf::Semantic::Positions | gltf::Semantic::Normals => check_type(
                &accessor,
                &path,
                &[Dimensions::Vec3],
                &[DataType::F32],
                "VEC3 of FLOAT",
            )?,
            gltf::Semantic::Tangents => check_type(
                &accessor,
                &path,
                &[Dimensions::Vec4],
                &[DataType::F32],
                "VEC4 of FLOAT",
            )?,
            gltf::Semantic::TexCoords(0) => check_type(
                &accessor,
                &path,
                &[Dimensions::Vec2],
                &[DataType::F32, DataType::U8, DataType::U16],
                "VEC2 of FLOAT or normalized UNSIGNED_BYTE/SHORT",
            )?,
            gltf::Semantic::Colors(0) => check_type(
                &accessor,
                &path,
                &[Dimensions::Vec3, Dimensions::Vec4],
                &[DataType::F32, DataType::U8, DataType::U16],
                "VEC3/VEC4 of FLOAT or normalized UNSIGNED_BYTE/SHORT",
            )?,
            _ => continue,
        }
        match vertex_count {
            None => vertex_count = Some(accessor.count()),
            Some(n) if n != accessor.count() => {
                return Err(GltfError::at(
                    path,
                    format!(
                        "{} elements, but the primitive's other attributes have {n}",
                        accessor.count()
                    ),
                ));
            }
            Some(_) => {}
        }
    }
    if let Some(indices) = primitive.indices() {
        check_type(
            &indices,
            &format!("{key}.indices"),
            &[Dimensions::Scalar],
            &[DataType::U8, DataType::U16, DataType::U32],
            "SCALAR of UNSIGNED_BYTE/SHORT/INT",
        )?;
    }

    let reader = primitive.reader(|b| buffers.get(b.index()).map(|b| &**b));
    let missing = |what: &str| GltfError::at(format!("{key}.attributes"), format!("no {what}"));
    let positions: Vec<[f32; 3]> = reader
        .read_positions()
        .ok_or_else(|| missing("POSITION (a primitive needs positions)"))?
        .collect();
    let in_range = |c: &f32| c.is_finite() && c.abs() <= crate::numbers::MAX_COORD;
    if let Some(bad) = positions.iter().position(|p| !p.iter().all(in_range)) {
        return Err(GltfError::at(
            format!("{key}.attributes.POSITION"),
            format!(
                "vertex {bad} is {:?}: expected finite coordinates within ±{}",
                positions[bad],
                crate::numbers::MAX_COORD
            ),
        ));
    }
    let n = positions.len();
    let normals: Option<Vec<[f32; 3]>> = reader.read_normals().map(Iterator::collect);
    let uvs: Option<Vec<[f32; 2]>> = reader.read_tex_coords(0).map(|t| t.into_f32().collect());
    let colors: Option<Vec<[f32; 3]>> = reader.read_colors(0).map(|c| c.into_rgb_f32().collect());
    let tangents: Option<Vec<[f32; 4]>> = reader.read_tangents().map(Iterator::collect);
    let lengths_ok = [
        normals.as_ref().map(Vec::len),
        uvs.as_ref().map(Vec::len),
        colors.as_ref().map(Vec::len),
        tangents.as_ref().map(Vec::len),
    ]
    .into_iter()
    .flatten()
    .all(|len| len == n);
    if !lengths_ok {
        return Err(GltfError::at(
            format!("{key}.attributes"),
            "the attributes could not all be read for every vertex",
        ));
    }

    let order: Vec<u32> = match reader.read_indices() {
        Some(indices) => indices.into_u32().collect(),
        None => (0..n as u32).collect(),
    };
    if let Some(bad) = order.iter().find(|&&i| i as usize >= n) {
        return Err(GltfError::at(
            format!("{key}.indices"),
            format!("index {bad} is past the primitive's {n} vertices"),
        ));
    }
    let mut notes = Vec::new();
    let triangles: Vec<[u32; 3]> = match mode {
        Mode::TriangleStrip => (0..order.len().saturating_sub(2))
            .map(|i| {
                let (a, b, c) = (order[i], order[i + 1], order[i + 2]);
                if i % 2 == 0 { [a, b, c] } else { [b, a, c] }
            })
            .collect(),
        Mode::TriangleFan => (1..order.len().saturating_sub(1))
            .map(|i| [order[0], order[i], order[i + 1]])
            .collect(),
        _ => {
            if !order.len().is_multiple_of(3) {
                notes.push(format!(
                    "{key}: {} indices are not a whole number of triangles; the last {} are dropped",
                    order.len(),
                    order.len() % 3
                ));
            }
            order.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()
        }
    };
    if triangles.is_empty() {
        return Ok(Read::Skipped(format!(
            "{key}: the primitive has no triangles"
        )));
    }

    let vertex = |i: u32, face_normal: [f32; 3]| {
        let i = i as usize;
        let normal = normals.as_ref().map_or(face_normal, |ns| {
            let v = glam::Vec3::from(ns[i]);
            v.try_normalize()
                .unwrap_or(glam::Vec3::from(face_normal))
                .into()
        });
        MeshVertex {
            position: positions[i],
            normal,
            uv: uvs.as_ref().map_or([0.0; 2], |u| u[i]),
            tangent: tangents.as_ref().map_or([1.0, 0.0, 0.0, 1.0], |t| t[i]),
        }
    };
    // MikkTSpace tangents, when the file has none, are made only for the meshes a normal map needs
    // them for (`GltfModel::mesh_for`): on a million triangles they cost seconds.
    let has_tangents = tangents.is_some();
    let tangents_wanted = uvs.is_some() && tangents.is_none();
    if normals.is_some() {
        // Already indexed and complete: no welding needed.
        let mut mesh = MeshData {
            has_tangents,
            vertices: (0..n as u32).map(|i| vertex(i, [0.0, 1.0, 0.0])).collect(),
            indices: triangles.iter().flatten().copied().collect(),
            colors: colors.clone().unwrap_or_default(),
            albedo_colors: colors.is_some(),
            ..Default::default()
        };
        (mesh.min, mesh.max) = bounds(&positions);
        return Ok(Read::Mesh(mesh, tangents_wanted, notes));
    }
    // No normals: flat ones, per face (so the corners are split, then welded again).
    let mut flat = Vec::with_capacity(triangles.len() * 3);
    let mut flat_colors = Vec::new();
    for t in &triangles {
        let [a, b, c] = t.map(|i| glam::Vec3::from(positions[i as usize]));
        let face = (b - a)
            .cross(c - a)
            .try_normalize()
            .unwrap_or(glam::Vec3::Y);
        for &i in t {
            flat.push(vertex(i, face.into()));
            if let Some(cs) = &colors {
                flat_colors.push(cs[i as usize]);
            }
        }
    }
    let mut mesh = weld(flat, &flat_colors, has_tangents);
    mesh.albedo_colors = colors.is_some();
    Ok(Read::Mesh(mesh, tangents_wanted, notes))
}

/// `mesh` with MikkTSpace tangents (computed on its unwelded triangles, then welded again, as
/// OBJ's are).
pub(super) fn with_tangents(mesh: &MeshData) -> MeshData {
    let flat_colors = mesh.colors.len() == mesh.vertices.len();
    let mut flat = Vec::with_capacity(mesh.indices.len());
    let mut colors = Vec::new();
    for &i in &mesh.indices {
        flat.push(mesh.vertices[i as usize]);
        if flat_colors {
            colors.push(mesh.colors[i as usize]);
        }
    }
    crate::scene::tangents::generate(&mut flat);
    let mut out = weld(flat, &colors, true);
    out.albedo_colors = mesh.albedo_colors;
    out
}

fn bounds(positions: &[[f32; 3]]) -> (glam::Vec3, glam::Vec3) {
    positions.iter().fold(
        (glam::Vec3::splat(f32::MAX), glam::Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min((*p).into()), hi.max((*p).into())),
    )
}
