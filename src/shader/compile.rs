//! The guarded compile path: read → compose imports (naga_oil) → parse + validate (naga) → pass
//! contract → unbounded-loop check. Parsing and validation run on a worker thread with a large
//! stack under `catch_unwind`: naga still has panics and deep-recursion failures on hostile input,
//! and nothing a user writes may take toonbox down. Every failure is a `Diagnostic` pointing at the
//! file and line the user wrote, through imports. GLSL 450 fragment shaders (`.frag`) go through
//! naga's GLSL front end with the same diagnostics (no imports).

use std::collections::BTreeMap;

use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, ComposerError, ComposerErrorInner, ErrSource,
    NagaModuleDescriptor,
};

use super::contract::{self, Contract};
use super::guards::{too_deep, unbounded_loops};
use super::library::Library;
use crate::diagnostic::{Diagnostic, Severity};

/// A shader that passed every check, ready for pipeline creation.
#[derive(Debug, Clone)]
pub struct Compiled {
    pub path: String,
    pub module: naga::Module,
    pub info: naga::valid::ModuleInfo,
    /// The user's file as read (for reflection annotations and diagnostics).
    pub source: String,
    /// Project-relative paths of the imported files (transitively).
    pub imports: Vec<String>,
}

impl Compiled {
    /// The frame buffers `contract` gives the pass that its entry points read (naga's analysis of
    /// each entry point, through the functions it calls).
    pub fn reads(
        &self,
        contract: &super::contract::Contract,
    ) -> std::collections::BTreeSet<super::contract::FrameBuffer> {
        let mut out = std::collections::BTreeSet::new();
        for (index, _) in self.module.entry_points.iter().enumerate() {
            let info = self.info.get_entry_point(index);
            for (handle, var) in self.module.global_variables.iter() {
                let (Some(binding), false) = (&var.binding, info[handle].is_empty()) else {
                    continue;
                };
                out.extend(
                    contract
                        .slots
                        .iter()
                        .filter(|s| s.group == binding.group && s.binding == binding.binding)
                        .filter_map(|s| s.buffer),
                );
            }
        }
        out
    }
}

pub use super::guarded::{COMPILE_BUDGET, GuardError, guarded};

/// A composable module of `shaders/common/`.
#[derive(Debug, Clone)]
struct CommonModule {
    path: String,
    source: String,
    name: String,
    imports: Vec<String>,
}

fn import_names(source: &str) -> Vec<String> {
    let mut names: Vec<String> = naga_oil::compose::get_preprocessor_data(source)
        .1
        .into_iter()
        .map(|i| i.import)
        .collect();
    // naga_oil lists only the imports the code uses; an `#import` whose items are all unused must
    // still be composed (naga alone cannot read the directive and would report "found `#`").
    for line in source.lines() {
        if let Some(rest) = line.trim_start().strip_prefix("#import") {
            let path: String = rest
                .trim_start()
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            let path = path.trim_end_matches(':');
            let known = |n: &String| path == n || path.starts_with(&format!("{n}::"));
            if !path.is_empty() && !names.iter().any(known) {
                names.push(path.to_string());
            }
        }
    }
    names
}

/// Byte offset of the `#import` line naming `module` in `source`.
fn import_position(source: &str, module: &str) -> usize {
    let mut offset = 0;
    for line in source.split_inclusive('\n') {
        if line.trim_start().starts_with("#import") && line.contains(module) {
            return offset + line.find("#import").unwrap_or(0);
        }
        offset += line.len();
    }
    0
}

/// The import's module name as written (`toonbox::frame::Frame` → the module `toonbox::frame`).
fn resolve<'a>(
    import: &str,
    modules: &'a BTreeMap<String, CommonModule>,
) -> Option<&'a CommonModule> {
    let mut name = import.to_string();
    loop {
        if let Some(m) = modules.get(&name) {
            return Some(m);
        }
        let (head, _) = name.rsplit_once("::")?;
        name = head.to_string();
    }
}

