//! What the command-line subcommands do (`main.rs` only parses arguments and calls these).
//!
//! Errors are `error::HostError`, split by who can fix them.

use std::path::{Path, PathBuf};

use crate::diagnostic::{Diagnostic, Severity};
use crate::document::{Document, SceneSource};
use crate::error::HostError;
use crate::project::{DEFAULT_SCENE, Project};
use crate::render::{Background, Gpu, RenderSettings, View};
use crate::scene::Camera;
use crate::scene::assets;
use crate::shader::Library;
use crate::shader::contract::Contract;
use crate::shader::passes::{self, PASSES};

fn user(e: impl ToString) -> HostError {
    HostError::user(e)
}

/// A path argument: anything but the empty string (for clap).
pub fn parse_path(s: &str) -> Result<PathBuf, String> {
    if s.is_empty() {
        return Err("the path is empty: expected a file or folder name".into());
    }
    Ok(PathBuf::from(s))
}

/// Parses an output name (a file, a `{frame}`/`{view}` pattern, or `-`).
pub fn parse_output(s: &str) -> Result<String, String> {
    if s.is_empty() {
        return Err("the output is empty: expected a file name, a pattern or `-`".into());
    }
    Ok(s.to_string())
}

/// Parses `WxH`.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let err = || format!("`{s}` is not a size; expected WIDTHxHEIGHT, e.g. 1280x720");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(err)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| err())?, h.parse().map_err(|_| err())?);
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!(
            "`{s}`: width and height must be between 1 and 16384"
        ));
    }
    Ok((w, h))
}

/// `X,Y`: a pixel position.
pub fn parse_pixel(s: &str) -> Result<(u32, u32), String> {
    let err = || format!("`{s}` is not a pixel; expected X,Y, e.g. 640,360");
    let (x, y) = s.split_once(',').ok_or_else(err)?;
    Ok((
        x.trim().parse().map_err(|_| err())?,
        y.trim().parse().map_err(|_| err())?,
    ))
}

/// The scene `source` names, and the camera to look with: `camera` by name, or (a model opened
/// without one) the model framed at `size`'s aspect.
fn open_with_camera(
    source: &SceneSource,
    camera: Option<&str>,
    size: (u32, u32),
) -> Result<(Document, Camera), HostError> {
    let doc = Document::open(source)?;
    let framed = (source.mesh.is_some() && camera.is_none())
        .then(|| doc.framed_camera(size.0 as f32 / size.1 as f32))
        .flatten();
    let camera = match framed {
        Some(c) => c,
        None => find_camera(&doc, camera)?.clone(),
    };
    Ok((doc, camera))
}

/// `toonbox inspect`: one pixel's breakdown, as pretty JSON.
pub fn inspect(
    source: &SceneSource,
    pixel: (u32, u32),
    size: (u32, u32),
    camera: Option<&str>,
) -> Result<String, HostError> {
    let (doc, camera) = open_with_camera(source, camera, size)?;
    // The frame and the probe's own targets of the same size, checked before any GPU work, as a
    // render's are; then the device's size limit and, after the probe, its errors.
    let need =
        2 * crate::offline::fits::frame_need(size, 1, crate::render::targets::COLOR_FORMAT, 4);
    crate::offline::fits::check(need, &format!("inspecting a {}x{} frame", size.0, size.1))
        .map_err(user)?;
    let gpu = Gpu::headless()?;
    let mut renderer = crate::offline::renderer(&gpu, &doc, size)?;
    let probed = renderer.probe_pixels(&camera, &[pixel]).map_err(user)?;
    if let Some(summary) = gpu.error_summary() {
        return Err(user(summary));
    }
    let first = probed.first().ok_or_else(|| user("nothing was probed"))?;
    let report = crate::inspect::report(doc.scene(), first, size);
    serde_json::to_string_pretty(&report).map_err(|e| user(e.to_string()))
}

