//! What the command-line subcommands do (`main.rs` only parses arguments and calls these).
//!
//! Errors are split by who can fix them: `CliError::User` (a bad path, file or option: exit 1, one
//! line, no backtrace) and `CliError::NoGpu` (exit 2: no adapter on this machine).

use std::path::{Path, PathBuf};

use glam::Vec3;
use thiserror::Error;

use crate::diagnostic::{Diagnostic, Severity};
use crate::files;
use crate::render::{Background, Gpu, GpuError, RenderSettings, Renderer, View};
use crate::scene::assets::{self, SceneAssets};
use crate::scene::project::{BUILTIN_FILES, DEFAULT_SCENE};
use crate::scene::{
    Albedo, Ambient, Attenuation, Camera, Directional, Lights, Material, Object, Point, Project,
    Ramp, Scene, Spot,
};
use crate::shader::Library;
use crate::shader::contract::{self, Contract};
use crate::shader::library::{is_project_shader, is_shader};

#[derive(Debug, Error)]
pub enum CliError {
    #[error("{0}")]
    User(String),
    #[error("{0}")]
    NoGpu(String),
}

impl CliError {
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::User(_) => 1,
            CliError::NoGpu(_) => 2,
        }
    }
}

impl From<GpuError> for CliError {
    fn from(e: GpuError) -> Self {
        match e {
            GpuError::NoAdapter(_) => CliError::NoGpu(e.to_string()),
            GpuError::Device(_) => CliError::NoGpu(e.to_string()),
        }
    }
}

fn user(e: impl ToString) -> CliError {
    CliError::User(e.to_string())
}

