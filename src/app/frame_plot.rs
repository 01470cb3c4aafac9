//! The frame panel's plot: how long each frame that rendered took, against time, with axes and
//! units (egui_plot). A frame's time runs from its start to the next frame's start; when the window
//! then sat idle (it waited for input before the next frame), the frame has no point and the line
//! has a gap, so an idle stretch never shows as a 13-second frame.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use eframe::egui;

/// A wait this long between one frame's end and the next one's start is the window idling (the
/// wait also holds egui's own painting and the present, a few hundred ms at most on a software
/// GPU).
const IDLE_WAIT: Duration = Duration::from_millis(1000);

/// How many points the plot keeps.
const KEPT: usize = 240;

/// One point per rendered frame: seconds since the editor started, milliseconds it took; `None`
/// marks a gap (the window idled).
pub struct FrameHistory {
    started: Instant,
    points: VecDeque<Option<[f64; 2]>>,
    /// The last frame: when it started and ended, and whether it rendered.
    last: Option<(Instant, Instant, bool)>,
    current_start: Option<Instant>,
}

impl FrameHistory {
    pub fn new(now: Instant) -> FrameHistory {
        FrameHistory {
            started: now,
            points: VecDeque::new(),
            last: None,
            current_start: None,
        }
    }

    /// A frame starts: the last one's time is known now (unless the window idled after it).
    pub fn begin(&mut self, now: Instant) {
        if let Some((start, end, true)) = self.last.take() {
            let waited = now.saturating_duration_since(end);
            let point = (waited < IDLE_WAIT).then(|| {
                let t = start.saturating_duration_since(self.started).as_secs_f64();
                [
                    t,
                    now.saturating_duration_since(start).as_secs_f64() * 1000.0,
                ]
            });
            if point.is_some() || self.points.back().is_some_and(Option::is_some) {
                self.points.push_back(point);
            }
            while self.points.len() > KEPT {
                self.points.pop_front();
            }
        }
        self.current_start = Some(now);
    }

    /// The frame ends; `rendered`: the renderer drew (a repaint that drew nothing is no frame).
    pub fn end(&mut self, now: Instant, rendered: bool) {
        let start = self.current_start.take().unwrap_or(now);
        self.last = Some((start, now, rendered));
    }

    /// The plotted lines: runs of points between gaps.
    pub fn segments(&self) -> Vec<Vec<[f64; 2]>> {
        let mut out = vec![Vec::new()];
        for p in &self.points {
            match p {
                Some(p) => out.last_mut().map_or((), |s| s.push(*p)),
                None => out.push(Vec::new()),
            }
        }
        out.retain(|s| !s.is_empty());
        out
    }

    /// The last rendered frame's milliseconds.
    pub fn last_ms(&self) -> Option<f64> {
        self.points.iter().rev().flatten().next().map(|p| p[1])
    }

    pub fn show(&self, ui: &mut egui::Ui) {
        let segments = self.segments();
        egui_plot::Plot::new("frame times")
            .height(90.0)
            .x_axis_label("s")
            .y_axis_label("ms")
            .include_y(0.0)
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .show(ui, |plot| {
                for (i, points) in segments.into_iter().enumerate() {
                    let name = format!("frames {i}");
                    plot.line(
                        egui_plot::Line::new(name, points)
                            .color(egui::Color32::from_rgb(120, 200, 255)),
                    );
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn idle_stretches_are_gaps_not_frames() {
        let t0 = Instant::now();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        let mut h = FrameHistory::new(t0);
        // Three frames of 50 ms, back to back.
        for k in 0..3 {
            h.begin(at(50 * k));
            h.end(at(50 * k + 48), true);
        }
        // The window idles 13 s (waits far beyond painting), then renders two more.
        h.begin(at(13_150));
        h.end(at(13_190), true);
        h.begin(at(13_240));
        h.end(at(13_280), true);
        h.begin(at(13_330));
        let segments = h.segments();
        assert_eq!(segments.len(), 2, "{segments:?}");
        let all: Vec<f64> = segments.iter().flatten().map(|p| p[1]).collect();
        assert!(
            all.iter().all(|ms| *ms < 100.0),
            "an idle stretch was plotted: {all:?}"
        );
        assert_eq!(all.len(), 4);
        // A repaint that drew nothing is no frame either.
        h.end(at(13_331), false);
        h.begin(at(13_340));
        assert_eq!(h.segments().iter().flatten().count(), 4);
    }
}