/// Compiles a project shader. `contract`: the pass layout it must fit (none = plain WGSL/GLSL).
pub fn compile(
    library: &Library,
    path: &str,
    contract: Option<&Contract>,
) -> Result<Compiled, Vec<Diagnostic>> {
    let source = library.read(path).map_err(|d| vec![d])?;
    if path.ends_with(".frag") {
        return compile_glsl(path, source, contract);
    }
    // Every common module, by its #define_import_path name.
    let mut modules = BTreeMap::new();
    for common in library.list("shaders/common") {
        let Ok(text) = library.read(&common) else {
            continue;
        };
        let (name, imports, _) = naga_oil::compose::get_preprocessor_data(&text);
        if let Some(name) = name {
            let imports = imports.into_iter().map(|i| i.import).collect();
            modules.insert(
                name.clone(),
                CommonModule {
                    path: common,
                    source: text,
                    name,
                    imports,
                },
            );
        }
    }
    // The imports the file needs, in dependency order; a missing module or a cycle is a diagnostic
    // at the `#import` line (naga_oil would recurse into a cycle).
    let mut order: Vec<CommonModule> = Vec::new();
    let mut visiting = Vec::new();
    visit(
        path,
        &source,
        &import_names(&source),
        &modules,
        &mut visiting,
        &mut order,
    )?;

    if let Some(d) =
        too_deep(path, &source).or_else(|| order.iter().find_map(|m| too_deep(&m.path, &m.source)))
    {
        return Err(vec![d]);
    }
    let (main_path, main_source, deps) = (path.to_string(), source.clone(), order.clone());
    // Without imports, naga parses the file directly: exact spans, and no size limit (naga_oil's
    // spans cover 2 MB per module).
    let direct = order.is_empty() || source.len() >= NAGA_OIL_MAX_SOURCE;
    let result = guarded(COMPILE_BUDGET, move || {
        if direct {
            parse_and_validate(&main_path, &main_source)
        } else {
            compose_and_validate(&main_path, &main_source, &deps)
        }
    })
    .map_err(|e| vec![e.diagnostic(path, "shader")])?;
    let (module, info) = result?;
    finish(
        path,
        source,
        module,
        info,
        contract,
        order.into_iter().map(|m| m.path).collect(),
    )
}

fn visit(
    from_path: &str,
    from_source: &str,
    imports: &[String],
    modules: &BTreeMap<String, CommonModule>,
    visiting: &mut Vec<String>,
    order: &mut Vec<CommonModule>,
) -> Result<(), Vec<Diagnostic>> {
    for import in imports {
        let at = import_position(from_source, import);
        let Some(module) = resolve(import, modules) else {
            let known: Vec<&str> = modules.keys().map(String::as_str).collect();
            return Err(vec![Diagnostic::at(
                from_path,
                from_source,
                at..at + "#import".len(),
                Severity::Error,
                format!("import `{import}` not found"),
                "no module by that name",
                vec![format!("shaders/common/ provides: {}", known.join(", "))],
            )]);
        };
        if visiting.contains(&module.name) {
            let mut chain = visiting.clone();
            chain.push(module.name.clone());
            return Err(vec![Diagnostic::at(
                from_path,
                from_source,
                at..at + "#import".len(),
                Severity::Error,
                format!("import cycle: {}", chain.join(" → ")),
                "this import closes the cycle",
                vec![],
            )]);
        }
        if order.iter().any(|m| m.name == module.name) {
            continue;
        }
        visiting.push(module.name.clone());
        visit(
            &module.path,
            &module.source,
            &module.imports,
            modules,
            visiting,
            order,
        )?;
        visiting.pop();
        order.push(module.clone());
    }
    Ok(())
}

/// naga_oil encodes a module's spans in 21 bits.
pub(crate) const NAGA_OIL_MAX_SOURCE: usize = 1 << 21;

pub(crate) fn validator() -> naga::valid::Validator {
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
}

/// A validation error's message (the outer error and its innermost cause: "Entry point fs_main is
/// invalid: the type of … doesn't match …") and its notes (every cause, and span labels that are
/// not naga's internal handle names).
fn validation_text(e: &naga::WithSpan<naga::valid::ValidationError>) -> (String, Vec<String>) {
    let mut notes: Vec<String> = e
        .spans()
        .map(|(_, l)| l.to_string())
        .filter(|l| !l.is_empty() && !l.starts_with("naga::"))
        .collect();
    let mut cause: Option<&dyn std::error::Error> = std::error::Error::source(e.as_inner());
    let mut innermost = None;
    while let Some(c) = cause {
        notes.push(c.to_string());
        innermost = Some(c.to_string());
        cause = c.source();
    }
    let message = match innermost {
        Some(inner) => format!("{}: {inner}", e.as_inner()),
        None => e.as_inner().to_string(),
    };
    (message, notes)
}

/// A naga validation error as a diagnostic at its first span.
fn validation_diagnostic(
    path: &str,
    source: &str,
    e: &naga::WithSpan<naga::valid::ValidationError>,
) -> Diagnostic {
    let (message, notes) = validation_text(e);
    match e.spans().next().and_then(|(s, _)| s.to_range()) {
        Some(r) => Diagnostic::at(path, source, r, Severity::Error, message, "", notes),
        None => Diagnostic::file(path, Severity::Error, message, notes),
    }
}

