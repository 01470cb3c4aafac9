//! toonbox: a playground for cartoon (cel-shaded, non-photorealistic) real-time rendering.
//!
//! Data flow (the README's "Layout" names every module):
//!
//! ```text
//! scenes/*.ron ─► scene::Scene ─────────────┐
//! assets/ (OBJ via tobj, PNG via image) ────┤
//! shaders/**/*.wgsl ─► shader ──────────────┼─► render::Renderer ─► Frame (GPU textures)
//!                                           │        │                    │
//!                                           │   per-stage timings  egui viewport / PNG / bench
//! ```
//!
//! One renderer, three hosts: the editor (`app`, eframe), the command line (`cli`), and the tests.
//! `render` and `shader` never depend on egui.

pub mod app;
pub mod bench;
pub mod changes;
pub mod cli;
pub mod clock;
pub mod diagnostic;
pub mod document;
pub mod files;
pub mod numbers;
pub mod param;
pub mod project;
pub mod render;
pub mod scene;
pub mod screenshot;
pub mod shader;
