//! Text that came from a file or the user, made safe to show. A file name, a glTF URI or a
//! material name can hold control characters: printed raw, `ESC[2J` clears the user's terminal
//! and `ESC]0;…` sets its title. Every message toonbox prints passes through [`terminal_safe`] at
//! the door (`report`, `main`'s error line, the progress lines), and the editor's panels show
//! messages through it too, so a control character appears as `\u{1b}`, never acts.

use std::borrow::Cow;
use std::path::Path;

/// Whether `c` must not reach a terminal as itself: C0 and C1 controls (C1 holds the one-byte
/// CSI, U+009B), DEL, and the bidirectional overrides that reorder what is shown.
fn is_unsafe(c: char) -> bool {
    c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

fn escaped(text: &str, keep: impl Fn(char) -> bool) -> Cow<'_, str> {
    if !text.chars().any(|c| is_unsafe(c) && !keep(c)) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match is_unsafe(c) && !keep(c) {
            true => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
            false => out.push(c),
        }
    }
    Cow::Owned(out)
}

/// A whole message for the terminal or a panel: line breaks and tabs kept, every other control
/// character written as `\u{…}`.
pub fn terminal_safe(text: &str) -> Cow<'_, str> {
    escaped(text, |c| c == '\n' || c == '\t')
}

/// One value inside a message (a name, a path): every control character escaped, line breaks
/// too, so the value cannot start a line that looks like toonbox's own.
pub fn shown(text: &str) -> Cow<'_, str> {
    escaped(text, |_| false)
}

/// A path as [`shown`] writes it.
pub fn shown_path(path: &Path) -> String {
    shown(&path.display().to_string()).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controls_are_escaped_and_plain_text_is_borrowed() {
        assert_eq!(terminal_safe("a\x1b[2Jb"), "a\\u{1b}[2Jb");
        assert_eq!(terminal_safe("t\x1b]0;title\x07"), "t\\u{1b}]0;title\\u{7}");
        assert_eq!(terminal_safe("csi \u{9b}2J"), "csi \\u{9b}2J");
        assert_eq!(terminal_safe("two\nlines\tkept"), "two\nlines\tkept");
        assert_eq!(shown("name\nerror: fake"), "name\\u{a}error: fake");
        assert_eq!(shown("rtl \u{202e}gnp.exe"), "rtl \\u{202e}gnp.exe");
        assert!(matches!(terminal_safe("château ✓"), Cow::Borrowed(_)));
    }
}
