//! `toonbox bench`: per-stage frame times beside floors measured in the same run.
//!
//! Each stage is recorded, submitted and waited for on its own, and timed on the CPU around that
//! (the software adapters have no useful timestamp resolution, and this is what a user waits for).
//! The floors are the cheapest work of the same shape at the same size: a clear-only pass, a
//! full-screen copy, and a depth-only draw of the same geometry. Medians over `frames` runs.

use std::fmt::Write;
use std::time::{Duration, Instant};

mod bake;
mod chunks;
mod debug;
mod editor;
mod lines;
mod load;
mod memory;
mod post;
mod reload;
mod sequence;
mod soak;

pub use bake::run_bake;
pub use chunks::run_chunks;
pub use debug::run_debug;
pub use editor::run_editor;
pub use lines::run_lines;
pub use load::run_load;
pub use memory::report as memory_report;
pub use reload::run_reload;
pub use sequence::run_sequence;
pub use soak::{Alive, run_soak};

use crate::document::{Document, SceneSource};
use crate::error::HostError;
use crate::render::{Gpu, Renderer};

fn median(mut samples: Vec<Duration>) -> f64 {
    samples.sort();
    samples
        .get(samples.len() / 2)
        .map_or(0.0, |d| d.as_secs_f64() * 1000.0)
}

/// A fresh project (the built-in one, written to a temp folder named after `name` and this
/// process) with its islands scene open and watched, as a bench that saves shaders needs it.
fn watched_project(name: &str) -> Result<(std::path::PathBuf, Document), HostError> {
    let dir = std::env::temp_dir().join(format!("toonbox-bench-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    crate::document::scaffold::init(&dir, false)?;
    let mut doc = Document::open(&SceneSource {
        scene: Some(dir.join("scenes/islands.ron")),
        ..Default::default()
    })?;
    doc.watch(|| {})?;
    Ok((dir, doc))
}

/// Peak resident memory of this process in MB (Linux: VmHWM), if the platform tells.
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn time_gpu(gpu: &Gpu, frames: usize, record: impl FnMut(&mut wgpu::CommandEncoder)) -> f64 {
    // The first two runs warm up pipelines and caches.
    time_gpu_after(gpu, 2, frames, record)
}

/// The median ms of `frames` runs after `warmups` untimed ones.
fn time_gpu_after(
    gpu: &Gpu,
    warmups: usize,
    frames: usize,
    mut record: impl FnMut(&mut wgpu::CommandEncoder),
) -> f64 {
    let samples: Vec<Duration> = (0..frames + warmups)
        .map(|_| Duration::from_secs_f64(gpu.submit_timed("bench::stage", &mut record) / 1000.0))
        .skip(warmups)
        .collect();
    median(samples)
}

fn clear_only(renderer: &Renderer, encoder: &mut wgpu::CommandEncoder) {
    let t = &renderer.targets;
    let clear = |view| {
        Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                store: wgpu::StoreOp::Store,
            },
        })
    };
    let _pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("bench::clear_only"),
        color_attachments: &[clear(&t.color_view), clear(&t.normal_view)],
        depth_stencil_attachment: crate::render::gpu_util::depth_attachment(
            &t.depth_view,
            wgpu::LoadOp::Clear(1.0),
        ),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
}

/// The scene opened, a device, its first camera and a renderer that has drawn one frame with it
/// (what `bench` times from and `info --memory` reports on).
pub(crate) fn first_frame(
    source: &SceneSource,
    size: (u32, u32),
) -> Result<(Document, Gpu, crate::scene::Camera, Renderer), HostError> {
    let doc = Document::open(source)?;
    let gpu = Gpu::headless()?;
    let camera = doc
        .scene()
        .camera(None)
        .cloned()
        .ok_or_else(|| HostError::User("the scene has no camera".into()))?;
    let mut renderer = Renderer::new(&gpu, doc.inputs(), size.0, size.1);
    renderer
        .render_rgba(&camera)
        .map_err(|e| HostError::User(e.to_string()))?;
    Ok((doc, gpu, camera, renderer))
}

