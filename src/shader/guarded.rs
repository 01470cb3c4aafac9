//! Running naga where a hostile shader cannot take toonbox down: on a fresh thread with a large
//! stack (deep nesting must not overflow it), under `catch_unwind` (naga still panics on some
//! input), and within a time budget (naga is superlinear on some inputs). A failure is a
//! diagnostic; the last good shader keeps drawing.

use std::panic::AssertUnwindSafe;

use crate::diagnostic::{Diagnostic, Severity};

/// Stack for the compile thread: deep nesting in user input must not overflow it.
const COMPILE_STACK: usize = 256 << 20;

/// How long a compile may take before toonbox stops waiting for it (naga is superlinear on some
/// inputs: a 100k-statement function takes ~20 s). The last good shader keeps drawing.
pub const COMPILE_BUDGET: std::time::Duration = std::time::Duration::from_secs(10);

/// Why a guarded compile gave no result.
#[derive(Debug, Clone, PartialEq)]
pub enum GuardError {
    Panicked(String),
    TimedOut(std::time::Duration),
}

impl GuardError {
    /// The diagnostic for `path`; `compiler` names the front end ("shader", "GLSL").
    pub(crate) fn diagnostic(&self, path: &str, compiler: &str) -> Diagnostic {
        match self {
            GuardError::Panicked(panic) => Diagnostic::file(
                path,
                Severity::Error,
                format!("the {compiler} compiler crashed on this file: {panic}"),
                vec!["this is a bug in naga; toonbox kept the last good shader".into()],
            ),
            GuardError::TimedOut(budget) => Diagnostic::file(
                path,
                Severity::Error,
                format!(
                    "compiling this file took longer than {} s, so toonbox stopped waiting",
                    budget.as_secs()
                ),
                vec![
                    "toonbox kept the last good shader".into(),
                    "split very long functions, or generate less code".into(),
                ],
            ),
        }
    }
}

/// Runs `f` on a fresh thread with a large stack and waits at most `budget` for it; a panic or
/// a timeout is an error (a timed-out thread is left to finish on its own; its result is dropped).
pub fn guarded<T: Send + 'static>(
    budget: std::time::Duration,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<T, GuardError> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::Builder::new()
        .name("toonbox-shader-compile".into())
        .stack_size(COMPILE_STACK)
        .spawn(move || {
            let _ = tx.send(std::panic::catch_unwind(AssertUnwindSafe(f)));
        })
        .map_err(|e| GuardError::Panicked(format!("could not start the compile thread: {e}")))?;
    match rx.recv_timeout(budget) {
        Ok(Ok(value)) => Ok(value),
        Ok(Err(panic)) => Err(GuardError::Panicked(
            panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into()),
        )),
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => Err(GuardError::TimedOut(budget)),
        Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => Err(GuardError::Panicked(
            "the compile thread ended without a result".into(),
        )),
    }
}
