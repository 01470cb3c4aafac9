//! Shaders: where their sources come from (`library`), the pass registry (`passes`: every pass,
//! once, with its file, contract and stage), the guarded compile path with imports and diagnostics
//! (`compile`, on a guarded worker: `guarded`), pass contracts (`contract`), parameter reflection
//! (`reflect`) and the file watcher that drives live reload (`watcher`). Imports no `scene`.
//!
//! Built-in shaders are embedded in the binary; a project's `shaders/` on disk take precedence.
//! A shader reaches wgpu only after it composed, parsed, validated and matched its pass contract.

pub mod compile;
mod composers;
pub mod contract;
mod guarded;
mod guards;
pub mod library;
pub mod passes;
pub mod reflect;

pub use compile::{Compiled, compile};
pub use library::Library;

/// A built-in shader, compiled against `contract`. The built-in shaders are tested to compile
/// (`tests/library/builtin.rs`), so a failure here is a defect of the build, never of user input.
pub fn builtin(path: &str, contract: Option<&contract::Contract>) -> Compiled {
    compile(&Library::default(), path, contract)
        .unwrap_or_else(|d| panic!("the built-in {path} is tested to compile: {d:?}"))
}

/// The full-screen vertex shader every screen-space pass draws with (`vs_main` of the present pass).
pub fn fullscreen_vertex() -> Compiled {
    builtin(passes::PassId::Present.shader(), Some(&contract::PRESENT))
}
