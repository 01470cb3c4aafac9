//! The WGSL debugger at a pixel: every value a pass's entry point computes at one pixel, in
//! execution order, with the file, line and column it comes from.
//!
//! How (see the README's "Debugging a pass"): the pass's naga module is instrumented
//! (`instrument`: a recording after each value, guarded by "this invocation is the pixel"), drawn
//! with the real pipeline's bindings over the pixel alone (a scissor), and its trace buffer read
//! back (`decode`). The GPU computes every value, so textures, samplers, derivatives and shadow
//! comparisons are exactly what the frame uses; the instrumented pipeline writes no colour, so
//! the frame is untouched. `spans` places each step in the user's files.

pub mod instrument;
mod ir;
mod record;
pub mod shape;
pub mod spans;

use serde::Serialize;
use serde_json::Value;

pub use instrument::{Event, EventKind, InstrumentError, Instrumented, MAX_EVENTS, instrument};
pub use ir::Layout;
pub use spans::{Location, SourceMap};

/// Entry point `entry` of `module` alone, with its overrides set to `constants` (the others at
/// their defaults) and everything it does not reach removed: what the instrumented shader is made
/// from, so that no later step (wgpu's own specialisation) rearranges the recordings.
pub fn specialize(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
    entry: &str,
    constants: &[(&str, f64)],
) -> Result<(naga::Module, naga::valid::ModuleInfo), String> {
    let constants: naga::back::PipelineConstants =
        constants.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let stage = naga::ShaderStage::Fragment;
    let (module, info) = naga::back::pipeline_constants::process_overrides(
        module,
        info,
        Some((stage, entry)),
        &constants,
    )
    .map_err(|e| format!("setting the shader's overrides: {e}"))?;
    let mut module = module.into_owned();
    let before = module.entry_points.len();
    module.entry_points.retain(|e| e.name == entry);
    let info = if module.entry_points.len() == before {
        info.into_owned()
    } else {
        (crate::shader::compile::validator().validate(&module))
            .map_err(|e| format!("the specialised shader: {}", e.as_inner()))?
    };
    Ok((module, info))
}

/// Entry point `fs_main` of a pass's `shader`, specialised with `constants` and instrumented for a
/// pipeline layout that binds `layout` groups of the adapter's `max_groups` (see `instrument`;
/// `map` places its steps); an error names the shader.
pub fn instrument_pass(
    shader: &crate::shader::Compiled,
    map: &SourceMap,
    constants: &[(&str, f64)],
    groups: (u32, u32),
    depth: bool,
) -> Result<Instrumented, String> {
    let path = &shader.path;
    let (module, info) = specialize(&shader.module, &shader.info, "fs_main", constants)
        .map_err(|e| format!("{path}: {e}"))?;
    let file_of = |name: Option<&str>| map.file_of(name);
    instrument(&module, &info, "fs_main", groups, depth, &file_of)
        .map_err(|e| format!("{path}: {e}"))
}

/// One recorded step.
#[derive(Debug, Clone, Serialize)]
pub struct Step {
    /// `enter`, `argument`, `let`, `assign`, `branch`, `iteration`, `return`.
    pub kind: &'static str,
    pub name: String,
    pub function: String,
    /// Where it is (none for what has no place in the source: a synthetic return).
    #[serde(flatten)]
    pub location: Option<Location>,
    /// The value's WGSL type and value (none for a step without one).
    #[serde(rename = "type", skip_serializing_if = "Option::is_none")]
    pub ty: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<Value>,
    /// Why the value is not shown (its type, its size).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unrecorded: Option<String>,
    /// Call depth: 1 in the entry point.
    pub depth: u32,
    /// For an iteration: which one (0-based).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iteration: Option<u32>,
}

/// A repeating site (a function's entry, a loop's iteration) that ran more often than the trace
/// keeps: after its first `recorded` runs, nothing inside it records.
#[derive(Debug, Clone, Serialize)]
pub struct Truncated {
    pub kind: &'static str,
    pub name: String,
    #[serde(flatten)]
    pub location: Option<Location>,
    /// Runs recorded, and runs after those (not recorded).
    pub recorded: u32,
    pub more: u32,
}

