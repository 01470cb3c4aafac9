//! Reading OBJ files: tobj does the parsing and triangulation (fan, so quads and n-gons work).
//! Before it, a line scan rejects what tobj would silently accept or report without a position:
//! NaN/inf coordinates and out-of-range face indices, each named with its line. After it the
//! geometry is finished by `mesh` (degenerate triangles dropped, normals, tangents, welding).
//! Also the MTL libraries' materials, and a mesh written back as OBJ text.

use std::fmt::Write as _;
use std::io::BufReader;

use glam::Vec3;

use super::mesh::{
    Corner, MeshData, MeshError, MeshOptions, MeshVertex, degenerate, smooth_normals, weld,
};
use crate::numbers::MAX_COORD;

/// A loaded OBJ: the mesh, the first material's diffuse colour if an MTL gave one, the MTL's
/// materials and which triangles use each, and warnings.
#[derive(Debug, Clone, Default)]
pub struct LoadedObj {
    pub mesh: MeshData,
    pub diffuse: Option<[f32; 3]>,
    /// The MTL library's materials, in its order.
    pub materials: Vec<ObjMaterial>,
    /// Per triangle of `mesh`, the index of its material (`usemtl`) in `materials`, if any.
    pub triangle_materials: Vec<Option<usize>>,
    pub warnings: Vec<String>,
}

/// One material of an OBJ's MTL library: what toonbox takes from it.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjMaterial {
    pub name: String,
    /// `Kd`
    pub diffuse: Option<[f32; 3]>,
    /// `map_Kd`, relative to the OBJ's folder (the file writes it relative to the MTL's).
    pub diffuse_texture: Option<String>,
}

/// Loads OBJ text. `read_mtl` returns an MTL library's text by the name the file gives, or an error.
pub fn load_obj(
    text: &str,
    path: &str,
    options: MeshOptions,
    read_mtl: impl Fn(&str) -> Result<String, String>,
) -> Result<LoadedObj, MeshError> {
    scan_lines(text, path)?;
    let mut loaded = LoadedObj::default();
    let models = parse_with_materials(text, path, read_mtl, &mut loaded)?;
    finish_mesh(&models, path, options, loaded)
}

/// An OBJ's materials (its MTL libraries, read as `load_obj` reads them, with their warnings), its
/// geometry not parsed: what copying a model or naming its colour needs.
pub fn obj_materials(
    text: &str,
    path: &str,
    read_mtl: impl Fn(&str) -> Result<String, String>,
) -> Result<LoadedObj, MeshError> {
    let libraries: String = (text.lines())
        .filter(|l| l.trim_start().starts_with("mtllib"))
        .map(|l| format!("{l}\n"))
        .collect();
    let mut loaded = LoadedObj::default();
    parse_with_materials(&libraries, path, read_mtl, &mut loaded)?;
    Ok(loaded)
}

