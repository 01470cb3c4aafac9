//! The broken-shader corpus (`tests/shaders/broken/`, made by `make_corpus.py`): each case replaces
//! the toon pass's shader in a live project. For every case: a diagnostic at exactly the expected
//! file, line and column, no panic, and the last good pipeline still renders the same image.

use crate::common;

use std::path::{Path, PathBuf};

use toonbox::changes::{Changes, Source};
use toonbox::document::{Document, SceneSource};
use toonbox::render::Renderer;

const TOON: &str = "shaders/scene/toon.wgsl";

struct Case {
    name: String,
    path: String,
    line: u32,
    column: u32,
    message: String,
    /// (project-relative path, contents); the first is the toon shader.
    files: Vec<(String, Vec<u8>)>,
}

fn parse(file: &Path) -> Case {
    let bytes = std::fs::read(file).unwrap();
    let name = file.file_stem().unwrap().to_string_lossy().to_string();
    let header_end = bytes.iter().position(|&b| b == b'\n').expect("header line");
    let header = std::str::from_utf8(&bytes[..header_end]).unwrap();
    let spec = header
        .strip_prefix("// expect: ")
        .unwrap_or_else(|| panic!("{name}: bad header"));
    let (location, message) = spec.split_once(' ').unwrap_or((spec, ""));
    let mut parts = location.rsplitn(3, ':');
    let column = parts.next().unwrap().parse().unwrap();
    let line = parts.next().unwrap().parse().unwrap();
    let path = parts.next().unwrap().to_string();
    let body = &bytes[header_end + 1..];
    let mut files = Vec::new();
    match std::str::from_utf8(body) {
        Ok(text) => {
            let mut sections = text.split("//// file: ");
            files.push((
                "shaders/scene/toon.wgsl".to_string(),
                sections.next().unwrap_or("").as_bytes().to_vec(),
            ));
            for section in sections {
                let (p, content) = section.split_once('\n').unwrap();
                files.push((p.to_string(), content.as_bytes().to_vec()));
            }
        }
        Err(_) => files.push(("shaders/scene/toon.wgsl".to_string(), body.to_vec())),
    }
    Case {
        name,
        path,
        line,
        column,
        message: message.to_string(),
        files,
    }
}

fn cases() -> Vec<Case> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/shaders/broken");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    paths.sort();
    let mut cases: Vec<Case> = paths.iter().map(|p| parse(p)).collect();
    // A file just under the shader size limit (generated here rather than committed): valid
    // comments, an error on the last line. And one of 5 MB: refused by its size, before parsing.
    let padding = "// padding padding padding padding padding padding padding padding padding\n";
    let limit = toonbox::files::FileKind::Shader.limit() as usize;
    let mut big = String::with_capacity(limit);
    while big.len() + padding.len() + 16 < limit {
        big.push_str(padding);
    }
    let last_line = big.lines().count() as u32 + 1;
    big.push_str("fn broken( {\n");
    cases.push(Case {
        name: "at_the_size_limit".into(),
        path: "shaders/scene/toon.wgsl".into(),
        line: last_line,
        column: 12,
        message: "expected".into(),
        files: vec![("shaders/scene/toon.wgsl".into(), big.into_bytes())],
    });
    let huge = padding.repeat((5 << 20) / padding.len());
    cases.push(Case {
        name: "five_megabytes".into(),
        path: "shaders/scene/toon.wgsl".into(),
        line: 0,
        column: 0,
        message: "too large for a shader (5.0 MiB; the limit is 256 KiB)".into(),
        files: vec![("shaders/scene/toon.wgsl".into(), huge.into_bytes())],
    });
    cases
}

#[test]
fn every_broken_shader_is_diagnosed_precisely_and_the_last_good_pipeline_keeps_drawing() {
    let cases = cases();
    assert!(
        cases.len() >= 60,
        "the corpus has only {} cases",
        cases.len()
    );
    let dir = std::env::temp_dir().join(format!("toonbox-corpus-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    toonbox::document::scaffold::init(&dir, false).unwrap();
    let doc = Document::open(&SceneSource {
        scene: Some(dir.join("scenes/islands.ron")),
        ..Default::default()
    })
    .unwrap();
    let inputs = doc.inputs();
    let mut renderer = Renderer::new(common::gpu(), inputs, 64, 64);
    assert!(
        renderer.diagnostics().is_empty(),
        "{:?}",
        renderer.diagnostics()
    );
    let toon = Source::File(TOON.to_string());
    let saved = |files: &[&str]| Changes {
        files: files.iter().map(|f| f.to_string()).collect(),
        ..Default::default()
    };
    let camera = doc.scene().camera(None).unwrap().clone();
    let before = renderer.render_rgba(&camera).unwrap();
    let original = std::fs::read(dir.join("shaders/scene/toon.wgsl")).unwrap();

    let mut failures = Vec::new();
    for case in &cases {
        for (path, bytes) in &case.files {
            std::fs::write(dir.join(path), bytes).unwrap();
        }
        let files: Vec<&str> = case.files.iter().map(|(p, _)| p.as_str()).collect();
        renderer.apply(&saved(&files), inputs);
        match renderer.problems().get(&toon) {
            None => failures.push(format!("{}: accepted, expected an error", case.name)),
            Some(diagnostics) => {
                let d = &diagnostics[0];
                let ok = d.path == case.path
                    && d.line == case.line
                    && d.column == case.column
                    && d.message.contains(&case.message);
                if !ok {
                    failures.push(format!(
                        "{}: expected {}:{}:{} \"{}\", got {}:{}:{} \"{}\"",
                        case.name,
                        case.path,
                        case.line,
                        case.column,
                        case.message,
                        d.path,
                        d.line,
                        d.column,
                        d.message
                    ));
                }
            }
        }
        // Drawn again from scratch: the pipeline kept is really the last good one.
        renderer.invalidate();
        let after = renderer.render_rgba(&camera).unwrap();
        if after != before {
            failures.push(format!(
                "{}: the image changed: the last good pipeline was not kept",
                case.name
            ));
        }
        for (path, _) in case.files.iter().skip(1) {
            let _ = std::fs::remove_file(dir.join(path));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
    // Restoring the good shader is accepted again, and its problems go.
    std::fs::write(dir.join(TOON), original).unwrap();
    let applied = renderer.apply(&saved(&[TOON]), inputs);
    assert_eq!(applied.rebuilt, vec![TOON.to_string()]);
    assert!(renderer.problems().is_empty(), "{:?}", renderer.problems());
    assert!(
        common::gpu().errors.lock().unwrap().is_empty(),
        "uncaptured GPU errors: {:?}",
        common::gpu().errors.lock().unwrap()
    );
}
