//! The numbers and counts a glTF file gives, held to the checks a scene file and an OBJ get:
//! the version (2.x only), every count against its cap before anything is allocated for it
//! (vertices, triangles, placed triangles), coordinates within ±`MAX_COORD`, cameras and lights
//! through `numbers::checked`. Each error names the JSON path and the value.

use gltf::mesh::Mode;

use super::{GltfError, MAX_TRIANGLES};
use crate::numbers::{MAX_COLOR, MAX_COORD, MAX_SCALAR, checked};

/// The most vertices (POSITION elements) of one model in all.
pub const MAX_VERTICES: usize = 16 << 20;
/// The most triangles the placed meshes draw in all (instances × their triangles).
pub const MAX_PLACED_TRIANGLES: usize = 64 << 20;

/// `asset.version` as a file states it, read without the rest of the document (so that a glTF
/// 1.0 file, whose layout the 2.0 parser refuses, is named by its version).
pub(super) fn stated_version(json: &[u8]) -> Option<String> {
    #[derive(serde::Deserialize)]
    struct Asset {
        version: Option<serde_json::Value>,
    }
    #[derive(serde::Deserialize)]
    struct Root {
        asset: Option<Asset>,
    }
    let root: Root = serde_json::from_slice(json).ok()?;
    match root.asset?.version? {
        serde_json::Value::String(s) => Some(s),
        other => Some(other.to_string()),
    }
}

/// Refuses any version but 2.x, naming it.
pub(super) fn check_version(version: &str) -> Result<(), GltfError> {
    match version.split('.').next() {
        Some("2") => Ok(()),
        _ => Err(GltfError::at(
            "asset.version",
            format!(
                "glTF {}: toonbox reads glTF 2.0 (convert older files, e.g. with the Khronos glTF \
                 converters)",
                crate::text::shown(version)
            ),
        )),
    }
}

/// The triangles `mode` makes of `n` corners.
fn triangles_of(mode: Mode, n: usize) -> usize {
    match mode {
        Mode::TriangleStrip | Mode::TriangleFan => n.saturating_sub(2),
        Mode::Triangles => n / 3,
        _ => 0,
    }
}

/// The triangles of each primitive by its counts alone (`meshes[i]` → per primitive), for the caps.
fn mesh_triangles(mesh: &gltf::Mesh) -> usize {
    (mesh.primitives())
        .map(|p| {
            let corners = match p.indices() {
                Some(indices) => indices.count(),
                None => p.get(&gltf::Semantic::Positions).map_or(0, |a| a.count()),
            };
            triangles_of(p.mode(), corners)
        })
        .sum()
}

/// Checks the model's vertex and triangle counts against the caps, from the accessors' counts,
/// before any vertex is read.
pub(super) fn check_counts(document: &gltf::Document) -> Result<(), GltfError> {
    let (mut vertices, mut triangles) = (0usize, 0usize);
    for mesh in document.meshes() {
        for primitive in mesh.primitives() {
            let path = format!("meshes[{}].primitives[{}]", mesh.index(), primitive.index());
            if let Some(positions) = primitive.get(&gltf::Semantic::Positions) {
                vertices = vertices.saturating_add(positions.count());
                if vertices > MAX_VERTICES {
                    return Err(GltfError::at(
                        format!("{path}.attributes.POSITION"),
                        format!(
                            "{} vertices bring the model past toonbox's cap of {MAX_VERTICES} vertices",
                            positions.count()
                        ),
                    ));
                }
            }
        }
        triangles = triangles.saturating_add(mesh_triangles(&mesh));
        if triangles > MAX_TRIANGLES {
            return Err(GltfError::at(
                format!("meshes[{}]", mesh.index()),
                format!("the model has over {MAX_TRIANGLES} triangles"),
            ));
        }
    }
    Ok(())
}

fn at(path: &str, what: &str, e: String) -> GltfError {
    GltfError::at(format!("{path}.{what}"), e)
}

/// A coordinate (a position, a translation): finite, within ±`MAX_COORD`.
pub(super) fn coordinate(path: &str, what: &str, x: f32) -> Result<f32, GltfError> {
    checked(x, -MAX_COORD, MAX_COORD, false, "a coordinate").map_err(|e| at(path, what, e))
}

/// A perspective camera's field of view (radians), near and far planes, checked: `yfov` in
/// (0, π), `znear` in (0, `MAX_COORD`], `zfar` (when given) above `znear`.
pub(super) fn perspective(
    path: &str,
    p: &gltf::camera::Perspective,
) -> Result<(f32, f32, Option<f32>), GltfError> {
    let path = format!("{path}.perspective");
    let yfov = checked(p.yfov(), 0.0, std::f32::consts::PI, true, "yfov (radians)")
        .map_err(|e| at(&path, "yfov", e))?;
    let near =
        checked(p.znear(), 0.0, MAX_COORD, true, "znear").map_err(|e| at(&path, "znear", e))?;
    let far = match p.zfar() {
        Some(far) => Some(
            checked(far, near, MAX_COORD * 10.0, true, "zfar (above znear)")
                .map_err(|e| at(&path, "zfar", e))?,
        ),
        None => None,
    };
    Ok((yfov, near, far))
}

/// A `KHR_lights_punctual` light's colour, intensity, range and cone angles, checked.
pub(super) fn light(path: &str, light: &gltf::khr_lights_punctual::Light) -> Result<(), GltfError> {
    for (c, x) in light.color().into_iter().enumerate() {
        checked(x, 0.0, MAX_COLOR, false, "a colour component")
            .map_err(|e| at(path, &format!("color[{c}]"), e))?;
    }
    checked(light.intensity(), 0.0, MAX_SCALAR, false, "intensity")
        .map_err(|e| at(path, "intensity", e))?;
    if let Some(range) = light.range() {
        checked(range, 0.0, MAX_COORD, true, "range").map_err(|e| at(path, "range", e))?;
    }
    if let gltf::khr_lights_punctual::Kind::Spot {
        inner_cone_angle,
        outer_cone_angle,
    } = light.kind()
    {
        let quarter = std::f32::consts::FRAC_PI_2;
        checked(
            outer_cone_angle,
            0.0,
            quarter,
            false,
            "outerConeAngle (radians)",
        )
        .map_err(|e| at(path, "spot.outerConeAngle", e))?;
        checked(
            inner_cone_angle,
            0.0,
            outer_cone_angle,
            false,
            "innerConeAngle (up to outerConeAngle)",
        )
        .map_err(|e| at(path, "spot.innerConeAngle", e))?;
    }
    Ok(())
}
