//! The real editor driven headless with egui_kittest: panels, shortcuts, the inspector, models, the window snapshot.
//!
//! One binary per area keeps the build to a few links (see `.ci/run`); each file is a module.

#[path = "../common/mod.rs"]
mod common;

mod editor;
mod editor_debugger;
mod editor_inspector;
mod editor_models;
mod editor_shortcuts;
mod soak;
mod undo;
