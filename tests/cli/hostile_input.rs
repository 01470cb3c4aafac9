//! toonbox under the hostile input of issue 27, one test per class: images decoded once under one
//! budget and memory decided before work, linear-time names, glTF held to the checks scenes get,
//! MTL values, terminal-safe messages, outputs by their extension, links at outputs, and no
//! silent fallbacks. Every case must end in an error or a warning naming the file and the value,
//! exit 1 where it refuses, within 10 s; the command-line cases run under a 2 GiB address-space
//! limit (`ulimit -v`), so one that needs more fails here.

use std::path::Path;
use std::process::Output;
use std::sync::Arc;
use std::time::{Duration, Instant};

use base64::Engine;
use serde_json::{Value, json};
use toonbox::document::{Document, SceneSource};
use toonbox::project::Project;
use toonbox::scene::{Scene, assets, gltf, obj};

use super::hostile::{LIMIT, run_within, scene_text, stderr, temp, toonbox};

const TEN_SECONDS: Duration = Duration::from_secs(10);
/// The issue's bound on what any of these cases may take: 2 GiB of address space (`ulimit -v`).
const TWO_GIB_IN_KIB: u64 = 2 << 20;

/// `toonbox render --size 64x48 ARGS` in `dir`, under the 2 GiB bound.
fn render(args: &[&str], dir: &Path) -> Output {
    limited(
        TWO_GIB_IN_KIB,
        &[&["render", "--size", "64x48"], args].concat(),
        dir,
    )
}

/// A one-triangle glTF: `positions` in a data-URI buffer, one node placing the mesh.
fn triangle(positions: [[f32; 3]; 3]) -> Value {
    let bytes: Vec<u8> = positions
        .iter()
        .flatten()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bytes)
    );
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "tri"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36, "uri": uri}],
    })
}

