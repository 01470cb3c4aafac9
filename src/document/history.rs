//! Undo and redo of every edit made through the document (`edit`, `edit_chain`): parameters,
//! lights, materials, objects, the chain, ramps. A step holds the whole scene as it was before
//! it (the scene is its file's data, not its assets: small) and what the edit changed, so undoing
//! it hands the renderer the same kind of change as the edit did, and the frame after an undo is
//! the frame before the edit.
//!
//! Edits that follow each other while a gesture is open (a slider dragged, a brush stroke: the
//! host keeps the step open while the pointer is down) are one step. The scene is copied once per
//! step, when it closes, never per frame. A scene re-read from its file or restored from an
//! autosave starts the history again: undo never reverts what happened outside the editor.

use super::Document;
use crate::changes::Changes;
use crate::scene::Scene;

/// The undo and redo stacks, and the step being made.
pub(super) struct History {
    /// The scene as the last closed step left it: what an open step undoes to.
    base: Option<Scene>,
    /// What the open step has changed so far (None: no step open).
    open: Option<Changes>,
    undo: Vec<Step>,
    redo: Vec<Step>,
}

/// A scene to go back to, and what going back changes.
struct Step {
    scene: Scene,
    what: Changes,
}

/// At most this many steps are kept (the oldest go first).
const DEPTH: usize = 200;

impl History {
    pub(super) fn new(scene: &Scene) -> History {
        History {
            base: Some(scene.clone()),
            open: None,
            undo: Vec::new(),
            redo: Vec::new(),
        }
    }

    /// An edit changed the scene by `what`: it joins the open step, or opens one.
    pub(super) fn edited(&mut self, what: &Changes) {
        match &mut self.open {
            Some(open) => open.merge(what.clone()),
            None => self.open = Some(what.clone()),
        }
    }

    /// Ends the open step (if any): it becomes the newest undo step, `scene` the new base.
    pub(super) fn close(&mut self, scene: &Scene) {
        let Some(what) = self.open.take() else {
            return;
        };
        if let Some(before) = self.base.replace(scene.clone()) {
            self.undo.push(Step {
                scene: before,
                what,
            });
            if self.undo.len() > DEPTH {
                self.undo.remove(0);
            }
            self.redo.clear();
        }
    }
}

impl Document {
    /// Ends the edit step in progress: the next edit is a step of its own. The editor calls it
    /// once a frame while no pointer button is down, so a drag or a stroke is one step.
    pub fn close_step(&mut self) {
        self.history.close(&self.scene);
    }

    /// Whether there is an edit to undo (an open step counts).
    pub fn can_undo(&self) -> bool {
        self.history.open.is_some() || !self.history.undo.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        self.history.open.is_none() && !self.history.redo.is_empty()
    }

    /// Undoes the last step; false when there is none.
    pub fn undo(&mut self) -> bool {
        self.close_step();
        let Some(step) = self.history.undo.pop() else {
            return false;
        };
        let after = self.swap_in(step);
        self.history.redo.push(after);
        true
    }

    /// Redoes the last undone step; false when there is none.
    pub fn redo(&mut self) -> bool {
        self.close_step();
        let Some(step) = self.history.redo.pop() else {
            return false;
        };
        let before = self.swap_in(step);
        self.history.undo.push(before);
        true
    }

    /// Starts the history again from the scene as it is (after it was replaced from outside).
    pub(super) fn restart_history(&mut self) {
        self.history = History::new(&self.scene);
    }

    /// Puts `step`'s scene in place and reports its change as an edit would; returns the step
    /// that goes back to the scene it replaced.
    fn swap_in(&mut self, step: Step) -> Step {
        let replaced = std::mem::replace(&mut self.scene, step.scene);
        self.history.base = Some(self.scene.clone());
        self.changed(step.what.clone());
        Step {
            scene: replaced,
            what: step.what,
        }
    }
}
