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

use std::collections::{BTreeMap, BTreeSet, HashMap};

use super::context::Gpu;
use super::flood_pass::FloodPass;
use super::gpu_scene::GpuScene;
use super::gpu_util::{
    bind_group_layouts, buffer, color_pass, screen_pipeline, shader_module, upload_image,
};
use super::targets::{COLOR_FORMAT, Targets, frame_texture};
use super::timestamps::{GpuTimer, Span};
use crate::diagnostic::{Diagnostic, Severity};
use crate::param::ParamValue;
use crate::scene::PostPass;
use crate::shader::contract::{FrameBuffer, POST};
use crate::shader::reflect::{self, ParamsLayout};
use crate::shader::{Compiled, Library, compile};

/// A compiled pass: its pipeline, reflected parameters and the frame buffers it reads.
struct Built {
    pipeline: wgpu::RenderPipeline,
    params: Option<ParamsLayout>,
    reads: BTreeSet<FrameBuffer>,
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
    /// Two ping-pong targets at the frame's size.
    outputs: Vec<(wgpu::Texture, wgpu::TextureView)>,
    built: HashMap<String, Built>,
    nodes: Vec<Node>,
    /// Group 0 for each input, for the targets and frame buffer of `frame_groups_for` (new ones
    /// replace them).
    frame_groups: HashMap<Input, wgpu::BindGroup>,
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
        let white = upload_image(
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
            frame_groups: HashMap::new(),
            frame_groups_for: (u64::MAX, None),
            builds: 0,
            buffers: 0,
            passes_drawn: 0,
            flood: FloodPass::new(gpu),
            pixel_scale: 1.0,
        }
    }

    fn build(&self, gpu: &Gpu, shader: Compiled) -> Result<Built, Vec<Diagnostic>> {
        let params = reflect::reflect(&shader)?;
        let reads = shader.reads(&POST);
        let pipeline = gpu
            .scoped(|device| {
                let module = shader_module(device, "PostChain::module", &shader);
                let stages = (&self.vertex, &module, "fs_main");
                let layout = &self.pipeline_layout;
                screen_pipeline(
                    gpu,
                    "PostChain::pipeline",
                    layout,
                    stages,
                    gpu.color_format,
                    &[],
                )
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
            reads,
            shader,
        })
    }

    /// Builds a post shader compiled elsewhere (live reload compiles off the UI thread) and swaps
    /// it in; the last good pipeline stays when it fails.
    pub fn install(
        &mut self,
        gpu: &Gpu,
        path: &str,
        compiled: Compiled,
    ) -> Result<(), Vec<Diagnostic>> {
        let built = self.build(gpu, compiled)?;
        self.builds += 1;
        self.built.insert(path.to_string(), built);
        Ok(())
    }

    /// Makes the chain run `entries` (in order): compiles shaders not seen yet, merges stored
    /// parameter values, uploads the parameter buffers. A node of the chain before whose shader and
    /// parameter size an entry shares keeps its buffer and bind group (enabling, disabling or
    /// moving a node creates none for the others). Returns each compile it tried.
    pub fn set_entries(
        &mut self,
        gpu: &Gpu,
        library: &Library,
        entries: &[PostPass],
    ) -> Vec<(String, Result<(), Vec<Diagnostic>>)> {
        let mut attempts = Vec::new();
        let mut spare: Vec<Node> = std::mem::take(&mut self.nodes);
        let mut nodes = Vec::new();
        for entry in entries {
            if !self.built.contains_key(&entry.shader)
                && !attempts.iter().any(|(p, _)| *p == entry.shader)
            {
                let result = compile(library, &entry.shader, Some(&POST))
                    .and_then(|compiled| self.install(gpu, &entry.shader, compiled));
                attempts.push((entry.shader.clone(), result));
            }
            // The first spare node of the same shader lends its buffer and bind group.
            let old =
                (spare.iter().position(|n| n.shader == entry.shader)).map(|at| spare.remove(at));
            let node = self.node(gpu, entry, old);
            nodes.push(node);
        }
        self.nodes = nodes;
        attempts
    }

    /// A node running `entry`: its values merged against its shader's parameters and written to
    /// `old`'s buffer when its size fits (a new buffer and bind group otherwise).
    fn node(&mut self, gpu: &Gpu, entry: &PostPass, old: Option<Node>) -> Node {
        let layout = self.built.get(&entry.shader).and_then(|b| b.params.clone());
        let (values, warnings) = match &layout {
            Some(l) => reflect::merge(l, &entry.params, &entry.shader),
            None => (BTreeMap::new(), vec![]),
        };
        let diagnostics = warnings
            .into_iter()
            .map(|w| Diagnostic::file(&entry.shader, Severity::Warning, w, vec![]))
            .collect();
        let bytes = layout
            .as_ref()
            .map_or(vec![0; 16], |l| reflect::pack(l, &values, self.pixel_scale));
        let reused = old.filter(|n| n.params_buffer.size() == bytes.len() as u64);
        let (params_buffer, params_group) = match reused {
            Some(n) => {
                gpu.queue.write_buffer(&n.params_buffer, 0, &bytes);
                (n.params_buffer, n.params_group)
            }
            None => self.params_binding(gpu, &bytes),
        };
        Node {
            shader: entry.shader.clone(),
            enabled: entry.enabled,
            values,
            stored: entry.params.clone(),
            diagnostics,
            params_buffer,
            params_group,
        }
    }

    /// A new parameter buffer holding `bytes`, and its bind group.
    fn params_binding(&mut self, gpu: &Gpu, bytes: &[u8]) -> (wgpu::Buffer, wgpu::BindGroup) {
        let params_buffer = buffer(
            gpu,
            "PostChain::params",
            bytes,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        self.buffers += 1;
        let params_group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("PostChain::params_group"),
            layout: &self.params_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: params_buffer.as_entire_binding(),
            }],
        });
        (params_buffer, params_group)
    }

    /// After `path` was rebuilt (`install`): its nodes' values merged again against its new
    /// parameters, the other nodes untouched. Returns the first node that uses it.
    pub fn remerge(&mut self, gpu: &Gpu, path: &str) -> Option<usize> {
        let first = self.nodes.iter().position(|n| n.shader == path)?;
        for index in first..self.nodes.len() {
            if self.nodes[index].shader != path {
                continue;
            }
            let old = self.nodes.remove(index);
            let entry = PostPass {
                shader: old.shader.clone(),
                enabled: old.enabled,
                params: old.stored.clone(),
            };
            let node = self.node(gpu, &entry, Some(old));
            self.nodes.insert(index, node);
        }
        Some(first)
    }

    /// Sets one parameter of node `index` to `value` (clamped to its range) and writes the node's
    /// buffer: no buffer, bind group or pipeline is created.
    pub fn set_param(&mut self, gpu: &Gpu, index: usize, name: &str, value: ParamValue) {
        let Some(node) = self.nodes.get_mut(index) else {
            return;
        };
        let Some(layout) = self.built.get(&node.shader).and_then(|b| b.params.as_ref()) else {
            return;
        };
        node.stored.insert(name.to_string(), value);
        let (values, warnings) = reflect::merge(layout, &node.stored, &node.shader);
        node.diagnostics = warnings
            .into_iter()
            .map(|w| Diagnostic::file(&node.shader, Severity::Warning, w, vec![]))
            .collect();
        gpu.queue.write_buffer(
            &node.params_buffer,
            0,
            &reflect::pack(layout, &values, self.pixel_scale),
        );
        node.values = values;
    }

    /// Sets the pixel scale (see `pixel_scale`) and writes every node's parameters again.
    pub fn set_pixel_scale(&mut self, gpu: &Gpu, scale: f32) {
        self.pixel_scale = scale;
        for node in &self.nodes {
            if let Some(layout) = self.built.get(&node.shader).and_then(|b| b.params.as_ref()) {
                let bytes = reflect::pack(layout, &node.values, scale);
                gpu.queue.write_buffer(&node.params_buffer, 0, &bytes);
            }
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

    /// Makes one output per node (at least two) at `targets`' size, and the bind groups hold the
    /// current targets and frame buffer. Each node keeps its own output, so a later frame can re-run
    /// the chain from any node on the cached output of the one before it.
    fn ensure_outputs(&mut self, gpu: &Gpu, targets: &Targets, scene: &GpuScene) {
        let count = self.nodes.len().max(2);
        let current = (targets.generation, Some(scene.frame_buffer.clone()));
        if self.frame_groups_for != current {
            self.frame_groups.clear();
            self.frame_groups_for = current;
        }
        let (width, height) = (targets.width, targets.height);
        if self
            .outputs
            .first()
            .is_some_and(|(t, _)| (t.width(), t.height()) != (width, height))
        {
            self.outputs.clear();
            self.frame_groups.clear();
        }
        if self.outputs.len() >= count {
            return;
        }
        let made = self.outputs.len();
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC;
        self.outputs.extend((made..count).map(|_| {
            let size = (width, height);
            let texture = frame_texture(gpu, "PostChain::output", size, gpu.color_format, usage);
            let view = texture.create_view(&Default::default());
            (texture, view)
        }));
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

    /// Records every enabled, built pass in order. `edges_only`: run just the passes that read the
    /// scene's geometry (depth, normals, ids), starting from white (the `edges` view). Returns where
    /// the result is.
    pub fn record(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &GpuScene,
        edges_only: bool,
    ) -> Output {
        self.record_from(gpu, encoder, targets, scene, edges_only, 0, None)
    }

    /// Records the passes of node `from` on, over the outputs the last `record` with the same
    /// targets, nodes and `edges_only` left for the nodes before it (what a parameter edit re-runs).
    /// `timer` marks the end of each pass drawn.
    #[allow(clippy::too_many_arguments)]
    pub fn record_from(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &GpuScene,
        edges_only: bool,
        from: usize,
        mut timer: Option<&mut GpuTimer>,
    ) -> Output {
        self.ensure_outputs(gpu, targets, scene);
        let runnable = self.runnable(edges_only);
        let mut result = Output::Scene;
        for (position, &node) in runnable.iter().enumerate() {
            result = Output::Ping(position);
            if node < from {
                continue;
            }
            let previous = match position.checked_sub(1) {
                Some(before) => Input::Ping(before),
                None if edges_only => Input::White,
                None => Input::Scene,
            };
            self.draw_node(gpu, encoder, targets, scene, node, previous, position);
            if let Some(timer) = timer.as_deref_mut() {
                timer.mark(encoder, Span::Post(node));
            }
        }
        result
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

    /// Records node `index` alone on the scene colour (the editor's solo view).
    pub fn record_solo(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &GpuScene,
        index: usize,
    ) -> Output {
        self.ensure_outputs(gpu, targets, scene);
        if !self
            .nodes
            .get(index)
            .is_some_and(|n| self.built.contains_key(&n.shader))
        {
            return Output::Scene;
        }
        self.draw_node(gpu, encoder, targets, scene, index, Input::Scene, 0);
        Output::Ping(0)
    }

    /// The `jfa` view: the field the first enabled pass that reads `scene_flood` floods (with its
    /// width, softness and group), or, with none, every object's field out to 64 px, drawn as a
    /// picture. Returns where it is.
    pub fn record_flood_view(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &GpuScene,
    ) -> Output {
        self.ensure_outputs(gpu, targets, scene);
        let reader = (0..self.nodes.len()).find(|&i| {
            let node = &self.nodes[i];
            node.enabled
                && (self.built.get(&node.shader))
                    .is_some_and(|b| b.reads.contains(&FrameBuffer::Flood))
        });
        match reader {
            Some(node) => self.flood_for(gpu, encoder, targets, scene, node),
            None => (self.flood).record(gpu, encoder, targets, &scene.objects_table, 0, 0, 64.0),
        }
        let into = &self.outputs[0].1;
        self.flood.record_show(gpu, encoder, targets, into);
        Output::Ping(0)
    }

    /// Records node `index` alone on a white input, enabled or not (for the benchmark).
    pub fn record_one(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &GpuScene,
        index: usize,
    ) {
        self.ensure_outputs(gpu, targets, scene);
        if self
            .nodes
            .get(index)
            .is_some_and(|n| self.built.contains_key(&n.shader))
        {
            self.draw_node(gpu, encoder, targets, scene, index, Input::White, 0);
        }
    }

    /// Group 0 with `input` as `previous`, made on first use for the current targets.
    fn frame_group(
        &mut self,
        gpu: &Gpu,
        targets: &Targets,
        scene: &GpuScene,
        input: Input,
    ) -> &wgpu::BindGroup {
        let flood = self.flood.result(gpu, targets).clone();
        let previous = match input {
            Input::Scene => &targets.color_view,
            Input::Ping(i) => &self.outputs[i].1,
            Input::White => &self.white,
        };
        let view = |binding, view| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::TextureView(view),
        };
        let flood = &flood;
        self.frame_groups.entry(input).or_insert_with(|| {
            gpu.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("PostChain::frame_group"),
                layout: &self.frame_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: scene.frame_buffer.as_entire_binding(),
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
                    view(7, flood),
                    view(8, &scene.objects_table),
                ],
            })
        })
    }

    /// Floods the field node `index` reads, if it reads one: from its `group` parameter's objects
    /// (0: all), as far as its `width` plus `softness` (pixels) reach.
    fn flood_for(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &GpuScene,
        index: usize,
    ) {
        let reads = (self.built.get(&self.nodes[index].shader))
            .is_some_and(|b| b.reads.contains(&FrameBuffer::Flood));
        if !reads {
            return;
        }
        let values = &self.nodes[index].values;
        let number = |name: &str| match values.get(name) {
            Some(ParamValue::F32(x)) => *x,
            Some(ParamValue::U32(x)) => *x as f32,
            Some(ParamValue::I32(x)) => *x as f32,
            _ => 0.0,
        };
        let reach = (number("width") + number("softness")) * self.pixel_scale;
        let group = number("group").max(0.0) as u32;
        let objects = &scene.objects_table;
        (self.flood).record(gpu, encoder, targets, objects, index, group, reach);
    }

    #[allow(clippy::too_many_arguments)]
    fn draw_node(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &GpuScene,
        index: usize,
        previous: Input,
        output: usize,
    ) {
        if !self
            .nodes
            .get(index)
            .is_some_and(|n| self.built.contains_key(&n.shader))
        {
            return;
        }
        let frame_group = self.frame_group(gpu, targets, scene, previous).clone();
        self.flood_for(gpu, encoder, targets, scene, index);
        self.passes_drawn += 1;
        let node = &self.nodes[index];
        let Some(built) = self.built.get(&node.shader) else {
            return;
        };
        let into = &self.outputs[output].1;
        let mut pass = color_pass(encoder, "PostChain::pass", into, wgpu::Color::TRANSPARENT);
        pass.set_pipeline(&built.pipeline);
        pass.set_bind_group(0, &frame_group, &[]);
        pass.set_bind_group(1, &node.params_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
