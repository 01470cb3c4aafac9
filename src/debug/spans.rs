//! Where a step is in the files the user wrote: a naga span of a composed module, as file, line
//! and column.
//!
//! A shader with imports is composed by naga_oil, whose spans are not offsets into the user's
//! text: each module's are offsets into its own parse string (a generated header of the items it
//! imports, then its preprocessed text), and an imported item's carry its module's number in the
//! bits above 21. The preprocessed text keeps every line of the file (directives become blanks,
//! imported names get a module suffix), so a line is exact once the header's length is known;
//! that length is found from the functions' argument names, whose spans name them exactly.
//! Which file an item is from is in its name: naga_oil suffixes an imported item with its
//! module's name. A file parsed directly (no imports) has exact spans.

use std::collections::{BTreeMap, HashMap};

use naga_oil::compose::Composer;
use naga_oil::compose::preprocess::Preprocessor;

use crate::shader::{Compiled, Library};

const SPAN_BITS: u32 = 21;
const DECORATION: &str = "X_naga_oil_mod_X";

/// A place in a file the user can open: 1-based line and column (in characters).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Location {
    pub file: String,
    pub line: u32,
    pub column: u32,
}

/// An imported name without naga_oil's module suffix (`FrameX_naga_oil_mod_X…X` → `Frame`).
pub fn plain_name(name: &str) -> String {
    match name.find(DECORATION) {
        Some(at) => name[..at].to_string(),
        None => name.to_string(),
    }
}

/// One file of a pass's shader: its text as written and as naga_oil preprocessed it.
struct File {
    path: String,
    source: String,
    /// The preprocessed text (lines as in `source`); None for a file parsed directly.
    preprocessed: Option<String>,
    /// naga_oil's suffix for this module's items (None: the pass's own file).
    suffix: Option<String>,
    /// The length of the header before the preprocessed text in the module's parse string.
    header: usize,
}

/// The files of one compiled pass shader, able to place its spans.
pub struct SourceMap {
    files: Vec<File>,
}

impl SourceMap {
    /// The pass's own file and each file it imports (read again from `library`), calibrated
    /// against `module`'s spans.
    pub fn new(compiled: &Compiled, library: &Library, module: &naga::Module) -> SourceMap {
        let direct = compiled.imports.is_empty()
            || compiled.source.len() >= crate::shader::compile::NAGA_OIL_MAX_SOURCE;
        let preprocess = |text: &str| {
            let text = text.replace("\r\n", "\n").replace('\r', "\n");
            (Preprocessor::default().preprocess(&text, &HashMap::new()))
                .map(|out| out.preprocessed_source)
                .ok()
        };
        let mut files = vec![File {
            path: compiled.path.clone(),
            source: compiled.source.clone(),
            preprocessed: if direct {
                None
            } else {
                preprocess(&compiled.source)
            },
            suffix: None,
            header: 0,
        }];
        if !direct {
            for path in &compiled.imports {
                let Ok(source) = library.read(path) else {
                    continue;
                };
                let (name, _, _) = naga_oil::compose::get_preprocessor_data(&source);
                let Some(name) = name else { continue };
                files.push(File {
                    path: path.clone(),
                    preprocessed: preprocess(&source),
                    source,
                    suffix: Some(Composer::decorated_name(Some(&name), "")),
                    header: 0,
                });
            }
        }
        let mut map = SourceMap { files };
        map.calibrate(module);
        map
    }

    /// Which file a function of the module is from, by its name.
    pub fn file_of(&self, function: Option<&str>) -> usize {
        let Some(name) = function else { return 0 };
        (self.files.iter())
            .position(|f| f.suffix.as_deref().is_some_and(|s| name.ends_with(s)))
            .unwrap_or(0)
    }

