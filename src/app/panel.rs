//! The one shape of a panel, as the egui demo app's windows have it: a struct that owns its UI
//! state, with one `ui` that draws it and returns what it asks of the editor as `Action`s.
//!
//! A panel reads the window through `Editor` (the document, the renderer's readouts, the clock,
//! the frame times) and changes nothing outside itself but the scene, through `Document::edit`
//! (the one road an edit takes: it marks what changed and makes the undo step). Everything else it
//! wants — a file written, a dialog, the renderer's view or shadows, the clock — comes back as an
//! `Action` that `ToonApp::handle` applies in one place.

use std::collections::VecDeque;
use std::time::Instant;

use eframe::egui;

use super::actions::Action;
use super::chain_panel::ChainPanel;
use super::code_editor::CodeEditor;
use super::debugger::Debugger;
use super::export::SequencePanel;
use super::face_panel::FacePanel;
use super::frame_panel::FramePanel;
use super::frame_plot::FrameHistory;
use super::inspector::Inspector;
use super::persisted::Persisted;
use super::ramp_panel::RampEditor;
use super::scene_panel::ScenePanel;
use super::status::Status;
use super::top_bar::TopBar;
use crate::clock::Clock;
use crate::document::Document;
use crate::render::{FrameStats, Renderer, StageTimes};

/// What a panel sees of the window while it draws.
pub struct Editor<'a> {
    /// The scene and its files: read anything, edit the scene with `Document::edit`.
    pub doc: &'a mut Document,
    /// The renderer, read only: its post chain, its settings, what the adapter can do.
    pub renderer: &'a Renderer,
    pub clock: &'a Clock,
    pub times: &'a FrameTimes,
    pub persisted: &'a Persisted,
    /// What the last file operation came to.
    pub status: &'a Status,
    /// Frames drawn since the window opened.
    pub frames: u64,
    /// Profile mode is on (the frame panel's switch): stage times are shown.
    pub profiling: bool,
}

/// A panel: draws itself, returns what it asks of the editor.
pub trait Panel {
    fn ui(&mut self, ui: &mut egui::Ui, editor: &mut Editor<'_>) -> Vec<Action>;
}

/// Every panel of the window, each owning its own state.
#[derive(Default)]
pub struct Panels {
    pub top: TopBar,
    pub sequence: SequencePanel,
    pub frame: FramePanel,
    pub scene: ScenePanel,
    pub ramps: RampEditor,
    pub inspector: Inspector,
    pub chain: ChainPanel,
    pub code: CodeEditor,
    pub debugger: Debugger,
    pub face: FacePanel,
}

/// What the window measured of its frames, for the frame panel and the bench.
pub struct FrameTimes {
    /// The last frame's draw counts.
    pub stats: FrameStats,
    /// Milliseconds between the window's last frames.
    pub intervals: VecDeque<f32>,
    /// The stage times of the last profiled frames.
    pub stages: VecDeque<StageTimes>,
    /// The rendered frames' times, for the frame panel's plot.
    pub plot: FrameHistory,
    last_frame: Instant,
    /// When measuring the editor's overhead: (frame interval ms, renderer ms incl. GPU wait).
    pub overhead: Option<Vec<(f32, f32)>>,
}

/// How many frames the interval and stage histories keep.
const HISTORY: usize = 120;

impl FrameTimes {
    pub fn new(now: Instant) -> FrameTimes {
        FrameTimes {
            stats: FrameStats::default(),
            intervals: VecDeque::new(),
            stages: VecDeque::new(),
            plot: FrameHistory::new(now),
            last_frame: now,
            overhead: None,
        }
    }

    /// The time since the last window frame.
    pub fn record_interval(&mut self, now: Instant) {
        let ms = now.duration_since(self.last_frame).as_secs_f32() * 1000.0;
        self.intervals.push_back(ms);
        self.last_frame = now;
        if self.intervals.len() > HISTORY {
            self.intervals.pop_front();
        }
    }

    /// A profiled frame's stage times.
    pub fn record_stages(&mut self, times: StageTimes) {
        self.stages.push_back(times);
        if self.stages.len() > HISTORY {
            self.stages.pop_front();
        }
    }

    /// The last profiled frame's stage times, when profiling.
    pub fn last_stages(&self, profiling: bool) -> Option<&StageTimes> {
        self.stages.back().filter(|_| profiling)
    }
}