pub fn run(source: &SceneSource, size: (u32, u32), frames: usize) -> Result<String, HostError> {
    let started = Instant::now();
    let frames = frames.max(1);
    let (doc, gpu, camera, mut renderer) = first_frame(source, size)?;
    let startup = started.elapsed().as_secs_f64();

    let mut cull = Vec::new();
    let mut visible = Vec::new();
    let mut stats = Default::default();
    for _ in 0..frames {
        let t = Instant::now();
        (visible, stats) = renderer.prepare(&camera);
        cull.push(t.elapsed());
    }
    let cull_ms = median(cull);
    let scene_ms = time_gpu(&gpu, frames, |e| renderer.record_scene(e, &visible, false));
    let mut shadows = Shadows::measure(&gpu, &mut renderer, &camera, frames);
    // The same frame with culling off: every object drawn.
    let everything = vec![true; visible.len()];
    let unculled_ms = time_gpu(&gpu, frames, |e| {
        renderer.record_scene(e, &everything, false)
    });
    let sky_ms = time_gpu(&gpu, frames, |e| {
        renderer.record_stage(e, crate::shader::passes::Stage::Sky, &visible, camera.eye)
    });
    let mut readback = Vec::new();
    for _ in 0..frames {
        let t = Instant::now();
        crate::render::readback::read_rgba8(&gpu, &renderer.targets.color)
            .map_err(HostError::User)?;
        readback.push(t.elapsed());
    }
    let readback_ms = median(readback);

    let clear_ms = time_gpu(&gpu, frames, |e| clear_only(&renderer, e));
    let mut copy = post::CopyFloor::new(&gpu, size);
    let copy_ms = time_gpu(&gpu, frames, |e| copy.record(&gpu, e));
    let depth_ms = time_gpu(&gpu, frames, |e| renderer.record_scene(e, &visible, true));
    let post = post::Post::measure(
        &gpu,
        &mut renderer,
        &mut copy,
        (&visible, camera.eye),
        frames,
    );
    let peak = peak_rss_mb();
    let memory = renderer.memory();
    // After the peak: the every-map renderer (each light's map at 2048²) and the forest's are
    // experiments beside the default scene, not its memory.
    shadows.every_map_2048 = Shadows::every_map_2048(&gpu, &doc, &camera, size, frames);
    let culling = Culling::measure(&gpu, size, frames)?;

    let errors = gpu.errors.lock().map(|e| e.len()).unwrap_or(0);
    if errors > 0 {
        return Err(HostError::User(format!(
            "the GPU reported {errors} error(s) during the benchmark; timings are not valid"
        )));
    }

    let scene_name = source
        .scene
        .as_ref()
        .map_or("islands (built-in)".to_string(), |p| {
            p.display().to_string()
        });
    let mut out = String::new();
    let _ = writeln!(
        out,
        "toonbox bench: {scene_name}, {}x{}, median of {frames} frames per stage",
        size.0, size.1
    );
    let _ = writeln!(
        out,
        "adapter: {} ({:?}, {})",
        gpu.info.name, gpu.info.backend, gpu.info.driver_info
    );
    let _ = writeln!(
        out,
        "scene: {} objects, {} triangles; drawn {}, culled {}\n",
        renderer.scene.objects.len(),
        renderer.triangles(),
        stats.drawn,
        stats.culled
    );
    let _ = writeln!(out, "| stage | median ms | floor | floor ms | ratio |");
    let _ = writeln!(out, "|---|---:|---|---:|---:|");
    let row = |out: &mut String, stage: &str, ms: f64, floor: Option<(&str, f64)>| {
        let _ = match floor {
            Some((name, f)) => writeln!(
                out,
                "| {stage} | {ms:.3} | {name} | {f:.3} | {:.2}x |",
                ms / f.max(1e-6)
            ),
            None => writeln!(out, "| {stage} | {ms:.3} | (CPU, no floor) | | |"),
        };
    };
    row(&mut out, "cull (CPU)", cull_ms, None);
    row(
        &mut out,
        "scene pass",
        scene_ms,
        Some(("depth-only draw", depth_ms)),
    );
    row(
        &mut out,
        "scene pass, culling off",
        unculled_ms,
        Some(("depth-only draw", depth_ms)),
    );
    row(&mut out, "sky", sky_ms, Some(("fullscreen copy", copy_ms)));
    row(
        &mut out,
        "readback",
        readback_ms,
        Some(("clear-only pass", clear_ms)),
    );
    post.rows(&mut out);
    shadows.rows(&mut out);
    let _ = writeln!(out, "| floor: clear-only pass | {clear_ms:.3} | | | |");
    let _ = writeln!(out, "| floor: fullscreen copy | {copy_ms:.3} | | | |");
    let _ = writeln!(out, "| floor: depth-only draw | {depth_ms:.3} | | | |");
    let verdict = |ok: bool| if ok { "met" } else { "MISSED" };
    let ratio = scene_ms / depth_ms.max(1e-6);
    let _ = write!(out, "\n{}", memory.table());
    let _ = writeln!(out, "\nstartup to first frame: {startup:.3} s");
    match peak {
        Some(mb) => writeln!(out, "peak RSS: {mb:.0} MB"),
        None => writeln!(out, "peak RSS: not available on this platform"),
    }
    .ok();
    // Figures, not goals: on a fragment-bound software GPU the shading, not the geometry, is
    // what a scene pass costs; and the default view culls nothing.
    let culled_ratio = scene_ms / unculled_ms.max(1e-6);
    let _ = writeln!(
        out,
        "scene pass ÷ depth-only floor: {ratio:.2}x; culled ÷ unculled here: {culled_ratio:.2}x with {} of {} objects drawn",
        stats.drawn,
        visible.len(),
    );
    let _ = writeln!(out, "\ngoals:");
    let _ = writeln!(
        out,
        "  culling pays on {FOREST} (camera \"ground\"): the cull {:.2} ms <= 5% of the {:.1} ms it saves ({} of {} objects drawn; scene pass culled {:.1} ms, all drawn {:.1} ms, {:.2}x): {:.1}%, {}",
        culling.cull_ms,
        culling.saved_ms(),
        culling.drawn,
        culling.objects,
        culling.culled_ms,
        culling.unculled_ms,
        culling.culled_ms / culling.unculled_ms.max(1e-6),
        100.0 * culling.cull_ms / culling.saved_ms().max(1e-6),
        verdict(culling.cull_ms <= 0.05 * culling.saved_ms())
    );
    let _ = writeln!(
        out,
        "  startup to first frame <= 1.5 s: {startup:.3} s, {}",
        verdict(startup <= 1.5)
    );
    if let Some(mb) = peak {
        let _ = writeln!(
            out,
            "  peak RSS <= 300 MB: {mb:.0} MB, {}",
            verdict(mb <= 300.0)
        );
    }
    post.goals(&mut out);
    shadows.goals(&mut out);
    Ok(out)
}