fn parse_and_validate(
    path: &str,
    source: &str,
) -> Result<(naga::Module, naga::valid::ModuleInfo), Vec<Diagnostic>> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| {
        let mut labels = e.labels();
        let (span, label) = labels.next().map_or((None, String::new()), |(s, l)| {
            (s.to_range(), l.to_string())
        });
        let notes = labels
            .map(|(_, l)| l.to_string())
            .filter(|l| !l.is_empty())
            .collect();
        vec![match span {
            Some(r) => Diagnostic::at(path, source, r, Severity::Error, e.message(), &label, notes),
            None => Diagnostic::file(path, Severity::Error, e.message(), notes),
        }]
    })?;
    let info = validator()
        .validate(&module)
        .map_err(|e| vec![validation_diagnostic(path, source, &e)])?;
    Ok((module, info))
}

/// naga_oil renames imported items `NAMEX_naga_oil_mod_X<base32 module>X`: show `module::NAME`.
fn undecorate(text: &str, deps: &[CommonModule]) -> String {
    let mut out = text.to_string();
    for m in deps {
        let suffix = Composer::decorated_name(Some(&m.name), "");
        while let Some(at) = out.find(&suffix) {
            let start = out[..at]
                .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
                .map_or(0, |i| i + 1);
            let item = out[start..at].to_string();
            out.replace_range(start..at + suffix.len(), &format!("{}::{item}", m.name));
        }
    }
    out
}

fn compose_and_validate(
    path: &str,
    source: &str,
    deps: &[CommonModule],
) -> Result<(naga::Module, naga::valid::ModuleInfo), Vec<Diagnostic>> {
    let modules = deps.iter().map(|m| (&*m.name, &*m.path, &*m.source));
    let mut borrowed = super::composers::borrow(modules).map_err(|failed| {
        vec![composer_diagnostic(
            &failed.0.composer,
            &failed.1,
            path,
            source,
            deps,
        )]
    })?;
    let module = (borrowed.composer)
        .make_naga_module(NagaModuleDescriptor {
            source,
            file_path: path,
            ..Default::default()
        })
        .map_err(|e| {
            vec![composer_diagnostic(
                &borrowed.composer,
                &e,
                path,
                source,
                deps,
            )]
        })?;
    super::composers::give_back(borrowed);
    match validator().validate(&module) {
        Ok(info) => Ok((module, info)),
        Err(e) => Err(vec![validation_failure(path, source, deps, &e)]),
    }
}

/// A composed module that failed validation, as a diagnostic: composed again by a validating
/// composer, whose error maps back to the line the user wrote (rare, so the second compose costs
/// nothing that matters); naga's plain message where that one does not fail.
fn validation_failure(
    path: &str,
    source: &str,
    deps: &[CommonModule],
    e: &naga::WithSpan<naga::valid::ValidationError>,
) -> Diagnostic {
    let mut composer = Composer::default();
    for m in deps {
        let added = composer.add_composable_module(ComposableModuleDescriptor {
            source: &m.source,
            file_path: &m.path,
            ..Default::default()
        });
        if let Err(e) = added {
            return composer_diagnostic(&composer, &e, path, source, deps);
        }
    }
    let composed = composer.make_naga_module(NagaModuleDescriptor {
        source,
        file_path: path,
        ..Default::default()
    });
    match composed {
        Err(e) => composer_diagnostic(&composer, &e, path, source, deps),
        Ok(_) => Diagnostic::file(path, Severity::Error, e.as_inner().to_string(), vec![]),
    }
}