    /// Each file's header length: the most common difference between an argument's span and
    /// where that argument's name is in the function's preprocessed declaration.
    fn calibrate(&mut self, module: &naga::Module) {
        let functions = (module.functions.iter().map(|(_, f)| f))
            .chain(module.entry_points.iter().map(|e| &e.function));
        let mut votes: Vec<BTreeMap<usize, usize>> = vec![BTreeMap::new(); self.files.len()];
        for function in functions {
            let file = self.file_of(function.name.as_deref());
            let Some(text) = self.files[file].preprocessed.as_deref() else {
                continue;
            };
            let Some(name) = function.name.as_deref() else {
                continue;
            };
            let Some(at) = declaration(text, &plain_name(name)) else {
                continue;
            };
            for (h, expr) in function.expressions.iter() {
                let naga::Expression::FunctionArgument(i) = *expr else {
                    continue;
                };
                let Some(arg) = function.arguments.get(i as usize) else {
                    continue;
                };
                let (Some(arg_name), Some(range)) = (
                    arg.name.as_deref(),
                    function.expressions.get_span(h).to_range(),
                ) else {
                    continue;
                };
                let span_start = range.start & ((1 << SPAN_BITS) - 1);
                if let Some(found) = word_after(text, at, arg_name)
                    && span_start >= found
                {
                    *votes[file].entry(span_start - found).or_default() += 1;
                }
            }
        }
        for (file, votes) in self.files.iter_mut().zip(votes) {
            if let Some((&header, _)) = votes.iter().max_by_key(|(_, n)| **n) {
                file.header = header;
            }
        }
    }

    /// Where `span` (of an expression or statement of a function from file `file`) is.
    pub fn locate(&self, file: usize, span: naga::Span) -> Option<Location> {
        let f = self.files.get(file)?;
        let range = span.to_range()?;
        let start = range.start & ((1 << SPAN_BITS) - 1);
        let (line, column) = match &f.preprocessed {
            None => line_column(&f.source, start),
            Some(text) => {
                let at = start.checked_sub(f.header)?;
                let (line, column) = line_column(text, at.min(text.len()));
                // Imported names are longer in the preprocessed line: count them out.
                let pre_line = text.lines().nth(line as usize - 1).unwrap_or("");
                let before: String = pre_line.chars().take(column as usize - 1).collect();
                let extra = decoration_chars(&before);
                (line, column.saturating_sub(extra).max(1))
            }
        };
        Some(Location {
            file: f.path.clone(),
            line,
            column,
        })
    }

    /// The text of a 1-based line of file `path` (for the editor's annotations).
    pub fn line_text(&self, path: &str, line: u32) -> Option<&str> {
        let f = self.files.iter().find(|f| f.path == path)?;
        f.source.lines().nth(line.checked_sub(1)? as usize)
    }
}

/// Where `fn name(` starts in `text`.
fn declaration(text: &str, name: &str) -> Option<usize> {
    let mut from = 0;
    while let Some(at) = text[from..].find("fn ") {
        let at = from + at;
        let rest = text[at + 3..].trim_start();
        let name_at = text.len() - rest.len();
        if rest.starts_with(name)
            && rest[name.len()..].trim_start().starts_with('(')
            && (at == 0 || !text.as_bytes()[at - 1].is_ascii_alphanumeric())
        {
            return Some(name_at);
        }
        from = at + 3;
    }
    None
}

/// The first whole-word `word` in `text` after `from`.
fn word_after(text: &str, from: usize, word: &str) -> Option<usize> {
    let is_ident = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    let bytes = text.as_bytes();
    let mut at = from;
    while let Some(found) = text.get(at..)?.find(word) {
        let start = at + found;
        let end = start + word.len();
        let before = start == 0 || !is_ident(bytes[start - 1]);
        let after = end >= bytes.len() || !is_ident(bytes[end]);
        if before && after {
            return Some(start);
        }
        at = end;
    }
    None
}

/// The 1-based line and column (in characters) of byte `at` of `text`.
fn line_column(text: &str, at: usize) -> (u32, u32) {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() as u32 + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = text[line_start..at].chars().count() as u32 + 1;
    (line, column)
}

/// The characters naga_oil's module suffixes add to `text` (`X_naga_oil_mod_X…X` each).
fn decoration_chars(text: &str) -> u32 {
    let mut extra = 0;
    let mut rest = text;
    while let Some(at) = rest.find(DECORATION) {
        let after = &rest[at + DECORATION.len()..];
        let end = after.find('X').map_or(after.len(), |i| i + 1);
        extra += (DECORATION.len() + end) as u32;
        rest = &after[end..];
    }
    extra
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_columns() {
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
        assert_eq!(declaration("fn a() {}\nfn ab(x: f32)", "ab"), Some(13));
        assert_eq!(word_after("x xy y x", 1, "x"), Some(7));
        assert_eq!(plain_name("FrameX_naga_oil_mod_XABCX"), "Frame");
        assert_eq!(decoration_chars("a: FrameX_naga_oil_mod_XABCX, "), 20);
    }
}
