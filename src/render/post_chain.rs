//! The post-processing chain: an ordered list of WGSL/GLSL passes from `shaders/post/`, each
//! reading the previous output and the scene's buffers (colour, depth, normal, id) and writing the
//! next, ping-ponging between two targets. Order, enabled flags and parameter values come from the
//! scene file (`Scene.post`); a pass's `Params` uniform is reflected from its shader.
//!
//! Pipelines are cached by shader path, so reordering, enabling, adding or removing passes never
//! rebuilds unrelated pipelines. A pass whose shader fails to compile keeps its last good pipeline;
//! one that never compiled is bypassed (the chain runs without it) and carries its diagnostics.

use std::collections::{BTreeMap, HashMap};

use super::context::Gpu;
use super::pipeline_check::bind_group_layouts;
use super::scene_pass::{buffer, shader_module};
use super::targets::{COLOR_FORMAT, Targets};
use crate::diagnostic::{Diagnostic, Severity};
use crate::scene::{ParamValue, PostPass};
use crate::shader::contract::POST;
use crate::shader::reflect::{self, ParamsLayout};
use crate::shader::{Compiled, Library, compile};

/// A compiled pass: its pipeline and reflected parameters.
struct Built {
    pipeline: wgpu::RenderPipeline,
    params: Option<ParamsLayout>,
    shader: Compiled,
}

/// One entry of the chain as it runs.
pub struct Node {
    pub shader: String,
    pub enabled: bool,
    /// Effective parameter values (stored ones where they fit, defaults elsewhere).
    pub values: BTreeMap<String, ParamValue>,
    /// What the scene file holds, including values of fields the shader no longer has.
    stored: BTreeMap<String, ParamValue>,
    /// Compile errors and parameter warnings for this entry.
    pub diagnostics: Vec<Diagnostic>,
    params_buffer: wgpu::Buffer,
}

pub struct PostChain {
    frame_layout: wgpu::BindGroupLayout,
    params_layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    vertex: wgpu::ShaderModule,
    sampler: wgpu::Sampler,
    white: wgpu::TextureView,
    /// Two ping-pong targets at the frame's size.
    outputs: Vec<(wgpu::Texture, wgpu::TextureView)>,
    built: HashMap<String, Built>,
    pub nodes: Vec<Node>,
    /// How many pipelines were built so far (chain edits must not rebuild unrelated ones).
    pub builds: usize,
}

/// Which texture holds a recorded chain's result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// No pass ran: the scene colour is the result.
    Scene,
    Ping(usize),
}

