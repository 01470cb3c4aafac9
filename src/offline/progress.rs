//! A sequence's progress on standard error (a bar with an ETA on a terminal, a plain line per frame
//! elsewhere), and Ctrl+C: the first one lets the frame being written finish and stops there, so
//! only complete frames are left.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_interrupt(_: libc::c_int) {
    // Only an atomic store: what a signal handler may do.
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// From now on Ctrl+C (SIGINT) and SIGTERM ask the render loop to stop between frames.
pub fn catch_interrupts() {
    let handler = on_interrupt as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

/// Whether Ctrl+C was pressed since `catch_interrupts`.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

pub enum Progress {
    Bar(indicatif::ProgressBar),
    Lines { total: u64, started: Instant },
    Silent,
}

impl Progress {
    /// For `total` frames: nothing for a single image.
    pub fn new(total: u64) -> Progress {
        if total <= 1 {
            return Progress::Silent;
        }
        if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(total);
            let style = indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} frames, {per_sec}, ETA {eta}",
            );
            if let Ok(style) = style {
                bar.set_style(style);
            }
            Progress::Bar(bar)
        } else {
            Progress::Lines {
                total,
                started: Instant::now(),
            }
        }
    }

    /// `done` of the frames are rendered.
    pub fn set(&self, done: u64) {
        match self {
            Progress::Bar(bar) => bar.set_position(done),
            Progress::Lines { total, started } => {
                let per = started.elapsed().as_secs_f64() / done.max(1) as f64;
                let eta = per * total.saturating_sub(done) as f64;
                eprintln!(
                    "frame {done}/{total}: {:.0} ms a frame, ETA {eta:.0} s",
                    per * 1000.0
                );
            }
            Progress::Silent => {}
        }
    }

    pub fn finish(&self) {
        if let Progress::Bar(bar) = self {
            bar.finish();
        }
    }
}