/// A path argument: anything but the empty string (for clap).
pub fn parse_path(s: &str) -> Result<PathBuf, String> {
    if s.is_empty() {
        return Err("the path is empty: expected a file or folder name".into());
    }
    Ok(PathBuf::from(s))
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

/// Where a frame's scene comes from.
#[derive(Debug, Clone, Default)]
pub struct SceneSource {
    /// A scene file; none = the built-in islands.
    pub scene: Option<PathBuf>,
    /// Render this OBJ alone, framed, with the default light rig (overrides `scene`).
    pub mesh: Option<PathBuf>,
    /// Let the scene read files outside its project folder.
    pub allow_outside: bool,
}

/// A scene, its project, and its assets (with warnings for anything substituted).
pub struct LoadedScene {
    pub scene: Scene,
    pub project: Project,
    pub assets: SceneAssets,
}

impl SceneSource {
    pub fn load(&self) -> Result<LoadedScene, CliError> {
        if let Some(mesh) = &self.mesh {
            return load_mesh_scene(mesh);
        }
        let (scene, project) = match &self.scene {
            Some(path) => (
                Scene::load(path).map_err(user)?,
                Project::for_file(path).allow_outside(self.allow_outside),
            ),
            None => (Scene::builtin(), Project::builtin()),
        };
        let assets = assets::load(&scene, &project);
        Ok(LoadedScene {
            scene,
            project,
            assets,
        })
    }
}

/// A camera that frames an axis-aligned box, looking from the front-right, slightly above.
pub fn framing_camera(min: Vec3, max: Vec3) -> Camera {
    let centre = (min + max) * 0.5;
    let radius = ((max - min).length() * 0.5).max(1e-3);
    let fov_y_deg: f32 = 35.0;
    let distance = radius / (fov_y_deg.to_radians() * 0.5).sin() * 1.05;
    let eye = centre + Vec3::new(0.55, 0.35, 1.0).normalize() * distance;
    Camera {
        name: "framed".into(),
        eye,
        target: centre,
        fov_y_deg,
        near: (distance - radius * 1.5).max(distance * 0.01),
        far: distance + radius * 2.0,
    }
}

/// The scene `--mesh` renders: the OBJ alone, toon-shaded, framed, with a default light rig.
fn load_mesh_scene(mesh: &Path) -> Result<LoadedScene, CliError> {
    let dir = mesh
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = mesh
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .ok_or_else(|| user(format!("{}: not a file", mesh.display())))?;
    let project = Project::at(dir);
    let loaded =
        assets::load_mesh(&project, &name).map_err(|d| user(d.location() + ": " + &d.message))?;
    Ok(scene_for_mesh(project, name, loaded))
}

/// A scene showing one already-loaded mesh, framed, with the default light rig (what `--mesh`
/// renders; the benchmark uses it for generated meshes).
pub fn scene_for_mesh(
    project: Project,
    name: String,
    loaded: crate::scene::mesh::LoadedObj,
) -> LoadedScene {
    let (min, max) = (loaded.mesh.min, loaded.mesh.max);
    let camera = framing_camera(min, max);
    let size = (max - min).length().max(1e-3);
    let centre = (min + max) * 0.5;
    let albedo = loaded.diffuse.unwrap_or([0.95, 0.62, 0.35]);
    let scene = Scene {
        cameras: vec![camera.clone()],
        lights: Lights {
            ambient: Ambient {
                color: [0.55, 0.6, 0.8],
                intensity: 0.35,
            },
            directional: vec![Directional {
                direction: Vec3::new(-0.5, -0.8, -0.6),
                color: [1.0, 0.97, 0.9],
                intensity: 0.9,
            }],
            point: vec![Point {
                position: camera.eye + Vec3::new(-size, 0.2 * size, 0.0),
                color: [0.6, 0.7, 1.0],
                intensity: 0.3,
                attenuation: Attenuation::default(),
            }],
            spot: vec![Spot {
                position: centre + Vec3::new(0.0, size, -size),
                direction: Vec3::new(0.0, -1.0, 1.0),
                color: [1.0, 0.9, 0.8],
                intensity: 0.3,
                attenuation: Attenuation::default(),
                exponent: 4.0,
                cone_deg: 40.0,
            }],
            attenuation_ramp: None,
        },
        ramps: [
            ("toon".to_string(), Ramp::bands(&[0.15, 0.55, 1.0])),
            ("highlight".to_string(), Ramp::bands(&[0.0, 0.0, 1.0])),
        ]
        .into(),
        materials: [(
            "model".to_string(),
            Material {
                albedo: Albedo::Color(albedo),
                normal_map: None,
                normal_mapping: false,
                ka: 1.0,
                kd: 1.0,
                ks: 0.4,
                shininess: 24.0,
                ramp: "toon".into(),
                specular_ramp: Some("highlight".into()),
            },
        )]
        .into(),
        objects: vec![Object {
            name: name.clone(),
            mesh: name.clone(),
            // (the mesh itself is already loaded: see `preloaded` below)
            material: "model".into(),
            position: Vec3::ZERO,
            rotation_deg: Vec3::ZERO,
            scale: Vec3::ONE,
            visible: true,
        }],
        sky: None,
        post: vec![],
        silhouettes: Default::default(),
    };
    // The mesh is already loaded (its bounds framed the camera): hand it over instead of
    // reading and processing the file a second time.
    let preloaded = SceneAssets {
        warnings: loaded
            .warnings
            .iter()
            .map(|w| assets::mesh_warning(&name, w))
            .collect(),
        meshes: [(name.clone(), loaded.mesh)].into(),
        ..Default::default()
    };
    let assets = assets::load_with(&scene, &project, preloaded);
    LoadedScene {
        scene,
        project,
        assets,
    }
}

pub struct RenderArgs {
    pub source: SceneSource,
    pub output: PathBuf,
    /// None: `final` (or a screenshot's own view with `from_png`).
    pub view: Option<View>,
    /// The project to re-render a screenshot in (default: the one around it or the current folder).
    pub project: Option<PathBuf>,
    /// None: 1280×720 (or a screenshot's own size with `from_png`).
    pub size: Option<(u32, u32)>,
    pub camera: Option<String>,
    /// Normal maps and background (`view` is above).
    pub settings: RenderSettings,
    /// Reproduce this toonbox screenshot: its scene, chain, camera and view.
    pub from_png: Option<PathBuf>,
}

/// Renders one image from a loaded scene (the library entry the CLI and the tests share).
pub fn render_image(
    gpu: &Gpu,
    loaded: &LoadedScene,
    camera: Option<&str>,
    size: (u32, u32),
    settings: RenderSettings,
) -> Result<image::RgbaImage, CliError> {
    let camera = find_camera(&loaded.scene, camera)?;
    render_from(gpu, loaded, camera, size, settings)
}

/// Renders one image of a loaded scene from `camera`.
pub fn render_from(
    gpu: &Gpu,
    loaded: &LoadedScene,
    camera: &Camera,
    size: (u32, u32),
    settings: RenderSettings,
) -> Result<image::RgbaImage, CliError> {
    // A size beyond the device is an error before any work.
    let max = gpu.device.limits().max_texture_dimension_2d;
    if size.0 > max || size.1 > max {
        return Err(user(format!(
            "--size {}x{}: this GPU renders at most {max}x{max}",
            size.0, size.1
        )));
    }
    let library = Library::new(loaded.project.clone());
    for d in library.unused_shaders() {
        log::warn!("{d}");
    }
    let mut renderer = Renderer::new(gpu, &loaded.scene, &loaded.assets, &library, size.0, size.1);
    for d in &renderer.diagnostics {
        log::warn!("{d}");
    }
    renderer.settings = settings;
    let image = renderer.render_rgba(camera).map_err(user)?;
    match gpu.error_summary() {
        Some(summary) => Err(user(summary)),
        None => Ok(image),
    }
}

pub fn render(args: RenderArgs) -> Result<(), CliError> {
    let (loaded, camera, settings, size, inputs) = match &args.from_png {
        Some(shot_path) => {
            let (shot, shot_size) = crate::screenshot::read(shot_path).map_err(user)?;
            let project = screenshot_project(shot_path, args.project.as_deref(), shot.project)
                .allow_outside(args.source.allow_outside);
            let assets = assets::load(&shot.scene, &project);
            let loaded = LoadedScene {
                scene: shot.scene,
                project,
                assets,
            };
            // The command line overrides what the screenshot says.
            let camera = match &args.camera {
                Some(name) => find_camera(&loaded.scene, Some(name))?.clone(),
                None => shot.camera,
            };
            let mut settings = args.settings;
            settings.view = args.view.unwrap_or(shot.view);
            let size = args.size.unwrap_or(shot_size);
            (loaded, camera, settings, size, vec![shot_path.clone()])
        }
        None => {
            let loaded = args.source.load()?;
            let camera = find_camera(&loaded.scene, args.camera.as_deref())?.clone();
            let mut settings = args.settings;
            settings.view = args.view.unwrap_or(View::Final);
            let inputs = [&args.source.scene, &args.source.mesh]
                .into_iter()
                .flatten()
                .cloned()
                .collect();
            (
                loaded,
                camera,
                settings,
                args.size.unwrap_or((1280, 720)),
                inputs,
            )
        }
    };
    for w in &loaded.assets.warnings {
        log::warn!("{w}");
    }
    // Refuse before any GPU work, and again before writing (the shaders are read while rendering).
    let refuse = || {
        let read = loaded.project.files_read();
        files::refuse_overwriting_inputs(
            &args.output,
            inputs.iter().chain(read.iter()).map(PathBuf::as_path),
        )
        .map_err(user)
    };
    refuse()?;
    let gpu = Gpu::headless()?;
    let mut image = render_from(&gpu, &loaded, &camera, size, settings)?;
    if settings.effective_background() != Background::Transparent {
        image.pixels_mut().for_each(|p| p.0[3] = 255);
    }
    let bytes = files::png_bytes(&image).map_err(user)?;
    refuse()?;
    files::write_output(&args.output, &bytes).map_err(user)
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
        log::warn!(
            "{}: the screenshot names the project {}; toonbox uses the project folder above the \
             screenshot or the current folder ({}), or --project DIR",
            shot.display(),
            hint.display(),
            chosen
                .as_deref()
                .map_or("none here: the built-in project".into(), |c| c
                    .display()
                    .to_string())
        );
    }
    chosen.map_or_else(Project::builtin, Project::at)
}