/// tobj's parse of `text`, its MTL libraries read through `read_mtl` into `loaded`'s materials
/// (and what went wrong with them into its warnings).
fn parse_with_materials(
    text: &str,
    path: &str,
    read_mtl: impl Fn(&str) -> Result<String, String>,
    loaded: &mut LoadedObj,
) -> Result<Vec<tobj::Model>, MeshError> {
    let load_options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let mtl_errors = std::cell::RefCell::new(Vec::new());
    let mtl_warnings = std::cell::RefCell::new(Vec::new());
    let refused_kd = std::cell::RefCell::new(std::collections::HashSet::new());
    // The library's folder: its `map_Kd` paths are relative to it.
    let mtl_dir = std::cell::RefCell::new(String::new());
    let (models, materials) =
        tobj::load_obj_buf(&mut BufReader::new(text.as_bytes()), &load_options, |p| {
            let name = p.to_string_lossy().to_string();
            if let Some(dir) = std::path::Path::new(&name).parent() {
                *mtl_dir.borrow_mut() = dir.to_string_lossy().to_string();
            }
            match read_mtl(&name) {
                Ok(mtl) => {
                    let checked = check_mtl(&name, &mtl);
                    mtl_warnings.borrow_mut().extend(checked.warnings);
                    refused_kd.borrow_mut().extend(checked.refused_kd);
                    tobj::load_mtl_buf(&mut BufReader::new(mtl.as_bytes()))
                }
                Err(why) => {
                    mtl_errors.borrow_mut().push(format!("{name}: {why}"));
                    Err(tobj::LoadError::OpenFileFailed)
                }
            }
        })
        .map_err(|e| MeshError::File {
            path: path.into(),
            message: format!("not a valid OBJ file: {e}"),
        })?;

    for e in mtl_errors.into_inner() {
        loaded.warnings.push(format!(
            "{path}: material library {e}; using the default material"
        ));
    }
    loaded.warnings.extend(mtl_warnings.into_inner());
    let refused_kd = refused_kd.into_inner();
    match materials {
        Ok(mats) => {
            let diffuse = |m: &tobj::Material| m.diffuse.filter(|_| !refused_kd.contains(&m.name));
            loaded.diffuse = mats.first().and_then(diffuse);
            let names: std::collections::HashSet<&str> =
                mats.iter().map(|m| m.name.as_str()).collect();
            loaded.warnings.extend(unknown_usemtl(text, path, &names));
            loaded.materials = (mats.iter())
                .map(|m| ObjMaterial {
                    name: m.name.clone(),
                    diffuse: diffuse(m),
                    diffuse_texture: (m.diffuse_texture.as_deref())
                        .map(str::trim)
                        .filter(|t| !t.is_empty())
                        .map(|t| match mtl_dir.borrow().as_str() {
                            "" => t.to_string(),
                            dir => format!("{dir}/{t}"),
                        }),
                })
                .collect();
        }
        Err(e)
            if text.lines().any(|l| l.trim_start().starts_with("mtllib"))
                && loaded.warnings.is_empty() =>
        {
            loaded.warnings.push(format!(
                "{path}: broken material library ({e}); using the default material"
            ))
        }
        Err(_) => {}
    }
    Ok(models)
}

/// What [`check_mtl`] found in one material library.
struct CheckedMtl {
    warnings: Vec<String>,
    /// Materials whose `Kd` was refused: they keep the default colour.
    refused_kd: Vec<String>,
}

/// Checks an MTL library's `Kd` colours as a scene's colours are checked (finite, within
/// 0..=`MAX_COLOR`): each bad one is a warning with its line, and its material keeps the
/// default colour (tobj would pass NaN or −5 on to the shader).
fn check_mtl(library: &str, text: &str) -> CheckedMtl {
    let mut checked = CheckedMtl {
        warnings: Vec::new(),
        refused_kd: Vec::new(),
    };
    let mut material = String::new();
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            // Names as tobj reads them: the rest of the line, trimmed.
            Some("newmtl") => material = line.trim_start()[6..].trim().to_string(),
            Some("Kd") => {
                let values: Vec<&str> = words.collect();
                let good = values.len() == 3
                    && (values.iter()).all(|v| {
                        v.parse::<f32>().is_ok_and(|x| {
                            x.is_finite() && (0.0..=crate::numbers::MAX_COLOR).contains(&x)
                        })
                    });
                if !good {
                    checked.warnings.push(format!(
                        "{}:{}: `Kd {}` of material `{}`: expected three finite numbers in 0..{}; the material keeps the default colour",
                        crate::text::shown(library),
                        i + 1,
                        crate::text::shown(&values.join(" ")),
                        crate::text::shown(&material),
                        crate::numbers::MAX_COLOR
                    ));
                    checked.refused_kd.push(material.clone());
                }
            }
            _ => {}
        }
    }
    checked
}

/// A warning for each `usemtl` line of the OBJ naming a material its libraries lack.
fn unknown_usemtl(text: &str, path: &str, names: &std::collections::HashSet<&str>) -> Vec<String> {
    let mut warnings = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.split_whitespace().next() == Some("usemtl") {
            let name = line.split_once(' ').unwrap_or_default().1.trim();
            if !name.is_empty() && !names.contains(name) {
                warnings.push(format!(
                    "{}:{}: `usemtl {}`: no material of that name in the material library; its faces use the default material",
                    crate::text::shown(path),
                    i + 1,
                    crate::text::shown(name)
                ));
            }
        }
    }
    warnings
}

