//! The scene pass (`shaders/scene/toon.wgsl`): draws every visible object with the reference's
//! ramp lighting into the colour and normal targets, with depth. Owns the pipelines; the bind
//! group layouts are the renderer's `SceneLayouts`, which `GpuScene` builds its bind groups against.
//!
//! The shade pipeline comes in variants (`Variant`): the shader's `override` constants say which
//! optional features the draw needs (shadows, PCF, feather, rim), and code behind a false one is
//! compiled out. Software rasterisers execute both sides of every branch, so a shader carrying
//! every feature costs every feature on every pixel; a variant costs only what its draw uses.

use std::collections::{BTreeMap, BTreeSet};

use super::context::Gpu;
use super::gpu_scene::GpuScene;
use super::gpu_util::{depth_attachment, mesh_vertex_layout, shader_module, tint_vertex_layout};
use super::pass::{Frame, Pass, PassError};
use super::scene_layouts::SceneLayouts;
use super::targets::{DEPTH_FORMAT, ID_FORMAT, NORMAL_FORMAT, Targets};
use super::uniforms::OBJECT_STRIDE;
use super::variant::Variant;
use crate::shader::Compiled;
use crate::shader::passes::PassId;

mod trace;

pub struct ScenePass {
    /// The scene contract's layouts (the renderer's, shared).
    layouts: SceneLayouts,
    layout: wgpu::PipelineLayout,
    /// The shader the pipelines were built from (new variants are built from it too).
    shader: Compiled,
    pipelines: Pipelines,
    /// The variants the last frame drew: what a new shader builds before its first frame.
    drawn: BTreeSet<Variant>,
    /// A variant built on first use that the GPU refused (the plainest one draws for it).
    refused_late: Option<PassError>,
}

/// How `record_objects` draws: the colour cleared to, whether it stops after the depth pre-pass
/// (the benchmark's floor), whether objects are shaded with their shadows.
#[derive(Debug, Clone, Copy)]
pub struct Draw {
    pub clear: wgpu::Color,
    pub depth_only: bool,
    pub shadows: bool,
}

/// What a pipeline of the toon shader is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Purpose {
    /// The frame's: `fs_main` with the depth test.
    Frame,
    /// The inspector's probe: `fs_probe`, no depth attachment.
    Probe,
    /// The debugger's: the instrumented `fs_main`, no depth attachment, no colour writes.
    Trace,
}

/// Built together from one shader; replaced together only when all built cleanly.
struct Pipelines {
    /// Shades each pixel once: depth was laid down by `depth_only`, this pass tests Equal.
    shade: BTreeMap<Variant, wgpu::RenderPipeline>,
    depth_only: wgpu::RenderPipeline,
    /// The inspector's probe pipelines (`fs_probe`, group 3 the probe buffer), built on the first
    /// probe of each variant and dropped with the rest when the shader changes.
    probe: BTreeMap<Variant, wgpu::RenderPipeline>,
    /// The debugger's instrumented pipelines (`trace.rs`), built on the first trace.
    traced: Option<trace::Traced>,
}

