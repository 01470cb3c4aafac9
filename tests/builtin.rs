//! The built-in project: the embedded table matches the repository, the committed assets are exactly
//! what the generator makes, and every built-in shader passes naga's validation.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use toonbox::scene::project::BUILTIN_FILES;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files_under(dir: &Path, out: &mut BTreeSet<String>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            files_under(&path, out);
        } else {
            out.insert(
                path.strip_prefix(root())
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/"),
            );
        }
    }
}

#[test]
fn embedded_table_matches_the_files_in_the_repository() {
    let mut on_disk = BTreeSet::new();
    for dir in ["scenes", "shaders", "assets"] {
        files_under(&root().join(dir), &mut on_disk);
    }
    let embedded: BTreeSet<String> = BUILTIN_FILES.iter().map(|(p, _)| p.to_string()).collect();
    assert_eq!(
        embedded, on_disk,
        "add new files to BUILTIN_FILES in src/scene/project.rs (or remove stale ones)"
    );
    for (path, bytes) in BUILTIN_FILES {
        assert_eq!(
            &std::fs::read(root().join(path)).unwrap(),
            bytes,
            "{path} is stale in the binary"
        );
    }
}

#[test]
fn committed_assets_are_what_the_generator_makes() {
    for (path, bytes) in toonbox::scene::generate::files() {
        let committed = std::fs::read(root().join(&path)).unwrap_or_else(|e| panic!("{path}: {e}"));
        if path.ends_with(".png") {
            let a = image::load_from_memory(&committed).unwrap().to_rgba8();
            let b = image::load_from_memory(&bytes).unwrap().to_rgba8();
            assert!(
                a == b,
                "{path}: committed pixels differ from the generator's; run `toonbox generate-assets .`"
            );
        } else {
            assert!(
                committed == bytes,
                "{path}: committed file differs from the generator's; run `toonbox generate-assets .`"
            );
        }
    }
    let total: usize = BUILTIN_FILES.iter().map(|(_, b)| b.len()).sum();
    assert!(
        total < 3_000_000,
        "built-in project is {total} bytes; keep it to a few MB"
    );
}

#[test]
fn every_builtin_shader_validates() {
    let shaders: Vec<_> = BUILTIN_FILES
        .iter()
        .filter(|(p, _)| p.ends_with(".wgsl"))
        .collect();
    assert!(shaders.len() >= 3);
    for (path, bytes) in shaders {
        let src = std::str::from_utf8(bytes).unwrap();
        if let Err(e) = toonbox::shader::validate(src, path) {
            panic!("{e}");
        }
    }
}

#[test]
fn a_broken_shader_is_reported_at_its_line_and_column() {
    let src = "@fragment\nfn fs_main() -> @location(0) vec4<f32> {\n    return vec4<f32>(1.0, 0.0, 0.0 1.0);\n}\n";
    match toonbox::shader::validate(src, "broken.wgsl") {
        Err(toonbox::shader::ShaderError::Invalid {
            line,
            column,
            rendered,
            ..
        }) => {
            assert_eq!((line, column), (3, 36), "{rendered}");
            assert!(rendered.contains("broken.wgsl"), "{rendered}");
        }
        other => panic!("expected a diagnostic, got {other:?}"),
    }
}