/// `toonbox debug`: the trace of one pass at one pixel, as JSON (schema in the README). `pass` is
/// a post shader's path (`#k` for its k-th use in the chain) or a stage name.
pub fn debug(
    source: &SceneSource,
    pass: &str,
    pixel: (u32, u32),
    size: (u32, u32),
    camera: Option<&str>,
) -> Result<String, HostError> {
    let (doc, camera) = open_with_camera(source, camera, size)?;
    if pixel.0 >= size.0 || pixel.1 >= size.1 {
        return Err(user(format!(
            "pixel {},{} is outside the {}x{} frame",
            pixel.0, pixel.1, size.0, size.1
        )));
    }
    let need = crate::offline::fits::frame_need(size, 1, crate::render::targets::COLOR_FORMAT, 4);
    crate::offline::fits::check(need, &format!("debugging a {}x{} frame", size.0, size.1))
        .map_err(user)?;
    let gpu = Gpu::headless()?;
    let mut renderer = crate::offline::renderer(&gpu, &doc, size)?;
    let traced = traced_pass(&renderer, pass)?;
    let library = &doc.inputs().library;
    let trace = (renderer.trace(&camera, library, &traced, [pixel.0, pixel.1])).map_err(user)?;
    if let Some(summary) = gpu.error_summary() {
        return Err(user(summary));
    }
    serde_json::to_string_pretty(&trace).map_err(|e| user(e.to_string()))
}

/// The pass `name` names in the renderer's frame: a post shader's path, with `#k` for its k-th
/// use when the chain uses it more than once.
fn traced_pass(
    renderer: &crate::render::Renderer,
    name: &str,
) -> Result<crate::render::trace::TracedPass, HostError> {
    use crate::render::trace::TracedPass;
    if name == "scene" || name == passes::PassId::Scene.shader() {
        return Ok(TracedPass::Scene);
    }
    if name == "sky" || name == passes::PassId::Sky.shader() {
        return Ok(TracedPass::Sky);
    }
    if name == "hull" || name == passes::PassId::Hull.shader() {
        return Ok(TracedPass::Hull);
    }
    let stage_shader = format!("shaders/scene/{name}.wgsl");
    if let Some(pass) = (PASSES.iter()).find(|p| p.shader == name || p.shader == stage_shader) {
        return Err(user(format!(
            "tracing {} is not built yet: trace `scene`, `sky`, `hull` or a post pass (a shader of shaders/post/)",
            pass.shader
        )));
    }
    let (path, k) = match name.rsplit_once('#') {
        Some((path, k)) => {
            let k: usize = k.parse().map_err(|_| {
                user(format!(
                    "`{name}`: after `#` comes a number (the use in the chain, from 0)"
                ))
            })?;
            (path, Some(k))
        }
        None => (name, None),
    };
    let uses: Vec<usize> = (renderer.post.nodes().iter().enumerate())
        .filter(|(_, n)| n.shader == path)
        .map(|(i, _)| i)
        .collect();
    let listed = || {
        let names: Vec<&str> = renderer
            .post
            .nodes()
            .iter()
            .map(|n| n.shader.as_str())
            .collect();
        format!("the chain runs: {}", names.join(", "))
    };
    match (uses.len(), k) {
        (0, _) => Err(user(format!(
            "`{path}` is not in the scene's post chain ({})",
            listed()
        ))),
        (1, None | Some(0)) => Ok(TracedPass::Post(uses[0])),
        (n, None) => Err(user(format!(
            "`{path}` is used {n} times in the chain: say which with `{path}#0` to `{path}#{}`",
            n - 1
        ))),
        (n, Some(k)) => uses.get(k).map(|&i| TracedPass::Post(i)).ok_or_else(|| {
            user(format!(
                "`{path}` is used {n} times in the chain: #{k} is not one of them"
            ))
        }),
    }
}

