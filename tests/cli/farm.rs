//! The job definitions in `jobs/` on the real engines, on this machine: a one-node Slurm cluster
//! (Debian's slurm-wlm and munge, started in a temporary folder by `tests/farm/slurm-cluster` and
//! stopped after) and OpenJD's own runner (`openjd run`, from PyPI's openjd-cli). A 48-frame
//! sequence as a 4-task array, and as the OpenJD job, is byte for byte (so SHA-256 for SHA-256)
//! the single process's; a task killed mid-chunk and run again with --resume leaves the same
//! frames and nothing else. The Flamenco job type is compiled by Node with stand-ins for the
//! Manager's `author` and `frameChunker` (`tests/farm/flamenco-compile.js`; no Manager runs here)
//! and its tasks' commands run. `.ci/run` installs the engines; without them these tests fail,
//! naming what is missing.

use crate::common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// The sequence every test renders: 48 frames, the camera turning, at 24 fps.
const SEQUENCE: [&str; 4] = ["--orbit", "90", "--fps", "24"];

/// The Slurm test's frame size: large enough that a chunk takes a second or two (so a task can be
/// killed in the middle of one).
const SLURM_SIZE: &str = "480x288";
/// The other engines' frame size.
const SIZE: &str = "320x192";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn toonbox_bin() -> &'static str {
    env!("CARGO_BIN_EXE_toonbox")
}

fn scene() -> PathBuf {
    root().join("scenes/islands.ron")
}

fn run(cmd: &mut Command, what: &str) -> Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot run it ({e}): .ci/run installs it"));
    assert!(
        out.status.success(),
        "{what}: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Every file in `dir` by name, with its bytes.
fn files_in(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            (name, std::fs::read(e.path()).unwrap())
        })
        .collect()
}

/// The 48 frames rendered by one process at `size`, the reference for every engine.
fn single_process(dir: &Path, size: &str) -> BTreeMap<String, Vec<u8>> {
    let out = dir.join("single");
    run(
        common::toonbox("error")
            .arg("render")
            .arg(scene())
            .args(SEQUENCE)
            .args(["--size", size, "--frames", "48", "-o"])
            .arg(out.join("frame-{frame:04}.png")),
        "toonbox render (one process)",
    );
    let frames = files_in(&out);
    assert_eq!(frames.len(), 48);
    frames
}

fn assert_same_frames(
    got: &BTreeMap<String, Vec<u8>>,
    want: &BTreeMap<String, Vec<u8>>,
    what: &str,
) {
    let names = |m: &BTreeMap<String, Vec<u8>>| m.keys().cloned().collect::<Vec<_>>();
    assert_eq!(
        names(got),
        names(want),
        "{what}: other files than the single process's"
    );
    for (name, bytes) in want {
        assert!(
            got[name] == *bytes,
            "{what}: {name} differs from the single process's"
        );
    }
}

/// A one-node Slurm cluster in a folder of its own; stopped when dropped.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
}

impl Cluster {
    fn start(dir: &Path) -> Cluster {
        let script = root().join("tests/farm/slurm-cluster");
        run(
            Command::new(&script).arg("start").arg(dir),
            "tests/farm/slurm-cluster start (Debian's slurm-wlm and munge)",
        );
        Cluster {
            dir: dir.to_path_buf(),
            conf: dir.join("slurm.conf"),
        }
    }