/// The scene whose camera sees about a tenth of its objects: where culling means something.
const FOREST: &str = "scenes/forest.ron";

/// The scene pass on the forest from its "ground" camera, culled and with every object drawn, and
/// what the cull itself costs on the CPU. (Its frame is fragment-bound: the tenth of the trees in
/// view cost more than the nine tenths culled, so culled ÷ unculled is a figure, not a goal.)
struct Culling {
    cull_ms: f64,
    culled_ms: f64,
    unculled_ms: f64,
    drawn: usize,
    objects: usize,
}

impl Culling {
    fn measure(gpu: &Gpu, size: (u32, u32), frames: usize) -> Result<Culling, HostError> {
        let user = HostError::User;
        let text = crate::project::builtin(FOREST)
            .ok_or_else(|| user(format!("{FOREST} is not built in")))?;
        let scene = crate::scene::Scene::parse(&String::from_utf8_lossy(text), FOREST)
            .map_err(|e| user(e.to_string()))?;
        let project = crate::project::Project::builtin();
        let assets = crate::scene::assets::load(&scene, &project);
        let doc = Document::new(scene, project, assets);
        let camera = (doc.scene().camera(Some("ground")).cloned())
            .ok_or_else(|| user(format!("{FOREST} has no camera \"ground\"")))?;
        let mut renderer = Renderer::new(gpu, doc.inputs(), size.0, size.1);
        renderer
            .render_rgba(&camera)
            .map_err(|e| user(e.to_string()))?;
        let mut cull = Vec::new();
        let (mut visible, mut stats) = (Vec::new(), Default::default());
        for _ in 0..frames {
            let t = Instant::now();
            (visible, stats) = renderer.prepare(&camera);
            cull.push(t.elapsed());
        }
        let cull_ms = median(cull);
        let culled_ms = time_gpu(gpu, frames, |e| renderer.record_scene(e, &visible, false));
        let everything = vec![true; visible.len()];
        let unculled_ms = time_gpu(gpu, frames, |e| {
            renderer.record_scene(e, &everything, false)
        });
        Ok(Culling {
            cull_ms,
            culled_ms,
            unculled_ms,
            drawn: stats.drawn,
            objects: visible.len(),
        })
    }