pub struct RenderArgs {
    pub source: SceneSource,
    /// A file name, a pattern with `{frame}` / `{view}`, a video (`.mp4`, `.webm`, `.gif`) or `-`
    /// (standard output).
    pub output: String,
    /// None: `final` (or a screenshot's own view with `from_png`). Several: each of them.
    pub views: Option<Vec<View>>,
    /// The project to re-render a screenshot in (default: the one around it or the current folder).
    pub project: Option<PathBuf>,
    /// None: 1280×720 (or a screenshot's own size with `from_png`).
    pub size: Option<(u32, u32)>,
    pub camera: Option<String>,
    /// Normal maps and background (`view` is above).
    pub settings: RenderSettings,
    /// Reproduce this toonbox screenshot: its scene, chain, camera and view.
    pub from_png: Option<PathBuf>,
    /// A sequence: these frames, `fps` apart, the camera turning `orbit_deg` over it; `chunk`: the
    /// part of them this run renders.
    pub frames: crate::offline::frames::FrameSet,
    pub chunk: Option<crate::offline::frames::Chunk>,
    /// `--progress json`: progress as JSON lines on standard error.
    pub progress_json: bool,
    /// `--resume`: keep frames already written, complete, from the same inputs.
    pub resume: bool,
    pub fps: f32,
    pub orbit_deg: f32,
    /// `--orbit-frames`: the frames the turn is spread over (default: the set's end).
    pub orbit_frames: Option<u32>,
    /// Raw RGBA8 frames instead of PNG.
    pub raw: bool,
    /// Supersampling factor (1: none).
    pub ssaa: u32,
    /// 16 bits per channel in PNG.
    pub depth16: bool,
    /// The lit buffer before the post chain.
    pub linear: bool,
    /// `--shadows on`: every light casts shadows, whatever the scene says (`settings.shadows`
    /// false is `--shadows off`; neither: the scene's own choice per light).
    pub every_light_casts_shadows: bool,
}

/// Renders one image of a document's scene from the camera named `camera` (the library entry the
/// CLI and the tests share).
pub fn render_image(
    gpu: &Gpu,
    doc: &Document,
    camera: Option<&str>,
    size: (u32, u32),
    settings: RenderSettings,
) -> Result<image::RgbaImage, HostError> {
    let camera = find_camera(doc, camera)?;
    render_from(gpu, doc, camera, size, settings)
}

/// Renders one image of a document's scene from `camera`, printing every problem as a warning.
pub fn render_from(
    gpu: &Gpu,
    doc: &Document,
    camera: &Camera,
    size: (u32, u32),
    settings: RenderSettings,
) -> Result<image::RgbaImage, HostError> {
    let mut renderer = crate::offline::renderer(gpu, doc, size)?;
    renderer.settings = settings;
    let image = renderer.render_rgba(camera).map_err(user)?;
    match gpu.error_summary() {
        Some(summary) => Err(user(summary)),
        None => Ok(image),
    }
}