impl ScenePass {
    /// Builds the layouts and the pipelines; fails (with wgpu's message) if the shader does.
    pub fn new(
        gpu: &Gpu,
        layouts: &SceneLayouts,
        shader: &Compiled,
    ) -> Result<ScenePass, PassError> {
        let device = &gpu.device;
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("ScenePass::layout"),
            bind_group_layouts: &[
                Some(&layouts.frame),
                Some(&layouts.material),
                Some(&layouts.object),
            ],
            immediate_size: 0,
        });
        let variants = BTreeSet::from([Variant::default()]);
        let pipelines = Self::build(gpu, &layout, shader, &variants)?;
        Ok(ScenePass {
            layouts: layouts.clone(),
            layout,
            shader: shader.clone(),
            pipelines,
            drawn: BTreeSet::new(),
            refused_late: None,
        })
    }

    /// Builds the variants the visible objects draw with that are not built yet (after a shader
    /// save, those the last frame did not draw), and remembers them as the frame's.
    pub fn ensure_drawn(&mut self, gpu: &Gpu, scene: &GpuScene, visible: &[bool], shadows: bool) {
        let drawn: BTreeSet<Variant> = (0..scene.objects.len())
            .filter(|&i| visible.get(i).copied().unwrap_or(false))
            .map(|i| scene.variant(i, shadows))
            .collect();
        if let Err(e) = self.ensure(gpu, &drawn) {
            self.refused_late = Some(e);
        }
        self.drawn = drawn;
    }

    /// A variant built on first use that the GPU refused, since the last rebuild.
    pub fn refused_late(&self) -> Option<&PassError> {
        self.refused_late.as_ref()
    }

    /// Builds the variants a scene draws with that are not built yet.
    pub fn ensure(&mut self, gpu: &Gpu, variants: &BTreeSet<Variant>) -> Result<(), PassError> {
        let missing: BTreeSet<Variant> = (variants.iter())
            .filter(|v| !self.pipelines.shade.contains_key(v))
            .copied()
            .collect();
        if missing.is_empty() {
            return Ok(());
        }
        let jobs: Vec<Option<Variant>> = missing.into_iter().map(Some).collect();
        let built = Self::create_concurrently(gpu, &self.layout, &self.shader, &jobs)?;
        (self.pipelines.shade).extend(built.into_iter().filter_map(|(v, p)| Some((v?, p))));
        Ok(())
    }

    /// Every pipeline of `variants` and the depth-only one, built together: the swap that follows
    /// replaces all of them at once, so no frame draws some objects with the old shader and some
    /// with the new.
    fn build(
        gpu: &Gpu,
        layout: &wgpu::PipelineLayout,
        shader: &Compiled,
        variants: &BTreeSet<Variant>,
    ) -> Result<Pipelines, PassError> {
        // The shade variants first, the (cheaper) depth-only pipeline last.
        let jobs: Vec<Option<Variant>> = (variants.iter().copied().map(Some))
            .chain(std::iter::once(None))
            .collect();
        let mut shade = BTreeMap::new();
        let mut depth_only = None;
        for (variant, pipeline) in Self::create_concurrently(gpu, layout, shader, &jobs)? {
            match variant {
                Some(v) => {
                    shade.insert(v, pipeline);
                }
                None => depth_only = Some(pipeline),
            }
        }
        let depth_only = depth_only
            .ok_or_else(|| PassError::Refused("the depth-only pipeline was not built".into()))?;
        Ok(Pipelines {
            shade,
            depth_only,
            probe: BTreeMap::new(),
            traced: None,
        })
    }

    /// The pipelines of `jobs` (a variant's shade pipeline, or none: the depth-only one), built on
    /// as many threads as the machine has cores: the driver compiles each pipeline when it is
    /// created (lavapipe: 10-15 ms each for the toon shader), and wgpu's device takes pipelines
    /// from several threads at once. Each thread catches its own errors (error scopes are per
    /// thread); any error fails the whole build, and the caller keeps the pipelines it had.
    fn create_concurrently(
        gpu: &Gpu,
        layout: &wgpu::PipelineLayout,
        shader: &Compiled,
        jobs: &[Option<Variant>],
    ) -> Result<Vec<(Option<Variant>, wgpu::RenderPipeline)>, PassError> {
        if jobs.is_empty() {
            return Ok(Vec::new());
        }
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = threads.clamp(1, jobs.len());
        // Each thread takes the next job not taken yet, so a slow pipeline never holds up the
        // ones queued behind it on its thread.
        let next = std::sync::atomic::AtomicUsize::new(0);
        let work = || {
            gpu.scoped(|_| {
                let mut built = Vec::new();
                loop {
                    let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(v) = jobs.get(k) else { break };
                    built.push((*v, Self::create_pipeline(gpu, layout, shader, *v)));
                }
                built
            })
        };
        let results: Vec<Result<Vec<_>, String>> = std::thread::scope(|scope| {
            let others: Vec<_> = (1..threads).map(|_| scope.spawn(work)).collect();
            // One share on this thread, the rest on their own.
            let mut results = vec![work()];
            for handle in others {
                let joined = handle.join();
                results.push(joined.unwrap_or_else(|_| Err("a pipeline build panicked".into())));
            }
            results
        });
        let mut built = Vec::with_capacity(jobs.len());
        for result in results {
            built.extend(result.map_err(PassError::Refused)?);
        }
        Ok(built)
    }

    /// The shade pipeline of `variant`, or (none) the depth-only one.
    fn create_pipeline(
        gpu: &Gpu,
        layout: &wgpu::PipelineLayout,
        shader: &Compiled,
        variant: Option<Variant>,
    ) -> wgpu::RenderPipeline {
        Self::create_pipeline_for(gpu, layout, shader, variant, Purpose::Frame, None)
    }

    /// Builds the probe pipelines of `variants` not built yet (entry point `fs_probe`, group 3 the
    /// probe buffer), from the shader now drawing, so the probe shades exactly as the frame does.
    pub(crate) fn ensure_probes(
        &mut self,
        gpu: &Gpu,
        variants: &BTreeSet<Variant>,
    ) -> Result<(), PassError> {
        let missing: Vec<Variant> = (variants.iter())
            .filter(|v| !self.pipelines.probe.contains_key(v))
            .copied()
            .collect();
        if missing.is_empty() {
            return Ok(());
        }
        let layout = gpu
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("ScenePass::probe_layout"),
                bind_group_layouts: &[
                    Some(&self.layouts.frame),
                    Some(&self.layouts.material),
                    Some(&self.layouts.object),
                    Some(&self.layouts.probe),
                ],
                immediate_size: 0,
            });
        let shader = &self.shader;
        let built = gpu
            .scoped(|_| {
                (missing.iter())
                    .map(|v| {
                        let p = Self::create_pipeline_for(
                            gpu,
                            &layout,
                            shader,
                            Some(*v),
                            Purpose::Probe,
                            None,
                        );
                        (*v, p)
                    })
                    .collect::<Vec<_>>()
            })
            .map_err(PassError::Refused)?;
        self.pipelines.probe.extend(built);
        Ok(())
    }

    /// Whether the shader now drawing has the probe's entry point (a project's older or edited
    /// toon.wgsl may not).
    pub fn can_probe(&self) -> bool {
        (self.shader.module.entry_points.iter()).any(|e| e.name == "fs_probe")
    }

    fn create_pipeline_for(
        gpu: &Gpu,
        layout: &wgpu::PipelineLayout,
        shader: &Compiled,
        variant: Option<Variant>,
        purpose: Purpose,
        traced_fragment: Option<&Compiled>,
    ) -> wgpu::RenderPipeline {
        let fragment_entry = match purpose {
            Purpose::Probe => "fs_probe",
            Purpose::Frame | Purpose::Trace => "fs_main",
        };
        // The trace writes only its buffer: the frame it draws over stays as it was.
        let writes = match purpose {
            Purpose::Trace => wgpu::ColorWrites::empty(),
            _ => wgpu::ColorWrites::ALL,
        };
        let module = shader_module(&gpu.device, "ScenePass::module", shader);
        let vertex_layout = mesh_vertex_layout();
        let constants = variant.unwrap_or_default().constants(shader);
        let options = wgpu::PipelineCompilationOptions {
            constants: &constants,
            ..Default::default()
        };
        // The debugger's fragment stage: its own module, specialised already (no constants).
        let traced = traced_fragment.map(|t| shader_module(&gpu.device, "ScenePass::traced", t));
        let fragment_options = match traced {
            Some(_) => wgpu::PipelineCompilationOptions::default(),
            None => options.clone(),
        };
        let make = |label, color: bool, compare, write| {
            let target = |format| wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: writes,
            };
            let targets = [
                Some(target(gpu.color_format)),
                Some(target(NORMAL_FORMAT)),
                Some(target(ID_FORMAT)),
            ];
            gpu.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: options.clone(),
                    buffers: &[Some(vertex_layout.clone()), Some(tint_vertex_layout())],
                },
                // No culling: open meshes (a teapot's rim, suzanne's eyes) show their insides,
                // lit with the flipped normal.
                primitive: wgpu::PrimitiveState::default(),
                // The probe and the trace draw without depth: their shaders compare with the
                // frame's depth themselves.
                depth_stencil: (purpose == Purpose::Frame).then(|| wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(write),
                    depth_compare: Some(compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: color.then(|| wgpu::FragmentState {
                    module: traced.as_ref().unwrap_or(&module),
                    entry_point: Some(fragment_entry),
                    compilation_options: fragment_options.clone(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        match variant {
            Some(_) => make(
                "ScenePass::shade",
                true,
                wgpu::CompareFunction::Equal,
                false,
            ),
            None => make(
                "ScenePass::depth_only",
                false,
                wgpu::CompareFunction::Less,
                true,
            ),
        }
    }

    /// Draws the visible objects (`visible[i]` for object i) in two passes: a depth pre-pass, then
    /// the shading pass with an Equal depth test, so each pixel runs the toon shader once whatever
    /// the overdraw (fragment work dominates on software rasterisers). `depth_only` stops after the
    /// first pass: the benchmark's floor.
    pub fn record_objects(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &GpuScene,
        visible: &[bool],
        draw: Draw,
    ) {
        let Draw {
            clear,
            depth_only,
            shadows,
        } = draw;
        let depth = |load| depth_attachment(&targets.depth_view, load);
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ScenePass::depth_prepass"),
                color_attachments: &[],
                depth_stencil_attachment: depth(wgpu::LoadOp::Clear(1.0)),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.draw_objects(
                &mut pass,
                |_| Some(&self.pipelines.depth_only),
                scene,
                visible,
            );
        }
        if depth_only {
            return;
        }
        let mut pass = self.shade_pass(encoder, targets, clear);
        let shade = |object: usize| {
            let variant = scene.variant(object, shadows);
            // A variant the GPU refused to build: the plainest one draws instead.
            (self.pipelines.shade.get(&variant)).or_else(|| self.pipelines.shade.values().next())
        };
        self.draw_objects(&mut pass, shade, scene, visible);
    }

    /// The shading pass over the depth the pre-pass laid down: colour cleared to `clear`, normals
    /// and ids to zero.
    fn shade_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        targets: &Targets,
        clear: wgpu::Color,
    ) -> wgpu::RenderPass<'e> {
        let depth = depth_attachment(&targets.depth_view, wgpu::LoadOp::Load);
        Self::colour_pass(encoder, "ScenePass::shade", targets, Some(clear), depth)
    }

    /// A pass drawing into the colour, normal and id targets (colour cleared to `clear`, the rest
    /// to zero; none: all kept as they are), with `depth` or without.
    fn colour_pass<'e>(
        encoder: &'e mut wgpu::CommandEncoder,
        label: &str,
        targets: &Targets,
        clear: Option<wgpu::Color>,
        depth: Option<wgpu::RenderPassDepthStencilAttachment<'_>>,
    ) -> wgpu::RenderPass<'e> {
        let attachment = |view, colour: wgpu::Color| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: clear.map_or(wgpu::LoadOp::Load, |_| wgpu::LoadOp::Clear(colour)),
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        let clear_colour = clear.unwrap_or(wgpu::Color::TRANSPARENT);
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[
                attachment(&targets.color_view, clear_colour),
                attachment(&targets.normal_view, wgpu::Color::TRANSPARENT),
                attachment(&targets.id_view, wgpu::Color::TRANSPARENT),
            ],
            depth_stencil_attachment: depth,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    /// The shading pass again, over the depth pre-pass just recorded into `targets` (the
    /// inspector's own), by the probe pipelines with the probe's group 3: the probed pixel's terms
    /// go to its buffer. Nothing is cleared: only the pixel (x, y) is drawn at all.
    pub(crate) fn record_probe(
        &self,
        (encoder, targets, scene, visible): (
            &mut wgpu::CommandEncoder,
            &Targets,
            &GpuScene,
            &[bool],
        ),
        shadows: bool,
        probe_group: &wgpu::BindGroup,
        (x, y): (u32, u32),
    ) {
        // No depth attachment: the probe reads the pre-pass's depth (group 3) to find the fragment
        // the frame kept, since a shader with side effects runs even where a depth test fails.
        let mut pass = Self::colour_pass(encoder, "ScenePass::probe", targets, None, None);
        pass.set_bind_group(3, probe_group, &[]);
        // Only the probed pixel's fragments matter: nothing else is shaded.
        pass.set_scissor_rect(x, y, 1, 1);
        let shade = |object: usize| self.pipelines.probe.get(&scene.variant(object, shadows));
        self.draw_objects(&mut pass, shade, scene, visible);
    }

    /// Draws the visible objects, each with the pipeline `pipeline(its index)` says.
    fn draw_objects<'p>(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        pipeline: impl Fn(usize) -> Option<&'p wgpu::RenderPipeline>,
        scene: &GpuScene,
        visible: &[bool],
    ) {
        pass.set_bind_group(0, &scene.frame_bind_group, &[]);
        let mut bound: Option<&wgpu::RenderPipeline> = None;
        for (i, object) in scene.objects.iter().enumerate() {
            if !visible.get(i).copied().unwrap_or(false) {
                continue;
            }
            let Some(p) = pipeline(i) else {
                continue;
            };
            if bound != Some(p) {
                pass.set_pipeline(p);
                bound = Some(p);
            }
            let mesh = &scene.meshes[object.shading_mesh];
            pass.set_bind_group(1, &scene.materials[object.material].bind_group, &[]);
            pass.set_bind_group(
                2,
                &scene.object_bind_group,
                &[(i as u64 * OBJECT_STRIDE) as u32],
            );
            mesh.draw_tinted(pass);
        }
    }
}

