//! Property tests for the parsers that take whatever a stranger sends: scene files, OBJ meshes,
//! glTF / GLB models and screenshot metadata. Arbitrary and mutated input never panics, and every case
//! finishes within a time bound. A few thousand cases per parser run in CI.

use std::time::{Duration, Instant};

use crate::common;

use proptest::prelude::*;
use proptest::sample::Index;
use toonbox::render::View;
use toonbox::scene::Scene;
use toonbox::scene::mesh::MeshOptions;
use toonbox::scene::obj::load_obj;
use toonbox::screenshot::{self, Shot};

const CASES: u32 = 2000;
const BOUND: Duration = Duration::from_secs(2);

/// Runs `f`, failing the case if it takes longer than `BOUND`.
fn bounded(what: &str, f: impl FnOnce()) -> Result<(), TestCaseError> {
    let started = Instant::now();
    f();
    let took = started.elapsed();
    prop_assert!(took < BOUND, "{what} took {took:?}");
    Ok(())
}

/// Up to eight edits (replace, insert or delete one byte) at arbitrary places.
fn edits() -> impl Strategy<Value = Vec<(Index, u8, u8)>> {
    prop::collection::vec((any::<Index>(), any::<u8>(), 0u8..3), 1..8)
}

fn mutate(original: &[u8], edits: &[(Index, u8, u8)]) -> Vec<u8> {
    let mut bytes = original.to_vec();
    for (at, byte, kind) in edits {
        if bytes.is_empty() {
            bytes.push(*byte);
            continue;
        }
        let i = at.index(bytes.len());
        match kind {
            0 => bytes[i] = *byte,
            1 => bytes.insert(i, *byte),
            _ => {
                bytes.remove(i);
            }
        }
    }
    bytes
}

fn islands() -> &'static [u8] {
    toonbox::project::builtin("scenes/islands.ron").expect("built in")
}

/// The first lines of a real model (the whole file makes each case slow for no gain).
fn cow_head() -> String {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/cow.obj"),
    )
    .expect("tests/models/cow.obj");
    let vertices: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("v "))
        .take(120)
        .collect();
    let faces: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("f "))
        .take(80)
        .collect();
    let mut out = vertices.join("\n");
    out.push('\n');
    // Only faces whose indices exist among the kept vertices.
    for f in faces {
        let ok = f.split_whitespace().skip(1).all(|c| {
            c.split('/')
                .next()
                .and_then(|i| i.parse::<usize>().ok())
                .is_some_and(|i| i <= 120)
        });
        if ok {
            out.push_str(f);
            out.push('\n');
        }
    }
    out
}

fn load(text: &str) {
    let _ = load_obj(text, "p.obj", MeshOptions::default(), |_| {
        Err("no material libraries here".into())
    });
}

/// A screenshot whose metadata entries are the given texts.
fn shot_with(scene: &str, camera: &str, view: &str) -> Vec<u8> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, 2, 2);
    encoder.set_color(png::ColorType::Rgba);
    for (key, text) in [
        ("toonbox:scene", scene),
        ("toonbox:camera", camera),
        ("toonbox:view", view),
    ] {
        encoder
            .add_itxt_chunk(key.to_string(), text.to_string())
            .expect("a keyword png accepts");
    }
    let mut writer = encoder.write_header().expect("header");
    writer.write_image_data(&[0; 16]).expect("pixels");
    writer.finish().expect("finish");
    bytes
}

fn valid_shot() -> Vec<u8> {
    let scene = Scene::builtin();
    let camera = scene.cameras[0].clone();
    let image = image::RgbaImage::new(2, 2);
    screenshot::encode(
        &image,
        &Shot {
            scene,
            camera,
            view: View::Final,
            project: None,
            shaders: Default::default(),
        },
    )
    .expect("encodes")
}

/// The Box sample's glTF JSON and the same model as a GLB.
fn gltf_box() -> &'static (String, Vec<u8>) {
    static BOX: std::sync::OnceLock<(String, Vec<u8>)> = std::sync::OnceLock::new();
    BOX.get_or_init(|| {
        let text = std::fs::read_to_string(common::root().join("tests/models/gltf/Box.gltf"))
            .expect("the Box sample");
        let glb = common::gltf::to_glb(&text);
        (text, glb)
    })
}

