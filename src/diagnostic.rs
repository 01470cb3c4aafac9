//! One diagnostic type for everything a user writes or loads: shaders, scene files and assets.
//!
//! A `Diagnostic` knows its file, line and column (1-based; columns count characters, not bytes),
//! the length of the span in characters, a severity, the message, a label, notes and the text of
//! its source line. It stays data until it is shown: `render` (or `render_as`, with the path as the
//! caller names the file, as naga's `emit_to_string_with_path` does) makes the codespan-style text
//! (`error: …`, `--> file:line:col`, the source line and a caret under the span) that the CLI prints
//! and the editor's overlay shows.

use std::fmt;
use std::ops::Range;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Error,
    Warning,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        })
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    pub path: String,
    /// 1-based; 0 when the problem concerns the whole file.
    pub line: u32,
    /// 1-based, in characters.
    pub column: u32,
    /// Span length in characters (0 = a point).
    pub length: u32,
    pub severity: Severity,
    pub message: String,
    pub notes: Vec<String>,
    /// The source line and the span's label (none for a problem of the whole file).
    pub excerpt: Option<Box<Excerpt>>,
}

/// What a diagnostic shows of its source: the text of the span's line, and the label under it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Excerpt {
    pub line_text: String,
    /// Shown after the caret under the span.
    pub label: String,
}

impl Diagnostic {
    /// A diagnostic for the byte range `span` of `source` (clamped to the source, and to char
    /// boundaries), with an optional label under the caret.
    pub fn at(
        path: &str,
        source: &str,
        span: Range<usize>,
        severity: Severity,
        message: impl Into<String>,
        label: &str,
        notes: Vec<String>,
    ) -> Diagnostic {
        let message = message.into();
        let start = floor_char_boundary(source, span.start.min(source.len()));
        let end = floor_char_boundary(source, span.end.clamp(start, source.len()));
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[start..]
            .find('\n')
            .map_or(source.len(), |i| start + i);
        let line = source[..start].matches('\n').count() as u32 + 1;
        let column = source[line_start..start].chars().count() as u32 + 1;
        let length = source[start..end.min(line_end).max(start)].chars().count() as u32;
        let text = source[line_start..line_end].trim_end_matches('\r');
        Diagnostic {
            path: path.into(),
            line,
            column,
            length,
            severity,
            message,
            notes,
            excerpt: Some(Box::new(Excerpt {
                line_text: text.into(),
                label: label.into(),
            })),
        }
    }

    /// A diagnostic about a whole file (unreadable, missing, …).
    pub fn file(
        path: &str,
        severity: Severity,
        message: impl Into<String>,
        notes: Vec<String>,
    ) -> Diagnostic {
        Diagnostic {
            path: path.into(),
            line: 0,
            column: 0,
            length: 0,
            severity,
            message: message.into(),
            notes,
            excerpt: None,
        }
    }

    /// A diagnostic at a known line and column (e.g. from a parser that reports positions only).
    pub fn at_line(
        path: &str,
        source: &str,
        line: u32,
        column: u32,
        severity: Severity,
        message: impl Into<String>,
    ) -> Diagnostic {
        let offset = source
            .split_inclusive('\n')
            .take(line.saturating_sub(1) as usize)
            .map(str::len)
            .sum::<usize>();
        let line_text = source[offset.min(source.len())..]
            .lines()
            .next()
            .unwrap_or("");
        let byte_col: usize = line_text
            .chars()
            .take(column.saturating_sub(1) as usize)
            .map(char::len_utf8)
            .sum();
        let at = offset + byte_col;
        Diagnostic::at(path, source, at..at, severity, message, "", vec![])
    }

    /// Adds a note.
    pub fn with_note(mut self, note: impl Into<String>) -> Diagnostic {
        self.notes.push(note.into());
        self
    }

    /// The codespan-style text, naming the file by its path.
    pub fn render(&self) -> String {
        self.render_as(&self.path)
    }

    /// The codespan-style text, naming the file `shown` (the path as the user typed it).
    pub fn render_as(&self, shown: &str) -> String {
        let mut out = format!("{}: {}\n", self.severity, self.message);
        let Some(excerpt) = &self.excerpt else {
            out += &format!(" --> {shown}\n");
            for note in &self.notes {
                out += &format!("  = note: {note}\n");
            }
            return out;
        };
        let (line, column) = (self.line, self.column);
        let pad = " ".repeat(line.to_string().len());
        let text = &excerpt.line_text;
        out += &format!("{pad}--> {shown}:{line}:{column}\n{pad} |\n{line} | {text}\n");
        let lead: String = text
            .chars()
            .take(column.saturating_sub(1) as usize)
            .map(|c| if c == '\t' { '\t' } else { ' ' })
            .collect();
        let carets = "^".repeat(self.length.max(1) as usize);
        let label = if excerpt.label.is_empty() {
            String::new()
        } else {
            format!(" {}", excerpt.label)
        };
        out += &format!("{pad} | {lead}{carets}{label}\n");
        for note in &self.notes {
            out += &format!("{pad} = note: {note}\n");
        }
        out
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// `file:line:col` (or just the file).
    pub fn location(&self) -> String {
        if self.line == 0 {
            self.path.clone()
        } else {
            format!("{}:{}:{}", self.path, self.line, self.column)
        }
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render())
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_characters_and_the_caret_sits_under_the_span() {
        let src = "let a = 1;\nlet é = ünknown;\n";
        let start = src.find("ünknown").unwrap();
        let d = Diagnostic::at(
            "f.wgsl",
            src,
            start..start + "ünknown".len(),
            Severity::Error,
            "no such name",
            "here",
            vec!["a note".into()],
        );
        assert_eq!((d.line, d.column, d.length), (2, 9, 7));
        let text = d.render();
        assert!(text.contains("--> f.wgsl:2:9"), "{text}");
        assert!(
            text.contains("2 | let é = ünknown;\n  |         ^^^^^^^ here"),
            "{text}"
        );
        assert!(text.contains("= note: a note"));
        assert_eq!(d.location(), "f.wgsl:2:9");
        // Rendered at the edge with the caller's path.
        assert!(d.render_as("./f.wgsl").contains("--> ./f.wgsl:2:9"));
        // A changed severity shows: nothing was rendered early.
        let warning = Diagnostic {
            severity: Severity::Warning,
            ..d
        };
        assert!(warning.render().starts_with("warning: no such name"));
    }

    #[test]
    fn spans_past_the_end_or_inside_a_character_do_not_panic() {
        let src = "é";
        let d = Diagnostic::at("f", src, 1..99, Severity::Warning, "m", "", vec![]);
        assert_eq!((d.line, d.column), (1, 1));
        let d = Diagnostic::at_line("f", "a\nbc\n", 2, 2, Severity::Error, "m");
        assert_eq!((d.line, d.column), (2, 2));
    }
}