impl Pass for ScenePass {
    /// Swaps in pipelines built from `shader` — only if they build without any wgpu error;
    /// otherwise the last good pipelines keep drawing and the error comes back. Only the variants
    /// the last frame drew are built now (every one built so far when none was drawn yet): the
    /// others are built from the new shader when a frame first draws them (`ensure_drawn`). The
    /// old pipelines all go in the swap, so no frame mixes two versions of the shader.
    fn rebuild(&mut self, gpu: &Gpu, shader: &Compiled) -> Result<(), PassError> {
        let variants: BTreeSet<Variant> = if self.drawn.is_empty() {
            self.pipelines.shade.keys().copied().collect()
        } else {
            self.drawn.clone()
        };
        self.pipelines = Self::build(gpu, &self.layout, shader, &variants)?;
        self.shader = shader.clone();
        self.refused_late = None;
        Ok(())
    }

    fn id(&self) -> PassId {
        PassId::Scene
    }

    fn wanted(&self, _: &Frame) -> bool {
        true
    }

    fn record(&mut self, encoder: &mut wgpu::CommandEncoder, frame: &mut Frame) {
        let (targets, scene) = (frame.targets, frame.scene);
        let shadows = frame.shadows;
        self.ensure_drawn(frame.gpu, scene, frame.visible, shadows);
        let draw = Draw {
            clear: frame.clear,
            depth_only: false,
            shadows,
        };
        self.record_objects(encoder, targets, scene, frame.visible, draw);
    }
}
