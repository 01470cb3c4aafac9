//! Recording the chain: each runnable node drawn into the next ping-pong target over the
//! previous one (from a given node on, over what the last frame left before it), one node alone
//! (solo, bench), and the jump-flood field view — which of them, the frame says (`Pass::record`).

use super::*;

impl Pass for PostChain {
    fn id(&self) -> PassId {
        PassId::Post
    }

    /// Always: in a view that shows no post pass, recording says the result is the scene colour.
    fn wanted(&self, _frame: &Frame) -> bool {
        true
    }

    /// The final view: the chain (from `frame.post_from` on), or its solo node alone; the edges
    /// view: the nodes that read the scene's geometry, on white; the `jfa` view: the flood field.
    fn record(&mut self, encoder: &mut wgpu::CommandEncoder, frame: &mut Frame) {
        let at = frame.drawing;
        let from = frame.post_from;
        let timer = frame.timer.as_deref_mut();
        self.output = match (frame.view, frame.solo) {
            (View::Final, Some(i)) => self.record_solo(encoder, at, i),
            (View::Final, None) => self.record_from(encoder, at, false, from, timer),
            (View::Edges, _) => self.record_from(encoder, at, true, from, timer),
            (View::Jfa, _) => self.record_flood_view(encoder, at),
            _ => Output::Scene,
        };
    }
}

