//! The architecture, held as a test (as rust-analyzer's tidy tests hold its ARCHITECTURE.md): it
//! reads `src/` and fails on
//! - an import that runs up the layer order written in the README's Architecture section,
//! - an import circle between files of different folders (a circle inside one folder is one
//!   piece split across files; across folders it is a knot), and in `src/render/` any circle but
//!   the one of `impl Renderer` spread over its own files,
//! - a source file over 650 lines (generated tables excepted, by name).
//!
//! An import is a path that starts with `crate::`, `super::` or `self::`, in a `use` or in code;
//! it is resolved to the file of the longest module prefix it names.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const MAX_LINES: usize = 650;
/// Generated tables may be longer (none today).
const GENERATED: &[&str] = &[];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file under `src/`, as (path relative to the root, text).
fn sources() -> Vec<(String, String)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let mut paths = Vec::new();
    walk(&root().join("src"), &mut paths);
    paths.sort();
    let rel = |p: &Path| {
        p.strip_prefix(root())
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/")
    };
    paths
        .iter()
        .map(|p| (rel(p), std::fs::read_to_string(p).unwrap()))
        .collect()
}

/// `src/render/pass.rs` → `["render", "pass"]`; `src/render/mod.rs` → `["render"]`.
fn module_of(file: &str) -> Vec<String> {
    let inner = file
        .strip_prefix("src/")
        .unwrap()
        .strip_suffix(".rs")
        .unwrap();
    let mut parts: Vec<String> = inner.split('/').map(String::from).collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

/// The code with comments, strings and character literals blanked out (so a path in a doc
/// comment or a message is no import).
fn code_only(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(b' ');
        } else if b[i] == b'r' && (b.get(i + 1) == Some(&b'"') || b.get(i + 1) == Some(&b'#')) {
            // A raw string: r"…", r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&b'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&b'"') {
                out.push(b[i]);
                i += 1;
                continue;
            }
            let close: Vec<u8> = std::iter::once(b'"')
                .chain(std::iter::repeat_n(b'#', hashes))
                .collect();
            j += 1;
            while j < b.len() && !b[j..].starts_with(&close) {
                j += 1;
            }
            i = j + close.len();
            out.push(b' ');
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push(b' ');
        } else if b[i] == b'\'' {
            // A character literal ('x', '\n', '"'); otherwise a lifetime.
            if b.get(i + 1) == Some(&b'\\') {
                i += 2;
                while i < b.len() && b[i] != b'\'' {
                    i += 1;
                }
                i += 1;
            } else if b.get(i + 2) == Some(&b'\'') {
                i += 3;
            } else {
                out.push(b[i]);
                i += 1;
                continue;
            }
            out.push(b' ');
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Expands a use tree (`a::{b, c::{d, e}}`) into its paths.
fn expand(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        let path = tree.split(" as ").next().unwrap_or("").trim();
        return vec![path.to_string()];
    };
    let prefix = tree[..open].trim_end_matches("::").trim();
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let (mut items, mut depth, mut start) = (Vec::new(), 0, 0);
    for (k, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&inner[start..k]);
                start = k + 1;
            }
            _ => {}
        }
    }
    items.push(&inner[start..]);
    let mut out = Vec::new();
    for item in items.iter().filter(|i| !i.trim().is_empty()) {
        for sub in expand(item) {
            out.push(match sub.as_str() {
                "self" => prefix.to_string(),
                _ => format!("{prefix}::{sub}"),
            });
        }
    }
    out
}

