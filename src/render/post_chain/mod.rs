//! The post-processing chain: an ordered list of WGSL/GLSL passes from `shaders/post/`, each
//! reading the previous output and the scene's buffers (colour, depth, normal, id) and writing the
//! next, ping-ponging between two targets. Order, enabled flags and parameter values come from the
//! scene file (`Scene.post`); a pass's `Params` uniform is reflected from its shader.
//!
//! Pipelines are cached by shader path, so reordering, enabling, adding or removing passes never
//! rebuilds unrelated pipelines. A pass whose shader fails to compile keeps its last good pipeline;
//! one that never compiled is bypassed (the chain runs without it). A parameter edit is one
//! `write_buffer` into its node's buffer; bind groups are made once per node and per input, and
//! again only when the targets they hold are replaced.
//!
//! The chain is the registry's `PassId::Post` row and records as every pass does (`pass::Pass`,
//! over the frame: its view, its solo node, the node it re-runs from). This file holds the chain's
//! state and what it tells; `pipelines.rs` its pipeline cache, `nodes.rs` its nodes and their
//! parameters, `record.rs` its recording.

mod nodes;
mod pipelines;
mod record;
mod trace;

use std::collections::{BTreeMap, BTreeSet, HashMap};

use super::context::Gpu;
use super::flood_pass::FloodPass;
use super::gpu_util::{
    bind_group_layouts, buffer, color_pass, screen_pipeline, shader_module, upload_image,
};
use super::pass::{Drawing, Frame, Pass};
use super::targets::{COLOR_FORMAT, Targets, frame_texture};
use super::timestamps::{GpuTimer, Span};
use super::view::View;
use crate::diagnostic::{Diagnostic, Severity};
use crate::param::ParamValue;
use crate::scene::PostPass;
use crate::shader::contract::{FrameBuffer, POST};
use crate::shader::passes::PassId;
use crate::shader::reflect::{self, ParamsLayout};
use crate::shader::{Compiled, Library, compile};

/// A compiled pass: its pipeline, reflected parameters and the frame buffers it reads.
struct Built {
    pipeline: wgpu::RenderPipeline,
    params: Option<ParamsLayout>,
    reads: BTreeSet<FrameBuffer>,
    shader: Compiled,
    /// Which build of the chain made it (the debugger's pipeline of a shader follows its build).
    generation: usize,
}

/// One entry of the chain as it runs.
pub struct Node {
    pub shader: String,
    pub enabled: bool,
    /// Effective parameter values (stored ones where they fit, defaults elsewhere).
    pub values: BTreeMap<String, ParamValue>,
    /// What the scene file holds, including values of fields the shader no longer has.
    stored: BTreeMap<String, ParamValue>,
    /// Parameter warnings for this entry (compile errors are the renderer's `problems`).
    pub diagnostics: Vec<Diagnostic>,
    params_buffer: wgpu::Buffer,
    params_group: wgpu::BindGroup,
}

/// What a pass reads as `previous`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Input {
    Scene,
    Ping(usize),
    White,
}

pub struct PostChain {
    frame_layout: wgpu::BindGroupLayout,
    params_layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    vertex: wgpu::ShaderModule,
    sampler: wgpu::Sampler,
    white: wgpu::TextureView,
    /// What a pass that does not read `scene_flood` has bound there (1×1), so the flood's fields
    /// are made only while a pass reads them.
    no_flood: wgpu::TextureView,
    /// One output per enabled pass, at the frame's size (each pass's result stays for an
    /// incremental frame to start from).
    outputs: Vec<(wgpu::Texture, wgpu::TextureView)>,
    /// The debugger's instrumented pipelines, by shader path.
    traced: HashMap<String, trace::Traced>,
    built: HashMap<String, Built>,
    nodes: Vec<Node>,
    /// Group 0 for each input (and whether it binds the flood's field), for the targets and
    /// frame buffer of `frame_groups_for` (new ones replace them).
    frame_groups: HashMap<(Input, bool), wgpu::BindGroup>,
    frame_groups_for: (u64, Option<wgpu::Buffer>),
    /// How many pipelines were built so far (chain edits must not rebuild unrelated ones).
    pub builds: usize,
    /// How many parameter buffers were created so far (a parameter edit creates none).
    pub buffers: usize,
    /// How many passes were drawn so far (what an incremental frame re-runs).
    pub passes_drawn: usize,
    /// The jump-flood field for the passes that read `scene_flood`.
    pub flood: FloodPass,
    /// Output pixels per frame pixel: `@px` parameters are multiplied by it (a supersampled
    /// render draws its lines as wide as the image it is downsampled to shows them).
    pixel_scale: f32,
    /// Where the last recording left the frame's result.
    output: Output,
}

/// Which texture holds a recorded chain's result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// No pass ran: the scene colour is the result.
    Scene,
    Ping(usize),
}

impl PostChain {
    /// The ping-pong outputs and parameter buffers, and the flood's fields.
    pub fn memory(&self, m: &mut crate::render::memory::MemoryUse) {
        use crate::render::memory::MemoryKind;
        for (texture, _) in &self.outputs {
            m.texture(MemoryKind::Post, texture);
        }
        m.view(MemoryKind::Post, &self.white);
        for node in &self.nodes {
            m.buffer(MemoryKind::Post, &node.params_buffer);
        }
        self.flood.memory(m);
    }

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
        let white = upload_image(
            gpu,
            "PostChain::white",
            &crate::scene::assets::Image::solid([255; 4]),
            COLOR_FORMAT,
            false,
        );
        let no_flood = crate::render::targets::frame_texture(
            gpu,
            "PostChain::no_flood",
            (1, 1),
            wgpu::TextureFormat::R32Uint,
            wgpu::TextureUsages::TEXTURE_BINDING,
        )
        .create_view(&Default::default());
        PostChain {
            frame_layout,
            no_flood,
            params_layout,
            pipeline_layout,
            vertex,
            sampler,
            white,
            outputs: vec![],
            traced: HashMap::new(),
            built: HashMap::new(),
            nodes: vec![],
            frame_groups: HashMap::new(),
            frame_groups_for: (u64::MAX, None),
            builds: 0,
            buffers: 0,
            passes_drawn: 0,
            flood: FloodPass::new(gpu),
            pixel_scale: 1.0,
            output: Output::Scene,
        }
    }

    /// The chain's entries as they run.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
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

    /// Where the last recorded frame's result is.
    pub fn output(&self) -> Output {
        self.output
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

    /// The nodes a `record` runs, in order (the n-th writes `Output::Ping(n)`): the enabled, built
    /// ones (`edges_only`: of those, the ones that read the scene's geometry).
    pub fn runnable(&self, edges_only: bool) -> Vec<usize> {
        (0..self.nodes.len())
            .filter(|&i| {
                let n = &self.nodes[i];
                n.enabled
                    && (self.built.get(&n.shader))
                        .is_some_and(|_| !edges_only || self.reads_geometry(i))
            })
            .collect()
    }

    /// Whether node `index` reads the scene's geometry (depth, normals, ids, the flood field):
    /// an outline method, to the inspector.
    pub fn reads_geometry(&self, index: usize) -> bool {
        (self.nodes.get(index))
            .and_then(|n| self.built.get(&n.shader))
            .is_some_and(|b| b.reads.iter().any(|r| r.is_geometry()))
    }
}
