//! The debugger on the built-in toon shader: at a pixel on each material of the default scene, the
//! N·L its trace records for each light equals the pixel inspector's, its output is the pixel the
//! scene pass drew, the frame is the same with the debugger as without (a post pass traced too),
//! and a second trace of the same variant builds no pipeline.

use crate::common;

use serde_json::Value;
use toonbox::document::{Document, SceneSource};
use toonbox::render::trace::TracedPass;
use toonbox::render::{Renderer, View};

const SIZE: (u32, u32) = (320, 192);

fn islands() -> Document {
    Document::open(&SceneSource::default()).unwrap()
}

fn srgb(l: f64) -> f64 {
    toonbox::color::linear_to_srgb(l as f32) as f64
}

#[test]
fn the_toon_shaders_trace_agrees_with_the_inspector_on_every_material() {
    let (_turn, gpu) = common::counting_gpu();
    let doc = islands();
    let camera = doc.scene().camera(None).cloned().unwrap();
    let mut renderer = Renderer::new(gpu, doc.inputs(), SIZE.0, SIZE.1);
    renderer.settings.view = View::Final;
    let before = renderer.render_rgba(&camera).unwrap();
    // A grid of pixels, probed at once; one pixel per material the camera sees.
    let grid: Vec<(u32, u32)> = (0..12)
        .flat_map(|i| (0..8).map(move |j| (12 + i * 25, 10 + j * 23)))
        .collect();
    let probed = renderer.probe_pixels(&camera, &grid).unwrap();
    let mut seen = std::collections::BTreeMap::new();
    for p in &probed {
        let report = toonbox::inspect::report(doc.scene(), p, SIZE);
        if let Some(material) = report["material"].as_str() {
            seen.entry(material.to_string()).or_insert(report.clone());
        }
    }
    assert!(seen.len() >= 4, "materials seen: {:?}", seen.keys());
    let library = &doc.inputs().library;
    for (material, report) in &seen {
        let pixel = [
            report["pixel"][0].as_u64().unwrap() as u32,
            report["pixel"][1].as_u64().unwrap() as u32,
        ];
        let trace = renderer
            .trace(&camera, library, &TracedPass::Scene, pixel)
            .unwrap_or_else(|e| panic!("{material} at {pixel:?}: {e}"));
        let trace = serde_json::to_value(&trace).unwrap();
        let steps = trace["steps"].as_array().unwrap();
        let nl: Vec<f64> = (steps.iter())
            .filter(|s| s["function"] == "shade_terms_at" && s["name"] == "nl")
            .map(|s| s["value"].as_f64().unwrap())
            .collect();
        let inspected: Vec<f64> = (report["lights"].as_array().unwrap().iter())
            .map(|l| l["n_dot_l"].as_f64().unwrap())
            .collect();
        assert_eq!(
            nl.len(),
            inspected.len(),
            "{material}: {nl:?} vs {inspected:?}"
        );
        for (a, b) in nl.iter().zip(&inspected) {
            assert!(
                (a - b).abs() < 1e-5,
                "{material} at {pixel:?}: N·L {nl:?} vs the inspector's {inspected:?}"
            );
        }
        // The last value is the scene pass's pixel (8 bits, sRGB) within 1/255.
        let output = &trace["output"]["color"];
        let rendered = &trace["rendered"];
        assert!(
            output.is_array(),
            "{material} at {pixel:?}: no output in the trace ({} steps, lost {}, truncated {})",
            steps.len(),
            trace["lost"],
            trace["truncated"],
        );
        for c in 0..3 {
            let (o, r) = (output[c].as_f64().unwrap(), rendered[c].as_f64().unwrap());
            assert!(
                (srgb(o) - srgb(r)).abs() <= 1.0 / 255.0 + 1e-6,
                "{material}: {output} vs {rendered}"
            );
        }
        assert_eq!(trace["pass"], Value::from("shaders/scene/toon.wgsl"));
    }
    // A second trace of a pixel already traced builds nothing.
    let (_, report) = seen.iter().next().unwrap();
    let pixel = [
        report["pixel"][0].as_u64().unwrap() as u32,
        report["pixel"][1].as_u64().unwrap() as u32,
    ];
    let pipelines = gpu.created().pipelines;
    renderer
        .trace(&camera, library, &TracedPass::Scene, pixel)
        .unwrap();
    assert_eq!(
        gpu.created().pipelines,
        pipelines,
        "a second trace built pipelines"
    );
    // A post pass traced too (edges.wgsl, over the chain's own output)...
    let edges = (renderer.post.nodes().iter())
        .position(|n| n.shader == "shaders/post/edges.wgsl")
        .unwrap();
    let trace = renderer
        .trace(&camera, library, &TracedPass::Post(edges), pixel)
        .unwrap();
    assert!(!trace.steps.is_empty());
    // ...and the frame is the frame without the debugger.
    assert!(
        renderer.render_rgba(&camera).unwrap() == before,
        "tracing changed the frame"
    );
    // The sky: a clear answer.
    let sky = probed
        .iter()
        .find(|p| p.data.pixel[2] != 1)
        .expect("a pixel on the sky");
    let e = renderer
        .trace(
            &camera,
            library,
            &TracedPass::Scene,
            [sky.pixel.0, sky.pixel.1],
        )
        .unwrap_err();
    assert!(
        e.contains("the scene pass drew nothing") && e.contains("the sky is there"),
        "{e}"
    );
}

#[test]
fn a_pass_using_every_bind_group_the_adapter_allows_is_refused_with_a_reason() {
    let library = toonbox::shader::Library::new(toonbox::project::Project::builtin());
    let edges = toonbox::shader::compile(&library, "shaders/post/edges.wgsl", None).unwrap();
    // The post contract's groups 0 and 1: the trace needs a third.
    let e =
        toonbox::debug::instrument(&edges.module, &edges.info, "fs_main", (2, 2), false, &|_| 0)
            .err()
            .expect("instrumented with no group free");
    let message = e.to_string();
    assert!(
        message.contains("binds 2 bind groups (0 to 1)")
            && message.contains("the adapter allows 2"),
        "{message}"
    );
    assert!(
        toonbox::debug::instrument(&edges.module, &edges.info, "fs_main", (2, 3), false, &|_| 0)
            .is_ok()
    );
}