/// The mesh of tobj's `models`: triangles, normals, tangents, colours, welded.
fn finish_mesh(
    models: &[tobj::Model],
    path: &str,
    options: MeshOptions,
    mut loaded: LoadedObj,
) -> Result<LoadedObj, MeshError> {
    let corners = collect_corners(models);
    if corners.is_empty() {
        return Err(MeshError::File {
            path: path.into(),
            message: "no faces: expected at least one `f` line with three vertices".into(),
        });
    }
    let has_normals = corners.iter().all(|c| c.normal.is_some());
    let has_uvs = corners.iter().all(|c| c.uv.is_some());
    let has_colors = corners.iter().all(|c| c.color.is_some());
    let mut triangles: Vec<[Corner; 3]> = corners
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .filter(|t| !degenerate(t))
        .collect();
    let dropped = corners.len() / 3 - triangles.len();
    if dropped > 0 {
        loaded
            .warnings
            .push(format!("{path}: dropped {dropped} degenerate face(s)"));
    }
    if triangles.is_empty() {
        return Err(MeshError::File {
            path: path.into(),
            message: "every face is degenerate (zero area)".into(),
        });
    }
    if !has_normals {
        smooth_normals(&mut triangles, options.crease_angle_deg);
    }
    let colors: Vec<[f32; 3]> = match has_colors {
        true => (triangles.iter().flatten())
            .map(|c| c.color.unwrap_or([1.0; 3]))
            .collect(),
        false => Vec::new(),
    };
    let mut flat: Vec<MeshVertex> = triangles
        .iter()
        .flatten()
        .map(|c| MeshVertex {
            position: c.position.to_array(),
            normal: c.normal.unwrap_or(Vec3::Y).normalize_or(Vec3::Y).to_array(),
            uv: c.uv.unwrap_or([0.0, 0.0]),
            tangent: [1.0, 0.0, 0.0, 1.0],
        })
        .collect();
    let has_tangents = has_uvs && options.tangents;
    if has_tangents {
        super::tangents::generate(&mut flat);
    } else if options.tangents {
        loaded.warnings.push(format!("{path}: no texture coordinates, so no tangent space: normal mapping is off for this mesh"));
    }
    let count = loaded.materials.len();
    loaded.triangle_materials = (triangles.iter())
        .map(|t| t[0].material.filter(|&m| m < count))
        .collect();
    loaded.mesh = weld(flat, &colors, has_tangents);
    Ok(loaded)
}

fn collect_corners(models: &[tobj::Model]) -> Vec<Corner> {
    let mut out = Vec::new();
    for model in models {
        let m = &model.mesh;
        let get3 = |v: &[f32], i: u32| Vec3::from_slice(&v[3 * i as usize..3 * i as usize + 3]);
        // tobj keeps a colour per position when `v` lines have one (the line scan refused files
        // where only some do; the length check keeps indexing in range whatever tobj returns).
        let colored = !m.vertex_color.is_empty() && m.vertex_color.len() == m.positions.len();
        for (k, &i) in m.indices.iter().enumerate() {
            out.push(Corner {
                material: m.material_id,
                color: colored.then(|| get3(&m.vertex_color, i).to_array()),
                position: get3(&m.positions, i),
                normal: m
                    .normal_indices
                    .get(k)
                    .filter(|_| !m.normals.is_empty())
                    .map(|&n| get3(&m.normals, n)),
                uv: m
                    .texcoord_indices
                    .get(k)
                    .filter(|_| !m.texcoords.is_empty())
                    .map(|&t| {
                        let t = 2 * t as usize;
                        // OBJ's v runs up; textures' rows run down.
                        [m.texcoords[t], 1.0 - m.texcoords[t + 1]]
                    }),
            });
        }
    }
    out
}

/// The most corners one `f` line may have (real polygons have a handful; a 10 MB face line would
/// otherwise be triangulated into millions of slivers).
pub const MAX_FACE_CORNERS: usize = 65_536;

