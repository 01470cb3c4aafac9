//! OBJ loading: every shared model, quads, missing MTL, bad indices, NaN, empty files, degenerate
//! faces, computed normals with crease splitting, and MikkTSpace tangents.

use std::path::PathBuf;

use glam::Vec3;
use toonbox::scene::mesh::{MeshData, MeshError, MeshOptions, uv_sphere};
use toonbox::scene::obj::{LoadedObj, load_obj};

fn load(text: &str) -> Result<LoadedObj, MeshError> {
    load_obj(text, "test.obj", MeshOptions::default(), |name| {
        Err(format!("{name} not found"))
    })
}

fn shared(name: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/models")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn assert_well_formed(name: &str, mesh: &MeshData) {
    assert!(!mesh.indices.is_empty(), "{name}: no triangles");
    assert_eq!(mesh.indices.len() % 3, 0);
    assert!(
        mesh.indices
            .iter()
            .all(|&i| (i as usize) < mesh.vertices.len()),
        "{name}: index out of range"
    );
    for v in &mesh.vertices {
        let n = Vec3::from(v.normal);
        assert!(
            (n.length() - 1.0).abs() < 1e-3,
            "{name}: normal {n} is not unit length"
        );
        assert!(v.position.iter().all(|x| x.is_finite()));
    }
    assert!(mesh.min.cmple(mesh.max).all());
}

#[test]
fn every_shared_model_loads() {
    // (file, faces in the file, has UVs)
    for (file, faces, uvs) in [
        ("suzanne.obj", 500, false),
        ("teapot.obj", 6320, false),
        ("spot.obj", 5856, true),
        ("cow.obj", 5804, false),
        ("fandisk.obj", 12946, false),
    ] {
        let loaded = load(&shared(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        let mesh = &loaded.mesh;
        assert_well_formed(file, mesh);
        let triangles = mesh.indices.len() / 3;
        // Suzanne's 468 quads become two triangles each.
        let expected = if file == "suzanne.obj" {
            468 * 2 + 32
        } else {
            faces
        };
        assert!(
            triangles <= expected && triangles + 8 >= expected,
            "{file}: {triangles} triangles, expected about {expected}"
        );
        assert_eq!(mesh.has_tangents, uvs, "{file}");
        if !uvs {
            assert!(
                loaded
                    .warnings
                    .iter()
                    .any(|w| w.contains("normal mapping is off")),
                "{file}: {:?}",
                loaded.warnings
            );
        }
    }
}

#[test]
fn quads_and_ngons_are_triangulated() {
    let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    assert_eq!(load(quad).unwrap().mesh.indices.len(), 6);
    let pentagon = "v 0 0 0\nv 1 0 0\nv 1.5 1 0\nv 0.5 1.5 0\nv -0.5 1 0\nf 1 2 3 4 5\n";
    assert_eq!(load(pentagon).unwrap().mesh.indices.len(), 9);
}

#[test]
fn missing_or_broken_mtl_warns_and_uses_the_default_material() {
    let text = "mtllib nowhere.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let loaded = load(text).expect("loads without its MTL");
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("nowhere.mtl") && w.contains("default material")),
        "{:?}",
        loaded.warnings
    );
    assert_eq!(loaded.diffuse, None);
    let with_mtl = load_obj(text, "t.obj", MeshOptions::default(), |_| {
        Ok("newmtl red\nKd 1 0 0\n".into())
    })
    .unwrap();
    assert_eq!(with_mtl.diffuse, Some([1.0, 0.0, 0.0]));
}

#[test]
fn out_of_range_indices_name_the_line() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n# comment\nf 1 2 3\nf 1 2 7\n";
    let err = load(text).unwrap_err();
    assert!(matches!(&err, MeshError::AtLine { line: 6, .. }), "{err}");
    assert!(
        err.to_string().contains("test.obj:6") && err.to_string().contains("out of range"),
        "{err}"
    );
    let negative = "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n";
    assert!(matches!(
        load(negative).unwrap_err(),
        MeshError::AtLine { line: 3, .. }
    ));
    let bad_uv = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n";
    let err = load(bad_uv).unwrap_err();
    assert!(
        err.to_string().contains("texture coordinate index 2"),
        "{err}"
    );
}

