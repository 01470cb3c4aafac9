//! The built-in project: the embedded table matches the repository, the committed assets are exactly
//! what the generator makes, and every built-in shader passes naga's validation.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use toonbox::project::BUILTIN_FILES;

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
        "add new files to BUILTIN_FILES in src/project.rs (or remove stale ones)"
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
fn every_builtin_shader_compiles_against_its_contract() {
    let library = toonbox::shader::Library::default();
    let passes: Vec<&str> = BUILTIN_FILES
        .iter()
        .map(|(p, _)| *p)
        .filter(|p| p.ends_with(".wgsl") && !p.starts_with("shaders/common/"))
        .collect();
    assert!(passes.len() >= 3);
    for path in passes {
        let contract = toonbox::shader::passes::contract_for(path);
        // The registry's built-in passes (shadows, silhouettes, debug lines) have fixed layouts.
        let internal = matches!(
            toonbox::shader::passes::role_of(path),
            Some(toonbox::shader::passes::Role::Pass(id)) if !id.pass().editable
        );
        assert!(
            contract.is_some() || internal,
            "{path} has no pass contract"
        );
        if let Err(diagnostics) = toonbox::shader::compile(&library, path, contract) {
            panic!(
                "{}",
                diagnostics.iter().map(|d| d.render()).collect::<String>()
            );
        }
    }
}