/// `toonbox render`: one image, or a sequence, of one view or several (see `offline`).
pub fn render(args: RenderArgs) -> Result<(), HostError> {
    let (doc, camera, views, size, inputs) = match &args.from_png {
        Some(shot_path) => {
            let (shot, shot_size) = crate::screenshot::read(shot_path).map_err(user)?;
            let project = screenshot_project(shot_path, args.project.as_deref(), shot.project)
                .allow_outside(args.source.allow_outside);
            let assets = assets::load(&shot.scene, &project);
            let doc = Document::new(shot.scene, project, assets);
            let now = crate::screenshot::shader_hashes(doc.library(), doc.scene());
            let changed = crate::screenshot::changed_shaders(&shot.shaders, &now);
            if !changed.is_empty() {
                crate::report::warning(&format!(
                    "{}: made with other versions of {} (the render uses the project's shaders as they are now)",
                    shot_path.display(),
                    changed.join(", ")
                ));
            }
            // The command line overrides what the screenshot says.
            let camera = match &args.camera {
                Some(name) => find_camera(&doc, Some(name))?.clone(),
                None => shot.camera,
            };
            let views = args.views.clone().unwrap_or_else(|| vec![shot.view]);
            let size = args.size.unwrap_or(shot_size);
            (doc, camera, views, size, vec![shot_path.clone()])
        }
        None => {
            let doc = Document::open(&args.source)?;
            let size = args.size.unwrap_or((1280, 720));
            let camera = match (&args.source.mesh, &args.camera) {
                // One model: framed for the output's shape.
                (Some(_), None) => doc.framed_camera(size.0 as f32 / size.1 as f32),
                _ => None,
            };
            let camera = match camera {
                Some(c) => c,
                None => find_camera(&doc, args.camera.as_deref())?.clone(),
            };
            let views = args.views.clone().unwrap_or_else(|| vec![View::Final]);
            let inputs = [&args.source.scene, &args.source.mesh]
                .into_iter()
                .flatten()
                .cloned()
                .collect();
            (doc, camera, views, size, inputs)
        }
    };
    let mut doc = doc;
    if args.every_light_casts_shadows {
        cast_every_shadow(&mut doc);
    }
    let destination = crate::offline::pattern::Destination::parse(&args.output).map_err(user)?;
    let plan = crate::offline::Plan {
        doc,
        camera,
        settings: args.settings,
        views,
        size,
        frames: args.frames,
        chunk: args.chunk,
        fps: args.fps,
        orbit_deg: args.orbit_deg,
        orbit_frames: args.orbit_frames,
        destination,
        raw: args.raw,
        ssaa: args.ssaa,
        depth16: args.depth16,
        linear: args.linear,
        inputs,
        progress_json: args.progress_json,
        resume: args.resume,
    };
    // A part with no frames (more parts than frames) is not an error: there is nothing to do.
    if let Some(chunk) = plan.chunk
        && plan.rendered().is_empty()
    {
        let said = format!(
            "chunk {}/{} of the {}-frame set has no frames: nothing to render",
            chunk.index,
            chunk.count,
            plan.frames.len()
        );
        match plan.progress_json {
            // A manager reading JSON lines gets its end line, as after any run.
            true => eprintln!(
                "{}",
                serde_json::json!({
                    "event": "done", "written": 0, "kept": 0, "total": 0, "ms": 0.0,
                    "message": said,
                })
            ),
            false => eprintln!("{said}"),
        }
        return Ok(());
    }
    crate::offline::render(plan).map(|_| ())
}

/// `--shadows on`: every light of the scene casts shadows (its `shadows: false` overridden).
fn cast_every_shadow(doc: &mut Document) {
    let what = crate::changes::Changes {
        objects: true,
        ..Default::default()
    };
    doc.edit(what, |scene| {
        let lights = &mut scene.lights;
        (lights.directional.iter_mut()).for_each(|l| l.shadows = true);
        (lights.point.iter_mut()).for_each(|l| l.shadows = true);
        (lights.spot.iter_mut()).for_each(|l| l.shadows = true);
        true
    });
}

/// The project a screenshot is re-rendered in: the one the user names, else the nearest project
/// folder above the screenshot, else the one around the current folder, else the built-in one.
/// The folder the screenshot names is only a hint: it never picks a folder by itself.
fn screenshot_project(shot: &Path, explicit: Option<&Path>, hint: Option<PathBuf>) -> Project {
    let canonical = |p: &Path| p.canonicalize().ok();
    let chosen = match explicit {
        Some(dir) => Some(dir.to_path_buf()),
        None => {
            let dir = shot.parent().filter(|d| !d.as_os_str().is_empty());
            Project::enclosing(dir.unwrap_or(Path::new(".")))
                .or_else(|| Project::enclosing(Path::new(".")))
        }
    };
    if let Some(hint) = hint
        && canonical(&hint).is_none_or(|h| chosen.as_deref().and_then(canonical) != Some(h))
    {
        crate::report::warning(&format!(
            "{}: the screenshot names the project {}; toonbox uses the project folder above the \
             screenshot or the current folder ({}), or --project DIR",
            shot.display(),
            hint.display(),
            chosen
                .as_deref()
                .map_or("none here: the built-in project".into(), |c| c
                    .display()
                    .to_string())
        ));
    }
    chosen.map_or_else(Project::builtin, Project::at)
}