    /// What drawing only the visible objects saves.
    fn saved_ms(&self) -> f64 {
        self.unculled_ms - self.culled_ms
    }
}

/// What cast shadows cost: the maps alone, the scene pass with and without them, and whole frames
/// with shadows off, on (maps kept, as while the camera moves) and on with the maps redrawn (as
/// after a light or object edit).
struct Shadows {
    maps_ms: f64,
    slices: usize,
    side: u32,
    scene_on_ms: f64,
    scene_off_ms: f64,
    frame_off_ms: f64,
    frame_kept_ms: f64,
    frame_redrawn_ms: f64,
    /// The same scene with every shadow map (each face of a point light's too) at 2048²: its maps
    /// and its scene pass (ms), and its slice count.
    every_map_2048: Option<(f64, f64, usize)>,
}

impl Shadows {
    /// Every quantity is sampled in turn within each round (maps, scene pass on, scene pass off,
    /// then the three frames), so a slow stretch of the machine slows all of them alike; medians
    /// over the rounds. `scene_on_ms` (the table's scene pass) is re-measured here for the ratio.
    fn measure(
        gpu: &Gpu,
        renderer: &mut Renderer,
        camera: &crate::scene::Camera,
        frames: usize,
    ) -> Shadows {
        let mut samples: [Vec<Duration>; 6] = Default::default();
        let ms = |d: f64| Duration::from_secs_f64(d / 1000.0);
        for round in 0..frames + 2 {
            let mut taken = [Duration::ZERO; 6];
            renderer.settings.shadows = true;
            let (visible, _) = renderer.prepare(camera);
            taken[0] = ms(
                gpu.submit_timed("bench::maps", |e: &mut wgpu::CommandEncoder| {
                    renderer.record_shadow_maps(e)
                }),
            );
            taken[1] = ms(
                gpu.submit_timed("bench::scene", |e: &mut wgpu::CommandEncoder| {
                    renderer.record_scene(e, &visible, false)
                }),
            );
            renderer.settings.shadows = false;
            renderer.prepare(camera);
            taken[2] = ms(
                gpu.submit_timed("bench::scene", |e: &mut wgpu::CommandEncoder| {
                    renderer.record_scene(e, &visible, false)
                }),
            );
            for (k, (shadows, redraw)) in [(false, false), (true, false), (true, true)]
                .into_iter()
                .enumerate()
            {
                renderer.settings.shadows = shadows;
                renderer.invalidate();
                if redraw {
                    renderer.invalidate_shadow_maps();
                }
                gpu.wait();
                let t = Instant::now();
                renderer.render(camera);
                gpu.wait();
                taken[3 + k] = t.elapsed();
            }
            // The first two rounds warm up.
            if round >= 2 {
                for (list, t) in samples.iter_mut().zip(taken) {
                    list.push(t);
                }
            }
        }
        renderer.settings.shadows = true;
        renderer.prepare(camera);
        let [maps, scene_on, scene_off, off, kept, redrawn] = samples.map(median);
        Shadows {
            maps_ms: maps,
            slices: renderer.scene.shadow_maps.slices.len(),
            side: renderer.scene.shadow_maps.side,
            scene_on_ms: scene_on,
            scene_off_ms: scene_off,
            frame_off_ms: off,
            frame_kept_ms: kept,
            frame_redrawn_ms: redrawn,
            every_map_2048: None,
        }
    }

