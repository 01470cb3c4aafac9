//! The document's one problem store: every current diagnostic, keyed by where it comes from
//! (`changes::Source`). The document's own sources (the scene file, assets, unused shader copies)
//! and the renderer's (pass builds, the chain's parameters, the device) are kept apart, so each
//! side replaces exactly its own.

use std::collections::BTreeMap;

use crate::changes::Source;
use crate::diagnostic::Diagnostic;

#[derive(Debug, Default, Clone)]
pub struct Problems {
    own: BTreeMap<Source, Vec<Diagnostic>>,
    renderer: BTreeMap<Source, Vec<Diagnostic>>,
}

impl Problems {
    /// Replaces the problems of `source` (an empty list clears it).
    pub fn set(&mut self, source: Source, found: Vec<Diagnostic>) {
        if found.is_empty() {
            self.own.remove(&source);
        } else {
            self.own.insert(source, found);
        }
    }

    /// Replaces every problem the renderer reported (`Renderer::problems`).
    pub fn set_renderer(&mut self, found: BTreeMap<Source, Vec<Diagnostic>>) {
        self.renderer = found;
    }

    /// The problems of one source.
    pub fn of(&self, source: &Source) -> Vec<&Diagnostic> {
        self.own
            .get(source)
            .into_iter()
            .chain(self.renderer.get(source))
            .flatten()
            .collect()
    }

    /// Every current problem: the document's, then the renderer's, each in source order.
    pub fn all(&self) -> Vec<&Diagnostic> {
        self.own
            .values()
            .chain(self.renderer.values())
            .flatten()
            .collect()
    }

    pub fn is_empty(&self) -> bool {
        self.own.is_empty() && self.renderer.is_empty()
    }
}
