//! Tests that run the `toonbox` binary: its subcommands, messages and exit codes, hostile files and outputs, offline sequences and videos, the farm job definitions on real engines.
//!
//! One binary per area keeps the build to a few links (see `.ci/run`); each file is a module.

#[path = "../common/mod.rs"]
mod common;

mod cli;
mod debugger;
mod farm;
mod hostile;
mod hostile_input;
mod offline;
mod video;