    /// The maps beside the scene pass with every shadowed light's map at 2048² (none when no
    /// light casts shadows).
    fn every_map_2048(
        gpu: &Gpu,
        doc: &Document,
        camera: &crate::scene::Camera,
        (w, h): (u32, u32),
        frames: usize,
    ) -> Option<(f64, f64, usize)> {
        let mut scene = doc.scene().clone();
        let l = &mut scene.lights;
        (l.directional.iter_mut().map(|d| &mut d.shadow_map))
            .chain(l.point.iter_mut().map(|p| &mut p.shadow_map))
            .chain(l.spot.iter_mut().map(|s| &mut s.shadow_map))
            .for_each(|m| m.resolution = 2048);
        let inputs = crate::changes::Inputs {
            scene: &scene,
            ..doc.inputs()
        };
        let mut renderer = Renderer::new(gpu, inputs, w, h);
        renderer.render(camera);
        let (visible, _) = renderer.prepare(camera);
        let slices = renderer.scene.shadow_maps.slices.len();
        if slices == 0 {
            return None;
        }
        let (mut maps, mut pass) = (Vec::new(), Vec::new());
        for _ in 0..frames {
            let ms = |d: f64| Duration::from_secs_f64(d / 1000.0);
            maps.push(ms(gpu
                .submit_timed("bench::maps", |e: &mut wgpu::CommandEncoder| {
                    renderer.record_shadow_maps(e)
                })));
            pass.push(ms(gpu
                .submit_timed("bench::scene", |e: &mut wgpu::CommandEncoder| {
                    renderer.record_scene(e, &visible, false)
                })));
        }
        Some((median(maps), median(pass), slices))
    }

    fn rows(&self, out: &mut String) {
        let s = self;
        let _ = writeln!(
            out,
            "| shadow maps ({} slices, {}² layers) | {:.3} | scene pass (same rounds) | {:.3} | {:.2}x |",
            s.slices,
            s.side,
            s.maps_ms,
            s.scene_on_ms,
            s.maps_ms / s.scene_on_ms.max(1e-6)
        );
        let _ = writeln!(
            out,
            "| scene pass, shadows off | {:.3} | scene pass (same rounds) | {:.3} | {:.2}x |",
            s.scene_off_ms,
            s.scene_on_ms,
            s.scene_off_ms / s.scene_on_ms.max(1e-6)
        );
        if let Some((maps, pass, slices)) = s.every_map_2048 {
            let _ = writeln!(
                out,
                "| shadow maps, every map 2048² ({slices} slices) | {maps:.3} | its scene pass | {pass:.3} | {:.2}x |",
                maps / pass.max(1e-6)
            );
        }
        for (name, ms) in [
            ("frame, shadows off", s.frame_off_ms),
            ("frame, shadows on, maps kept", s.frame_kept_ms),
            ("frame, shadows on, maps redrawn", s.frame_redrawn_ms),
        ] {
            let _ = writeln!(
                out,
                "| {name} | {ms:.3} | frame, shadows off | {:.3} | {:.2}x |",
                s.frame_off_ms,
                ms / s.frame_off_ms.max(1e-6)
            );
        }
    }

    fn goals(&self, out: &mut String) {
        let s = self;
        let verdict = |ok: bool| if ok { "met" } else { "MISSED" };
        let maps = s.maps_ms / s.scene_on_ms.max(1e-6);
        let _ = writeln!(
            out,
            "  shadow-map passes <= 30% of the scene pass: {:.0}%, {}",
            maps * 100.0,
            verdict(maps <= 0.3)
        );
        if let Some((m, pass, _)) = s.every_map_2048 {
            let r = m / pass.max(1e-6);
            let _ = writeln!(
                out,
                "  the same with every map (each point-light face too) at 2048²: {:.0}%, {}",
                r * 100.0,
                verdict(r <= 0.3)
            );
        }
        for (what, ms) in [
            ("maps kept", s.frame_kept_ms),
            ("maps redrawn", s.frame_redrawn_ms),
        ] {
            let ratio = ms / s.frame_off_ms.max(1e-6);
            let _ = writeln!(
                out,
                "  frame with shadows ({what}) <= 1.35x without: {ratio:.2}x, {}",
                verdict(ratio <= 1.35)
            );
        }
    }
}