/// The paths `code` names that start with `crate`, `super` or `self`, or with one of the file's
/// own child modules (`children`: a parent naming `child::x` imports the child), the latter as
/// `self::child::x`.
fn paths_in(code: &str, children: &BTreeSet<String>) -> Vec<String> {
    let mut out = Vec::new();
    // Use declarations, trees expanded.
    let mut rest = code;
    while let Some(at) = rest.find("use ") {
        let before = rest[..at].chars().next_back();
        rest = &rest[at + 4..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let end = rest.find(';').unwrap_or(rest.len());
        out.extend(expand(&rest[..end]));
    }
    // Paths in code.
    let bytes = code.as_bytes();
    let starts = ["crate", "super", "self"].into_iter().map(String::from);
    for start in starts.chain(children.iter().cloned()) {
        let start = format!("{start}::");
        for (at, _) in code.match_indices(&start) {
            if at > 0 && (bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_') {
                continue;
            }
            let end = code[at..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .map_or(code.len(), |e| at + e);
            // `a::{…}` and `a::*` are use trees: the `use` pass above expanded them.
            if !code[at..end].ends_with("::") {
                out.push(code[at..end].to_string());
            }
        }
    }
    let first = |p: &str| p.split("::").next().unwrap_or("").to_string();
    out.into_iter()
        .filter_map(|p| match first(&p).as_str() {
            "crate" | "super" | "self" => Some(p),
            child if children.contains(child) => Some(format!("self::{p}")),
            _ => None,
        })
        .collect()
}

/// `code` without its `#[cfg(test)] mod NAME { … }` blocks (comments and strings already blanked,
/// so the braces balance).
fn without_test_modules(code: &str) -> String {
    let mut out = String::with_capacity(code.len());
    let mut rest = code;
    while let Some(at) = rest.find("#[cfg(test)]") {
        let after = &rest[at + "#[cfg(test)]".len()..];
        let is_module = after.trim_start().starts_with("mod ");
        let open = after.find('{').filter(|_| is_module);
        let Some(open) = open else {
            out.push_str(&rest[..at + "#[cfg(test)]".len()]);
            rest = after;
            continue;
        };
        let mut depth = 0;
        let mut end = after.len();
        for (i, c) in after[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + i + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        out.push_str(&rest[..at]);
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

/// The files each file imports.
fn import_graph(files: &[(String, String)]) -> BTreeMap<String, BTreeSet<String>> {
    let modules: BTreeMap<Vec<String>, &str> = files
        .iter()
        .map(|(f, _)| (module_of(f), f.as_str()))
        .collect();
    // What each module re-exports from its children (`pub use child::Name;`): a path through the
    // re-export is an import of the child, not of the module that re-exports it.
    let mut reexports: BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>> = BTreeMap::new();
    for (file, text) in files {
        let me = module_of(file);
        let code = code_only(text);
        let mut rest = code.as_str();
        while let Some(at) = rest.find("pub use ") {
            rest = &rest[at + 8..];
            let end = rest.find(';').unwrap_or(rest.len());
            for path in expand(&rest[..end]) {
                let segs: Vec<&str> = path.split("::").collect();
                if segs.len() < 2 || matches!(segs[0], "crate" | "super" | "self") {
                    continue;
                }
                let mut target = me.clone();
                target.extend(segs.iter().map(|s| s.to_string()));
                let name = segs[segs.len() - 1].to_string();
                reexports
                    .entry(me.clone())
                    .or_default()
                    .insert(name, target);
            }
        }
    }
    let mut graph = BTreeMap::new();
    for (file, text) in files {
        let me = module_of(file);
        let is_dir = file.ends_with("/mod.rs") || file == "src/lib.rs";
        // `super` of a file is its folder's module; of a mod.rs, the folder above.
        let parent = me[..me.len().saturating_sub(1)].to_vec();
        let mut targets = BTreeSet::new();
        // Modules declared inside this one (a folder's files, for a mod.rs).
        let children: BTreeSet<String> = (modules.keys())
            .filter(|m| is_dir && m.len() == me.len() + 1 && m.starts_with(&me))
            .map(|m| m[me.len()].clone())
            .collect();
        // A file's unit tests (`#[cfg(test)] mod tests { … }`) are no part of the architecture,
        // and their `super` is the file itself.
        let code = without_test_modules(&code_only(text));
        for path in paths_in(&code, &children) {
            let mut segs: Vec<&str> = path.split("::").collect();
            let mut base = match segs[0] {
                "crate" => vec![],
                "self" if is_dir => me.clone(),
                "self" => continue,
                _ => parent.clone(),
            };
            segs.remove(0);
            while segs.first() == Some(&"super") {
                base.pop();
                segs.remove(0);
            }
            base.extend(segs.iter().map(|s| s.to_string()));
            let found = resolve(&modules, &reexports, base);
            if let Some(target) = found.filter(|t| *t != file) {
                targets.insert(target.to_string());
            }
        }
        graph.insert(file.clone(), targets);
    }
    graph
}

/// The file a module path names: the longest module prefix, followed through its re-exports.
fn resolve<'a>(
    modules: &BTreeMap<Vec<String>, &'a str>,
    reexports: &BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>>,
    mut path: Vec<String>,
) -> Option<&'a str> {
    for _ in 0..8 {
        let n = (0..=path.len())
            .rev()
            .find(|n| modules.contains_key(&path[..*n]))?;
        let through = (path.get(n))
            .and_then(|name| reexports.get(&path[..n])?.get(name))
            .cloned();
        match through {
            Some(mut target) => {
                target.extend(path[n + 1..].iter().cloned());
                path = target;
            }
            None => return modules.get(&path[..n]).copied(),
        }
    }
    None
}

/// The layers, lowest first, from the README's line `**Layers, lowest first**: …` (modules in
/// backticks; `<` between layers).
fn layers() -> BTreeMap<String, usize> {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let line = readme
        .lines()
        .find(|l| l.starts_with("**Layers, lowest first**"))
        .expect("the README's Architecture section has a '**Layers, lowest first**' line");
    let order = line.split_once(':').unwrap().1;
    let mut rank = BTreeMap::new();
    for (k, layer) in order.split('<').enumerate() {
        for name in layer.split('`').skip(1).step_by(2) {
            rank.insert(name.to_string(), k);
        }
    }
    assert!(
        rank.len() > 10,
        "the layers line names too few modules: {line}"
    );
    rank
}

/// Strongly connected components with more than one file (Tarjan).
fn circles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct State<'a> {
        graph: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a str) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on.insert(v);
        let graph = s.graph;
        for w in graph.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !s.index.contains_key(w) {
                visit(s, w);
                let low = s.low[v].min(s.low[w]);
                s.low.insert(v, low);
            } else if s.on.contains(w) {
                let low = s.low[v].min(s.index[w]);
                s.low.insert(v, low);
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on.remove(w);
                component.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.out.push(component);
            }
        }
    }
    let mut s = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !s.index.contains_key(v.as_str()) {
            visit(&mut s, v);
        }
    }
    s.out
}

