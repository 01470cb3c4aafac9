//! The renderer: GPU context, targets, culling, one file per pass (each shaped by `pass::Pass`,
//! built from the registry in `shader::passes`), the post chain, readback, timings. What changed
//! comes in through `Renderer::apply` (`reload.rs`), which decides what to rebuild. Never depends on
//! egui, and imports no host: the editor, the CLI, the bench and the tests all drive the same
//! `Renderer`. GPU helpers shared by the passes are in `gpu_util`.

pub mod context;
pub mod cull;
pub mod debug_pass;
pub mod flood_pass;
mod frame;
mod frame_passes;
pub mod gpu_material;
pub mod gpu_mesh;
pub mod gpu_scene;
pub mod gpu_util;
pub mod hair_shadow_pass;
pub mod hull_pass;
pub mod light_gizmo_pass;
pub mod memory;
pub mod pass;
pub mod pipeline_check;
pub mod post_chain;
pub mod present_pass;
pub mod probe;
mod profiling;
pub mod readback;
mod reload;
mod renderer;
pub mod scene_layouts;
pub mod scene_pass;
pub mod shadow_fit;
pub mod shadow_maps;
pub mod shadow_pass;
pub mod silhouette_pass;
pub mod sky_pass;
pub mod targets;
pub mod timestamps;
pub mod trace;
pub mod trace_buffers;
pub mod uniforms;
pub mod variant;
pub mod view;

pub use context::{Created, Gpu, GpuError};
pub use frame::FrameInputs;
pub use pass::PassError;
pub use reload::{Applied, COMPILE_WAIT, PassKey};
pub use renderer::{FrameStats, RenderError, Renderer};
pub use timestamps::StageTimes;
pub use view::{Background, RenderSettings, View};