#[test]
fn nan_and_infinite_coordinates_name_the_line() {
    for bad in ["nan", "inf", "-inf", "NaN"] {
        let text = format!("v 0 0 0\nv 1 {bad} 0\nv 0 1 0\nf 1 2 3\n");
        let err = load(&text).unwrap_err();
        assert!(
            matches!(&err, MeshError::AtLine { line: 2, .. }),
            "{bad}: {err}"
        );
        assert!(err.to_string().contains("not a finite number"), "{err}");
    }
}

#[test]
fn empty_and_faceless_files_are_rejected() {
    for text in ["", "# nothing\n", "v 0 0 0\nv 1 0 0\n"] {
        let err = load(text).unwrap_err();
        assert!(err.to_string().contains("no faces"), "{err}");
    }
}

#[test]
fn degenerate_faces_are_dropped_with_a_warning() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\nf 1 1 2\n";
    let loaded = load(text).unwrap();
    assert_eq!(loaded.mesh.indices.len(), 3);
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("dropped 2 degenerate")),
        "{:?}",
        loaded.warnings
    );
    let all_degenerate = "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n";
    assert!(
        load(all_degenerate)
            .unwrap_err()
            .to_string()
            .contains("degenerate")
    );
}

const CUBE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
    f 5 6 7 8\nf 2 1 4 3\nf 6 2 3 7\nf 1 5 8 4\nf 8 7 3 4\nf 1 2 6 5\n";

#[test]
fn computed_normals_split_at_creases_and_smooth_below_the_threshold() {
    // A cube's faces meet at 90°: with a 50° crease angle every corner gets its face's normal.
    let cube = load(CUBE).unwrap().mesh;
    assert_eq!(cube.vertices.len(), 24, "8 corners × 3 faces each");
    for v in &cube.vertices {
        let n = Vec3::from(v.normal);
        assert!(
            (n.abs().max_element() - 1.0).abs() < 1e-5,
            "cube normal {n} not axis-aligned"
        );
    }
    // With a 100° crease angle the corners are shared and the normals point diagonally.
    let smooth = load_obj(
        CUBE,
        "c.obj",
        MeshOptions {
            crease_angle_deg: 100.0,
            ..Default::default()
        },
        |_| Err(String::new()),
    )
    .unwrap()
    .mesh;
    assert_eq!(smooth.vertices.len(), 8);
    for v in &smooth.vertices {
        let n = Vec3::from(v.normal);
        let outward = (Vec3::from(v.position) - Vec3::splat(0.5)).normalize();
        assert!(
            n.dot(outward) > 0.99,
            "smoothed normal {n} should point along {outward}"
        );
    }
}

#[test]
fn normals_are_angle_weighted() {
    // A corner shared by one big-angle face and two thin slivers of another plane: angle weighting
    // keeps the big face's share the same however finely the other plane is split.
    let base = "v 0 0 0\nv 1 0 0\nv 0 0 -1\nv 0 1 0\nv 0 1 -0.5\nv 0 0 -1\n";
    let split = format!("{base}f 1 2 3\nf 1 4 5\nf 1 5 6\n");
    let whole = format!("{base}f 1 2 3\nf 1 4 6\n");
    let options = MeshOptions {
        crease_angle_deg: 120.0,
        ..Default::default()
    };
    let normal_at_origin = |text: &str| {
        let mesh = load_obj(text, "w.obj", options, |_| Err(String::new()))
            .unwrap()
            .mesh;
        let v = mesh
            .vertices
            .iter()
            .find(|v| Vec3::from(v.position) == Vec3::ZERO)
            .unwrap();
        Vec3::from(v.normal)
    };
    let (a, b) = (normal_at_origin(&split), normal_at_origin(&whole));
    assert!((a - b).length() < 1e-4, "split {a} vs whole {b}");
}