/// The trace of one pass at one pixel.
#[derive(Debug, Clone, Serialize)]
pub struct Trace {
    /// The pass's shader file (a post node: `#k` when the chain uses it more than once).
    pub pass: String,
    pub pixel: [u32; 2],
    pub steps: Vec<Step>,
    /// Sites that ran more often than `Layout::CAP` (each site keeps its first runs).
    pub truncated: Vec<Truncated>,
    /// Words of records lost for want of room in the trace buffer.
    pub lost: u32,
    /// The entry point's return value: what the pass computed at the pixel.
    pub output: Option<Value>,
    /// The pixel of the pass's output as the frame has it (the target's values, 0..1 for colour).
    pub rendered: Option<[f32; 4]>,
}

fn kind_name(kind: &EventKind) -> &'static str {
    match kind {
        EventKind::Enter => "enter",
        EventKind::Argument => "argument",
        EventKind::Let => "let",
        EventKind::Assign => "assign",
        EventKind::Branch(_) => "branch",
        EventKind::Iteration => "iteration",
        EventKind::Return => "return",
    }
}

/// The trace in `words` (the whole trace buffer read back) of `instrumented`.
pub fn decode(
    instrumented: &Instrumented,
    map: &SourceMap,
    words: &[u32],
    pass: &str,
    pixel: [u32; 2],
) -> Trace {
    let events = &instrumented.events;
    let locate = |e: &Event| map.locate(e.file, e.span);
    let word = |i: u32| words.get(i as usize).copied().unwrap_or(0);
    // The records: each `event + 1` and its value's words, up to a 0 (or the end of the room).
    let data_start = Layout::data(MAX_EVENTS) as usize;
    let wanted = word(Layout::CURSOR) as usize;
    let data = words.get(data_start..).unwrap_or(&[]);
    let data = &data[..data.len().min(Layout::DATA_WORDS as usize - 1)];
    let mut steps = Vec::new();
    let mut depth = 0u32;
    let mut iterations = vec![0u32; events.len()];
    let mut output = None;
    let mut at = 0;
    while at < data.len() {
        let Some(id) = (data[at] as usize).checked_sub(1) else {
            break;
        };
        let Some(event) = events.get(id) else { break };
        let n = event.value.as_ref().map_or(0, |(_, s)| s.words()) as usize;
        let Some(value_words) = data.get(at + 1..at + 1 + n) else {
            break;
        };
        at += 1 + n;
        if event.kind == EventKind::Enter {
            depth += 1;
        }
        let value = event.value.as_ref().map(|(_, s)| s.decode(value_words));
        let iteration = (event.kind == EventKind::Iteration).then(|| {
            iterations[id] += 1;
            iterations[id] - 1
        });
        if event.kind == EventKind::Return && depth == 1 {
            output = value.clone();
        }
        steps.push(Step {
            kind: kind_name(&event.kind),
            name: event.name.clone(),
            function: event.function.clone(),
            location: locate(event),
            ty: event.value.as_ref().map(|(t, _)| t.clone()),
            value,
            unrecorded: event.unrecorded.clone(),
            depth: depth.max(1),
            iteration,
        });
        if event.kind == EventKind::Return {
            depth = depth.saturating_sub(1);
        }
        // The entry point's return ends the trace. Two fragments at the frame's depth (faces
        // that meet at the pixel, coplanar ones) both record, from the same start: a longer
        // one's tail can follow the shorter one's output, and is not this trace.
        if output.is_some() && depth == 0 {
            break;
        }
    }
    // Only repeating sites (a function's entry, a loop's iteration) count their runs.
    let truncated = (events.iter().enumerate())
        .filter(|(_, e)| matches!(e.kind, EventKind::Enter | EventKind::Iteration))
        .filter_map(|(i, e)| {
            let count = word(Layout::COUNTS + i as u32);
            (count > Layout::CAP).then(|| Truncated {
                kind: kind_name(&e.kind),
                name: e.name.clone(),
                location: locate(e),
                recorded: Layout::CAP,
                more: count - Layout::CAP,
            })
        })
        .collect();
    Trace {
        pass: pass.to_string(),
        pixel,
        steps,
        truncated,
        lost: wanted.saturating_sub(data.len()) as u32,
        output,
        rendered: None,
    }
}