/// Rejects non-finite coordinates and out-of-range face indices, naming the line.
fn scan_lines(text: &str, path: &str) -> Result<(), MeshError> {
    let at = |line: usize, message: String| MeshError::AtLine {
        path: path.into(),
        line,
        message,
    };
    let (mut nv, mut nt, mut nn) = (0i64, 0i64, 0i64);
    // The first `v` line, and whether it has a colour.
    let mut first_v: Option<(usize, bool)> = None;
    let mut faces = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let mut words = line.split_whitespace();
        match words.next() {
            Some(kind @ ("v" | "vt" | "vn")) => {
                let numbers = words.clone().count();
                if kind == "v" {
                    // Vertex colours (`v x y z r g b`) on every `v` line or none: tobj cannot
                    // index colours that only some vertices have.
                    let coloured = numbers >= 6;
                    match first_v {
                        None => first_v = Some((line_no, coloured)),
                        Some((first, with)) if with != coloured => {
                            let (has, lacks) = if coloured {
                                (line_no, first)
                            } else {
                                (first, line_no)
                            };
                            return Err(at(
                                line_no,
                                format!(
                                    "line {has}'s vertex has a colour (r g b after x y z) and line {lacks}'s has none: give every `v` line a colour, or none"
                                ),
                            ));
                        }
                        Some(_) => {}
                    }
                }
                for w in words {
                    match w.parse::<f32>() {
                        Ok(x) if !x.is_finite() => {
                            return Err(at(
                                line_no,
                                format!("coordinate `{w}` is not a finite number"),
                            ));
                        }
                        Ok(x) if x.abs() > MAX_COORD => {
                            return Err(at(
                                line_no,
                                format!(
                                    "coordinate `{w}` is out of range: expected a number within ±{MAX_COORD:e}"
                                ),
                            ));
                        }
                        Ok(_) => {}
                        Err(_) => {
                            return Err(at(line_no, format!("expected a number, found `{w}`")));
                        }
                    }
                }
                match kind {
                    "v" => nv += 1,
                    "vt" => nt += 1,
                    _ => nn += 1,
                }
            }
            Some("f") => faces.push((line_no, line.to_string(), nv, nt, nn)),
            _ => {}
        }
    }
    let totals = [nv, nt, nn];
    for (line_no, line, sv, st, sn) in faces {
        let corners = line.split_whitespace().count().saturating_sub(1);
        if corners > MAX_FACE_CORNERS {
            return Err(at(
                line_no,
                format!(
                    "a face with {corners} corners; toonbox reads faces of at most {MAX_FACE_CORNERS} (split it into smaller polygons)"
                ),
            ));
        }
        let seen = [sv, st, sn];
        for corner in line.split_whitespace().skip(1) {
            for (slot, part) in corner.split('/').enumerate().take(3) {
                if part.is_empty() {
                    continue;
                }
                let what = ["vertex", "texture coordinate", "normal"][slot];
                let whats = ["vertices", "texture coordinates", "normals"][slot];
                let Ok(idx) = part.parse::<i64>() else {
                    return Err(at(
                        line_no,
                        format!("expected a {what} index, found `{part}`"),
                    ));
                };
                // Negative indices count back from the last element defined so far.
                let resolved = if idx < 0 { seen[slot] + idx + 1 } else { idx };
                if resolved < 1 || resolved > totals[slot] {
                    return Err(at(
                        line_no,
                        format!(
                            "{what} index {idx} is out of range (the file has {} {whats})",
                            totals[slot]
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The mesh as OBJ text: positions, UVs (OBJ's v runs up: flipped from the mesh's rows-down v),
/// normals and faces.
pub fn to_obj_text(mesh: &MeshData) -> String {
    let mut out = String::with_capacity(mesh.vertices.len() * 96 + mesh.indices.len() * 12);
    for v in &mesh.vertices {
        let [x, y, z] = v.position;
        let _ = writeln!(out, "v {x} {y} {z}");
    }
    for v in &mesh.vertices {
        let _ = writeln!(out, "vt {} {}", v.uv[0], 1.0 - v.uv[1]);
    }
    for v in &mesh.vertices {
        let [x, y, z] = v.normal;
        let _ = writeln!(out, "vn {x} {y} {z}");
    }
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0] + 1, t[1] + 1, t[2] + 1];
        let _ = writeln!(out, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}");
    }
    out
}
