//! The WGSL debugger in the editor: a pass traced at a pinned probe (`crate::debug`), taken again
//! whenever the frame changes (a save, a parameter, the camera) at most five times a second; a
//! step bar to walk the recorded execution one step at a time (the current line highlighted in the
//! code editor, the call depth and loop iteration shown), watches, and each line's values for the
//! code editor to show after the line. A shader that no longer compiles keeps the last trace,
//! greyed, under its error.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use eframe::egui;

use super::actions::Action;
use super::panel::{Editor, Panel};
use crate::debug::{Step, Trace};
use crate::render::Renderer;
use crate::render::trace::TracedPass;
use crate::scene::Camera;
use crate::shader::Library;

/// What the code editor shows of a trace for one file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Annotations {
    /// By 1-based line: the values recorded there up to the current step (`name = value`), and a
    /// colour swatch for an RGB(A) value in 0..1.
    pub values: BTreeMap<u32, (String, Option<egui::Color32>)>,
    /// Lines that ran (at least one step); the others are greyed.
    pub ran: std::collections::BTreeSet<u32>,
    /// The current step's line.
    pub current: Option<u32>,
    /// The trace is the last good one, from before the shader broke.
    pub stale: bool,
    /// The current step changed since the code editor last showed it: scroll to its line.
    pub scroll: bool,
}

pub struct Debugger {
    /// What is traced: the pass, and the pin (index into the inspector's pins) it follows.
    pub target: Option<(TracedPass, usize)>,
    pub trace: Option<Trace>,
    /// The trace is from before the pass's shader failed to compile.
    pub stale: bool,
    /// The shader's error while it does not compile.
    pub broken: Option<String>,
    pub error: Option<String>,
    /// The step shown (an index into the trace's steps).
    pub step: usize,
    /// Names pinned: each one's value at the current step.
    pub watches: Vec<String>,
    /// The name typed into the watch field.
    pub watch_input: String,
    /// The step the code editor last scrolled to.
    scrolled: std::cell::Cell<Option<usize>>,
    /// What the last trace was taken of: the frame's inputs and the pixel.
    traced: Option<(crate::render::FrameInputs, [u32; 2])>,
    last: Option<Instant>,
    pub throttle: Duration,
}

impl Default for Debugger {
    fn default() -> Self {
        Debugger {
            target: None,
            trace: None,
            stale: false,
            broken: None,
            error: None,
            step: 0,
            watches: vec![],
            watch_input: String::new(),
            scrolled: std::cell::Cell::new(None),
            traced: None,
            last: None,
            throttle: Duration::from_millis(200),
        }
    }
}

impl Debugger {
    /// Starts tracing `pass` at pin `pin`.
    pub fn start(&mut self, pass: TracedPass, pin: usize) {
        self.target = Some((pass, pin));
        self.trace = None;
        self.traced = None;
        self.step = 0;
        self.error = None;
        self.stale = false;
    }

    /// The file of the pass traced (what the code editor opens).
    pub fn file(&self, renderer: &Renderer) -> Option<String> {
        match self.target.as_ref()?.0 {
            TracedPass::Scene => Some(crate::shader::passes::PassId::Scene.shader().to_string()),
            TracedPass::Sky => Some(crate::shader::passes::PassId::Sky.shader().to_string()),
            TracedPass::Hull => Some(crate::shader::passes::PassId::Hull.shader().to_string()),
            TracedPass::Post(node) => Some(renderer.post.nodes().get(node)?.shader.clone()),
        }
    }

