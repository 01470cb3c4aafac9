//! The renderer: GPU context, targets, culling, one file per pass, readback, timings.
//! Never depends on egui: the editor, the CLI and the tests all drive the same `Renderer`.

pub mod context;
pub mod cull;
pub mod debug_pass;
pub mod gpu_scene;
pub mod gpu_util;
pub mod pass;
pub mod pipeline_check;
pub mod post_chain;
pub mod present_pass;
pub mod readback;
mod reload;
mod renderer;
pub mod scene_pass;
pub mod silhouette_pass;
pub mod sky_pass;
pub mod targets;
pub mod uniforms;
pub mod view;

pub use context::{Gpu, GpuError};
pub use reload::{Applied, COMPILE_WAIT, PassKey};
pub use renderer::{FrameStats, PassError, RenderError, Renderer, StageTimes};
pub use view::{Background, RenderSettings, View};
