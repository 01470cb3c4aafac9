//! The `toonbox` command line: argument parsing only; the work is in `toonbox::cli` and `toonbox::app`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use toonbox::cli::{self, RenderArgs};
use toonbox::document::SceneSource;
use toonbox::error::HostError;
use toonbox::render::{Background, RenderSettings, View};

#[derive(Parser)]
#[command(
    name = "toonbox",
    version,
    about = "A playground for cartoon (cel-shaded) real-time rendering",
    after_help = "Examples:
  toonbox                                       the editor on the built-in islands scene
  toonbox render -o islands.png                 the same frame, headless, to PNG
  toonbox render --frames 48 -o 'out/f-{frame:04}.png'   an image sequence
  toonbox inspect --pixel 640,360               one pixel's toon shading, term by term, as JSON
  toonbox check shaders/post/edges.wgsl         compile a shader as live reload does
  toonbox bench --editor                        time the editor's frames
  toonbox robot.glb                             the editor on a model (OBJ, glTF, GLB, VRM), framed and lit
  toonbox init my-look                          write a project to edit (then: toonbox my-look/scenes/islands.ron)
  toonbox info                                  the GPU adapter toonbox renders with"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Hide warnings (errors still show).
    #[arg(long, global = true)]
    quiet: bool,
    #[command(flatten)]
    editor: EditorArgs,
}

#[derive(Args)]
struct EditorArgs {
    /// Scene file or model (.obj, .gltf, .glb, .vrm) to open (default: the built-in islands scene).
    #[arg(value_parser = cli::parse_path)]
    scene: Option<PathBuf>,
    /// Let the scene read files outside its project folder.
    #[arg(long)]
    allow_outside: bool,
    /// Close the window after this many frames (for smoke tests).
    #[arg(long, value_name = "N")]
    exit_after_frames: Option<u64>,
}

