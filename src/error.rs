//! The one error type of the hosts (the editor, the command line, the bench, the offline
//! renderer): split by who can fix it. `HostError::User` is a bad path, file or option (exit 1,
//! one line, no backtrace); `HostError::NoGpu` means this machine has no usable adapter (exit 2).
//! A leaf, so every host and service can return it without importing another host; the
//! conversions from the layers' own errors live beside those errors (`render::context`,
//! `document`).

use thiserror::Error;

#[derive(Debug, Error)]
pub enum HostError {
    #[error("{0}")]
    User(String),
    #[error("{0}")]
    NoGpu(String),
    /// Stopped by Ctrl+C or SIGTERM between frames: every frame written is complete.
    #[error("{0}")]
    Interrupted(String),
    /// The GPU was lost or ran out of memory: the job may succeed on another machine.
    #[error("{0}")]
    Device(String),
}

impl HostError {
    /// A user error from anything printable.
    pub fn user(e: impl ToString) -> Self {
        HostError::User(e.to_string())
    }

    /// The process's exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            HostError::User(_) => 1,
            HostError::NoGpu(_) => 2,
            HostError::Interrupted(_) => 3,
            HostError::Device(_) => 4,
        }
    }
}
