//! How a batch tells its caller how far it has got. The library only
//! reports; what the user sees (a bar on a terminal, a line per run in a
//! log) is the command layer's business (`cli::progress`).

use super::generate::Shape;
use super::vary::Values;
use crate::planning::PlannerId;
use std::fmt;
use std::path::Path;

/// Told about a batch as it runs, from its worker threads.
pub trait Progress: Sync {
    /// The batch `label` (the command) has `total` items.
    fn start(&self, label: &'static str, total: u64);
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
    /// The batch is over.
    fn finish(&self);
}

/// Reports nothing: for callers that do not watch the batch.
#[derive(Debug, Default, Clone, Copy)]
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _label: &'static str, _total: u64) {}
    fn finished(&self, _what: &str, _verdict: &str) {}
    fn note(&self, _line: &str) {}
    fn finish(&self) {}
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
    pub shape: &'a Shape,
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