/// Maps a naga_oil error to the file the user wrote: the module it arose in (an import) or the
/// file itself, at the span naga reported.
fn composer_diagnostic(
    composer: &Composer,
    e: &ComposerError,
    path: &str,
    source: &str,
    deps: &[CommonModule],
) -> Diagnostic {
    let (file, raw, composed, offset) = match &e.source {
        ErrSource::Module { name, offset, .. } => {
            let m = deps.iter().find(|m| m.name == *name);
            let raw = m.map_or(String::new(), |m| m.source.clone());
            (
                m.map_or(name.clone(), |m| m.path.clone()),
                raw.clone(),
                e.source.source(composer).to_string(),
                *offset,
            )
        }
        ErrSource::Constructing {
            source: composed,
            offset,
            ..
        } => (
            path.to_string(),
            source.to_string(),
            composed.clone(),
            *offset,
        ),
    };
    let mask = |x: usize| (x & ((1 << 20) - 1)).saturating_sub(offset);
    let (span, message, notes): (Option<std::ops::Range<usize>>, String, Vec<String>) =
        match &e.inner {
            ComposerErrorInner::WgslParseError(p) => {
                let span = p.labels().next().and_then(|(s, _)| s.to_range());
                let notes = p
                    .labels()
                    .filter(|(_, l)| !l.is_empty())
                    .map(|(_, l)| l.to_string())
                    .collect();
                (
                    span.map(|r| mask(r.start)..mask(r.end)),
                    p.message().to_string(),
                    notes,
                )
            }
            ComposerErrorInner::ShaderValidationError(v)
            | ComposerErrorInner::HeaderValidationError(v) => {
                let span = v.spans().next().and_then(|(s, _)| s.to_range());
                let (message, notes) = validation_text(v);
                (span.map(|r| mask(r.start)..mask(r.end)), message, notes)
            }
            ComposerErrorInner::ImportNotFound(name, pos) => (
                Some(*pos..*pos),
                format!("import `{name}` not found"),
                vec![],
            ),
            other => (None, other.to_string(), vec![]),
        };
    let message = undecorate(&message, deps);
    let notes: Vec<String> = notes.iter().map(|n| undecorate(n, deps)).collect();
    let Some(span) = span else {
        return Diagnostic::file(&file, Severity::Error, message, notes);
    };
    // Positions are in the composer's preprocessed text, which keeps the lines of the file: take
    // the line and column there, and show them on the file as written.
    let composed_span = span.start.min(composed.len())..span.end.min(composed.len());
    let probe = Diagnostic::at(
        &file,
        &composed,
        composed_span.clone(),
        Severity::Error,
        "",
        "",
        vec![],
    );
    let mut d = Diagnostic::at_line(&file, &raw, probe.line, probe.column, Severity::Error, "");
    let label = notes.first().cloned().unwrap_or_default();
    let start = byte_offset(&raw, d.line, d.column);
    let end = start + composed[composed_span].len();
    d = Diagnostic::at(
        &file,
        &raw,
        start..end,
        Severity::Error,
        message,
        &label,
        notes.into_iter().skip(1).collect(),
    );
    d
}

fn byte_offset(source: &str, line: u32, column: u32) -> usize {
    let line_start: usize = source
        .split_inclusive('\n')
        .take(line.saturating_sub(1) as usize)
        .map(str::len)
        .sum();
    let rest = &source[line_start.min(source.len())..];
    line_start
        + rest
            .chars()
            .take(column.saturating_sub(1) as usize)
            .map(char::len_utf8)
            .sum::<usize>()
}

fn compile_glsl(
    path: &str,
    source: String,
    contract: Option<&Contract>,
) -> Result<Compiled, Vec<Diagnostic>> {
    let (p, src) = (path.to_string(), source.clone());
    let parsed = guarded(
        COMPILE_BUDGET,
        move || -> Result<(naga::Module, naga::valid::ModuleInfo), Vec<Diagnostic>> {
            let options = naga::front::glsl::Options::from(naga::ShaderStage::Fragment);
            let module = naga::front::glsl::Frontend::default()
                .parse(&options, &src)
                .map_err(|e| {
                    e.errors
                        .iter()
                        .map(|err| {
                            let r = err.meta.to_range().unwrap_or(0..0);
                            Diagnostic::at(
                                &p,
                                &src,
                                r,
                                Severity::Error,
                                err.kind.to_string(),
                                "",
                                vec![],
                            )
                        })
                        .collect::<Vec<_>>()
                })?;
            let info = validator()
                .validate(&module)
                .map_err(|e| vec![validation_diagnostic(&p, &src, &e)])?;
            Ok((module, info))
        },
    )
    .map_err(|e| vec![e.diagnostic(path, "GLSL")])?;
    let (mut module, info): (naga::Module, _) = parsed?;
    // naga names a GLSL fragment shader's entry point `main`; the post contract calls it `fs_main`.
    for e in module.entry_points.iter_mut() {
        if e.name == "main" && e.stage == naga::ShaderStage::Fragment {
            e.name = "fs_main".into();
        }
    }
    finish(path, source, module, info, contract, vec![])
}

fn finish(
    path: &str,
    source: String,
    module: naga::Module,
    info: naga::valid::ModuleInfo,
    contract: Option<&Contract>,
    imports: Vec<String>,
) -> Result<Compiled, Vec<Diagnostic>> {
    let mut diagnostics = Vec::new();
    if let Some(contract) = contract {
        diagnostics.extend(contract::check(contract, &module, &source, path));
    }
    diagnostics.extend(unbounded_loops(&module, &source, path));
    if diagnostics.is_empty() {
        Ok(Compiled {
            path: path.into(),
            module,
            info,
            source,
            imports,
        })
    } else {
        Err(diagnostics)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preprocessor_reports_imports() {
        // naga_oil reports the modules a file uses; an unused import is still listed.
        let src = "#import toonbox::cycle_a::value_a\n#import toonbox::frame::Frame\nfn f(x: Frame) -> f32 { return value_a(); }\n";
        let names = import_names(src);
        assert_eq!(names.len(), 2, "{names:?}");
        let unused = import_names("#import toonbox::fullscreen::FullscreenVertex\nfn f() {}\n");
        assert_eq!(unused, ["toonbox::fullscreen::FullscreenVertex"]);
    }
}
