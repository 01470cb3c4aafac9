//! `toonbox bench`: per-stage frame times beside floors measured in the same run.

use crate::cli::{CliError, SceneSource};

pub fn run(_source: &SceneSource, _size: (u32, u32), _frames: usize) -> Result<String, CliError> {
    Err(CliError::User("bench: not built yet".into()))
}
