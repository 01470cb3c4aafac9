//! `toonbox bench --load`: loading a ~1M-triangle model as GLB beside the same mesh as OBJ (a UV
//! sphere with positions, normals and UVs, no tangents), each read from disk through the project
//! as `--mesh` reads it. Both loaders make MikkTSpace tangents only for meshes a normal map needs
//! them for, so each file is timed both ways, and like is compared with like. Goals: GLB ≤ 1.5×
//! OBJ and under 1 s.

use std::fmt::Write;
use std::time::{Duration, Instant};

use crate::error::HostError;
use crate::project::Project;
use crate::scene::assets;
use crate::scene::mesh::{MeshData, uv_sphere};
use crate::scene::obj::to_obj_text;

/// The mesh as a GLB: one buffer of positions, normals, UVs and u32 indices.
fn glb_bytes(mesh: &MeshData) -> Vec<u8> {
    let n = mesh.vertices.len();
    let mut bin: Vec<u8> = Vec::new();
    for v in &mesh.vertices {
        bin.extend(v.position.iter().flat_map(|f| f.to_le_bytes()));
    }
    for v in &mesh.vertices {
        bin.extend(v.normal.iter().flat_map(|f| f.to_le_bytes()));
    }
    for v in &mesh.vertices {
        bin.extend(v.uv.iter().flat_map(|f| f.to_le_bytes()));
    }
    bin.extend(mesh.indices.iter().flat_map(|i| i.to_le_bytes()));
    let (p, uv, idx) = (n * 12, n * 8, mesh.indices.len() * 4);
    let json = serde_json::json!({
        "asset": { "version": "2.0", "generator": "toonbox bench --load" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{
            "attributes": { "POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2 }, "indices": 3
        }]}],
        "buffers": [{ "byteLength": bin.len() }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": p },
            { "buffer": 0, "byteOffset": p, "byteLength": p },
            { "buffer": 0, "byteOffset": 2 * p, "byteLength": uv },
            { "buffer": 0, "byteOffset": 2 * p + uv, "byteLength": idx },
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3",
              "min": mesh.min.to_array(), "max": mesh.max.to_array() },
            { "bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3" },
            { "bufferView": 2, "componentType": 5126, "count": n, "type": "VEC2" },
            { "bufferView": 3, "componentType": 5125, "count": mesh.indices.len(), "type": "SCALAR" },
        ],
    });
    crate::scene::gltf::glb(json.to_string().as_bytes(), Some(&bin))
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1000.0
}

pub fn run_load(runs: usize) -> Result<String, HostError> {
    let runs = runs.clamp(3, 15);
    let user = |e: String| HostError::User(e);
    // 708 × 708 rings and segments: about a million triangles.
    let mesh = uv_sphere(1.0, 708, 708);
    let triangles = mesh.indices.len() / 3;
    let dir = std::env::temp_dir().join(format!("toonbox-bench-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| user(format!("{}: {e}", dir.display())))?;
    let write = |name: &str, bytes: &[u8]| {
        crate::files::write_atomically(&dir.join(name), bytes).map_err(|e| user(e.to_string()))
    };
    write("sphere.obj", to_obj_text(&mesh).as_bytes())?;
    write("sphere.glb", &glb_bytes(&mesh))?;
    let size = |name: &str| std::fs::metadata(dir.join(name)).map_or(0, |m| m.len()) as f64 / 1e6;
    let (obj_mb, glb_mb) = (size("sphere.obj"), size("sphere.glb"));
    let project = Project::at(&dir);
    let (mut obj, mut glb) = (Vec::new(), Vec::new());
    let (mut obj_tangents, mut glb_tangents) = (Vec::new(), Vec::new());
    for _ in 0..runs {
        let t = Instant::now();
        let loaded =
            assets::load_mesh(&project, "sphere.obj", false).map_err(|d| user(d.message))?;
        obj.push(t.elapsed());
        let obj_triangles = loaded.mesh.indices.len() / 3;
        drop(loaded);
        let t = Instant::now();
        let loaded =
            assets::load_mesh(&project, "sphere.obj", true).map_err(|d| user(d.message))?;
        obj_tangents.push(t.elapsed());
        if !loaded.mesh.has_tangents {
            return Err(user("the OBJ's mesh got no tangents".into()));
        }
        drop(loaded);
        let t = Instant::now();
        let model = assets::load_model(&project, "sphere.glb").map_err(|d| user(d.message))?;
        glb.push(t.elapsed());
        let glb_triangles: usize = model.meshes.values().map(|m| m.indices.len() / 3).sum();
        // As a normal-mapped material uses it: with MikkTSpace tangents.
        let t = Instant::now();
        let model = assets::load_model(&project, "sphere.glb").map_err(|d| user(d.message))?;
        let with_tangents = model.mesh_for("meshes[0].primitives[0]", true);
        glb_tangents.push(t.elapsed());
        if with_tangents.is_none_or(|m| !m.has_tangents) {
            return Err(user("the GLB's mesh got no tangents".into()));
        }
        if glb_triangles != obj_triangles {
            return Err(user(format!(
                "the GLB loaded {glb_triangles} triangles, the OBJ {obj_triangles}"
            )));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    let stats = |mut s: Vec<Duration>| {
        s.sort();
        (
            ms(s[s.len() / 2]),
            ms(s[(s.len() * 95 / 100).min(s.len() - 1)]),
        )
    };
    let (obj50, obj95) = stats(obj);
    let (glb50, glb95) = stats(glb);
    let (obj_tan50, obj_tan95) = stats(obj_tangents);
    let (tan50, tan95) = stats(glb_tangents);
    let ratio = glb50 / obj50.max(1e-9);
    let ratio_tangents = tan50 / obj_tan50.max(1e-9);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "toonbox bench --load: a UV sphere of {triangles} triangles (positions, normals, UVs), {runs} loads each, release build"
    );
    let _ = writeln!(out, "| file | size MB | p50 ms | p95 ms |");
    let _ = writeln!(out, "|---|---:|---:|---:|");
    let _ = writeln!(
        out,
        "| sphere.obj | {obj_mb:.1} | {obj50:.1} | {obj95:.1} |"
    );
    let _ = writeln!(
        out,
        "| sphere.glb | {glb_mb:.1} | {glb50:.1} | {glb95:.1} |"
    );
    let _ = writeln!(
        out,
        "| sphere.obj, MikkTSpace tangents made (a normal-mapped material) | {obj_mb:.1} | {obj_tan50:.1} | {obj_tan95:.1} |"
    );
    let _ = writeln!(
        out,
        "| sphere.glb, MikkTSpace tangents made (a normal-mapped material) | {glb_mb:.1} | {tan50:.1} | {tan95:.1} |"
    );
    let verdict = |ok: bool| if ok { "met" } else { "MISSED" };
    let _ = writeln!(
        out,
        "  GLB load <= 1.5x OBJ: {ratio:.2}x, {} (with tangents made: {ratio_tangents:.2}x, {})",
        verdict(ratio <= 1.5),
        verdict(ratio_tangents <= 1.5)
    );
    let _ = writeln!(
        out,
        "  GLB load < 1 s: {glb50:.0} ms, {}",
        verdict(glb50 < 1000.0)
    );
    Ok(out)
}