// Parsed once per run: the render variant's size is no cost worth boxing its fields for.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// Render a scene (or one model) to an image file (PNG, EXR or JPEG), a sequence or a video.
    Render {
        /// Scene file, or a model (.obj, .gltf, .glb, .vrm) as with --mesh (default: the built-in
        /// islands scene).
        #[arg(value_parser = cli::parse_path)]
        scene: Option<PathBuf>,
        /// The image to write, by its extension: .png, .exr or .jpg/.jpeg (atomically; never over
        /// a file the render reads; a link there is replaced, not written through); with --frames
        /// or several views a pattern: `out/frame-{frame:04}.png`, `out/{view}.png`; `-`: standard
        /// output (PNGs one after another, or raw RGBA8 frames with --raw); .mp4, .webm or .gif:
        /// the whole sequence as one video at --fps, encoded by ffmpeg.
        #[arg(short, long, value_parser = cli::parse_output)]
        output: String,
        /// The frames to render: N (frames 0 to N-1), or ranges and lists like 0-239 or
        /// 1-3,5,7-20:2 (every 2nd); frame f is at f / FPS seconds and written under its own number.
        #[arg(long, value_name = "SET", default_value = "1", allow_hyphen_values = true, value_parser = toonbox::offline::frames::FrameSet::parse)]
        frames: toonbox::offline::frames::FrameSet,
        /// Render part I (0-based) of the frame set cut into N contiguous parts (an array job's
        /// task index and count).
        #[arg(long, value_name = "I/N", allow_hyphen_values = true, value_parser = toonbox::offline::frames::Chunk::parse)]
        chunk: Option<toonbox::offline::frames::Chunk>,
        /// How a sequence's progress shows on standard error: auto (a bar on a terminal, a line a
        /// frame elsewhere) or json (a JSON object a line per image written, and one at the end).
        #[arg(long, default_value = "auto", value_parser = ["auto", "json"])]
        progress: String,
        /// Keep each frame whose file exists, decodes completely and was made from the same
        /// inputs (the scene, its assets and shaders, the options: a stamp in the PNG); render
        /// the others, a truncated or stale one again.
        #[arg(long)]
        resume: bool,
        /// Frames per second of a sequence.
        #[arg(long, value_name = "F", default_value_t = 24.0)]
        fps: f32,
        /// Turn the camera this many degrees about its target over the sequence (a turntable).
        #[arg(
            long,
            value_name = "DEG",
            default_value_t = 0.0,
            allow_hyphen_values = true
        )]
        orbit: f32,
        /// The number of frames --orbit's turn is spread over (default: the set's last frame + 1).
        /// A farm manager that hands each task its own frame list passes the whole sequence's
        /// count here, so every task turns the camera alike.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
        orbit_frames: Option<u32>,
        /// Write raw RGBA8 frames (rows top to bottom, no header) instead of PNG (with `-o -`).
        #[arg(long)]
        raw: bool,
        /// Supersample: render K times larger and average each KxK block (line widths stay in
        /// output pixels).
        #[arg(long, value_name = "K", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=4))]
        ssaa: u32,
        /// Bits per channel of PNG output: 8 or 16 (16 renders in half floats).
        #[arg(long, default_value = "8", value_parser = ["8", "16"])]
        depth: String,
        /// Write the lit buffer before the post chain (its tone and colour passes): with an .exr
        /// output, the scene's linear light.
        #[arg(long)]
        linear: bool,
        /// Image size, WIDTHxHEIGHT (default 1280x720, or the screenshot's with --from-png).
        #[arg(long, value_parser = cli::parse_size)]
        size: Option<(u32, u32)>,
        /// Reproduce a toonbox screenshot from the scene, chain, camera and view embedded in it.
        #[arg(long, value_name = "SHOT.png", conflicts_with_all = ["scene", "mesh"], value_parser = cli::parse_path)]
        from_png: Option<PathBuf>,
        /// With --from-png: the project folder to render in (default: the project folder above
        /// the screenshot, or the current one). The folder a screenshot names is only a hint.
        #[arg(long, value_name = "DIR", requires = "from_png", value_parser = cli::parse_path)]
        project: Option<PathBuf>,
        /// The view: final, lit, ambient, directional, point, spot, albedo, normals, depth, ids,
        /// ramp-coords, shadows, rim, hull, jfa, edges, silhouettes, silhouette-wireframe, wireframe,
        /// normal-lines, wireframe-normals (default: final, or the screenshot's with --from-png).
        /// Several, comma-separated, write each view of the same frame (name the output with
        /// `{view}`).
        #[arg(long, value_parser = cli::parse_view, value_delimiter = ',')]
        view: Option<Vec<View>>,
        /// A camera of the scene by name (default: its first).
        #[arg(long)]
        camera: Option<String>,
        /// Switch normal mapping on or off globally.
        #[arg(long, default_value = "on", value_parser = ["on", "off"])]
        normal_maps: String,
        /// scene: shadows from the lights that ask for them (`shadows: true`); on: every light
        /// casts shadows; off: none at all.
        #[arg(long, default_value = "scene", value_parser = ["scene", "on", "off"])]
        shadows: String,
        /// sky, transparent (PNG with alpha) or #RRGGBB.
        #[arg(long, value_parser = cli::parse_background)]
        background: Option<Background>,
        /// Render this model (OBJ, glTF, GLB or VRM) toon-shaded, framed, with a default light rig
        /// (or the model's own lights and cameras).
        #[arg(long, value_name = "MODEL", conflicts_with = "scene", value_parser = cli::parse_path)]
        mesh: Option<PathBuf>,
        /// Let the scene read files outside its project folder.
        #[arg(long)]
        allow_outside: bool,
    },
    /// Check shaders as live reload compiles them (imports, naga, pass contracts, pipelines) and
    /// print rustc-style diagnostics; exit 1 on errors. No paths: every pass shader of the project
    /// in the current folder (or the built-in project).
    Check {
        #[arg(value_parser = cli::parse_path)]
        paths: Vec<PathBuf>,
        /// naga only: do not create pipelines on a GPU.
        #[arg(long)]
        no_gpu: bool,
    },
    /// Bake a face-shadow threshold map from masks of the face's lit area at known light angles
    /// (0 in front, 180 behind; the light on the face's right), for a material's face_shadow.
    BakeFaceShadow {
        /// Black and white images of the lit area (white: lit), one per angle, all one size.
        #[arg(required = true, value_parser = cli::parse_path)]
        masks: Vec<PathBuf>,
        /// The light's angle of each mask in degrees, comma-separated, in the masks' order.
        #[arg(
            long,
            value_delimiter = ',',
            required = true,
            allow_hyphen_values = true
        )]
        angles: Vec<f32>,
        /// The map to write (a greyscale PNG: the threshold × 180°).
        #[arg(short, long, value_parser = cli::parse_path)]
        output: PathBuf,
    },
    /// Print one pixel's toon shading, term by term, as JSON (schema in the README).
    Inspect {
        /// Scene file (default: the built-in islands scene).
        #[arg(value_parser = cli::parse_path)]
        scene: Option<PathBuf>,
        /// The pixel, X,Y from the top left.
        #[arg(long, value_parser = cli::parse_pixel)]
        pixel: (u32, u32),
        #[arg(long, default_value = "1280x720", value_parser = cli::parse_size)]
        size: (u32, u32),
        /// A camera of the scene by name (default: its first).
        #[arg(long)]
        camera: Option<String>,
        /// Inspect this model (OBJ, glTF, GLB or VRM) toon-shaded, framed, as `render --mesh` shows it.
        #[arg(long, value_name = "MODEL", conflicts_with = "scene", value_parser = cli::parse_path)]
        mesh: Option<PathBuf>,
        /// Let the scene read files outside its project folder.
        #[arg(long)]
        allow_outside: bool,
    },
    /// Trace one pass at one pixel: every value its shader computes there, in execution order, with
    /// file, line and column, as JSON (schema in the README).
    Debug {
        /// Scene file (default: the built-in islands scene).
        #[arg(value_parser = cli::parse_path)]
        scene: Option<PathBuf>,
        /// The pixel, X,Y from the top left.
        #[arg(long, value_parser = cli::parse_pixel)]
        pixel: (u32, u32),
        /// The pass: `scene`, `sky`, `hull`, or a post shader's path (`shaders/post/edges.wgsl`; `#k` for its k-th use in the chain).
        #[arg(long)]
        pass: String,
        #[arg(long, default_value = "1280x720", value_parser = cli::parse_size)]
        size: (u32, u32),
        /// A camera of the scene by name (default: its first).
        #[arg(long)]
        camera: Option<String>,
        /// Debug this model (OBJ, glTF, GLB or VRM) toon-shaded, framed, as `render --mesh` shows it.
        #[arg(long, value_name = "MODEL", conflicts_with = "scene", value_parser = cli::parse_path)]
        mesh: Option<PathBuf>,
        /// Let the scene read files outside its project folder.
        #[arg(long)]
        allow_outside: bool,
    },
    /// Per-stage timings beside measured floors.
    Bench {
        scene: Option<PathBuf>,
        #[arg(long, default_value = "1280x720", value_parser = cli::parse_size)]
        size: (u32, u32),
        /// Frames to time per stage (with --reload: reloads to time).
        #[arg(long, default_value_t = 30)]
        frames: usize,
        /// Measure live reload instead: from writing a changed shader to the first frame using it.
        #[arg(long)]
        reload: bool,
        /// Measure silhouette extraction + strokes on a generated 100k-triangle mesh instead.
        #[arg(long, conflicts_with = "reload")]
        silhouettes: bool,
        /// Measure the editor instead: the real app, headless, driven through repaints, parameter
        /// edits, ramp strokes and an orbit (--size is then the window's, in points).
        #[arg(long, conflicts_with_all = ["reload", "silhouettes"])]
        editor: bool,
        /// Measure the line methods instead: jump-flood outlines at 4–256 px beside a brute-force
        /// dilation, and the inverted hull beside the scene pass, on the default scene.
        #[arg(long, conflicts_with_all = ["reload", "silhouettes", "editor"])]
        lines: bool,
        /// Measure an offline sequence instead: --frames frames of the default scene written as
        /// PNG, beside a single frame (goal: per frame / single <= 1.1).
        #[arg(long, conflicts_with_all = ["reload", "silhouettes", "editor", "lines"])]
        sequence: bool,
        /// Measure model loading instead: a 1M-triangle mesh as GLB beside the same as OBJ
        /// (goals: GLB <= 1.5x OBJ, under 1 s); --frames loads of each.
        #[arg(long, conflicts_with_all = ["reload", "silhouettes", "editor", "lines", "sequence"])]
        load: bool,
        /// Soak the editor instead: SAVES shader saves (default 1,000) through the watcher, ten
        /// parameter edits per save and a ramp stroke every second one, on a fresh project; peak
        /// RSS and GPU objects alive at the start, middle and end (--size is the window's).
        #[arg(long, value_name = "SAVES", num_args = 0..=1, default_missing_value = "1000",
              conflicts_with_all = ["reload", "silhouettes", "editor", "lines", "sequence", "load"])]
        soak: Option<usize>,
        /// With --sequence: the same sequence also as K `toonbox render` processes side by side
        /// (`--chunk i/K`) beside one process and a one-frame process: start-up and per-frame
        /// cost, and the chunk size that keeps start-up under a tenth of a task.
        #[arg(long, value_name = "K", requires = "sequence")]
        chunks: Option<u32>,
        /// Measure the debugger instead: a click's and a save's trace of the scene pass and of a
        /// post pass, beside a full frame (goal: <= 1.5x); --frames clicks a pass.
        #[arg(long, conflicts_with_all = ["reload", "silhouettes", "editor", "lines", "sequence", "load", "soak"])]
        debug: bool,
        /// Measure the face-shadow baker instead: bake-face-shadow on nine 1024² masks (goal:
        /// under 1 s); --frames runs.
        #[arg(long, conflicts_with_all = ["reload", "silhouettes", "editor", "lines", "sequence", "load", "soak", "debug"])]
        bake: bool,
    },
    /// Write the built-in project (scene, shaders, assets) into DIR for editing.
    Init {
        #[arg(value_parser = cli::parse_path)]
        dir: PathBuf,
        /// Overwrite files that already exist.
        #[arg(long)]
        force: bool,
    },
    /// Print the GPU adapter, backend, driver and features (with --memory: what a scene's
    /// renderer holds on the GPU, by kind, after one frame).
    Info {
        /// Render one frame of SCENE (default: the project's) and print its GPU memory by kind.
        #[arg(long)]
        memory: bool,
        #[arg(requires = "memory")]
        scene: Option<PathBuf>,
        #[arg(long, default_value = "1280x720", value_parser = cli::parse_size, requires = "memory")]
        size: (u32, u32),
    },
    /// Regenerate the built-in assets into DIR (a project folder; default: the current one).
    #[command(hide = true)]
    GenerateAssets { dir: Option<PathBuf> },
}