impl PostChain {
    pub fn new(gpu: &Gpu) -> PostChain {
        let device = &gpu.device;
        let mut layouts = bind_group_layouts(device, &POST).into_iter();
        let (frame_layout, params_layout) = match (layouts.next(), layouts.next()) {
            (Some(a), Some(b)) => (a, b),
            _ => unreachable!("the post contract has groups 0 and 1"),
        };
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("PostChain::pipeline_layout"),
            bind_group_layouts: &[Some(&frame_layout), Some(&params_layout)],
            immediate_size: 0,
        });
        let present = crate::shader::fullscreen_vertex();
        let vertex = shader_module(device, "PostChain::vertex", &present);
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("PostChain::sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let white = super::gpu_scene::upload_image(
            gpu,
            "PostChain::white",
            &crate::scene::assets::Image::solid([255; 4]),
            COLOR_FORMAT,
            false,
        );
        PostChain {
            frame_layout,
            params_layout,
            pipeline_layout,
            vertex,
            sampler,
            white,
            outputs: vec![],
            built: HashMap::new(),
            nodes: vec![],
            builds: 0,
        }
    }

    fn build(&self, gpu: &Gpu, shader: Compiled) -> Result<Built, Vec<Diagnostic>> {
        let params = reflect::reflect(&shader)?;
        let pipeline = gpu
            .scoped(|device| {
                let module = shader_module(device, "PostChain::module", &shader);
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some("PostChain::pipeline"),
                    layout: Some(&self.pipeline_layout),
                    vertex: wgpu::VertexState {
                        module: &self.vertex,
                        entry_point: Some("vs_main"),
                        compilation_options: Default::default(),
                        buffers: &[],
                    },
                    primitive: Default::default(),
                    depth_stencil: None,
                    multisample: Default::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &module,
                        entry_point: Some("fs_main"),
                        compilation_options: Default::default(),
                        targets: &[Some(COLOR_FORMAT.into())],
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            })
            .map_err(|e| {
                vec![Diagnostic::file(
                    &shader.path,
                    Severity::Error,
                    format!("the GPU refused the shader: {e}"),
                    vec![],
                )]
            })?;
        Ok(Built {
            pipeline,
            params,
            shader,
        })
    }

    /// Compiles `path` (if it changed) and swaps it in when it builds; diagnostics otherwise.
    /// `Ok(true)`: rebuilt.
    pub fn reload(
        &mut self,
        gpu: &Gpu,
        library: &Library,
        path: &str,
    ) -> Result<bool, Vec<Diagnostic>> {
        let compiled = compile(library, path, Some(&POST))?;
        self.install(gpu, path, compiled)
    }

    /// Builds a post shader compiled elsewhere (live reload compiles off the UI thread); false
    /// when its inputs are unchanged.
    pub fn install(
        &mut self,
        gpu: &Gpu,
        path: &str,
        compiled: Compiled,
    ) -> Result<bool, Vec<Diagnostic>> {
        if self
            .built
            .get(path)
            .is_some_and(|b| b.shader.inputs_hash == compiled.inputs_hash)
        {
            return Ok(false);
        }
        let built = self.build(gpu, compiled)?;
        self.builds += 1;
        self.built.insert(path.to_string(), built);
        Ok(true)
    }

    /// Makes the chain run `entries` (in order): compiles shaders not seen yet, merges stored
    /// parameter values, uploads the parameter buffers.
    pub fn set_entries(&mut self, gpu: &Gpu, library: &Library, entries: &[PostPass]) {
        let mut nodes = Vec::new();
        for entry in entries {
            let mut diagnostics = Vec::new();
            if !self.built.contains_key(&entry.shader)
                && let Err(found) = self.reload(gpu, library, &entry.shader)
            {
                diagnostics.extend(found);
            }
            let layout = self.built.get(&entry.shader).and_then(|b| b.params.clone());
            let (values, warnings) = match &layout {
                Some(l) => reflect::merge(l, &entry.params, &entry.shader),
                None => (BTreeMap::new(), vec![]),
            };
            diagnostics.extend(
                warnings
                    .into_iter()
                    .map(|w| Diagnostic::file(&entry.shader, Severity::Warning, w, vec![])),
            );
            let bytes = layout
                .as_ref()
                .map_or(vec![0; 16], |l| reflect::pack(l, &values));
            let params_buffer = buffer(
                &gpu.device,
                "PostChain::params",
                &bytes,
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            );
            nodes.push(Node {
                shader: entry.shader.clone(),
                enabled: entry.enabled,
                values,
                stored: entry.params.clone(),
                diagnostics,
                params_buffer,
            });
        }
        self.nodes = nodes;
    }

    /// The chain as scene entries to store back: effective values over what was stored.
    pub fn entries(&self) -> Vec<PostPass> {
        self.nodes
            .iter()
            .map(|n| {
                let mut params = n.stored.clone();
                reflect::store(&mut params, &n.values);
                PostPass {
                    shader: n.shader.clone(),
                    enabled: n.enabled,
                    params,
                }
            })
            .collect()
    }

    /// For each pass shader in use: the files it is made of.
    pub fn inputs(&self) -> BTreeMap<String, Vec<String>> {
        self.nodes
            .iter()
            .map(|n| {
                let imports = self
                    .built
                    .get(&n.shader)
                    .map(|b| b.shader.imports.clone())
                    .unwrap_or_default();
                (
                    n.shader.clone(),
                    std::iter::once(n.shader.clone()).chain(imports).collect(),
                )
            })
            .collect()
    }

    /// The reflected parameters of a pass's shader, once it has built.
    pub fn params_layout(&self, path: &str) -> Option<&ParamsLayout> {
        self.built.get(path).and_then(|b| b.params.as_ref())
    }

    pub fn is_built(&self, path: &str) -> bool {
        self.built.contains_key(path)
    }

    fn ensure_outputs(&mut self, device: &wgpu::Device, width: u32, height: u32) {
        if self
            .outputs
            .first()
            .is_some_and(|(t, _)| (t.width(), t.height()) == (width, height))
        {
            return;
        }
        self.outputs = (0..2)
            .map(|i| {
                let texture = device.create_texture(&wgpu::TextureDescriptor {
                    label: Some(if i == 0 {
                        "PostChain::ping"
                    } else {
                        "PostChain::pong"
                    }),
                    size: wgpu::Extent3d {
                        width,
                        height,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: COLOR_FORMAT,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                        | wgpu::TextureUsages::TEXTURE_BINDING
                        | wgpu::TextureUsages::COPY_SRC,
                    view_formats: &[],
                });
                let view = texture.create_view(&Default::default());
                (texture, view)
            })
            .collect();
    }

    pub fn output_texture<'a>(&'a self, output: Output, targets: &'a Targets) -> &'a wgpu::Texture {
        match output {
            Output::Ping(i) => &self.outputs[i].0,
            Output::Scene => &targets.color,
        }
    }

    pub fn output_view<'a>(
        &'a self,
        output: Output,
        targets: &'a Targets,
    ) -> &'a wgpu::TextureView {
        match output {
            Output::Ping(i) => &self.outputs[i].1,
            Output::Scene => &targets.color_view,
        }
    }

    /// Records every enabled, built pass in order. `only`: run just the passes it accepts, starting
    /// from white (the `edges` view). Returns where the result is.
    pub fn record(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        frame: &wgpu::Buffer,
        only: Option<&dyn Fn(&str) -> bool>,
    ) -> Output {
        self.ensure_outputs(&gpu.device, targets.width, targets.height);
        let runnable: Vec<usize> = (0..self.nodes.len())
            .filter(|&i| {
                let n = &self.nodes[i];
                n.enabled && self.built.contains_key(&n.shader) && only.is_none_or(|f| f(&n.shader))
            })
            .collect();
        let mut input = if only.is_some() {
            None
        } else {
            Some(Output::Scene)
        };
        let mut next = 0;
        for i in runnable {
            let previous = match input {
                Some(o) => self.output_view(o, targets),
                None => &self.white,
            };
            self.draw_node(gpu, encoder, targets, frame, i, previous, next);
            input = Some(Output::Ping(next));
            next = 1 - next;
        }
        input.unwrap_or(Output::Scene)
    }

    /// Records node `index` alone on the scene colour (the editor's solo view).
    pub fn record_solo(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        frame: &wgpu::Buffer,
        index: usize,
    ) -> Output {
        self.ensure_outputs(&gpu.device, targets.width, targets.height);
        if !self
            .nodes
            .get(index)
            .is_some_and(|n| self.built.contains_key(&n.shader))
        {
            return Output::Scene;
        }
        self.draw_node(gpu, encoder, targets, frame, index, &targets.color_view, 0);
        Output::Ping(0)
    }

    /// Records node `index` alone on a white input, enabled or not (for the benchmark).
    pub fn record_one(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        frame: &wgpu::Buffer,
        index: usize,
    ) {
        self.ensure_outputs(&gpu.device, targets.width, targets.height);
        if self
            .nodes
            .get(index)
            .is_some_and(|n| self.built.contains_key(&n.shader))
        {
            self.draw_node(gpu, encoder, targets, frame, index, &self.white, 0);
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn draw_node(
        &self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        frame: &wgpu::Buffer,
        index: usize,
        previous: &wgpu::TextureView,
        output: usize,
    ) {
        let node = &self.nodes[index];
        let Some(built) = self.built.get(&node.shader) else {
            return;
        };
        let view = |binding, view| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::TextureView(view),
        };
        let frame_group = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("PostChain::frame_group"),
            layout: &self.frame_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame.as_entire_binding(),
                },
                view(1, previous),
                view(2, &targets.color_view),
                view(3, &targets.depth_view),
                view(4, &targets.normal_view),
                view(5, &targets.id_view),
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        });
        let params_group = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("PostChain::params_group"),
            layout: &self.params_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: node.params_buffer.as_entire_binding(),
            }],
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("PostChain::pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.outputs[output].1,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&built.pipeline);
        pass.set_bind_group(0, &frame_group, &[]);
        pass.set_bind_group(1, &params_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
