//! One shape for the passes of a frame. Each pass is one file and one struct owning its pipelines
//! and layouts; it is built with `new` (from what it needs), swaps shaders with `rebuild` when its
//! shader is user-editable, and implements `Pass`: which stage of the registry it is, whether it
//! draws in this frame, and `record`, which opens its own labelled passes. The renderer records
//! every pass that wants to, stage by stage, with one `Frame` describing what is being drawn.

use glam::Vec3;
use thiserror::Error;

use super::context::Gpu;
use super::gpu_scene::GpuScene;
use super::targets::Targets;
use super::view::{Background, View};
use crate::shader::passes::Stage;

/// Why a pass could not be built.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum PassError {
    /// wgpu refused a shader that naga validated (its message).
    #[error("the GPU refused the shader: {0}")]
    Refused(String),
    /// The adapter lacks what the pass needs (compute, vertex storage buffers).
    #[error("{0}")]
    Unsupported(String),
}

/// What a pass records against: the targets, the scene on the GPU, what the camera sees, the view.
pub struct Frame<'a> {
    pub gpu: &'a Gpu,
    pub targets: &'a Targets,
    pub scene: &'a GpuScene,
    /// Which of the scene's objects the camera sees (by object index).
    pub visible: &'a [bool],
    pub eye: Vec3,
    pub view: View,
    /// The background after the view's own (`RenderSettings::effective_background`).
    pub background: Background,
    /// What the colour target is cleared to.
    pub clear: wgpu::Color,
    /// The shadow maps are out of date and shadows are on: the shadow pass draws them.
    pub shadow_maps_due: bool,
    /// Objects are shaded with their shadows (on, and some light casts them).
    pub shadows: bool,
}

pub trait Pass {
    /// When the pass runs (the registry's stage).
    fn stage(&self) -> Stage;
    /// Whether the pass draws in `frame`.
    fn wanted(&self, frame: &Frame) -> bool;
    /// Records the pass into `encoder`.
    fn record(&self, encoder: &mut wgpu::CommandEncoder, frame: &Frame);
}