fn plain_triangle() -> Value {
    triangle([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
}

fn load(doc: &Value) -> Result<gltf::GltfModel, String> {
    let bytes = serde_json::to_vec(doc).unwrap();
    gltf::load(&bytes, &|name| Err(format!("{name}: not found"))).map_err(|e| e.to_string())
}

fn open_model(path: &Path) -> Document {
    Document::open(&SceneSource {
        mesh: Some(path.to_path_buf()),
        ..Default::default()
    })
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn has_escape(out: &Output) -> bool {
    out.stderr.contains(&0x1b) || out.stdout.contains(&0x1b)
}

/// `toonbox` under an address-space limit of `kib` KiB (as `ulimit -v` sets), in `dir`.
fn limited(kib: u64, args: &[&str], dir: &Path) -> Output {
    let exe = env!("CARGO_BIN_EXE_toonbox");
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    run_within(
        std::process::Command::new("sh")
            .current_dir(dir)
            .arg("-c")
            .arg(format!(
                "ulimit -v {kib} && exec '{exe}' {}",
                quoted.join(" ")
            )),
        LIMIT,
    )
}

// ---- 1. One decode per content, one budget per scene; memory decided before work ---------------

#[test]
fn images_are_decoded_once_per_content_and_frames_are_sized_before_work() {
    let dir = temp("decode-once");
    std::fs::create_dir_all(dir.join("assets/t")).unwrap();
    let png = image::RgbaImage::from_pixel(64, 64, image::Rgba([10, 200, 10, 255]));
    png.save(dir.join("assets/t/t.png")).unwrap();
    std::fs::write(
        dir.join("assets/t/copy.png"),
        std::fs::read(dir.join("assets/t/t.png")).unwrap(),
    )
    .unwrap();
    let spellings = [
        "assets/t/t.png",
        "./assets/t/t.png",
        "assets/../assets/t/t.png",
        "assets/t/./t.png",
        "assets//t/t.png",
        "assets/t/copy.png",
    ];
    let materials: Vec<String> = (spellings.iter().enumerate())
        .map(|(i, p)| format!(r#""m{i}": Material(albedo: Texture("{p}"), ramp: "flat")"#))
        .collect();
    let text = scene_text("Color((1.0, 1.0, 1.0))").replace(
        r#"{"m": Material(albedo: Color((1.0, 1.0, 1.0)), ka: 1.0, kd: 0.0, ramp: "flat")}"#,
        &format!("{{{}}}", materials.join(", ")),
    );
    let text = text.replace(r#"material: "m""#, r#"material: "m0""#);
    let scene = Scene::parse(&text, "decode.ron").unwrap();
    let loaded = assets::load(&scene, &Project::at(&dir));
    let first = &loaded.images[spellings[0]];
    for p in spellings {
        assert!(
            Arc::ptr_eq(first, &loaded.images[p]),
            "{p} was decoded again (24 spellings of an 8192² texture were 5.6 GB)"
        );
    }

    // A glTF whose images all name one PNG: one decode.
    let mut doc = plain_triangle();
    std::fs::copy(dir.join("assets/t/t.png"), dir.join("t.png")).unwrap();
    doc["images"] = json!((0..24).map(|_| json!({"uri": "t.png"})).collect::<Vec<_>>());
    doc["textures"] = json!((0..24).map(|i| json!({"source": i})).collect::<Vec<_>>());
    doc["materials"] = json!(
        (0..24)
            .map(|i| json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": i}}}))
            .collect::<Vec<_>>()
    );
    let bytes = serde_json::to_vec(&doc).unwrap();
    let t = std::fs::read(dir.join("t.png")).unwrap();
    let model = gltf::load(&bytes, &|_| Ok(t.clone())).unwrap();
    let decoded: Vec<&Arc<_>> = model.images.values().collect();
    assert_eq!(decoded.len(), 24);
    assert!(decoded.iter().all(|i| Arc::ptr_eq(i, decoded[0])));

    // A sparse accessor of 60 M zero vertices: refused from its count, before any allocation.
    let mut sparse = plain_triangle();
    sparse["accessors"][0] = json!({"componentType": 5126, "count": 60_000_000, "type": "VEC3",
        "min": [0.0, 0.0, 0.0], "max": [0.0, 0.0, 0.0],
        "sparse": {"count": 1, "indices": {"bufferView": 0, "componentType": 5125},
                   "values": {"bufferView": 0}}});
    let started = Instant::now();
    let e = load(&sparse).unwrap_err();
    assert!(e.contains("vertices") && e.contains("cap"), "{e}");
    assert!(started.elapsed() < TEN_SECONDS);

    // A scene whose objects place more triangles than the cap (objects × triangles).
    let mut placed = assets::SceneAssets::default();
    let big = toonbox::scene::mesh::MeshData {
        indices: vec![0; 3 << 20],
        ..Default::default()
    };
    placed.meshes.insert("big.obj".into(), big);
    let objects: Vec<String> = (0..65)
        .map(|i| format!(r#"Object(name: "o{i}", mesh: "big.obj", material: "m")"#))
        .collect();
    let many = scene_text("Color((1.0, 1.0, 1.0))").replace(
        r#"objects: [Object(name: "ball", mesh: "assets/meshes/sphere.obj", material: "m")]"#,
        &format!("objects: [{}]", objects.join(", ")),
    );
    let many = Scene::parse(&many, "many.ron").unwrap();
    let e = assets::check_placed("many.ron", &many, &placed).unwrap_err();
    assert!(
        e.contains("many.ron") && e.contains("68157440 triangles"),
        "{e}"
    );

    // Frames too large for the machine: refused with the estimate, before any GPU work.
    for args in [
        vec![
            "render",
            "--ssaa",
            "4",
            "--size",
            "4096x2304",
            "-o",
            "big.png",
        ],
        vec!["render", "--size", "16384x16384", "-o", "big.png"],
        vec!["inspect", "--size", "8192x8192", "--pixel", "1,1"],
    ] {
        let started = Instant::now();
        let out = limited(TWO_GIB_IN_KIB, &args, &dir);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        let err = stderr(&out);
        // The estimate, and the limit it was held against (so the 2 GiB bound is in force).
        assert!(
            err.contains("needs about") && err.contains("GiB") && err.contains("ulimit -v"),
            "{args:?}: {err}"
        );
        assert!(started.elapsed() < TEN_SECONDS, "{args:?}");
        assert!(!dir.join("big.png").exists());
    }
}

// ---- 2. Names made unique in linear time ----------------------------------------------------------

#[test]
fn names_are_made_unique_in_linear_time() {
    let dir = temp("names");
    let mut doc = plain_triangle();
    let meshes = 65_536;
    let cameras = 50_000;
    let mut nodes: Vec<Value> = (0..meshes)
        .map(|_| json!({"mesh": 0, "name": "n"}))
        .collect();
    nodes.extend((0..cameras).map(|_| json!({"camera": 0, "name": "c", "translation": [0, 0, 5]})));
    doc["scenes"][0]["nodes"] = json!((0..meshes + cameras).collect::<Vec<_>>());
    doc["nodes"] = json!(nodes);
    doc["cameras"] = json!([{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}]);
    doc["materials"] = json!(
        (0..cameras)
            .map(|_| json!({"name": "m"}))
            .collect::<Vec<_>>()
    );
    doc["meshes"][0]["primitives"][0]["material"] = json!(cameras - 1);
    let path = dir.join("many.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    let started = Instant::now();
    let opened = open_model(&path);
    let took = started.elapsed();
    let scene = opened.scene();
    let names: std::collections::HashSet<&str> =
        scene.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names.len(), meshes, "every object named apart");
    assert!(scene.objects.iter().any(|o| o.name == "n 65536"));
    assert!(
        scene
            .cameras
            .iter()
            .any(|c| c.name == format!("c {cameras}"))
    );
    assert!(scene.materials.contains_key(&format!("m {cameras}")));
    assert!(
        took < TEN_SECONDS,
        "{took:?} (quadratic names took minutes)"
    );
}

// ---- 3. glTF values through the checks a scene's get -----------------------------------------

#[test]
fn gltf_values_are_checked_as_a_scenes_are() {
    let refused: Vec<(&str, Value, &str)> = vec![
        (
            "a position of 1e38",
            triangle([[1e38, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
            "POSITION",
        ),
        (
            "a translation of 1e30",
            {
                let mut d = plain_triangle();
                d["nodes"][0]["translation"] = json!([1e30, 0.0, 0.0]);
                d
            },
            "nodes[0].translation",
        ),
        (
            "yfov 0",
            with_camera(json!({"yfov": 0.0, "znear": 0.1})),
            "cameras[0].perspective.yfov",
        ),
        (
            "yfov infinite",
            with_camera(json!({"yfov": 1e39, "znear": 0.1})),
            "cameras[0].perspective.yfov",
        ),
        (
            "znear 0",
            with_camera(json!({"yfov": 0.8, "znear": 0.0})),
            "cameras[0].perspective.znear",
        ),
        (
            "zfar below znear",
            with_camera(json!({"yfov": 0.8, "znear": 1.0, "zfar": 0.5})),
            "cameras[0].perspective.zfar",
        ),
        (
            "a light of intensity -50",
            with_light(json!({"type": "point", "intensity": -50.0})),
            "lights[0].intensity",
        ),
        (
            "a light of infinite intensity",
            with_light(json!({"type": "point", "intensity": 1e39})),
            "lights[0].intensity",
        ),
        (
            "a sparse index past the count",
            with_sparse(7, None),
            "sparse.indices",
        ),
        (
            "a sparse index view with a byteStride",
            with_sparse(1, Some(4)),
            "byteStride",
        ),
        (
            "glTF 1.0",
            {
                let mut d = plain_triangle();
                d["asset"]["version"] = json!("1.0");
                d["meshes"] = json!({"m": {}});
                d
            },
            "glTF 1.0",
        ),
    ];
    for (what, doc, expected) in refused {
        match load(&doc) {
            Ok(_) => panic!("{what}: accepted"),
            Err(e) => assert!(
                e.contains(expected),
                "{what}: {e:?} does not name {expected:?}"
            ),
        }
    }
    // `extras` of any JSON type, as the specification allows.
    for extras in [json!([1, 2]), json!(1), json!("text"), json!({"k": true})] {
        let mut d = plain_triangle();
        d["extras"] = extras.clone();
        d["nodes"][0]["extras"] = extras.clone();
        assert!(load(&d).is_ok(), "extras {extras}: {:?}", load(&d).err());
    }
    // No meshes: a warning, not an empty frame without a word.
    let mut none = plain_triangle();
    none["nodes"] = json!([{"name": "empty"}]);
    let warned = load(&none).unwrap().warnings.join("\n");
    assert!(warned.contains("no triangle mesh"), "{warned}");

    // A model whose name holds `#` loads its own mesh, not a unit cube.
    let dir = temp("hash-name");
    let path = dir.join("x#y.gltf");
    std::fs::write(&path, serde_json::to_vec(&plain_triangle()).unwrap()).unwrap();
    let opened = open_model(&path);
    let mesh = &opened.assets().meshes[&opened.scene().objects[0].mesh];
    assert_eq!(
        mesh.vertices.len(),
        3,
        "the triangle, not the cube's 24 vertices"
    );
}

fn with_camera(perspective: Value) -> Value {
    let mut d = plain_triangle();
    d["cameras"] = json!([{"type": "perspective", "perspective": perspective}]);
    d["nodes"] = json!([{"mesh": 0}, {"camera": 0}]);
    d["scenes"][0]["nodes"] = json!([0, 1]);
    d
}

fn with_light(light: Value) -> Value {
    let mut d = plain_triangle();
    d["extensionsUsed"] = json!(["KHR_lights_punctual"]);
    d["extensions"] = json!({"KHR_lights_punctual": {"lights": [light]}});
    d["nodes"] = json!([{"mesh": 0}, {"extensions": {"KHR_lights_punctual": {"light": 0}}}]);
    d["scenes"][0]["nodes"] = json!([0, 1]);
    d
}

/// The triangle's positions with one sparse substitution at `index` (its indices' view given a
/// `stride` when one is named).
fn with_sparse(index: u32, stride: Option<u32>) -> Value {
    let mut d = plain_triangle();
    let extra: Vec<u8> = (index.to_le_bytes().into_iter()).chain([0u8; 12]).collect();
    let mut bytes: Vec<u8> = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        .iter()
        .flatten()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    bytes.extend(extra);
    d["buffers"][0] = json!({"byteLength": bytes.len(), "uri": format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bytes)
    )});
    let mut indices = json!({"buffer": 0, "byteOffset": 36, "byteLength": 4});
    if let Some(s) = stride {
        indices["byteStride"] = json!(s);
    }
    d["bufferViews"] = json!([
        {"buffer": 0, "byteLength": 36},
        indices,
        {"buffer": 0, "byteOffset": 40, "byteLength": 12},
    ]);
    d["accessors"][0]["sparse"] = json!({"count": 1,
        "indices": {"bufferView": 1, "componentType": 5125},
        "values": {"bufferView": 2}});
    d
}

// ---- 4. MTL values checked with their line ---------------------------------------------------

#[test]
fn mtl_values_are_checked_with_their_line() {
    let mtl = "newmtl nan\nKd nan 0 0\nnewmtl huge\nKd 1e39 0 0\nnewmtl negative\nKd -5 0 0\n\
               newmtl good\nKd 0.5 0.25 1\n";
    let obj =
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl good\nf 1 2 3\nusemtl ghost\nf 1 3 2\n";
    let loaded = obj::load_obj(obj, "m.obj", Default::default(), |_| Ok(mtl.to_string())).unwrap();
    let warned = loaded.warnings.join("\n");
    for (line, value) in [(2, "nan"), (4, "1e39"), (6, "-5")] {
        assert!(
            warned.contains(&format!("m.mtl:{line}:")) && warned.contains(value),
            "{warned}"
        );
    }
    assert!(
        warned.contains("m.obj:7:") && warned.contains("ghost"),
        "{warned}"
    );
    let kd = |name: &str| {
        loaded
            .materials
            .iter()
            .find(|m| m.name == name)
            .unwrap()
            .diffuse
    };
    assert_eq!(kd("nan"), None);
    assert_eq!(kd("huge"), None);
    assert_eq!(kd("negative"), None);
    assert_eq!(kd("good"), Some([0.5, 0.25, 1.0]));
}

// ---- 5. Terminal-safe text ------------------------------------------------------------------------

#[test]
fn text_from_files_and_arguments_reaches_the_terminal_escaped() {
    let dir = temp("escapes");
    // A scene file name, a glTF's extension and material names, an argument clap refuses.
    let mut doc = plain_triangle();
    doc["extensionsUsed"] = json!(["EXT_\u{1b}]0;pwned\u{7}"]);
    doc["materials"] = json!([{"name": "\u{1b}[2Jcleared"}]);
    doc["meshes"][0]["primitives"][0]["material"] = json!(0);
    doc["images"] = json!([{"uri": "\u{1b}[31mred.png"}]);
    doc["textures"] = json!([{"source": 0}]);
    doc["materials"][0]["pbrMetallicRoughness"] = json!({"baseColorTexture": {"index": 0}});
    std::fs::write(dir.join("m.gltf"), serde_json::to_vec(&doc).unwrap()).unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec!["render", "\u{1b}[2J.ron", "-o", "a.png"],
        vec![
            "render", "--mesh", "m.gltf", "-o", "b.png", "--view", "albedo", "--size", "32x24",
        ],
        vec!["render", "--view", "\u{1b}]0;title\u{7}", "-o", "c.png"],
        vec!["render", "-o", "\u{1b}[2J.bmp"],
    ];
    for args in cases {
        let out = limited(TWO_GIB_IN_KIB, &args, &dir);
        assert!(
            !has_escape(&out),
            "{args:?} printed a raw ESC: {:?}",
            stderr(&out)
        );
        // Clap's own messages strip escape sequences from what they quote; toonbox's show them.
        let quoted_by_clap = args[1] == "--view";
        assert!(
            quoted_by_clap || stderr(&out).contains("\\u{1b}"),
            "{args:?}: {}",
            stderr(&out)
        );
    }
}

// ---- 6. Outputs by their extension ----------------------------------------------------------------

#[test]
fn outputs_are_written_by_their_extension() {
    let dir = temp("extensions");
    let ok = |args: &[&str]| {
        let out = render(&[&["--view", "albedo"], args].concat(), &dir);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {}", stderr(&out));
    };
    ok(&["-o", "shot.jpg"]);
    ok(&["-o", "shot.JPEG"]);
    for name in ["shot.jpg", "shot.JPEG"] {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        assert_eq!(&bytes[..3], &[0xff, 0xd8, 0xff], "{name} is a JPEG");
    }
    ok(&["-o", "shot.png"]);
    assert!(
        std::fs::read(dir.join("shot.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
    for (args, expected) in [
        (vec!["-o", "shot.bmp"], ".png, .exr, .jpg or .jpeg"),
        (vec!["-o", "noextension"], ".png, .exr, .jpg or .jpeg"),
        (vec!["-o", "frame.png", "--raw"], "standard output only"),
        (
            vec!["-o", "alpha.jpg", "--background", "transparent"],
            "no alpha",
        ),
    ] {
        let out = render(&[&["--view", "albedo"], &args[..]].concat(), &dir);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains(expected),
            "{args:?}: {}",
            stderr(&out)
        );
        assert!(!dir.join(args[1]).exists(), "{args:?} wrote a file");
    }
}

// ---- 7. Links at outputs are replaced, never written through -------------------------------------

#[cfg(unix)]
#[test]
fn links_at_outputs_are_replaced_and_patterns_leave_no_folders() {
    use std::os::unix::fs::FileTypeExt;
    let dir = temp("links");
    let fifo = dir.join("fifo");
    let c = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    std::os::unix::fs::symlink(&fifo, dir.join("to-fifo.png")).unwrap();
    std::os::unix::fs::symlink("/dev/null", dir.join("to-null.png")).unwrap();
    for link in ["to-fifo.png", "to-null.png"] {
        let started = Instant::now();
        let out = render(&["--view", "albedo", "-o", link], &dir);
        assert_eq!(out.status.code(), Some(0), "{link}: {}", stderr(&out));
        assert!(started.elapsed() < Duration::from_secs(60), "{link}: hung");
        let meta = std::fs::symlink_metadata(dir.join(link)).unwrap();
        assert!(meta.is_file(), "{link}: the link is replaced by the image");
        use std::os::unix::fs::PermissionsExt;
        assert_eq!(
            meta.permissions().mode() & 0o111,
            0,
            "{link}: not executable, as the link was"
        );
        assert!(
            std::fs::read(dir.join(link))
                .unwrap()
                .starts_with(b"\x89PNG")
        );
    }
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    // A device named directly keeps working.
    let out = render(&["--view", "albedo", "-o", "/dev/null"], &dir);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    // A pattern's `..` leaves no folders behind.
    let out = render(
        &[
            "--view",
            "albedo",
            "--frames",
            "2",
            "-o",
            "a/b/../../x-{frame}.png",
        ],
        &dir,
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(dir.join("x-0.png").is_file() && dir.join("x-1.png").is_file());
    assert!(!dir.join("a").exists(), "the folders a/b were left behind");
    // Nor does `..` get past the input check: an output that lands on a texture is refused.
    let texture = image::RgbaImage::from_pixel(4, 4, image::Rgba([0, 255, 0, 255]));
    texture.save(dir.join("tex.png")).unwrap();
    let before = std::fs::read(dir.join("tex.png")).unwrap();
    std::fs::write(dir.join("s.ron"), scene_text(r#"Texture("tex.png")"#)).unwrap();
    let out = render(&["s.ron", "-o", "q/../tex.png"], &dir);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("refused"), "{}", stderr(&out));
    assert_eq!(std::fs::read(dir.join("tex.png")).unwrap(), before);
    assert!(!dir.join("q").exists());
}

// ---- 8. No silent fallbacks --------------------------------------------------------------------

#[test]
fn fallbacks_and_overrides_are_never_silent() {
    let dir = temp("fallbacks");
    assert!(
        run_within(toonbox().arg("init").arg(&dir), LIMIT)
            .status
            .success()
    );
    std::fs::remove_file(dir.join("assets/meshes/castle.obj")).unwrap();
    let out = render(
        &["scenes/islands.ron", "--view", "albedo", "-o", "a.png"],
        &dir,
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("assets/meshes/castle.obj") && stderr(&out).contains("built-in"),
        "{}",
        stderr(&out)
    );

    let scene = |sky: &str, cameras: &str| {
        scene_text("Color((1.0, 1.0, 1.0))")
            .replace(
                r#"cameras: [Camera(name: "main", eye: (0.0, 0.0, 3.0), target: (0.0, 0.0, 0.0), fov_y_deg: 50.0)],"#,
                cameras,
            )
            .replace("  lights:", &format!("  {sky}\n  lights:"))
    };
    let main = r#"cameras: [Camera(name: "main", eye: (0.0, 0.0, 3.0), target: (0.0, 0.0, 0.0))],"#;
    let both = r#"sky: Some(Sky(px: "assets/sky/px.png", nx: "assets/sky/nx.png", py: "assets/sky/py.png", ny: "assets/sky/ny.png", pz: "assets/sky/pz.png", nz: "assets/sky/nz.png", equirect: Some("assets/sky/px.png"))),"#;
    std::fs::write(dir.join("both.ron"), scene(both, main)).unwrap();
    let out = render(&["both.ron", "-o", "b.png"], &dir);
    assert!(
        stderr(&out).contains("both six faces and an equirect"),
        "{}",
        stderr(&out)
    );
    let twice = r#"cameras: [Camera(name: "main", eye: (0.0, 0.0, 3.0), target: (0.0, 0.0, 0.0)), Camera(name: "main", eye: (0.0, 1.0, 3.0), target: (0.0, 0.0, 0.0))],"#;
    std::fs::write(dir.join("twice.ron"), scene("", twice)).unwrap();
    let out = render(&["twice.ron", "-o", "c.png"], &dir);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("two cameras are named \"main\""),
        "{}",
        stderr(&out)
    );

    // --shadows on: every light casts, whatever the scene says; the default is the scene's choice.
    let islands = std::fs::read_to_string(dir.join("scenes/islands.ron")).unwrap();
    assert!(islands.contains("shadows: true"));
    std::fs::write(
        dir.join("scenes/unshadowed.ron"),
        islands.replace("shadows: true", "shadows: false"),
    )
    .unwrap();
    let view = |shadows: &str, name: &str| -> image::RgbaImage {
        let out = render(
            &[
                "scenes/unshadowed.ron",
                "--view",
                "shadows",
                "--shadows",
                shadows,
                "-o",
                name,
            ],
            &dir,
        );
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        image::open(dir.join(name)).unwrap().to_rgba8()
    };
    let (scene_choice, on, off) = (
        view("scene", "s.png"),
        view("on", "on.png"),
        view("off", "off.png"),
    );
    assert_eq!(scene_choice, off, "the scene's lights say shadows: false");
    assert_ne!(
        on, off,
        "--shadows on casts the shadows the scene switched off"
    );

    // --mesh through a link, with --allow-outside as the refusal recommends.
    let elsewhere = temp("fallbacks-elsewhere");
    std::fs::write(
        elsewhere.join("t.gltf"),
        serde_json::to_vec(&plain_triangle()).unwrap(),
    )
    .unwrap();
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(elsewhere.join("t.gltf"), dir.join("link.gltf")).unwrap();
        let out = render(
            &["--mesh", "link.gltf", "--view", "albedo", "-o", "l.png"],
            &dir,
        );
        assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
        assert!(stderr(&out).contains("--allow-outside"), "{}", stderr(&out));
        let out = render(
            &[
                "--mesh",
                "link.gltf",
                "--allow-outside",
                "--view",
                "albedo",
                "-o",
                "l.png",
            ],
            &dir,
        );
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    }

    // A camera the import skipped says why.
    let mut ortho = plain_triangle();
    ortho["cameras"] = json!([{"name": "top", "type": "orthographic",
        "orthographic": {"xmag": 1.0, "ymag": 1.0, "znear": 0.1, "zfar": 10.0}}]);
    ortho["nodes"] = json!([{"mesh": 0}, {"camera": 0}]);
    ortho["scenes"][0]["nodes"] = json!([0, 1]);
    std::fs::write(dir.join("ortho.gltf"), serde_json::to_vec(&ortho).unwrap()).unwrap();
    let out = render(
        &["--mesh", "ortho.gltf", "--camera", "top", "-o", "o.png"],
        &dir,
    );
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("orthographic"), "{}", stderr(&out));
}
