//! Shaders: where their sources come from (`library`), the guarded compile path with imports and
//! diagnostics (`compile`), pass contracts (`contract`), parameter reflection (`reflect`) and the
//! file watcher that drives live reload (`watcher`).
//!
//! Built-in shaders are embedded in the binary; a project's `shaders/` on disk take precedence.
//! A shader reaches wgpu only after it composed, parsed, validated and matched its pass contract.

pub mod compile;
pub mod contract;
mod guards;
pub mod library;
pub mod reflect;
pub mod watcher;

pub use compile::{Compiled, compile};
pub use library::Library;