    /// Takes the trace again if the frame or the pixel changed since the last one (a changed
    /// frame after `throttle`). `pixel`: the pin's pixel now; `failing`: the pass's shader does
    /// not compile now, and why (the last trace stays, greyed, under it).
    pub fn update(
        &mut self,
        renderer: &mut Renderer,
        (camera, library): (&Camera, &Library),
        pixel: Option<[u32; 2]>,
        failing: Option<String>,
        ctx: &egui::Context,
    ) {
        let (Some((pass, _)), Some(pixel)) = (self.target.clone(), pixel) else {
            return;
        };
        self.stale = failing.is_some() && self.trace.is_some();
        self.broken = failing;
        let inputs = renderer.frame_inputs(camera);
        let (same_frame, same_pixel) =
            (self.traced.as_ref()).map_or((false, false), |(f, p)| (*f == inputs, *p == pixel));
        if same_frame && same_pixel {
            return;
        }
        if same_pixel && super::inspector::throttled(self.last, self.throttle, ctx) {
            return;
        }
        match renderer.trace(camera, library, &pass, pixel) {
            Ok(trace) => {
                self.step = self.step.min(trace.steps.len().saturating_sub(1));
                self.trace = Some(trace);
                self.error = None;
            }
            Err(e) => self.error = Some(e),
        }
        self.traced = Some((renderer.frame_inputs(camera), pixel));
        self.last = Some(Instant::now());
    }

    /// What the code editor shows for `path`: the values of each line up to the current step.
    pub fn annotations(&self, path: &str) -> Option<Annotations> {
        let trace = self.trace.as_ref()?;
        let mut a = Annotations {
            stale: self.stale,
            scroll: self.scrolled.replace(Some(self.step)) != Some(self.step),
            ..Default::default()
        };
        // By line: the latest value of each name, the last assigned last.
        let mut lines: BTreeMap<u32, Vec<(&str, String)>> = BTreeMap::new();
        for (i, step) in trace.steps.iter().enumerate() {
            let Some(at) = step.location.as_ref().filter(|l| l.file == path) else {
                continue;
            };
            a.ran.insert(at.line);
            if i == self.step {
                a.current = Some(at.line);
            }
            if i > self.step {
                continue;
            }
            if let Some(value) = &step.value {
                let names = lines.entry(at.line).or_default();
                names.retain(|(name, _)| *name != step.name);
                names.push((&step.name, format!("{} = {}", step.name, short(value))));
                let entry = a.values.entry(at.line).or_insert((String::new(), None));
                entry.1 = swatch(value).or(entry.1);
            }
        }
        for (line, names) in lines {
            let shown: Vec<String> = names.into_iter().map(|(_, shown)| shown).collect();
            if let Some(entry) = a.values.get_mut(&line) {
                entry.0 = shown.join("   ");
            }
        }
        Some(a)
    }

    /// The current step.
    pub fn current(&self) -> Option<&Step> {
        self.trace.as_ref()?.steps.get(self.step)
    }

    /// The value of `name` at the current step: its latest step up to it.
    fn watched(&self, name: &str) -> Option<&Step> {
        let trace = self.trace.as_ref()?;
        let upto = (self.step + 1).min(trace.steps.len());
        trace.steps[..upto]
            .iter()
            .rev()
            .find(|s| s.name == name && s.value.is_some())
    }

