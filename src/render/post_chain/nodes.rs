//! The chain's nodes and their parameters: `set_entries` makes the chain run the scene's
//! entries (a node keeps its parameter buffer and bind group across enables, moves and
//! re-merges), `remerge` re-reads one shader's nodes after it was rebuilt, `set_param` writes
//! one value.

use super::*;

impl PostChain {
    /// Makes the chain run `entries` (in order): compiles shaders not seen yet, merges stored
    /// parameter values, uploads the parameter buffers. An entry whose shader a node of the last
    /// chain ran takes over that node's parameter buffer and bind group while their size fits, so
    /// enabling, disabling or moving a node creates none for the others. Returns each compile it
    /// tried.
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
    pub(super) fn node(&mut self, gpu: &Gpu, entry: &PostPass, old: Option<Node>) -> Node {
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
    pub(super) fn params_binding(
        &mut self,
        gpu: &Gpu,
        bytes: &[u8],
    ) -> (wgpu::Buffer, wgpu::BindGroup) {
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
        let nodes = std::mem::take(&mut self.nodes);
        self.nodes = (nodes.into_iter())
            .map(|old| {
                if old.shader != path {
                    return old;
                }
                let entry = PostPass {
                    shader: old.shader.clone(),
                    enabled: old.enabled,
                    params: old.stored.clone(),
                };
                self.node(gpu, &entry, Some(old))
            })
            .collect();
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
}
