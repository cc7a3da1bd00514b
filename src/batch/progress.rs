//! How a batch tells its caller how far it has got. The library only
//! reports; what the user sees (a bar on a terminal, a line per run in a
//! log) is the command layer's business (`cli::progress`).

use super::generate::LayoutFamily;
use super::vary::Values;
use crate::planning::PlannerId;
use crate::report::Event;
use std::fmt;
use std::path::Path;

/// Told about a batch as it runs, from its worker threads.
pub trait Progress: Sync {
    /// The batch `label` (the command) has `total` items.
    fn start(&self, label: &'static str, total: u64);
    /// The batch `label` has `total` items, `done` of which an earlier
    /// process finished (a resumed sweep), so that what is shown counts
    /// them as the status file does ([`Pace`]). By default
    /// [`start`](Progress::start) with the items left.
    fn start_from(&self, label: &'static str, done: u64, total: u64) {
        self.start(label, total.saturating_sub(done));
    }
    /// One item finished: `what` names it, `verdict` says how it went
    /// (one short line either way).
    fn finished(&self, what: &str, verdict: &str);
    /// A line worth reading while the batch goes on (a recording that
    /// went wrong).
    fn note(&self, line: &str);
    /// A sweep's run collided: what reproduces its layout. By default a
    /// [`note`](Progress::note) of its [`Display`](std::fmt::Display).
    fn collided(&self, run: &Collided<'_>) {
        self.note(&run.to_string());
    }
    /// An entry of a run's event log, as it happens (only when the batch
    /// was asked to trace its runs). By default nothing.
    fn event(&self, event: &Event<'_>) {
        let _ = event;
    }
    /// The batch is over.
    fn finish(&self);
}

/// Reports nothing: for callers that do not watch the batch.
#[derive(Debug, Default, Clone, Copy)]
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _label: &'static str, _total: u64) {}
    fn start_from(&self, _label: &'static str, _done: u64, _total: u64) {}
    fn finished(&self, _what: &str, _verdict: &str) {}
    fn note(&self, _line: &str) {}
    fn finish(&self) {}
}

/// How far a batch has got and how fast it goes: what the terminal shows
/// and what a sweep's status file says, computed in this one place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pace {
    /// Items finished, an earlier process's included.
    pub done: u64,
    /// Items in all.
    pub total: u64,
    /// Items per second this process has finished (0 before the first).
    pub per_second: f64,
    /// Seconds left at that rate (`None` before this process finished
    /// one: an earlier process's items say nothing of this one's speed).
    pub seconds_left: Option<f64>,
}

impl Pace {
    /// `now` items finished by this process in `elapsed_s` seconds, after
    /// `before` finished by earlier ones, of `total`.
    #[must_use]
    pub fn new(before: u64, now: u64, total: u64, elapsed_s: f64) -> Self {
        let per_second = if elapsed_s > 0.0 {
            now as f64 / elapsed_s
        } else {
            0.0
        };
        let done = before + now;
        Self {
            done,
            total,
            per_second,
            seconds_left: (per_second > 0.0)
                .then(|| total.saturating_sub(done) as f64 / per_second),
        }
    }
}

impl fmt::Display for Pace {
    /// `3.10/s, 1 m 25 s left` (without the time left before this process
    /// finished an item).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:.2}/s", self.per_second)?;
        if let Some(s) = self.seconds_left {
            write!(f, ", {} left", super::human_duration(s))?;
        }
        Ok(())
    }
}

/// A sweep's run that collided, and what reproduces its layout: the
/// scene, the layout's seed, its box count and shape, and the scene
/// fields drawn for it.
#[derive(Debug, Clone, Copy)]
pub struct Collided<'a> {
    /// The layout's number in the sweep.
    pub layout: usize,
    /// The planner of the run.
    pub planner: &'a PlannerId,
    /// How many collisions it counted.
    pub collisions: u64,
    /// The scene the sweep runs.
    pub scene: &'a Path,
    /// The layout's seed.
    pub seed: u64,
    /// Its static boxes.
    pub obstacles: usize,
    /// Their shape (and the moving boxes').
    pub shape: &'a LayoutFamily,
    /// The scene fields drawn for the layout.
    pub drawn: &'a Values,
}

impl Collided<'_> {
    /// `", with F = V, ... in the scene"` for the drawn fields, or nothing.
    #[must_use]
    pub fn drawn_text(&self) -> String {
        if self.drawn.is_empty() {
            return String::new();
        }
        let drawn: Vec<String> = self
            .drawn
            .iter()
            .map(|(f, v)| format!("{f} = {v}"))
            .collect();
        format!(", with {} in the scene", drawn.join(", "))
    }
}

impl fmt::Display for Collided<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "sweep: layout {} ({}) collided: scene {}, layout seed {}, {} boxes of {} m at clearance {} m{}",
            self.layout,
            self.planner,
            self.scene.display(),
            self.seed,
            self.obstacles,
            self.shape.size,
            self.shape.clearance,
            self.drawn_text()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resumed_batchs_pace_counts_earlier_items_but_not_their_time() {
        // 100 of 400 done before; this process did 50 in 10 s.
        let pace = Pace::new(100, 50, 400, 10.0);
        assert_eq!((pace.done, pace.total), (150, 400));
        assert!((pace.per_second - 5.0).abs() < 1e-12);
        assert_eq!(pace.seconds_left, Some(50.0));
        // Nothing finished yet by this process: no rate, no time left.
        let fresh = Pace::new(100, 0, 400, 3.0);
        assert_eq!(
            (fresh.done, fresh.per_second, fresh.seconds_left),
            (100, 0.0, None)
        );
    }
}
