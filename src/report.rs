//! What the command line tells the user on standard error: diagnostics and warnings as plain
//! rustc-style `error:` / `warning:` blocks — the same text `toonbox check` prints — coloured when
//! standard error is a terminal (and `NO_COLOR` is unset), never as log lines. `--quiet` hides
//! warnings; errors always show. `RUST_LOG` still turns the log on for debugging.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::diagnostic::{Diagnostic, Severity};

static QUIET: AtomicBool = AtomicBool::new(false);

/// Hide warnings from now on (`--quiet`).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

fn colour() -> bool {
    std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none()
}

/// `text` (a rendered diagnostic or a message starting with its severity) with the severity word
/// coloured: red errors, yellow warnings.
fn painted(text: &str) -> String {
    if !colour() {
        return text.to_string();
    }
    for (word, code) in [("error", "1;31"), ("warning", "1;33")] {
        if let Some(rest) = text.strip_prefix(word) {
            return format!("\x1b[{code}m{word}\x1b[0m{rest}");
        }
    }
    text.to_string()
}

/// Prints a diagnostic as `toonbox check` does (`shown`: the file as the user named it).
pub fn diagnostic_as(d: &Diagnostic, shown: &str) {
    if d.severity != Severity::Error && QUIET.load(Ordering::Relaxed) {
        return;
    }
    eprintln!(
        "{}",
        painted(&crate::text::terminal_safe(&d.render_as(shown)))
    );
}

/// Prints a diagnostic naming its file by its project path.
pub fn diagnostic(d: &Diagnostic) {
    diagnostic_as(d, &d.path);
}

/// Prints `warning: message` (unless quiet).
pub fn warning(message: &str) {
    if !QUIET.load(Ordering::Relaxed) {
        eprintln!(
            "{}",
            painted(&format!("warning: {}", crate::text::terminal_safe(message)))
        );
    }
}
