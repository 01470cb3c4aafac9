//! toonbox: a playground for cartoon (cel-shaded, non-photorealistic) real-time rendering.
//!
//! Data flow (the README's "Layout" names every module):
//!
//! ```text
//! scenes/*.ron, assets/, shaders/ ─► document::Document ──inputs(), poll() → Changes──┐
//!   (scene + assets + library,          (watcher, dirty/autosave,                    ▼
//!    one problem store)                  problems)               render::Renderer::apply
//!                                                                  │ rebuilds what changed
//!                                                                  ▼
//!                               Frame (GPU textures) ─► egui viewport / PNG / bench
//! ```
//!
//! One renderer, three hosts: the editor (`app`, eframe), the command line (`cli`, `bench`), and
//! the tests. `render` imports no host and no `document`; `shader` imports no `scene`; the shared
//! types live in leaf modules (`changes`, `param`, `project`, `numbers`, `diagnostic`, `files`,
//! `error`: the hosts' one error type). The README's `**Layers, lowest first**` line is the order
//! `tests/library/architecture.rs` holds every import to.
//! `render` and `shader` never depend on egui.

pub mod app;
pub mod bake;
pub mod bench;
pub mod changes;
pub mod cli;
pub mod clock;
pub mod color;
pub mod debug;
pub mod diagnostic;
pub mod document;
pub mod error;
pub mod files;
pub mod inspect;
pub mod numbers;
pub mod offline;
pub mod param;
pub mod project;
pub mod render;
pub mod report;
pub mod scene;
pub mod screenshot;
pub mod shader;
pub mod text;