    /// The step bar and the watches.
    fn show(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let actions = Vec::new();
        if self.target.is_none() {
            ui.label("Pin a probe in the viewport, then \"debug\" a pass in the pixel inspector.");
            return actions;
        }
        if let Some(e) = &self.error {
            ui.colored_label(egui::Color32::from_rgb(255, 120, 120), e);
        }
        if let Some(e) = &self.broken {
            ui.colored_label(
                egui::Color32::from_rgb(255, 120, 120),
                format!("{e}; the trace below is from its last good build"),
            );
        }
        let count = self.trace.as_ref().map_or(0, |t| t.steps.len());
        ui.horizontal(|ui| {
            let last = count.saturating_sub(1);
            if ui.button("first step").clicked() {
                self.step = 0;
            }
            if ui.button("step back").clicked() {
                self.step = self.step.saturating_sub(1);
            }
            if ui.button("step").clicked() {
                self.step = (self.step + 1).min(last);
            }
            if ui.button("last step").clicked() {
                self.step = last;
            }
            ui.label(format!("step {} of {count}", (self.step + 1).min(count)));
            if ui.button("close").clicked() {
                self.target = None;
                self.trace = None;
            }
        });
        if let Some(step) = self.current().cloned() {
            let place = (step.location.as_ref())
                .map_or_else(String::new, |l| format!(" ({}:{})", l.file, l.line));
            let value = step
                .value
                .as_ref()
                .map_or_else(String::new, |v| format!(" = {}", short(v)));
            let iteration = step
                .iteration
                .map_or_else(String::new, |k| format!(", iteration {k}"));
            let text = format!(
                "{} {}{value}{place}, in {}, call depth {}{iteration}",
                step.kind, step.name, step.function, step.depth
            );
            let text = egui::RichText::new(text).monospace();
            ui.label(if self.stale { text.weak() } else { text });
        }
        // Loops and calls past the cap: how many runs were not recorded.
        for t in self.trace.iter().flat_map(|t| &t.truncated) {
            let place = (t.location.as_ref())
                .map_or_else(String::new, |l| format!(" at {}:{}", l.file, l.line));
            let what = if t.kind == "iteration" {
                "iterations"
            } else {
                "calls"
            };
            ui.label(format!(
                "{}{place}: the first {} {what} recorded, and {} more",
                t.name, t.recorded, t.more
            ));
        }
        ui.horizontal(|ui| {
            let input = ui.add(
                egui::TextEdit::singleline(&mut self.watch_input)
                    .hint_text("watch a name")
                    .desired_width(140.0),
            );
            let enter = input.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if (ui.button("watch").clicked() || enter) && !self.watch_input.trim().is_empty() {
                self.watches.push(self.watch_input.trim().to_string());
                self.watch_input.clear();
            }
        });
        let mut unwatch = None;
        for (i, name) in self.watches.iter().enumerate() {
            ui.horizontal(|ui| {
                let value = (self.watched(name))
                    .and_then(|s| s.value.as_ref())
                    .map(short);
                ui.monospace(format!(
                    "{name} = {}",
                    value.unwrap_or_else(|| "(not yet)".into())
                ));
                if ui.small_button("unwatch").clicked() {
                    unwatch = Some(i);
                }
            });
        }
        if let Some(i) = unwatch {
            self.watches.remove(i);
        }
        actions
    }
}

impl Panel for Debugger {
    fn ui(&mut self, ui: &mut egui::Ui, _editor: &mut Editor<'_>) -> Vec<Action> {
        self.show(ui)
    }
}

/// A value in a few characters: numbers to 3 decimals, vectors in brackets, structs by member.
pub fn short(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() => format!("{x:.3}"),
            _ => n.to_string(),
        },
        serde_json::Value::Array(items) => {
            let inner: Vec<String> = items.iter().map(short).collect();
            format!("({})", inner.join(", "))
        }
        serde_json::Value::Object(members) => {
            let inner: Vec<String> = (members.iter())
                .map(|(k, v)| format!("{k}: {}", short(v)))
                .collect();
            format!("{{{}}}", inner.join(", "))
        }
        other => other.to_string(),
    }
}

/// A colour for a vec3/vec4 of numbers in 0..1 (linear, shown as sRGB).
fn swatch(v: &serde_json::Value) -> Option<egui::Color32> {
    let items = v.as_array()?;
    if !(3..=4).contains(&items.len()) {
        return None;
    }
    let c: Vec<f32> = items
        .iter()
        .filter_map(|x| x.as_f64())
        .map(|x| x as f32)
        .collect();
    if c.len() != items.len() || c.iter().any(|x| !(0.0..=1.0).contains(x)) {
        return None;
    }
    let [r, g, b] =
        [c[0], c[1], c[2]].map(|x| (crate::color::linear_to_srgb(x) * 255.0).round() as u8);
    Some(egui::Color32::from_rgb(r, g, b))
}