/// Milliseconds, sorted (at least one sample: the callers time one or more).
fn sorted_ms(v: &[Duration]) -> Vec<f64> {
    let mut ms: Vec<f64> = v.iter().map(|d| d.as_secs_f64() * 1000.0).collect();
    ms.sort_by(f64::total_cmp);
    ms
}

/// The `q` quantile (0..1) of sorted samples, nearest rank.
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let rank = ((sorted.len() as f64 * q).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

/// The line of the built-in toon shader that writes the lit colour: what the reload benchmark and
/// the tests replace to paint everything one colour, or to break the shader.
pub const TOON_COLOR_LINE: &str = "out.color = vec4<f32>(color, alpha);";

/// `toon` (the toon shader's text) with its colour line replaced by `line` (a WGSL statement).
/// None when the text has no such line (it was edited beyond recognition).
pub fn patch_toon(toon: &str, line: &str) -> Option<String> {
    toon.contains(TOON_COLOR_LINE)
        .then(|| toon.replacen(TOON_COLOR_LINE, line, 1))
}

/// `toonbox bench --silhouettes`: silhouette extraction + strokes on a generated mesh of over 100k
/// triangles (a UV sphere), beside that mesh's scene pass, at `size`.
pub fn run_silhouettes(size: (u32, u32), frames: usize) -> Result<String, HostError> {
    let frames = frames.max(1);
    let mesh = crate::scene::mesh::uv_sphere(1.0, 230, 230);
    let triangles = mesh.indices.len() / 3;
    let loaded = crate::scene::obj::LoadedObj {
        mesh,
        ..Default::default()
    };
    let doc = Document::for_mesh(
        crate::project::Project::builtin(),
        "generated sphere".into(),
        loaded,
    );
    let gpu = Gpu::headless()?;
    let mut renderer = Renderer::new(&gpu, doc.inputs(), size.0, size.1);
    renderer.settings.view = crate::render::View::Silhouettes;
    let camera = doc
        .scene()
        .camera(None)
        .cloned()
        .ok_or_else(|| HostError::User("no camera".into()))?;
    renderer.render(&camera);
    gpu.wait();
    let (visible, _) = renderer.prepare(&camera);
    let scene_ms = time_gpu(&gpu, frames, |e| renderer.record_scene(e, &visible, false));
    let strokes_ms = time_gpu(&gpu, frames, |e| {
        renderer.record_silhouettes(e, &visible, camera.eye)
    });
    let errors = gpu.errors.lock().map(|e| e.len()).unwrap_or(0);
    if errors > 0 {
        return Err(HostError::User(format!(
            "the GPU reported {errors} error(s); timings are not valid"
        )));
    }
    let ratio = strokes_ms / scene_ms.max(1e-6);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "toonbox bench --silhouettes: a {triangles}-triangle sphere, {}x{}, median of {frames} frames",
        size.0, size.1
    );
    let _ = writeln!(out, "adapter: {} ({:?})\n", gpu.info.name, gpu.info.backend);
    let _ = writeln!(out, "| stage | median ms |");
    let _ = writeln!(out, "|---|---:|");
    let _ = writeln!(out, "| scene pass (this mesh) | {scene_ms:.3} |");
    let _ = writeln!(out, "| silhouette extraction + strokes | {strokes_ms:.3} |");
    let _ = writeln!(
        out,
        "\ngoal: strokes <= 25% of the scene pass: {:.0}%, {}",
        ratio * 100.0,
        if ratio <= 0.25 { "met" } else { "MISSED" }
    );
    Ok(out)
}
