//! The scene contract's bind group layouts (`shader::contract::SCENE`): frame (camera, lights, ramp
//! atlas, shadows), material, object and the inspector's probe buffer. Built once by the renderer
//! and handed to everything that draws objects or binds against them — the scene pass, the hulls,
//! the debug views, the shadow pass and the scene on the GPU — so none of them imports another
//! for a layout.

use super::context::Gpu;
use super::gpu_util::bind_group_layouts;
use crate::shader::contract;

/// wgpu's handles are reference-counted: a clone is the same layout.
#[derive(Clone)]
pub struct SceneLayouts {
    pub frame: wgpu::BindGroupLayout,
    pub material: wgpu::BindGroupLayout,
    pub object: wgpu::BindGroupLayout,
    /// Group 3 of the probe pipelines (`render::probe`): the inspector's storage buffer.
    pub probe: wgpu::BindGroupLayout,
}

impl SceneLayouts {
    /// The same layouts `toonbox check` builds its pipelines with: one builder, one contract.
    pub fn new(gpu: &Gpu) -> SceneLayouts {
        let mut layouts = bind_group_layouts(&gpu.device, &contract::SCENE).into_iter();
        let (Some(frame), Some(material), Some(object), Some(probe)) = (
            layouts.next(),
            layouts.next(),
            layouts.next(),
            layouts.next(),
        ) else {
            unreachable!("the scene contract has groups 0 to 3")
        };
        SceneLayouts {
            frame,
            material,
            object,
            probe,
        }
    }
}
