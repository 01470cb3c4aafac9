//! The document's one problem store: every current diagnostic, keyed by where it comes from
//! (`changes::Source`). The document's own sources (the scene file, assets, unused shader copies)
//! and the renderer's (pass builds, the chain's parameters, the device) are kept apart, so each
//! side replaces exactly its own.
//!
//! A source that turns from clean to broken is held back from display for `SETTLE`: a save
//! arrives as several change events, and a half-written file that the rest of the same save makes
//! clean again must not flash an error overlay.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use crate::changes::Source;
use crate::diagnostic::Diagnostic;

/// How long a newly broken source waits before it is shown (a save's events come within a few
/// milliseconds of each other).
pub const SETTLE: Duration = Duration::from_millis(150);

#[derive(Debug, Default, Clone)]
pub struct Problems {
    own: BTreeMap<Source, Vec<Diagnostic>>,
    renderer: BTreeMap<Source, Vec<Diagnostic>>,
    /// When each source with errors turned from clean to broken.
    broken_since: BTreeMap<Source, Instant>,
}

fn has_errors(list: Option<&Vec<Diagnostic>>) -> bool {
    list.is_some_and(|l| l.iter().any(Diagnostic::is_error))
}

impl Problems {
    /// Replaces the problems of `source` (an empty list clears it).
    pub fn set(&mut self, source: Source, found: Vec<Diagnostic>) {
        if found.is_empty() {
            self.own.remove(&source);
        } else {
            self.own.insert(source.clone(), found);
        }
        self.stamp([source]);
    }

    /// Replaces every problem the renderer reported (`Renderer::problems`).
    pub fn set_renderer(&mut self, found: BTreeMap<Source, Vec<Diagnostic>>) {
        let touched: Vec<Source> = self.renderer.keys().chain(found.keys()).cloned().collect();
        self.renderer = found;
        self.stamp(touched);
    }

    /// Notes when each of `sources` turned broken, and forgets those that are clean now.
    fn stamp(&mut self, sources: impl IntoIterator<Item = Source>) {
        let now = Instant::now();
        for source in sources {
            let broken =
                has_errors(self.own.get(&source)) || has_errors(self.renderer.get(&source));
            if !broken {
                self.broken_since.remove(&source);
            } else {
                self.broken_since.entry(source).or_insert(now);
            }
        }
    }

    /// The problems to show at `now`: all but those of sources broken for less than `SETTLE`;
    /// and when some are held back, how long until they show.
    pub fn settled(&self, now: Instant) -> (Vec<&Diagnostic>, Option<Duration>) {
        let held = |source: &Source| {
            (self.broken_since.get(source))
                .map(|since| SETTLE.saturating_sub(now.duration_since(*since)))
                .filter(|left| !left.is_zero())
        };
        let mut wait: Option<Duration> = None;
        let mut shown = Vec::new();
        for (source, list) in self.own.iter().chain(&self.renderer) {
            match held(source) {
                Some(left) => wait = Some(wait.map_or(left, |w| w.min(left))),
                None => shown.extend(list),
            }
        }
        (shown, wait)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostic::Severity;

    fn error(path: &str) -> Vec<Diagnostic> {
        vec![Diagnostic::file(
            path,
            Severity::Error,
            "expected `;`",
            vec![],
        )]
    }

    #[test]
    fn a_newly_broken_file_is_held_back_until_it_settles() {
        let toon = Source::File("shaders/scene/toon.wgsl".into());
        let mut problems = Problems::default();
        problems.set_renderer([(toon.clone(), error("toon.wgsl"))].into());
        let (shown, wait) = problems.settled(Instant::now());
        assert!(shown.is_empty(), "a half-written save must not flash");
        assert!(wait.is_some_and(|w| w <= SETTLE));
        let (shown, wait) = problems.settled(Instant::now() + SETTLE);
        assert_eq!((shown.len(), wait), (1, None), "a lasting error shows");
        // The rest of the save fixes it: nothing is held or shown.
        problems.set_renderer(BTreeMap::new());
        assert_eq!(problems.settled(Instant::now()).0.len(), 0);
        assert!(problems.broken_since.is_empty());
        // A source already broken shows its new errors at once.
        problems.set(Source::Scene, error("scene.ron"));
        let later = Instant::now() + SETTLE;
        problems.set(Source::Scene, error("scene.ron"));
        assert_eq!(problems.settled(later).0.len(), 1);
    }
}
