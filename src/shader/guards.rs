//! Guards against shaders that would hang or overflow rather than fail: bracket nesting deeper than
//! naga's recursion can take (refused before parsing) and loops that can never end (a software GPU
//! runs them forever). Both are reported as diagnostics at the offending character.

use crate::diagnostic::{Diagnostic, Severity};

/// Bracket nesting beyond this is refused before naga sees it (naga recurses per level).
pub const MAX_NESTING: usize = 256;

/// A diagnostic at the first bracket nested deeper than `MAX_NESTING`, if any.
pub(crate) fn too_deep(path: &str, source: &str) -> Option<Diagnostic> {
    let mut depth = 0usize;
    let mut offset = 0;
    for line in source.split_inclusive('\n') {
        let code = line.split("//").next().unwrap_or("");
        for (i, c) in code.char_indices() {
            match c {
                '(' | '[' | '{' => {
                    depth += 1;
                    if depth > MAX_NESTING {
                        let at = offset + i;
                        return Some(Diagnostic::at(
                            path,
                            source,
                            at..at + 1,
                            Severity::Error,
                            format!("brackets nested more than {MAX_NESTING} deep"),
                            "too deep",
                            vec!["split the expression with `let` bindings".into()],
                        ));
                    }
                }
                ')' | ']' | '}' => depth = depth.saturating_sub(1),
                _ => {}
            }
        }
        offset += line.len();
    }
    None
}

/// Loops with no `break`, `break if`, `return` or `discard` anywhere in them never end: on a
/// software rasteriser that hangs the program, so they are refused. Reported at the loop keyword.
pub(crate) fn unbounded_loops(module: &naga::Module, source: &str, path: &str) -> Vec<Diagnostic> {
    let mut loops = Vec::new();
    let functions = module
        .functions
        .iter()
        .map(|(_, f)| f)
        .chain(module.entry_points.iter().map(|e| &e.function));
    for f in functions {
        if f.name
            .as_deref()
            .is_some_and(|n| n.contains("X_naga_oil_mod_X"))
        {
            continue;
        }
        collect_loops(&f.body, &mut loops);
    }
    let keywords = loop_keywords(source);
    let mut out = Vec::new();
    for (i, ends) in loops.iter().enumerate() {
        if !ends {
            let at = keywords.get(i).copied().unwrap_or(0);
            out.push(Diagnostic::at(
                path,
                source,
                at..at + 4,
                Severity::Error,
                "this loop can never end (it has no break, return or discard)",
                "unbounded loop",
                vec![
                    "an endless loop would hang the GPU; add a `break` (or `break if`) condition"
                        .into(),
                ],
            ));
        }
    }
    out
}

/// For every loop in `block`, in source order: whether it has a way out.
fn collect_loops(block: &naga::Block, out: &mut Vec<bool>) {
    for statement in block.iter() {
        match statement {
            naga::Statement::Loop {
                body,
                continuing,
                break_if,
            } => {
                let index = out.len();
                out.push(false);
                collect_loops(body, out);
                collect_loops(continuing, out);
                out[index] = break_if.is_some() || exits(body) || exits(continuing);
            }
            naga::Statement::Block(b) => collect_loops(b, out),
            naga::Statement::If { accept, reject, .. } => {
                collect_loops(accept, out);
                collect_loops(reject, out);
            }
            naga::Statement::Switch { cases, .. } => {
                cases.iter().for_each(|c| collect_loops(&c.body, out))
            }
            _ => {}
        }
    }
}

/// Whether `block` can leave the innermost enclosing loop (break / return / discard).
fn exits(block: &naga::Block) -> bool {
    leaves(block, true)
}

/// Whether `block` can leave its loop: by return or discard, or by `break` where `break_leaves`
/// (a `break` inside a nested switch or loop leaves only that).
fn leaves(block: &naga::Block, break_leaves: bool) -> bool {
    block.iter().any(|s| match s {
        naga::Statement::Return { .. } | naga::Statement::Kill => true,
        naga::Statement::Break => break_leaves,
        naga::Statement::Block(b) => leaves(b, break_leaves),
        naga::Statement::If { accept, reject, .. } => {
            leaves(accept, break_leaves) || leaves(reject, break_leaves)
        }
        naga::Statement::Switch { cases, .. } => cases.iter().any(|c| leaves(&c.body, false)),
        naga::Statement::Loop {
            body, continuing, ..
        } => leaves(body, false) || leaves(continuing, false),
        _ => false,
    })
}

/// Byte offsets of `loop`, `for` and `while` keywords outside comments, in order.
fn loop_keywords(source: &str) -> Vec<usize> {
    let mut out = Vec::new();
    let mut offset = 0;
    for line in source.split_inclusive('\n') {
        let code = line.split("//").next().unwrap_or("");
        let bytes = code.as_bytes();
        for kw in ["loop", "for", "while"] {
            for (i, _) in code.match_indices(kw) {
                let before = i.checked_sub(1).map(|j| bytes[j]);
                let after = bytes.get(i + kw.len()).copied();
                let ident =
                    |c: Option<u8>| c.is_some_and(|c| c.is_ascii_alphanumeric() || c == b'_');
                if !ident(before) && !ident(after) {
                    out.push(offset + i);
                }
            }
        }
        offset += line.len();
    }
    out.sort();
    out
}