fn load_gltf(bytes: &[u8]) {
    let _ = toonbox::scene::gltf::load(bytes, &|_| Err("no files here".into()));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: CASES, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn the_gltf_loader_takes_mutated_glb_bytes(edits in edits()) {
        let bytes = mutate(&gltf_box().1, &edits);
        bounded("gltf::load (GLB)", || load_gltf(&bytes))?;
    }

    #[test]
    fn the_gltf_loader_takes_mutated_json(edits in edits()) {
        let bytes = mutate(gltf_box().0.as_bytes(), &edits);
        bounded("gltf::load (JSON)", || load_gltf(&bytes))?;
    }

    #[test]
    fn the_gltf_loader_takes_any_json_value_anywhere_in_the_document(
        picks in prop::collection::vec(any::<Index>(), 1..4),
        replacement in 0usize..9,
        number in any::<i64>(),
    ) {
        // Structure-aware: walk to a random node of the Box sample's JSON (through objects and
        // arrays) and put another value of another kind there.
        let mut doc: serde_json::Value = serde_json::from_str(&gltf_box().0).expect("JSON");
        let depth = 1 + (number.unsigned_abs() % 5) as usize;
        for pick in &picks {
            let mut pointer = String::new();
            let mut at = &doc;
            for _ in 0..depth {
                let (segment, next) = match at {
                    serde_json::Value::Object(m) if !m.is_empty() => {
                        let key = m.keys().nth(pick.index(m.len())).cloned().unwrap_or_default();
                        (key.replace('~', "~0").replace('/', "~1"), &m[&key])
                    }
                    serde_json::Value::Array(a) if !a.is_empty() => {
                        let i = pick.index(a.len());
                        (i.to_string(), &a[i])
                    }
                    _ => break,
                };
                pointer.push('/');
                pointer.push_str(&segment);
                at = next;
            }
            let Some(slot) = doc.pointer_mut(&pointer) else { continue };
            *slot = match replacement {
                0 => serde_json::json!(number),
                1 => serde_json::json!(-1),
                2 => serde_json::json!(u64::MAX),
                3 => serde_json::json!(1e300),
                4 => serde_json::json!("x"),
                5 => serde_json::json!([]),
                6 => serde_json::json!({}),
                7 => serde_json::Value::Null,
                _ => serde_json::json!([number, number, number]),
            };
        }
        let text = serde_json::to_vec(&doc).expect("JSON");
        bounded("gltf::load (values)", || load_gltf(&text))?;
        let glb = common::gltf::to_glb_if_possible(&doc);
        bounded("gltf::load (values, GLB)", || load_gltf(&glb))?;
    }

    #[test]
    fn the_gltf_loader_takes_arbitrary_numbers_in_the_json(
        field in 0usize..8,
        value in prop_oneof![any::<i64>().prop_map(|v| v.to_string()), Just("-1".to_string()), Just("1e30".to_string()), Just("null".to_string())],
    ) {
        // One of the numbers that steer reading (counts, offsets, lengths, strides, indices) set
        // to anything.
        let keys = ["count", "byteOffset", "byteLength", "byteStride", "bufferView", "indices", "componentType", "mesh"];
        let text = &gltf_box().0;
        let key = format!("\"{}\":", keys[field]);
        let mutated = match text.find(&key) {
            Some(at) => {
                let start = at + key.len();
                let end = start + text[start..].find([',', '\n', '}']).unwrap_or(0);
                format!("{} {value}{}", &text[..start], &text[end..])
            }
            None => text.clone(),
        };
        bounded("gltf::load (numbers)", || load_gltf(mutated.as_bytes()))?;
    }

    #[test]
    fn the_scene_parser_takes_arbitrary_text(text in any::<String>()) {
        bounded("Scene::parse", || { let _ = Scene::parse(&text, "p.ron"); })?;
    }

    #[test]
    fn the_scene_parser_takes_mutated_scenes(edits in edits()) {
        let bytes = mutate(islands(), &edits);
        let text = String::from_utf8_lossy(&bytes);
        bounded("Scene::parse", || { let _ = Scene::parse(&text, "p.ron"); })?;
    }

    #[test]
    fn the_obj_loader_takes_arbitrary_lines(
        lines in prop::collection::vec(
            "(v|vt|vn|f|o|g|s|l|p|usemtl|mtllib|#)( [-+0-9./eEnaif]{0,10}){0,7}",
            0..40,
        )
    ) {
        let text = lines.join("\n");
        bounded("load_obj", || load(&text))?;
    }

    #[test]
    fn the_obj_loader_takes_mutated_models(edits in edits()) {
        let bytes = mutate(cow_head().as_bytes(), &edits);
        let text = String::from_utf8_lossy(&bytes);
        bounded("load_obj", || load(&text))?;
    }

    #[test]
    fn the_screenshot_reader_takes_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..256)) {
        // With and without a PNG signature in front.
        let mut signed = b"\x89PNG\r\n\x1a\n".to_vec();
        signed.extend_from_slice(&bytes);
        bounded("screenshot::parse", || {
            let _ = screenshot::parse(&bytes, "p.png");
            let _ = screenshot::parse(&signed, "p.png");
        })?;
    }

    #[test]
    fn the_screenshot_reader_takes_mutated_screenshots(edits in edits()) {
        let bytes = mutate(&valid_shot(), &edits);
        bounded("screenshot::parse", || { let _ = screenshot::parse(&bytes, "p.png"); })?;
    }

    #[test]
    fn the_screenshot_reader_takes_arbitrary_metadata(
        scene in any::<String>(),
        camera in "(Camera\\(|\\(|name|eye|target|fov_y_deg|near|far|: |, |\"|[-0-9.eE]|NaN|inf|\\))*",
        view in any::<String>(),
    ) {
        let bytes = shot_with(&scene, &camera, &view);
        bounded("screenshot::parse", || { let _ = screenshot::parse(&bytes, "p.png"); })?;
    }
}