fn find_camera<'a>(scene: &'a Scene, name: Option<&str>) -> Result<&'a Camera, CliError> {
    scene.camera(name).ok_or_else(|| {
        let names: Vec<&str> = scene.cameras.iter().map(|c| c.name.as_str()).collect();
        user(format!(
            "no camera named `{}`; the scene has: {}",
            name.unwrap_or_default(),
            names.join(", ")
        ))
    })
}

/// `toonbox init DIR`: writes the built-in project; refuses to overwrite unless `force`. Nothing
/// is written through a symlink inside DIR (a link in the way is replaced with `force`, a linked
/// folder refuses), and it is all or nothing: every file is staged beside its target first and
/// only then renamed into place.
pub fn init(dir: &Path, force: bool) -> Result<Vec<PathBuf>, CliError> {
    // Built-in-only shaders are not copied: editing them in a project would change nothing.
    let targets: Vec<(PathBuf, &[u8])> = BUILTIN_FILES
        .iter()
        .filter(|(p, _)| !is_shader(p) || is_project_shader(p))
        .map(|(p, b)| (dir.join(p), *b))
        .collect();
    let mut existing = Vec::new();
    for (path, _) in &targets {
        // Every folder between DIR and the file must be a real folder (or not exist yet).
        let rel = path.strip_prefix(dir).unwrap_or(path);
        let mut at = dir.to_path_buf();
        for part in rel.parent().into_iter().flat_map(Path::components) {
            at.push(part);
            match std::fs::symlink_metadata(&at) {
                Ok(m) if m.is_symlink() => {
                    return Err(user(format!(
                        "{}: is a symbolic link; init never writes through links. Nothing was written",
                        at.display()
                    )));
                }
                Ok(m) if !m.is_dir() => {
                    return Err(user(format!(
                        "{}: is a file where init needs a folder. Nothing was written",
                        at.display()
                    )));
                }
                _ => {}
            }
        }
        match std::fs::symlink_metadata(path) {
            Ok(m) if m.is_file() || m.is_symlink() => existing.push(path.display().to_string()),
            Ok(_) => {
                return Err(user(format!(
                    "{}: is not a regular file; init replaces only files. Nothing was written",
                    path.display()
                )));
            }
            Err(_) => {}
        }
    }
    if !force && !existing.is_empty() {
        return Err(user(format!(
            "{} file(s) already exist (e.g. {}); nothing was written. Pass --force to overwrite them",
            existing.len(),
            existing[0]
        )));
    }
    let mut staged = Vec::with_capacity(targets.len());
    for (path, bytes) in &targets {
        // On failure the staged files are dropped: no target changes, no temporary stays.
        staged.push(files::stage(path, bytes).map_err(user)?);
    }
    for file in staged {
        file.commit().map_err(user)?;
    }
    for sub in [
        "shaders/common",
        "shaders/post",
        "shaders/debug",
        "assets/ramps",
    ] {
        let _ = std::fs::create_dir_all(dir.join(sub));
    }
    Ok(targets.into_iter().map(|(p, _)| p).collect())
}