impl PostChain {
    /// Makes one output per node (at least two) at `targets`' size, and the bind groups hold the
    /// current targets and frame buffer. Each node keeps its own output, so a later frame can re-run
    /// the chain from any node on the cached output of the one before it.
    pub(super) fn ensure_outputs(&mut self, at: Drawing<'_>) {
        // One per enabled pass (the solo and flood views use the first).
        let count = self.runnable(false).len().max(1);
        let current = (at.targets.generation, Some(at.scene.frame_buffer.clone()));
        if self.frame_groups_for != current {
            self.frame_groups.clear();
            self.frame_groups_for = current;
        }
        let (width, height) = (at.targets.width, at.targets.height);
        if self
            .outputs
            .first()
            .is_some_and(|(t, _)| (t.width(), t.height()) != (width, height))
        {
            self.outputs.clear();
            self.frame_groups.clear();
        }
        if self.outputs.len() > count {
            self.outputs.truncate(count);
            self.frame_groups
                .retain(|(input, _), _| !matches!(input, Input::Ping(i) if *i >= count));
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
            let texture = frame_texture(
                at.gpu,
                "PostChain::output",
                size,
                at.gpu.color_format,
                usage,
            );
            let view = texture.create_view(&Default::default());
            (texture, view)
        }));
    }

    /// Records every enabled, built pass of node `from` on in order (`edges_only`: just the passes
    /// that read the scene's geometry, starting from white: the `edges` view), over the outputs
    /// the last recording with the same
    /// targets, nodes and `edges_only` left for the nodes before it (what a parameter edit re-runs).
    /// `timer` marks the end of each pass drawn.
    pub fn record_from(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        at: Drawing<'_>,
        edges_only: bool,
        from: usize,
        mut timer: Option<&mut GpuTimer>,
    ) -> Output {
        if !(0..self.nodes.len()).any(|i| self.nodes[i].enabled && self.reads_flood(i)) {
            // No pass reads the field now: its textures go (and the groups that bind them).
            self.frame_groups.retain(|(_, flood), _| !flood);
            self.flood.release();
        }
        self.ensure_outputs(at);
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
            self.draw_node(encoder, at, node, previous, position);
            if let Some(timer) = timer.as_deref_mut() {
                timer.mark(encoder, Span::Post(node));
            }
        }
        result
    }

    /// Records node `index` alone on the scene colour (the editor's solo view).
    fn record_solo(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        at: Drawing<'_>,
        index: usize,
    ) -> Output {
        self.ensure_outputs(at);
        if !self
            .nodes
            .get(index)
            .is_some_and(|n| self.built.contains_key(&n.shader))
        {
            return Output::Scene;
        }
        self.draw_node(encoder, at, index, Input::Scene, 0);
        Output::Ping(0)
    }

    /// The `jfa` view: the field the first enabled pass that reads `scene_flood` floods (with its
    /// width, softness and group), or, with none, every object's field out to 64 px, drawn as a
    /// picture. Returns where it is.
    fn record_flood_view(&mut self, encoder: &mut wgpu::CommandEncoder, at: Drawing<'_>) -> Output {
        self.ensure_outputs(at);
        let reader = (0..self.nodes.len()).find(|&i| {
            let node = &self.nodes[i];
            node.enabled
                && (self.built.get(&node.shader))
                    .is_some_and(|b| b.reads.contains(&FrameBuffer::Flood))
        });
        match reader {
            Some(node) => self.flood_for(encoder, at, node),
            None => (self.flood).record(
                at.gpu,
                encoder,
                at.targets,
                &at.scene.objects_table,
                0,
                0,
                64.0,
            ),
        }
        let into = &self.outputs[0].1;
        self.flood.record_show(at.gpu, encoder, at.targets, into);
        Output::Ping(0)
    }

    /// Records node `index` alone on a white input, enabled or not (for the benchmark).
    pub fn record_one(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        at: Drawing<'_>,
        index: usize,
    ) {
        self.ensure_outputs(at);
        if self
            .nodes
            .get(index)
            .is_some_and(|n| self.built.contains_key(&n.shader))
        {
            self.draw_node(encoder, at, index, Input::White, 0);
        }
    }

    /// Group 0 with `input` as `previous`, made on first use for the current targets.
    pub(super) fn frame_group(
        &mut self,
        at: Drawing<'_>,
        input: Input,
        reads_flood: bool,
    ) -> &wgpu::BindGroup {
        let flood = match reads_flood {
            true => self.flood.result(at.gpu, at.targets).clone(),
            false => self.no_flood.clone(),
        };
        let previous = match input {
            Input::Scene => &at.targets.color_view,
            Input::Ping(i) => &self.outputs[i].1,
            Input::White => &self.white,
        };
        let view = |binding, view| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::TextureView(view),
        };
        let flood = &flood;
        self.frame_groups
            .entry((input, reads_flood))
            .or_insert_with(|| {
                at.gpu.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("PostChain::frame_group"),
                    layout: &self.frame_layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: at.scene.frame_buffer.as_entire_binding(),
                        },
                        view(1, previous),
                        view(2, &at.targets.color_view),
                        view(3, &at.targets.depth_view),
                        view(4, &at.targets.normal_view),
                        view(5, &at.targets.id_view),
                        wgpu::BindGroupEntry {
                            binding: 6,
                            resource: wgpu::BindingResource::Sampler(&self.sampler),
                        },
                        view(7, flood),
                        view(8, &at.scene.objects_table),
                    ],
                })
            })
    }

    /// Floods the field node `index` reads, if it reads one: from its `group` parameter's objects
    /// (0: all), as far as its `width` plus `softness` (pixels) reach.
    pub(super) fn flood_for(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        at: Drawing<'_>,
        index: usize,
    ) {
        if !self.reads_flood(index) {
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
        let objects = &at.scene.objects_table;
        (self.flood).record(at.gpu, encoder, at.targets, objects, index, group, reach);
    }

    /// Whether node `index`'s shader reads `scene_flood`.
    pub(super) fn reads_flood(&self, index: usize) -> bool {
        (self.nodes.get(index))
            .and_then(|n| self.built.get(&n.shader))
            .is_some_and(|b| b.reads.contains(&FrameBuffer::Flood))
    }

    pub(super) fn draw_node(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        at: Drawing<'_>,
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
        let frame_group = self
            .frame_group(at, previous, self.reads_flood(index))
            .clone();
        self.flood_for(encoder, at, index);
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
