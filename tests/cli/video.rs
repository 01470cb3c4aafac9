//! `toonbox render -o x.mp4` (`.webm`, `.gif`): the sequence as one video through ffmpeg, which
//! ffprobe reads back with the sequence's frame count, size and rate; without ffmpeg the message
//! names the package before any frame is drawn, and a failing ffmpeg leaves no video, partial or
//! whole. These tests need Debian's `ffmpeg` (ffmpeg and ffprobe): `.ci/run` installs it, and
//! without it they fail, saying so.

use crate::common;

use std::path::Path;
use std::process::Command;

fn toonbox() -> Command {
    common::toonbox("error")
}

/// ffprobe's view of the video's first stream: (frames, width, height, rate).
fn probe(video: &Path) -> (u32, u32, u32, String) {
    let out = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=nb_read_frames,width,height,r_frame_rate",
        ])
        .args(["-of", "json"])
        .arg(video)
        .output()
        .expect("these tests need ffprobe (Debian's package ffmpeg: apt-get install ffmpeg)");
    assert!(
        out.status.success(),
        "ffprobe {}: {}",
        video.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let stream = &json["streams"][0];
    let number = |v: &serde_json::Value| match v {
        serde_json::Value::String(s) => s.parse::<u32>().unwrap(),
        v => v.as_u64().unwrap() as u32,
    };
    (
        number(&stream["nb_read_frames"]),
        number(&stream["width"]),
        number(&stream["height"]),
        stream["r_frame_rate"].as_str().unwrap().to_string(),
    )
}

/// Frame `n` of `video`, decoded by ffmpeg.
fn decoded_frame(video: &Path, n: u32, dir: &Path) -> image::RgbaImage {
    let png = dir.join(format!("decoded-{n}.png"));
    let out = Command::new("ffmpeg")
        .args(["-v", "error", "-y", "-i"])
        .arg(video)
        .args(["-vf", &format!("select=eq(n\\,{n})"), "-frames:v", "1"])
        .arg(&png)
        .output()
        .expect("these tests need ffmpeg (apt-get install ffmpeg)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    image::open(&png).unwrap().to_rgba8()
}

fn mean_difference(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions());
    let sum: u64 = (a.as_raw().iter().zip(b.as_raw()))
        .map(|(x, y)| x.abs_diff(*y) as u64)
        .sum();
    sum as f64 / a.as_raw().len() as f64
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_sequence_becomes_a_video_with_its_frames_size_and_rate() {
    let dir = common::temp("video", "formats");
    let out = dir.join("out");
    let sequence = ["--size", "160x96", "--frames", "12", "--orbit", "90"];
    for (name, fps, rate) in [
        ("spin.mp4", "24", "24/1"),
        ("spin.webm", "24", "24/1"),
        ("spin.gif", "25", "25/1"),
    ] {
        let video = out.join(name);
        let run = toonbox()
            .arg("render")
            .args(sequence)
            .args(["--fps", fps, "-o"])
            .arg(&video)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        assert_eq!(probe(&video), (12, 160, 96, rate.to_string()), "{name}");
    }
    // Only the videos are left: no partial file beside them.
    assert_eq!(names_in(&out), ["spin.gif", "spin.mp4", "spin.webm"]);

    // The video's frames are the sequence's, in order: frame k decodes close to the PNG of frame
    // k, and further from the others (the camera turns 90 degrees over the twelve).
    let frames = dir.join("frames");
    let run = toonbox()
        .arg("render")
        .args(sequence)
        .args(["--fps", "24", "-o"])
        .arg(frames.join("f-{frame:02}.png"))
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for k in [0, 6, 11] {
        let decoded = decoded_frame(&out.join("spin.mp4"), k, &dir);
        let png = |i: u32| {
            image::open(frames.join(format!("f-{i:02}.png")))
                .unwrap()
                .to_rgba8()
        };
        let own = mean_difference(&decoded, &png(k));
        let other = mean_difference(&decoded, &png((k + 6) % 12));
        assert!(
            own < 4.0,
            "frame {k}: the video's frame is {own:.2} levels off its PNG"
        );
        assert!(
            own * 3.0 < other,
            "frame {k}: {own:.2} off its own PNG, {other:.2} off another"
        );
    }
}

#[test]
fn without_ffmpeg_the_message_names_the_package_before_any_frame() {
    let dir = common::temp("video", "missing");
    let empty = dir.join("no-programs");
    std::fs::create_dir_all(&empty).unwrap();
    let video = dir.join("spin.mp4");
    let run = toonbox()
        .env("PATH", &empty)
        .arg("render")
        .args([
            "--size",
            "64x48",
            "--frames",
            "3",
            "--progress",
            "json",
            "-o",
        ])
        .arg(&video)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{err}");
    assert!(
        err.contains("needs ffmpeg") && err.contains("apt-get install ffmpeg"),
        "{err}"
    );
    assert!(
        !err.contains("\"event\""),
        "a frame was rendered first: {err}"
    );
    assert_eq!(names_in(&dir), ["no-programs"]);
}

#[cfg(unix)]
#[test]
fn a_failing_ffmpeg_leaves_no_video_and_its_message_is_shown() {
    use std::os::unix::fs::PermissionsExt;
    let dir = common::temp("video", "failing");
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    // An ffmpeg that starts its output, takes two frames' worth of input and fails, as a full
    // disk or a broken encoder would.
    let fake = bin.join("ffmpeg");
    std::fs::write(
        &fake,
        "#!/bin/sh\n\
         [ \"$1\" = -version ] && exit 0\n\
         for last; do :; done\n\
         echo partial > \"$last\"\n\
         head -c 24576 > /dev/null\n\
         echo 'No space left on device (the test ffmpeg)' >&2\n\
         exit 1\n",
    )
    .unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let path = format!("{}:/usr/bin:/bin", bin.display());
    let run = toonbox()
        .env("PATH", path)
        .arg("render")
        .args(["--size", "64x48", "--frames", "8", "-o"])
        .arg(out.join("spin.mp4"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{err}");
    assert!(
        err.contains("No space left on device (the test ffmpeg)"),
        "{err}"
    );
    assert!(err.contains("no video written"), "{err}");
    assert!(
        names_in(&out).is_empty(),
        "left behind: {:?}",
        names_in(&out)
    );
}

#[test]
fn what_a_video_cannot_take_is_refused_before_any_work() {
    let dir = common::temp("video", "refused");
    let cases: [(&[&str], &str); 7] = [
        (&["--size", "65x48", "-o", "a.mp4"], "must be even"),
        (
            &[
                "--size",
                "64x48",
                "--background",
                "transparent",
                "-o",
                "a.mp4",
            ],
            "no alpha",
        ),
        (
            &["--frames", "8", "--chunk", "0/2", "-o", "a.webm"],
            "one process",
        ),
        (&["--frames", "8", "-o", "a-{frame}.gif"], "no {frame}"),
        (&["--view", "final,edges", "-o", "a.gif"], "one view"),
        (&["--depth", "16", "-o", "a.mp4"], "8 bits"),
        (&["--frames", "4", "--resume", "-o", "a.mp4"], "videos"),
    ];
    for (args, expected) in cases {
        let run = toonbox()
            .current_dir(&dir)
            .arg("render")
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(expected),
            "{args:?}: expected `{expected}` in: {err}"
        );
    }
    assert!(
        names_in(&dir).is_empty(),
        "left behind: {:?}",
        names_in(&dir)
    );
}
