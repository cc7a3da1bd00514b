//! What `armtwin check --baseline` found: per scene, the numbers that
//! moved beyond their tolerance, and over the run, the counts. The check's
//! summary holds these; [`super::baseline`] makes them.

use serde::Serialize;
use std::fmt;
use std::path::PathBuf;

/// One number that moved beyond its tolerance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Change {
    /// The field, as the baseline file spells it.
    pub field: &'static str,
    /// Its value in the baseline (`none`: the baseline has none).
    pub was: String,
    /// Its value now (`none`: this run has none).
    pub now: String,
    /// The tolerance it moved beyond (`None` for the outcome, which has
    /// none).
    pub tolerance: Option<String>,
}

impl fmt::Display for Change {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: was {}, now {}", self.field, self.was, self.now)?;
        if let Some(t) = &self.tolerance {
            write!(f, " (tolerance {t})")?;
        }
        Ok(())
    }
}

/// How one scene of the run compares with the baseline.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct SceneComparison {
    /// The scene is not in the baseline: reported, not failed.
    pub new: bool,
    /// What got worse: each fails the scene.
    pub regressions: Vec<Change>,
    /// What got better: reported only.
    pub improvements: Vec<Change>,
}

/// A scene the baseline has and this run does not.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NotRun {
    /// Its key in the baseline.
    pub name: String,
    /// Its file, as the baseline says.
    pub file: String,
}

/// The whole run against the baseline (the per-scene part is in each
/// [`SceneOutcome::baseline`](super::check::SceneOutcome::baseline)).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BaselineSummary {
    /// The baseline file.
    pub file: PathBuf,
    /// Scenes with a regression.
    pub regressed: usize,
    /// Scenes with an improvement.
    pub improved: usize,
    /// Scenes not in the baseline.
    pub new: usize,
    /// Scenes in the baseline that this run did not have: reported, not
    /// failed (a run of a subset of the scenes is legitimate).
    pub not_run: Vec<NotRun>,
}