/// `toonbox check [PATH...]`: compiles shaders the way live reload does — imports, naga, the pass
/// contract for files that are passes (plain WGSL/GLSL otherwise) and, unless `no_gpu`, the
/// pipelines. No paths: every pass shader of the project in the current folder (or the built-in
/// one). Prints every diagnostic; `Ok(n)` when all `n` are clean.
pub fn check(paths: &[PathBuf], no_gpu: bool) -> Result<usize, CliError> {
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
        let mut shaders: Vec<String> = crate::render::PASS_SHADERS
            .iter()
            .map(|(p, _)| p.to_string())
            .collect();
        shaders.extend(library.list("shaders/post"));
        for path in shaders {
            let contract = contract::for_path(&path);
            jobs.push((project.clone(), path.clone(), contract, path));
        }
    }
    for path in paths {
        // A file inside a project is checked as that project's pass (with its imports).
        let project = Project::for_file(path);
        let root = project.root().map(Path::to_path_buf).unwrap_or_default();
        let canonical = |p: &Path| p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
        let relative = canonical(path)
            .strip_prefix(canonical(&root))
            .map(|r| r.to_string_lossy().replace('\\', "/"))
            .ok();
        let shown = path.display().to_string();
        match relative {
            Some(rel) if rel.starts_with("shaders/") => {
                let contract = contract::for_path(&rel);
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
                    eprint!(
                        "{}",
                        d.rendered
                            .replacen(&format!("--> {path}"), &format!("--> {shown}"), 1)
                    );
                    eprintln!();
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