fn run(cli: Cli) -> Result<(), HostError> {
    match cli.command {
        None => {
            let source = SceneSource {
                scene: cli.editor.scene,
                mesh: None,
                allow_outside: cli.editor.allow_outside,
            };
            toonbox::app::run(source, cli.editor.exit_after_frames)
        }
        Some(Command::Render {
            scene,
            output,
            size,
            view,
            camera,
            normal_maps,
            shadows,
            background,
            mesh,
            allow_outside,
            from_png,
            project,
            frames,
            chunk,
            progress,
            resume,
            fps,
            orbit,
            orbit_frames,
            raw,
            ssaa,
            depth,
            linear,
        }) => cli::render(RenderArgs {
            source: SceneSource {
                scene,
                mesh,
                allow_outside,
            },
            output,
            views: view,
            frames,
            chunk,
            progress_json: progress == "json",
            resume,
            fps,
            orbit_deg: orbit,
            orbit_frames,
            raw,
            ssaa,
            depth16: depth == "16",
            linear,
            project,
            size,
            camera,
            settings: RenderSettings {
                normal_maps: normal_maps == "on",
                shadows: shadows != "off",
                background,
                ..RenderSettings::default()
            },
            from_png,
            every_light_casts_shadows: shadows == "on",
        }),
        Some(Command::BakeFaceShadow {
            masks,
            angles,
            output,
        }) => {
            let baked =
                toonbox::bake::bake_files(&masks, &angles, &output).map_err(HostError::User)?;
            println!(
                "baked {} masks ({}x{}) in {:.0} ms into {}",
                masks.len(),
                baked.width,
                baked.height,
                baked.ms,
                output.display()
            );
            Ok(())
        }
        Some(Command::Inspect {
            scene,
            pixel,
            size,
            camera,
            mesh,
            allow_outside,
        }) => {
            let source = SceneSource {
                scene,
                mesh,
                allow_outside,
            };
            println!("{}", cli::inspect(&source, pixel, size, camera.as_deref())?);
            Ok(())
        }
        Some(Command::Debug {
            scene,
            pixel,
            pass,
            size,
            camera,
            mesh,
            allow_outside,
        }) => {
            let source = SceneSource {
                scene,
                mesh,
                allow_outside,
            };
            let trace = cli::debug(&source, &pass, pixel, size, camera.as_deref())?;
            println!("{trace}");
            Ok(())
        }
        Some(Command::Check { paths, no_gpu }) => {
            let n = cli::check(&paths, no_gpu)?;
            println!("{n} shader(s) ok");
            Ok(())
        }
        Some(Command::Bench {
            silhouettes: true,
            size,
            frames,
            ..
        }) => {
            println!("{}", toonbox::bench::run_silhouettes(size, frames)?);
            Ok(())
        }
        Some(Command::Bench {
            bake: true, frames, ..
        }) => {
            println!("{}", toonbox::bench::run_bake(frames.min(5))?);
            Ok(())
        }
        Some(Command::Bench {
            load: true, frames, ..
        }) => {
            println!("{}", toonbox::bench::run_load(frames)?);
            Ok(())
        }
        Some(Command::Bench {
            sequence: true,
            chunks: Some(k),
            size,
            frames,
            ..
        }) => {
            println!("{}", toonbox::bench::run_chunks(size, frames, k)?);
            Ok(())
        }
        Some(Command::Bench {
            sequence: true,
            size,
            frames,
            ..
        }) => {
            println!("{}", toonbox::bench::run_sequence(size, frames)?);
            Ok(())
        }
        Some(Command::Bench {
            lines: true,
            size,
            frames,
            ..
        }) => {
            println!("{}", toonbox::bench::run_lines(size, frames)?);
            Ok(())
        }
        Some(Command::Bench {
            debug: true,
            size,
            frames,
            ..
        }) => {
            println!("{}", toonbox::bench::run_debug(size, frames.min(10))?);
            Ok(())
        }
        Some(Command::Bench {
            soak: Some(saves),
            size,
            ..
        }) => {
            println!("{}", toonbox::bench::run_soak(size, saves)?);
            Ok(())
        }
        Some(Command::Bench {
            editor: true,
            size,
            frames,
            ..
        }) => {
            println!("{}", toonbox::bench::run_editor(size, frames)?);
            Ok(())
        }
        Some(Command::Bench {
            reload: true,
            size,
            frames,
            ..
        }) => {
            println!("{}", toonbox::bench::run_reload(size, frames)?);
            Ok(())
        }
        Some(Command::Bench {
            scene,
            size,
            frames,
            ..
        }) => {
            let report = toonbox::bench::run(
                &SceneSource {
                    scene,
                    mesh: None,
                    allow_outside: false,
                },
                size,
                frames,
            )?;
            println!("{report}");
            Ok(())
        }
        Some(Command::Init { dir, force }) => {
            let written = toonbox::document::scaffold::init(&dir, force)?;
            println!(
                "wrote {} files to {}; open it with: toonbox {}",
                written.len(),
                dir.display(),
                dir.join(cli::default_scene_name()).display()
            );
            Ok(())
        }
        Some(Command::Info {
            memory,
            scene,
            size,
        }) => {
            if memory {
                let source = SceneSource {
                    scene,
                    mesh: None,
                    allow_outside: false,
                };
                println!("{}", toonbox::bench::memory_report(&source, size)?);
            } else {
                let gpu = toonbox::render::Gpu::headless()?;
                println!("{}", gpu.describe());
            }
            Ok(())
        }
        Some(Command::GenerateAssets { dir }) => {
            let dir = dir.unwrap_or_else(|| PathBuf::from("."));
            let written = toonbox::scene::generate::write_all(&dir)
                .map_err(|e| HostError::User(e.to_string()))?;
            println!("wrote {} assets to {}", written.len(), dir.display());
            Ok(())
        }
    }
}

