//! One shape for the passes of a frame. Each pass is one file (or, for the post chain, one folder)
//! and one struct owning its pipelines and layouts; it is built with `new` (from what it needs)
//! and implements `Pass`: which row of the registry it is (`shader::passes`: shader, contract,
//! stage), whether it draws in this frame, `record`, which opens its own labelled passes (and may
//! make what it draws into on first use: the chain's ping-pong outputs), and `rebuild` when the
//! registry marks its shader editable. The renderer records every pass that wants to, in the
//! registry's order, stage by stage, with one `Frame` describing what is being drawn.

use glam::Vec3;
use thiserror::Error;

use super::context::Gpu;
use super::gpu_scene::GpuScene;
use super::targets::Targets;
use super::timestamps::GpuTimer;
use super::view::{Background, View};
use crate::shader::Compiled;
use crate::shader::passes::PassId;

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

/// What every pass draws with: the device, the frame's targets and the scene on the GPU (the
/// benchmark times single post nodes over this alone); a `Frame` is one of these and what the
/// camera sees.
#[derive(Clone, Copy)]
pub struct Drawing<'a> {
    pub gpu: &'a Gpu,
    pub targets: &'a Targets,
    pub scene: &'a GpuScene,
}

/// What a pass records against: the targets, the scene on the GPU (`frame.gpu`, `frame.targets`,
/// `frame.scene`, through `Drawing`), what the camera sees, the view.
pub struct Frame<'a> {
    pub drawing: Drawing<'a>,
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
    /// Markers where the lights are are wanted (`RenderSettings::gizmos`).
    pub gizmos: bool,
    /// The post pass shown alone (on the scene colour) in the final view, if any.
    pub solo: Option<usize>,
    /// The post chain runs from this node on, over what the last frame left for the nodes before
    /// it (0: the whole chain).
    pub post_from: usize,
    /// When profiling: where the post chain marks the end of each node it draws (the renderer
    /// marks the stages).
    pub timer: Option<&'a mut GpuTimer>,
}

impl<'a> std::ops::Deref for Frame<'a> {
    type Target = Drawing<'a>;
    fn deref(&self) -> &Drawing<'a> {
        &self.drawing
    }
}

pub trait Pass {
    /// The registry's row for this pass (`shader::passes::PASSES`): its shader, its contract and
    /// the stage it runs in (the renderer records a stage's rows in the registry's order).
    fn id(&self) -> PassId;
    /// Whether the pass draws in `frame`.
    fn wanted(&self, frame: &Frame) -> bool;
    /// Records the pass into `encoder`.
    fn record(&mut self, encoder: &mut wgpu::CommandEncoder, frame: &mut Frame);
    /// Swaps in pipelines built from `shader` — only a pass the registry marks `editable` is ever
    /// asked (a project's copy of its shader draws) — keeping the last good ones when they fail.
    fn rebuild(&mut self, _gpu: &Gpu, _shader: &Compiled) -> Result<(), PassError> {
        Err(PassError::Unsupported(format!(
            "{} is built in: a project's copy is never drawn",
            self.id().shader()
        )))
    }
}