#[test]
fn file_normals_are_kept() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0.6 0.8\nf 1//1 2//1 3//1\n";
    let mesh = load(text).unwrap().mesh;
    assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.6, 0.8]));
}

#[test]
fn mikktspace_tangents_are_unit_orthogonal_and_follow_u() {
    let sphere = uv_sphere(1.0, 16, 32);
    assert!(sphere.has_tangents);
    for v in &sphere.vertices {
        let (n, t) = (Vec3::from(v.normal), Vec3::from_slice(&v.tangent[..3]));
        assert!((t.length() - 1.0).abs() < 1e-3, "tangent {t} not unit");
        assert!(n.dot(t).abs() < 1e-3, "tangent {t} not orthogonal to {n}");
        assert!(v.tangent[3].abs() == 1.0);
    }
    // A quad with u along +x: tangents point along +x.
    let quad =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n";
    let mesh = load(quad).unwrap().mesh;
    assert!(mesh.has_tangents);
    for v in &mesh.vertices {
        assert!(
            Vec3::from_slice(&v.tangent[..3]).dot(Vec3::X) > 0.99,
            "{:?}",
            v.tangent
        );
    }
}

#[test]
fn edge_adjacency_of_the_shared_models() {
    use toonbox::scene::edges::{EdgeMesh, NO_VERTEX};
    // (file, boundary edges at least, non-manifold edges at least). The teapot's 1,036 open edges
    // of the raw file are mostly seams between duplicated vertices: welded, 160 remain.
    for (file, boundary, non_manifold) in [
        ("teapot.obj", 100, 0),
        ("suzanne.obj", 1, 1),
        ("cow.obj", 0, 0),
        ("fandisk.obj", 0, 0),
    ] {
        let mesh = load(&shared(file)).unwrap().mesh;
        let e = EdgeMesh::build(&mesh);
        assert!(
            e.boundary_edges >= boundary,
            "{file}: {} boundary edges",
            e.boundary_edges
        );
        assert!(
            e.non_manifold_edges >= non_manifold,
            "{file}: {} non-manifold edges",
            e.non_manifold_edges
        );
        if boundary == 0 && non_manifold == 0 {
            assert_eq!(
                e.boundary_edges + e.non_manifold_edges,
                0,
                "{file} is closed"
            );
        }
        let n = e.positions.len() as u32;
        for edge in &e.edges {
            assert!(
                edge.v0 < n && edge.v1 < n && edge.opposite0 < n,
                "{file}: {edge:?}"
            );
            assert!(
                edge.opposite1 == NO_VERTEX || edge.opposite1 < n,
                "{file}: {edge:?}"
            );
        }
    }
}

#[test]
fn vertex_colours_are_kept_per_vertex_and_partial_ones_are_refused_with_their_lines() {
    let coloured =
        "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 1 1 0 0.5 0.5 0.5\nf 1 2 3\nf 2 4 3\n";
    let loaded = load(coloured).unwrap();
    let mesh = &loaded.mesh;
    assert_eq!(mesh.colors.len(), mesh.vertices.len());
    // Each vertex keeps its own line's colour.
    for (v, c) in mesh.vertices.iter().zip(&mesh.colors) {
        let expected = match v.position {
            [0.0, 0.0, _] => [1.0, 0.0, 0.0],
            [1.0, 0.0, _] => [0.0, 1.0, 0.0],
            [0.0, 1.0, _] => [0.0, 0.0, 1.0],
            _ => [0.5, 0.5, 0.5],
        };
        assert_eq!(*c, expected, "{v:?}");
    }
    assert!(
        loaded.warnings.iter().all(|w| !w.contains("colour")),
        "{:?}",
        loaded.warnings
    );
    // Only some `v` lines with a colour: refused, naming the lines.
    let partial = "v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let message = load(partial).unwrap_err().to_string();
    assert!(
        message.contains("test.obj:2:") && message.contains("line 1's vertex has a colour"),
        "{message}"
    );
    // Without colours: none.
    assert!(
        load("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
            .unwrap()
            .mesh
            .colors
            .is_empty()
    );
}
