//! Building a shader's pipelines against its pass contract without drawing anything: what
//! `toonbox check` does with a GPU (naga can't see everything a driver refuses). The layouts come
//! from the contract's slots through `gpu_util::bind_group_layouts`, the builder the passes draw with.

use super::context::Gpu;
use super::gpu_util::{bind_group_layouts, mesh_vertex_layout, shader_module, tint_vertex_layout};
use super::targets::DEPTH_FORMAT;
use crate::shader::Compiled;
use crate::shader::contract::Contract;

/// Creates every pipeline `contract` implies for `shader`, inside error scopes. Without a contract,
/// only the shader module is created.
pub fn check(gpu: &Gpu, shader: &Compiled, contract: Option<&Contract>) -> Result<(), String> {
    let Some(contract) = contract else {
        return gpu.scoped(|device| drop(shader_module(device, "pipeline_check::module", shader)));
    };
    // Post passes draw after the shared full-screen vertex shader (the present pass's).
    let post_vertex = if contract.shared_vertex {
        Some(crate::shader::fullscreen_vertex())
    } else {
        None
    };
    gpu.scoped(|device| {
        let layouts = bind_group_layouts(device, contract);
        let refs: Vec<Option<&wgpu::BindGroupLayout>> = layouts.iter().map(Some).collect();
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("pipeline_check::pipeline_layout"),
            bind_group_layouts: &refs,
            immediate_size: 0,
        });
        let module = shader_module(device, "pipeline_check::module", shader);
        let vertex_module = post_vertex
            .as_ref()
            .map(|p| shader_module(device, "pipeline_check::vertex", p));
        let (vs_module, vs_entry) = match &vertex_module {
            Some(m) => (m, "vs_main"),
            None => (
                &module,
                contract
                    .entry_points
                    .iter()
                    .find(|e| e.stage == naga::ShaderStage::Vertex)
                    .map_or("vs_main", |e| e.name),
            ),
        };
        let vertex_layout = mesh_vertex_layout();
        let buffers = if contract.vertex_inputs.is_empty() {
            vec![]
        } else {
            vec![Some(vertex_layout), Some(tint_vertex_layout())]
        };
        for entry in contract
            .entry_points
            .iter()
            .filter(|e| e.stage == naga::ShaderStage::Fragment)
        {
            let targets: Vec<Option<wgpu::ColorTargetState>> = entry
                .outputs
                .iter()
                .map(|&(l, _)| Some(super::targets::format_at(l).into()))
                .collect();
            let depth = contract.depth_test.then(|| wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: Default::default(),
                bias: Default::default(),
            });
            let _pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("pipeline_check::pipeline"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: vs_module,
                    entry_point: Some(vs_entry),
                    compilation_options: Default::default(),
                    buffers: &buffers,
                },
                primitive: Default::default(),
                depth_stencil: depth,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(entry.name),
                    compilation_options: Default::default(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            });
        }
    })
}
