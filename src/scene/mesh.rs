//! OBJ meshes: loading with tobj, validation with line numbers, normals, tangents, bounds.
//!
//! tobj does the parsing and triangulation (fan, so quads and n-gons work). Before it, a line scan
//! rejects what tobj would silently accept or report without a position: NaN/inf coordinates and
//! out-of-range face indices, each named with its line. After it: degenerate triangles are dropped;
//! if the file has no normals, angle-weighted smooth normals are computed and split where the faces
//! around a vertex differ by more than the crease angle; if it has UVs and tangents are asked for
//! (a normal map will use them), MikkTSpace tangents (bevy_mikktspace) are generated, otherwise
//! normal mapping is off for the mesh (with a note when a normal map wanted it).
//! Finally identical corners are welded into an indexed vertex buffer.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::BufReader;

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use thiserror::Error;

use crate::numbers::MAX_COORD;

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
    // The library's folder: its `map_Kd` paths are relative to it.
    let mtl_dir = std::cell::RefCell::new(String::new());
    let (models, materials) =
        tobj::load_obj_buf(&mut BufReader::new(text.as_bytes()), &load_options, |p| {
            let name = p.to_string_lossy().to_string();
            if let Some(dir) = std::path::Path::new(&name).parent() {
                *mtl_dir.borrow_mut() = dir.to_string_lossy().to_string();
            }
            match read_mtl(&name) {
                Ok(mtl) => tobj::load_mtl_buf(&mut BufReader::new(mtl.as_bytes())),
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
    match materials {
        Ok(mats) => {
            loaded.diffuse = mats.first().and_then(|m| m.diffuse);
            loaded.materials = (mats.iter())
                .map(|m| ObjMaterial {
                    name: m.name.clone(),
                    diffuse: m.diffuse,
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

#[derive(Debug, Clone, Copy)]
struct Corner {
    /// The material (`usemtl`) of the face the corner belongs to.
    material: Option<usize>,
    position: Vec3,
    normal: Option<Vec3>,
    uv: Option<[f32; 2]>,
    color: Option<[f32; 3]>,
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

fn degenerate(t: &[Corner; 3]) -> bool {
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
fn smooth_normals(triangles: &mut [[Corner; 3]], crease_angle_deg: f32) {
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