/// At most two malloc arenas (glibc's default is eight per core). toonbox's other threads are few
/// and short-lived (pipeline builds, the image writer, the software rasteriser's workers), and
/// memory one of them frees stays in its own arena: with two, `toonbox bench`'s peak RSS on
/// llvmpipe is 298 MB instead of 304. Set before any thread starts.
fn limit_malloc_arenas() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets an allocator parameter; called before any other thread exists.
    unsafe {
        libc::mallopt(libc::M_ARENA_MAX, 2);
    }
}

fn main() -> ExitCode {
    limit_malloc_arenas();
    env_logger::Builder::from_env(
        env_logger::Env::default()
            // What users read comes through `toonbox::report`; the log is for RUST_LOG debugging.
            .default_filter_or("off"),
    )
    .init();
    // Usage errors exit 1 (the README's table): clap's own default, 2, means "no GPU" here.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Clap quotes the arguments it refuses: shown through the same escape as every
            // other message (an argument can hold control characters).
            let text = e.render().to_string();
            let text = toonbox::text::terminal_safe(&text);
            match e.use_stderr() {
                true => eprint!("{text}"),
                false => print!("{text}"),
            }
            return ExitCode::from(if e.use_stderr() { 1 } else { 0 });
        }
    };
    toonbox::report::set_quiet(cli.quiet);
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("toonbox: {}", toonbox::text::terminal_safe(&e.to_string()));
            ExitCode::from(e.exit_code())
        }
    }
}