fn find_camera<'a>(doc: &'a Document, name: Option<&str>) -> Result<&'a Camera, HostError> {
    let scene = doc.scene();
    scene.camera(name).ok_or_else(|| {
        let names: Vec<&str> = scene.cameras.iter().map(|c| c.name.as_str()).collect();
        let wanted = name.unwrap_or_default();
        // A model's orthographic camera was skipped on import: say so, not only "no camera".
        let why = match doc.skipped_cameras().iter().any(|c| c == wanted) {
            true => " (the model's orthographic camera of that name was skipped: toonbox's cameras are perspective)",
            false => "",
        };
        user(format!(
            "no camera named `{}`{why}; the scene has: {}",
            crate::text::shown(wanted),
            names.join(", ")
        ))
    })
}

/// `toonbox check [PATH...]`: compiles shaders the way live reload does — imports, naga, the pass
/// contract for files that are passes (plain WGSL/GLSL otherwise) and, unless `no_gpu`, the
/// pipelines. No paths: every pass shader of the project in the current folder (or the built-in
/// one). Prints every diagnostic; `Ok(n)` when all `n` are clean.
pub fn check(paths: &[PathBuf], no_gpu: bool) -> Result<usize, HostError> {
    // (project, project-relative path, contract, the path as the user named it)
    let mut jobs: Vec<(Project, String, Option<&'static Contract>, String)> = Vec::new();
    if paths.is_empty() {
        let here = Path::new(".");
        let project = if here.join("shaders").is_dir() {
            Project::at(here)
        } else {
            Project::builtin()
        };
        let library = Library::new(project.clone());
        // The passes a project may replace, then every post pass.
        let mut shaders: Vec<String> = PASSES
            .iter()
            .filter(|p| p.editable)
            .filter_map(|p| p.file())
            .map(str::to_string)
            .collect();
        shaders.extend(library.list(passes::POST_DIR));
        for path in shaders {
            let contract = passes::contract_for(&path);
            jobs.push((project.clone(), path.clone(), contract, path));
        }
    }
    for path in paths {
        // A file inside a project is checked as that project's pass (with its imports).
        let project = Project::for_file(path);
        let relative = project.root().map(|_| project.relative(path));
        let shown = path.display().to_string();
        match relative {
            Some(rel) if rel.starts_with("shaders/") => {
                let contract = passes::contract_for(&rel);
                jobs.push((project, rel, contract, shown));
            }
            _ => {
                let dir = path
                    .parent()
                    .filter(|p| !p.as_os_str().is_empty())
                    .unwrap_or(Path::new("."));
                let name = path
                    .file_name()
                    .map(|n| n.to_string_lossy().to_string())
                    .unwrap_or_default();
                jobs.push((Project::at(dir), name, None, shown));
            }
        }
    }
    let gpu = if no_gpu { None } else { Some(Gpu::headless()?) };
    let mut failed = 0;
    for (project, path, contract, shown) in &jobs {
        let result = crate::shader::compile(&Library::new(project.clone()), path, *contract)
            .and_then(|compiled| match &gpu {
                Some(gpu) => crate::render::pipeline_check::check(gpu, &compiled, *contract)
                    .map_err(|e| {
                        vec![Diagnostic::file(
                            path,
                            Severity::Error,
                            format!("the GPU refused the shader: {e}"),
                            vec![],
                        )]
                    }),
                None => Ok(()),
            });
        match result {
            Ok(()) => println!(
                "ok: {shown}{}",
                contract.map_or(" (plain WGSL)".to_string(), |c| format!(" ({})", c.pass))
            ),
            Err(diagnostics) => {
                failed += 1;
                for d in diagnostics {
                    // The checked file as the user named it; its imports by project path.
                    match d.path == *path {
                        true => crate::report::diagnostic_as(&d, shown),
                        false => crate::report::diagnostic(&d),
                    }
                }
            }
        }
    }
    if failed > 0 {
        return Err(user(format!(
            "{failed} of {} shader(s) have errors",
            jobs.len()
        )));
    }
    Ok(jobs.len())
}

/// The default scene's path, for messages.
pub fn default_scene_name() -> &'static str {
    DEFAULT_SCENE
}

/// Parses a view name (for clap).
pub fn parse_view(s: &str) -> Result<View, String> {
    s.parse()
}

/// Parses a background (for clap).
pub fn parse_background(s: &str) -> Result<Background, String> {
    s.parse()
}