fn folder(file: &str) -> &str {
    file.rsplit_once('/').map_or("", |(d, _)| d)
}

#[test]
fn no_import_runs_up_the_layers() {
    let files = sources();
    let rank = layers();
    let graph = import_graph(&files);
    let top = |file: &str| module_of(file).first().cloned().unwrap_or_default();
    let mut wrong = Vec::new();
    for (file, targets) in &graph {
        let from = top(file);
        if from.is_empty() {
            continue; // lib.rs declares the modules
        }
        let Some(&mine) = rank.get(&from) else {
            wrong.push(format!(
                "{file}: module `{from}` is in no layer of the README"
            ));
            continue;
        };
        for target in targets {
            let to = top(target);
            match rank.get(&to) {
                Some(&theirs) if theirs > mine => {
                    wrong.push(format!("{file} imports {target}: `{from}` is below `{to}`"))
                }
                None if !to.is_empty() => wrong.push(format!(
                    "{target}: module `{to}` is in no layer of the README"
                )),
                _ => {}
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports that run up the layers:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn no_import_circle_crosses_folders() {
    let graph = import_graph(&sources());
    let mut wrong = Vec::new();
    let mut render_circles = Vec::new();
    for circle in circles(&graph) {
        let folders: BTreeSet<&str> = circle.iter().map(|f| folder(f)).collect();
        if folders.len() > 1 {
            wrong.push(format!("a circle across folders: {}", circle.join(" → ")));
        } else if folders.contains("src/render") {
            render_circles.push(circle);
        }
    }
    // In render/, only `impl Renderer` spread over its own files may be one.
    match render_circles.as_slice() {
        [] => {}
        [one] if one.contains(&"src/render/renderer.rs".to_string()) => {
            for file in one.iter().filter(|f| !f.ends_with("/renderer.rs")) {
                let text = &sources().into_iter().find(|(f, _)| f == file).unwrap().1;
                let code = code_only(text);
                assert!(
                    code.contains("impl Renderer {"),
                    "{file} is in the renderer's circle but holds no `impl Renderer`"
                );
            }
        }
        more => wrong.push(format!(
            "src/render/ has more than the renderer's circle: {more:?}"
        )),
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn no_source_file_is_over_650_lines() {
    let long: Vec<String> = sources()
        .iter()
        .filter(|(f, _)| !GENERATED.contains(&f.as_str()))
        .map(|(f, text)| (f, text.lines().count()))
        .filter(|(_, n)| *n > MAX_LINES)
        .map(|(f, n)| format!("{f}: {n} lines"))
        .collect();
    assert!(
        long.is_empty(),
        "split these by responsibility:\n{}",
        long.join("\n")
    );
}

/// The checker itself: a knot it must see, in files made for the purpose.
#[test]
fn the_checker_sees_an_upward_import_and_a_circle() {
    let files =
        vec![
        ("src/a/mod.rs".to_string(), "use crate::b::Thing;".to_string()),
        (
            "src/b/mod.rs".to_string(),
            "// use crate::c::X; is a comment\nfn f() { let s = \"crate::c::Y\"; crate::a::g(); }"
                .to_string(),
        ),
        ("src/c/one.rs".to_string(), "use super::{two::{self, T}};".to_string()),
        ("src/c/two.rs".to_string(), "use super::one::U;".to_string()),
        ("src/c/mod.rs".to_string(), "mod one; mod two;".to_string()),
        // A parent naming its child (`inner::f`) imports it: with the child naming a file of
        // another folder that imports the parent, a circle across folders.
        ("src/d/mod.rs".to_string(), "mod inner; fn g() { inner::f(); }".to_string()),
        ("src/d/inner.rs".to_string(), "use crate::e::H;".to_string()),
        ("src/e/mod.rs".to_string(), "use crate::d::g;".to_string()),
        // A unit-test module's imports are left out; what follows it still counts.
        (
            "src/f/mod.rs".to_string(),
            "#[cfg(test)]\nmod tests { use crate::a::x; }\nfn h() { crate::b::y(); }".to_string(),
        ),
    ];
    let graph = import_graph(&files);
    assert_eq!(
        graph["src/a/mod.rs"],
        BTreeSet::from(["src/b/mod.rs".to_string()])
    );
    assert_eq!(
        graph["src/b/mod.rs"],
        BTreeSet::from(["src/a/mod.rs".to_string()])
    );
    assert_eq!(
        graph["src/c/one.rs"],
        BTreeSet::from(["src/c/two.rs".to_string()])
    );
    assert_eq!(
        graph["src/d/mod.rs"],
        BTreeSet::from(["src/d/inner.rs".to_string()])
    );
    let found = circles(&graph);
    assert_eq!(found.len(), 3, "{found:?}");
    assert!(
        found
            .iter()
            .any(|c| c == &["src/d/inner.rs", "src/d/mod.rs", "src/e/mod.rs"])
    );
    assert!(found.iter().any(|c| c == &["src/a/mod.rs", "src/b/mod.rs"]));
    assert!(found.iter().any(|c| c == &["src/c/one.rs", "src/c/two.rs"]));
}
