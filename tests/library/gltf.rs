//! glTF 2.0 / GLB / VRM import: the public Khronos samples in `tests/models/gltf/` render with
//! their colours, as `.gltf` and as `.glb` to the same image; node transforms place the parts;
//! a normal map changes the shading; VRM's MToon shade colour becomes the ramp's first band; and
//! every class of bad input gets an error naming the file and the JSON path, without a panic.

use crate::common;

use std::path::{Path, PathBuf};

use image::RgbaImage;
use serde_json::json;
use toonbox::document::{Document, SceneSource};
use toonbox::render::View;
use toonbox::scene::gltf::{self, GltfModel};

const SIZE: (u32, u32) = (320, 192);

fn sample(name: &str) -> PathBuf {
    common::root().join("tests/models/gltf").join(name)
}

fn sample_text(name: &str) -> String {
    std::fs::read_to_string(sample(name)).expect("the sample")
}

fn open(path: &Path) -> Document {
    Document::open(&SceneSource {
        mesh: Some(path.to_path_buf()),
        ..Default::default()
    })
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn render(path: &Path, view: View) -> RgbaImage {
    let doc = open(path);
    let camera = doc
        .framed_camera(SIZE.0 as f32 / SIZE.1 as f32)
        .expect("a framed camera");
    let mut renderer = common::fresh_renderer(&doc, SIZE, [0.0, 0.0, 0.0]);
    renderer.settings.view = view;
    renderer.render_rgba(&camera).expect("render")
}

/// Loads bytes as the library does, files beside it refused.
fn load(bytes: &[u8]) -> Result<GltfModel, gltf::GltfError> {
    gltf::load(bytes, &|name| Err(format!("{name}: not found")))
}

/// The pixels that are not the black background.
fn foreground(image: &RgbaImage) -> Vec<[u8; 4]> {
    image
        .pixels()
        .map(|p| p.0)
        .filter(|p| p[..3] != [0, 0, 0])
        .collect()
}

/// Writes the sample as a GLB beside a copy of the .gltf in a temporary folder.
fn as_glb(name: &str, dir: &Path) -> PathBuf {
    let glb = dir.join(name.replace(".gltf", ".glb"));
    std::fs::write(&glb, common::gltf::to_glb(&sample_text(name))).unwrap();
    glb
}

/// Checks a render's foreground pixels for a sample's colours; the error says what was found.
type ColourCheck = fn(&[[u8; 4]]) -> Result<(), String>;

#[test]
fn each_sample_renders_with_its_colours_as_gltf_and_as_glb_alike() {
    let dir = common::temp("gltf", "samples");
    let samples: [(&str, ColourCheck); 4] = [
        ("Box.gltf", |px| {
            // baseColorFactor (0.8, 0, 0): red, lit and shaded.
            let red = px
                .iter()
                .filter(|p| p[0] > 100 && p[1] < 40 && p[2] < 60)
                .count();
            (red * 2 > px.len())
                .then_some(())
                .ok_or(format!("{red} of {} red", px.len()))
        }),
        ("BoxTextured.gltf", |px| {
            // The Cesium logo: its sky blue and its grass green both show.
            let blue = px.iter().filter(|p| p[2] > 150 && p[2] > p[0] + 40).count();
            let green = px
                .iter()
                .filter(|p| p[1] > 70 && p[1] > p[0] + 20 && p[1] > p[2] + 20)
                .count();
            (blue > 200 && green > 200)
                .then_some(())
                .ok_or(format!("{blue} blue, {green} green"))
        }),
        ("BoxVertexColors.gltf", |px| {
            // COLOR_0 multiplies the (white) albedo: red-, green- and blue-dominated pixels.
            let dominated = |c: usize| {
                px.iter()
                    .filter(|p| (0..3).all(|o| o == c || p[c] as i32 > p[o] as i32 + 60))
                    .count()
            };
            let (r, g, b) = (dominated(0), dominated(1), dominated(2));
            (r > 50 && g > 50 && b > 50)
                .then_some(())
                .ok_or(format!("{r} red, {g} green, {b} blue"))
        }),
        ("SimpleMeshes.gltf", |px| {
            // No material: glTF's default, white.
            let light = px
                .iter()
                .filter(|p| p[0] > 150 && p[1] > 150 && p[2] > 150)
                .count();
            (light * 2 > px.len())
                .then_some(())
                .ok_or(format!("{light} of {} light", px.len()))
        }),
    ];
    for (name, colours) in samples {
        let as_gltf = render(&sample(name), View::Final);
        let px = foreground(&as_gltf);
        assert!(px.len() > 2000, "{name}: only {} pixels drawn", px.len());
        colours(&px).unwrap_or_else(|why| panic!("{name}: {why}"));
        let as_glb = render(&as_glb(name, &dir), View::Final);
        let diff = common::difference(&as_gltf, &as_glb);
        assert!(
            diff.max == 0.0,
            "{name}: the GLB renders differently (max {})",
            diff.max
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn node_transforms_place_the_parts_where_the_matrices_say() {
    // SimpleMeshes: one triangle placed twice, the second node translated by (1, 0, 0).
    let doc = open(&sample("SimpleMeshes.gltf"));
    let objects = &doc.scene().objects;
    assert_eq!(objects.len(), 2);
    assert_eq!(objects[0].mesh, objects[1].mesh);
    assert!(objects[0].position.abs_diff_eq(glam::Vec3::ZERO, 1e-6));
    assert!(
        objects[1].position.abs_diff_eq(glam::Vec3::X, 1e-6),
        "{:?}",
        objects[1].position
    );
    // Box: the mesh's node is a child of one whose matrix turns +Y to −Z (−90° about X).
    let doc = open(&sample("Box.gltf"));
    let boxed = &doc.scene().objects[0];
    let to_world = boxed.transform();
    assert!(
        to_world
            .transform_vector3(glam::Vec3::Y)
            .abs_diff_eq(glam::Vec3::NEG_Z, 1e-5)
    );
    assert!(
        to_world
            .transform_vector3(glam::Vec3::Z)
            .abs_diff_eq(glam::Vec3::Y, 1e-5)
    );
    // And in the image: SimpleMeshes' two triangles are two shapes side by side.
    let image = render(&sample("SimpleMeshes.gltf"), View::Ids);
    let row = SIZE.1 / 2;
    let mut runs = 0;
    let mut inside = false;
    for x in 0..SIZE.0 {
        let drawn = image.get_pixel(x, row).0[..3] != [0, 0, 0];
        runs += (drawn && !inside) as u32;
        inside = drawn;
    }
    assert_eq!(runs, 2, "row {row} crosses {runs} shapes");
}

#[test]
fn a_normal_texture_changes_the_shading() {
    let dir = common::temp("gltf", "normal");
    let brick = std::fs::read(common::root().join("assets/textures/brick_normal.png")).unwrap();
    let uri = format!(
        "data:image/png;base64,{}",
        base64::Engine::encode(&base64::engine::general_purpose::STANDARD, brick)
    );
    let with_normals = common::gltf::edited(&sample_text("BoxTextured.gltf"), |doc| {
        doc["images"]
            .as_array_mut()
            .unwrap()
            .push(json!({ "uri": uri }));
        doc["textures"]
            .as_array_mut()
            .unwrap()
            .push(json!({ "source": 1 }));
        doc["materials"][0]["normalTexture"] = json!({ "index": 1 });
    });
    let path = dir.join("normal_mapped.gltf");
    std::fs::write(&path, with_normals).unwrap();
    let doc = open(&path);
    let material = doc.scene().objects[0].material.clone();
    assert!(doc.scene().materials[&material].normal_map.is_some());
    let plain = render(&sample("BoxTextured.gltf"), View::Normals);
    let mapped = render(&path, View::Normals);
    let changed = common::fraction_differing(&plain, &mapped, 0.05);
    assert!(
        changed > 0.05,
        "the normal map changed {:.1}% of the pixels",
        changed * 100.0
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A scene that places one mesh (a glTF part, an OBJ) twice, the first time with a plain material
/// and the second with a normal map that is switched off (as a user leaves it before switching it
/// on in the editor, which does not reload meshes): the mesh is loaded with tangents all the same,
/// and without them when no material has a normal map (they cost seconds on large meshes).
#[test]
fn a_mesh_has_tangents_when_any_object_placing_it_has_a_normal_map() {
    use toonbox::project::Project;
    use toonbox::scene::{Scene, assets};
    let dir = common::temp("gltf", "shared-mesh");
    std::fs::copy(sample("BoxTextured.gltf"), dir.join("box.gltf")).unwrap();
    std::fs::copy(
        common::root().join("tests/models/spot.obj"),
        dir.join("spot.obj"),
    )
    .unwrap();
    for key in ["box.gltf#meshes[0].primitives[0]", "spot.obj"] {
        let mut scene = Scene::builtin();
        let mut plain = scene.materials.values().next().unwrap().clone();
        plain.normal_map = None;
        plain.normal_mapping = false;
        let bumpy = toonbox::scene::Material {
            normal_map: Some("box.gltf#images[0]".into()),
            ..plain.clone()
        };
        scene.materials.insert("plain".into(), plain);
        scene.materials.insert("bumpy".into(), bumpy);
        let object = scene.objects[0].clone();
        scene.objects = ["plain", "bumpy"]
            .map(|material| toonbox::scene::Object {
                mesh: key.into(),
                material: material.into(),
                ..object.clone()
            })
            .to_vec();
        let loaded = assets::load(&scene, &Project::at(&dir));
        assert!(
            loaded.meshes[key].has_tangents,
            "{key}: {:?}",
            loaded.warnings
        );
        scene.materials.get_mut("bumpy").unwrap().normal_map = None;
        let loaded = assets::load(&scene, &Project::at(&dir));
        assert!(!loaded.meshes[key].has_tangents, "{key}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A one-box VRM 1.0 (or, with `vrm0`, 0.x) whose material is MToon with `shade` (linear) over a
/// white lit colour.
fn vrm_box(shade: [f32; 3], vrm0: bool) -> Vec<u8> {
    vrm_box_with(shade, vrm0, false, 1.0)
}

/// `vrm_box` with a lit colour of `lit` grey, and with `matcap` a MatCap of `matcap.png` beside the
/// file (VRM 1.0's `matcapTexture` with `matcapFactor` (1, 0.5, 0.25), or VRM 0.x's `_SphereAdd`).
fn vrm_box_with(shade: [f32; 3], vrm0: bool, matcap: bool, lit: f32) -> Vec<u8> {
    let box_text = sample_text("Box.gltf");
    let text = common::gltf::edited(&box_text, |doc| {
        if matcap {
            doc["images"] = json!([{ "uri": "matcap.png" }]);
            doc["textures"] = json!([{ "source": 0 }]);
        }
        doc["materials"][0]["name"] = json!("skin");
        doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] =
            json!([lit, lit, lit, 1.0]);
        if vrm0 {
            doc["extensionsUsed"] = json!(["VRM"]);
            let srgb = shade.map(toonbox::color::linear_to_srgb);
            doc["extensions"] = json!({ "VRM": { "materialProperties": [{
                "name": "skin", "shader": "VRM/MToon",
                "floatProperties": { "_ShadeShift": -0.2, "_ShadeToony": 0.95 },
                "vectorProperties": { "_ShadeColor": [srgb[0], srgb[1], srgb[2], 1.0] },
            }]}});
            if matcap {
                doc["extensions"]["VRM"]["materialProperties"][0]["textureProperties"] =
                    json!({ "_SphereAdd": 0 });
            }
        } else {
            doc["extensionsUsed"] = json!(["VRMC_vrm", "VRMC_materials_mtoon"]);
            doc["materials"][0]["extensions"] = json!({ "VRMC_materials_mtoon": {
                "specVersion": "1.0", "shadeColorFactor": shade,
                "shadingShiftFactor": -0.2, "shadingToonyFactor": 0.95,
                "outlineWidthMode": "worldCoordinates", "outlineWidthFactor": 0.02,
                "outlineColorFactor": [0.0, 0.0, 0.0],
            }});
            if matcap {
                let mtoon = &mut doc["materials"][0]["extensions"]["VRMC_materials_mtoon"];
                mtoon["matcapTexture"] = json!({ "index": 0 });
                mtoon["matcapFactor"] = json!([1.0, 0.5, 0.25]);
            }
        }
    });
    common::gltf::to_glb(&text)
}

#[test]
fn a_vrm_materials_mtoon_shade_colour_is_the_ramps_first_band() {
    let dir = common::temp("gltf", "vrm");
    let shade = [0.2, 0.3, 0.8];
    for vrm0 in [false, true] {
        let path = dir.join(if vrm0 { "box0.vrm" } else { "box1.vrm" });
        std::fs::write(&path, vrm_box(shade, vrm0)).unwrap();
        let doc = open(&path);
        let scene = doc.scene();
        let material = &scene.materials[&scene.objects[0].material];
        let ramp = &scene.ramps[&material.ramp];
        let first = ramp.stops[0].value;
        for c in 0..3 {
            assert!(
                (first[c] - shade[c]).abs() < 0.01,
                "vrm0 {vrm0}: first band {first:?}, shade {shade:?}"
            );
        }
        assert_eq!(ramp.stops[1].value, [1.0; 3]);
        assert!(
            (ramp.stops[1].at - 0.2).abs() < 1e-4,
            "the shift moves the band edge: {:?}",
            ramp.stops[1]
        );
        assert!(
            (material.feather - 0.1).abs() < 1e-4,
            "toony 0.95 is a feather of 0.1"
        );
        if !vrm0 {
            let outline = material
                .outline
                .as_ref()
                .expect("the MToon outline as a hull");
            assert!((outline.width - 0.02).abs() < 1e-6);
        }
        // The render's shaded side takes the shade colour: some pixels are shade-blue.
        let image = render(&path, View::Lit);
        let blue = foreground(&image)
            .iter()
            .filter(|p| p[2] > p[0] + 60 && p[2] > p[1] + 40)
            .count();
        assert!(blue > 500, "vrm0 {vrm0}: {blue} shade-blue pixels");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_vrm_materials_mtoon_matcap_becomes_its_matcap() {
    let dir = common::temp("gltf", "vrm-matcap");
    let grey = image::RgbaImage::from_pixel(4, 4, image::Rgba([128, 128, 128, 255]));
    grey.save(dir.join("matcap.png")).unwrap();
    for vrm0 in [false, true] {
        let name = if vrm0 { "m0" } else { "m1" };
        let with = dir.join(format!("{name}.vrm"));
        let without = dir.join(format!("{name}-plain.vrm"));
        std::fs::write(&with, vrm_box_with([0.02, 0.03, 0.08], vrm0, true, 0.1)).unwrap();
        std::fs::write(&without, vrm_box_with([0.02, 0.03, 0.08], vrm0, false, 0.1)).unwrap();
        let doc = open(&with);
        let scene = doc.scene();
        let material = &scene.materials[&scene.objects[0].material];
        let matcap = material.matcap.as_ref().expect("the MToon MatCap mapped");
        assert!(matcap.texture.ends_with("#images[0]"), "{}", matcap.texture);
        assert_eq!(matcap.blend, toonbox::scene::MatcapBlend::Add);
        let factor = if vrm0 { [1.0; 3] } else { [1.0, 0.5, 0.25] };
        let expected = factor.map(toonbox::color::linear_to_srgb);
        for (got, want) in matcap.color.iter().zip(expected) {
            assert!((got - want).abs() < 1e-4, "vrm0 {vrm0}: {:?}", matcap.color);
        }
        assert!(
            open(&without)
                .scene()
                .materials
                .values()
                .all(|m| m.matcap.is_none())
        );
        // Added: the box is brighter with it, most in red for VRM 1.0's orange factor.
        let mean = |path: &Path| {
            let pixels = foreground(&render(path, View::Lit));
            let n = pixels.len().max(1) as f64;
            [0, 1, 2].map(|c| pixels.iter().map(|p| p[c] as f64).sum::<f64>() / n)
        };
        let (a, b) = (mean(&with), mean(&without));
        assert!(a[0] > b[0] + 20.0, "vrm0 {vrm0}: {a:?} vs {b:?}");
        if !vrm0 {
            assert!(
                a[0] - b[0] > a[2] - b[2] + 10.0,
                "the factor tints it: {a:?} vs {b:?}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The error `load` gives for `bytes`, as text.
fn error_of(bytes: &[u8]) -> String {
    match load(bytes) {
        Ok(_) => panic!(
            "loaded: {}",
            String::from_utf8_lossy(&bytes[..bytes.len().min(200)])
        ),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_input_names_the_json_path_and_never_panics() {
    let box_text = sample_text("Box.gltf");
    let edit = |f: fn(&mut serde_json::Value)| common::gltf::edited(&box_text, f).into_bytes();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "malformed JSON",
            b"{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [".to_vec(),
            "line 1",
        ),
        (
            "an accessor past its buffer",
            edit(|d| d["accessors"][2]["count"] = json!(1000)),
            "accessors[2]",
        ),
        (
            "a view past its buffer",
            edit(|d| d["bufferViews"][1]["byteLength"] = json!(100_000)),
            "bufferViews[1]",
        ),
        (
            "a count over the cap",
            edit(|d| d["accessors"][0]["count"] = json!(1u64 << 40)),
            "accessors[0]",
        ),
        (
            "an index past the vertices",
            edit(|d| d["accessors"][2]["count"] = json!(4)),
            "meshes[0].primitives[0]",
        ),
        (
            "a missing external file",
            edit(|d| d["buffers"][0]["uri"] = json!("missing.bin")),
            "buffers[0].uri",
        ),
        (
            "a dangling reference",
            edit(|d| d["meshes"][0]["primitives"][0]["indices"] = json!(99)),
            "meshes[0].primitives[0].indices",
        ),
        (
            // gltf-json's own validation would index past the accessors here (it panicked).
            "a dangling POSITION",
            edit(|d| d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(99)),
            "meshes[0].primitives[0].attributes.POSITION",
        ),
        (
            "a required extension toonbox lacks",
            edit(|d| {
                d["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
                d["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
            }),
            "KHR_draco_mesh_compression",
        ),
        (
            "positions of the wrong type",
            edit(|d| d["accessors"][2]["componentType"] = json!(5123)),
            "meshes[0].primitives[0].attributes.POSITION",
        ),
    ];
    for (what, bytes, expected) in cases {
        let message = error_of(&bytes);
        assert!(
            message.contains(expected),
            "{what}: {message:?} does not name {expected:?}"
        );
    }
    // The GLB container: a chunk longer than the file, a header that lies about the length.
    let glb = common::gltf::to_glb(&box_text);
    let mut long_chunk = glb.clone();
    long_chunk[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(
        error_of(&long_chunk).contains("GLB: chunk 0"),
        "{}",
        error_of(&long_chunk)
    );
    let mut short = glb.clone();
    short.truncate(glb.len() - 8);
    assert!(error_of(&short).contains("GLB"), "{}", error_of(&short));
    let mut tiny = b"glTF".to_vec();
    tiny.extend_from_slice(&2u32.to_le_bytes());
    tiny.extend_from_slice(&4u32.to_le_bytes());
    assert!(error_of(&tiny).contains("GLB"));
}

#[test]
fn warnings_name_what_was_skipped() {
    let box_text = sample_text("Box.gltf");
    let lines = common::gltf::edited(&box_text, |d| {
        d["meshes"][0]["primitives"]
            .as_array_mut()
            .unwrap()
            .push(json!({ "attributes": { "POSITION": 2 }, "mode": 1 }));
        d["extensionsUsed"] = json!(["KHR_texture_transform"]);
        d["skins"] = json!([{ "joints": [1] }]);
        // A non-uniform scale above a rotation: a shear no object transform holds.
        d["nodes"][0]["matrix"] = json!([
            2.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0
        ]);
        d["nodes"][1].as_object_mut().unwrap().remove("matrix");
        d["nodes"][1]["rotation"] = json!([0.0, 0.0, 0.38268343, 0.9238795]);
    });
    let model = load(lines.as_bytes()).expect("loads with warnings");
    let all = model.warnings.join("\n");
    for expected in [
        "meshes[0].primitives[1]: a primitive of Lines is skipped",
        "KHR_texture_transform",
        "bind pose",
        "nodes[1]: its world transform shears",
    ] {
        assert!(
            all.contains(expected),
            "no warning naming {expected:?} in:\n{all}"
        );
    }
    assert_eq!(model.meshes.len(), 1);
}

#[test]
fn files_beside_the_model_go_through_the_path_guard() {
    let dir = common::temp("gltf", "guard");
    let project = dir.join("project");
    std::fs::create_dir_all(project.join("shaders")).unwrap();
    std::fs::create_dir_all(project.join("models")).unwrap();
    let box_text = sample_text("Box.gltf");
    let bytes = {
        let doc: serde_json::Value = serde_json::from_str(&box_text).unwrap();
        let uri = doc["buffers"][0]["uri"].as_str().unwrap().to_string();
        base64::Engine::decode(
            &base64::engine::general_purpose::STANDARD,
            uri.split_once(',').unwrap().1,
        )
        .unwrap()
    };
    // Inside the project, beside the model (with a %-escaped name): read.
    std::fs::write(project.join("models/box data.bin"), &bytes).unwrap();
    let inside = common::gltf::edited(&box_text, |d| {
        d["buffers"][0]["uri"] = json!("box%20data.bin")
    });
    std::fs::write(project.join("models/inside.gltf"), inside).unwrap();
    let doc = open(&project.join("models/inside.gltf"));
    assert_eq!(doc.scene().objects.len(), 1);
    // Outside the project: refused, naming the buffer.
    std::fs::write(dir.join("outside.bin"), &bytes).unwrap();
    let outside = common::gltf::edited(&box_text, |d| {
        d["buffers"][0]["uri"] = json!("../../outside.bin")
    });
    std::fs::write(project.join("models/outside.gltf"), outside).unwrap();
    let err = Document::open(&SceneSource {
        mesh: Some(project.join("models/outside.gltf")),
        ..Default::default()
    })
    .err()
    .expect("refused");
    let message = err.to_string();
    assert!(
        message.contains("outside.gltf") && message.contains("buffers[0].uri"),
        "{message}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_cli_opens_models_by_extension_and_refuses_other_files() {
    let dir = common::temp("gltf", "cli");
    let png = dir.join("box.png");
    let out = common::toonbox("error")
        .args(["render", "--size", "160x96"])
        .arg(sample("Box.gltf"))
        .arg("-o")
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(png.exists());
    let fbx = dir.join("model.fbx");
    std::fs::write(&fbx, "Kaydara FBX Binary").unwrap();
    let out = common::toonbox("error")
        .args(["render", "-o"])
        .arg(dir.join("x.png"))
        .arg(&fbx)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("model.fbx") && stderr.contains("glTF 2.0") && !stderr.contains("enable"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn khr_lights_punctual_and_cameras_become_the_scenes_lights_and_cameras() {
    let dir = common::temp("gltf", "lights");
    let text = common::gltf::edited(&sample_text("Box.gltf"), |d| {
        d["extensionsUsed"] = json!(["KHR_lights_punctual"]);
        d["extensions"] = json!({ "KHR_lights_punctual": { "lights": [
            { "type": "directional", "color": [1.0, 0.5, 0.25], "intensity": 3.0 },
            { "type": "spot", "intensity": 1.5, "range": 10.0,
              "spot": { "innerConeAngle": 0.2, "outerConeAngle": 0.5 } },
        ]}});
        d["cameras"] = json!([{ "name": "closeup", "type": "perspective",
            "perspective": { "yfov": 0.6, "znear": 0.05, "zfar": 50.0, "aspectRatio": 1.5 } }]);
        let nodes = d["nodes"].as_array_mut().unwrap();
        // A sun pointing straight down (−Z turned to −Y), a spot at (0, 3, 0), a camera at z = 5.
        nodes.push(json!({ "rotation": [-0.70710677, 0.0, 0.0, 0.70710677],
            "extensions": { "KHR_lights_punctual": { "light": 0 } } }));
        nodes.push(json!({ "translation": [0.0, 3.0, 0.0],
            "extensions": { "KHR_lights_punctual": { "light": 1 } } }));
        nodes.push(json!({ "translation": [0.0, 0.0, 5.0], "camera": 0 }));
        d["scenes"][0]["nodes"] = json!([0, 2, 3, 4]);
    });
    let path = dir.join("lit.gltf");
    std::fs::write(&path, text).unwrap();
    let doc = open(&path);
    let lights = &doc.scene().lights;
    assert_eq!(lights.directional.len(), 1);
    assert_eq!(lights.spot.len(), 1);
    assert!(
        lights.point.is_empty(),
        "the model's lights replace the rig's"
    );
    let sun = &lights.directional[0];
    assert!(
        sun.direction.abs_diff_eq(glam::Vec3::NEG_Y, 1e-5),
        "{:?}",
        sun.direction
    );
    assert!(
        (sun.intensity - 1.0).abs() < 1e-6,
        "the brightest light is scaled to 1"
    );
    let spot = &lights.spot[0];
    assert!(
        spot.position
            .abs_diff_eq(glam::Vec3::new(0.0, 3.0, 0.0), 1e-5)
    );
    assert!((spot.cone_deg - 0.5f32.to_degrees()).abs() < 1e-3);
    let cameras = &doc.scene().cameras;
    assert_eq!(cameras.len(), 2, "the framing camera, then the model's");
    let closeup = &cameras[1];
    assert_eq!(closeup.name, "closeup");
    assert!(
        closeup
            .eye
            .abs_diff_eq(glam::Vec3::new(0.0, 0.0, 5.0), 1e-5)
    );
    assert!((closeup.fov_y_deg - 0.6f32.to_degrees()).abs() < 1e-3);
    assert!(closeup.target.z < closeup.eye.z, "it looks down −Z");
    let _ = std::fs::remove_dir_all(&dir);
}