    fn command(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf)
            .env("TOONBOX", toonbox_bin())
            .env("RUST_LOG", "error")
            .current_dir(root());
        c
    }

    /// Submits the array script for `tasks` (an --array spec), its logs in `logs`.
    fn submit(&self, tasks: &str, logs: &Path, out: &Path, extra_env: &[(&str, &str)]) -> String {
        let mut sbatch = self.command("sbatch");
        for (k, v) in extra_env {
            sbatch.env(k, v);
        }
        let submitted = run(
            sbatch
                .args(["--parsable", &format!("--array={tasks}"), "-o"])
                .arg(logs.join("task-%a.log"))
                .arg(root().join("jobs/slurm/toonbox-array.sbatch"))
                .arg(scene())
                .arg("48")
                .arg(out.join("frame-{frame:04}.png"))
                .args(SEQUENCE)
                .args(["--size", SLURM_SIZE]),
            "sbatch",
        );
        let id = String::from_utf8_lossy(&submitted.stdout)
            .trim()
            .to_string();
        id.split(';').next().unwrap_or_default().to_string()
    }

    /// Waits until Slurm has no task of `job` left, within `limit`.
    fn wait(&self, job: &str, limit: Duration) {
        let started = Instant::now();
        loop {
            let queue = run(self.command("squeue").args(["-h", "-j", job]), "squeue");
            if queue.stdout.iter().all(u8::is_ascii_whitespace) {
                return;
            }
            assert!(
                started.elapsed() < limit,
                "job {job} still queued after {limit:?}: {}",
                String::from_utf8_lossy(&queue.stdout)
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(root().join("tests/farm/slurm-cluster"))
            .arg("stop")
            .arg(&self.dir)
            .status();
    }
}

#[test]
fn a_slurm_array_gives_the_single_process_frames_and_a_killed_task_resumes() {
    let dir = common::temp("farm", "slurm");
    let want = single_process(&dir, SLURM_SIZE);
    let cluster = Cluster::start(&dir.join("cluster"));
    let (logs, out) = (dir.join("logs"), dir.join("out"));
    std::fs::create_dir_all(&logs).unwrap();

    let job = cluster.submit("0-3", &logs, &out, &[]);
    // Task 1 (frames 12 to 23) is cancelled once it has written its first frame.
    let log1 = logs.join("task-1.log");
    let started = Instant::now();
    while !std::fs::read_to_string(&log1).is_ok_and(|t| t.contains("\"event\":\"frame\"")) {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "task 1 wrote no frame"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    run(
        cluster.command("scancel").arg(format!("{job}_1")),
        "scancel",
    );
    cluster.wait(&job, Duration::from_secs(300));

    let log = std::fs::read_to_string(&log1).unwrap();
    assert!(
        log.contains("\"event\":\"interrupted\""),
        "task 1 was not interrupted: {log}"
    );
    let after_kill = files_in(&out);
    let chunk1: Vec<&String> = (after_kill.keys())
        .filter(|n| (12..24).any(|f| **n == format!("frame-{f:04}.png")))
        .collect();
    assert!(
        !chunk1.is_empty() && chunk1.len() < 12,
        "task 1 was to be killed mid-chunk; it left {} of its 12 frames",
        chunk1.len()
    );
    // Only complete frames: every file there is one of the single process's, byte for byte.
    for (name, bytes) in &after_kill {
        assert!(
            want.get(name) == Some(bytes),
            "after the kill, {name} is not a complete frame"
        );
    }

    // Task 1 again, alone (so Slurm's own count is 1: the script is told the array's size).
    let again = cluster.submit("1", &logs, &out, &[("TOONBOX_CHUNKS", "4")]);
    cluster.wait(&again, Duration::from_secs(300));
    let log = std::fs::read_to_string(&log1).unwrap();
    let kept = log.matches("\"event\":\"kept\"").count();
    assert_eq!(kept, chunk1.len(), "the re-run kept {kept} frames: {log}");
    assert!(log.contains("\"event\":\"done\""), "{log}");
    assert_same_frames(&files_in(&out), &want, "the Slurm array");
}

#[test]
fn the_open_job_description_job_and_the_flamenco_tasks_give_the_single_process_frames() {
    let dir = common::temp("farm", "openjd");
    let want = single_process(&dir, SIZE);
    let out = dir.join("out");
    let param = |k: &str, v: &str| ["-p".to_string(), format!("{k}={v}")];
    let mut openjd = Command::new("openjd");
    openjd
        .env("RUST_LOG", "error")
        .arg("run")
        .arg(root().join("jobs/openjd/toonbox-render.yaml"))
        .args(param("Toonbox", toonbox_bin()))
        .args(param("Scene", &scene().to_string_lossy()))
        .args(param("Frames", "0-47"))
        .args(param("FrameCount", "48"))
        .args(param("FramesPerTask", "12"))
        .args(param("OutputDir", &out.to_string_lossy()))
        .args(param("Size", SIZE))
        .args(param("Orbit", SEQUENCE[1]))
        .args(param("Fps", SEQUENCE[3]));
    let ran = run(&mut openjd, "openjd run (PyPI's openjd-cli)");
    let log = String::from_utf8_lossy(&ran.stdout);
    assert_eq!(
        log.matches("\"event\":\"done\"").count(),
        4,
        "expected four chunks of 12: {log}"
    );
    assert_same_frames(&files_in(&out), &want, "the OpenJD job");

    // The Flamenco job type: compiled as the Manager would, each task's command run.
    let flamenco = dir.join("flamenco");
    let settings = serde_json::json!({
        "toonbox": toonbox_bin(), "scene": scene(), "frames": "0-47", "chunk_size": 12,
        "output": flamenco.join("frame-{frame:04}.png"), "size": SIZE,
        "fps": SEQUENCE[3].parse::<f32>().unwrap(), "orbit": SEQUENCE[1].parse::<f32>().unwrap(),
    });
    let settings_file = dir.join("flamenco-settings.json");
    std::fs::write(&settings_file, settings.to_string()).unwrap();
    let compiled = run(
        Command::new("node")
            .arg(root().join("tests/farm/flamenco-compile.js"))
            .arg(&settings_file),
        "node (Debian's nodejs) compiling the Flamenco job type",
    );
    let tasks: serde_json::Value = serde_json::from_slice(&compiled.stdout).unwrap();
    let tasks = tasks.as_array().unwrap();
    assert_eq!(tasks.len(), 4, "{tasks:?}");
    for task in tasks {
        let command = &task["commands"][0];
        assert_eq!(command["name"], "exec");
        let args: Vec<&str> = (command["parameters"]["args"].as_array().unwrap().iter())
            .map(|a| a.as_str().unwrap())
            .collect();
        let exe = command["parameters"]["exe"].as_str().unwrap();
        run(
            Command::new(exe).env("RUST_LOG", "error").args(&args),
            &format!("the Flamenco task {}", task["name"]),
        );
    }
    assert_same_frames(&files_in(&flamenco), &want, "the Flamenco tasks");
}
