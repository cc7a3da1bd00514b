//! `armtwin check`: every scene against its `[expect]` table, in parallel,
//! with a summary table, JUnit XML and one exit code for CI.
//!
//! Verdicts and exit codes: a scene *passes* when its run meets every
//! expectation (and reaches B, unless `expect.reached = false`); it
//! *fails* (exit 1) otherwise; it is *bad input* (exit 2) when it cannot be
//! run at all (unreadable or invalid file, a point out of reach). Bad input
//! does not stop the batch: a user checking a folder wants the whole table,
//! so every scene runs, a bad one is a row and a JUnit `<error>` named after
//! its file, and the exit code is 2 if any scene was bad input, else 1 if
//! any failed, else 0. A scene that exists to show an error says so with
//! `expect.error = "FIELD"`: it passes when the run is rejected as bad input
//! naming that field (or a field inside it) and fails otherwise.
//!
//! [`check_with`] is its steps in order, a module each: the files named
//! (`collect`), the recordings' folder and paths (`recording`), each scene
//! run (`run`; a failure run again to record it) and judged (`judge`), and,
//! once it has run, the summary table (`table`) and the JUnit suite
//! ([`junit`](super::junit)).

mod collect;
mod judge;
mod recording;
mod run;
mod table;

#[doc(inline)]
pub use collect::collect_scenes;

use super::comparison::{BaselineSummary, SceneComparison};
use super::progress::Progress;
use super::thread_pool;
use crate::batch::BatchError;
use crate::planning::{FreeSpaceTables, PlannerChoice};
use crate::report::RunReport;
use crate::scene::{self, LoadedScene, SceneError};
use rayon::prelude::*;
use run::Shared;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Where `check` looks when given no paths.
pub const DEFAULT_SCENES_DIR: &str = "scenes";

/// How a scene did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every expectation met.
    Pass,
    /// An expectation failed (exit code 1).
    Fail,
    /// The scene could not be run (exit code 2).
    BadInput,
}

impl Verdict {
    /// The word in the table.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "FAIL",
            Verdict::BadInput => "BAD INPUT",
        }
    }
}

/// One scene's result.
#[derive(Debug, Clone, Serialize)]
pub struct SceneOutcome {
    /// The scene file.
    pub file: PathBuf,
    /// The scene's name (the file stem when the file cannot be read).
    pub name: String,
    /// How it did.
    pub verdict: Verdict,
    /// Why it failed: one line per failed expectation, or the input error.
    pub reasons: Vec<String>,
    /// Something worth knowing about a pass (an expected rejection).
    pub note: Option<String>,
    /// The run, when there was one.
    pub report: Option<RunReport>,
    /// The recording written, when there was one.
    pub recording: Option<PathBuf>,
    /// Wall time spent on this scene.
    pub wall_time_s: f64,
    /// How it compares with the baseline (`check --baseline`); absent
    /// without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline: Option<SceneComparison>,
}

impl SceneOutcome {
    /// Why it failed: the failed expectations (or the input error), then
    /// the regressions against the baseline.
    pub fn all_reasons(&self) -> Vec<String> {
        let regressions = self.baseline.iter().flat_map(|b| &b.regressions);
        self.reasons
            .iter()
            .cloned()
            .chain(regressions.map(|c| format!("baseline: {c}")))
            .collect()
    }
}

/// The whole batch.
#[derive(Debug, Clone, Serialize)]
pub struct CheckSummary {
    /// Per scene, in the order the scenes were given.
    pub scenes: Vec<SceneOutcome>,
    /// Scenes that passed.
    pub passed: usize,
    /// Scenes that failed an expectation.
    pub failed: usize,
    /// Scenes that could not be run.
    pub bad_input: usize,
    /// Wall time of the batch.
    pub wall_time_s: f64,
    /// The comparison with the baseline (`check --baseline`); absent
    /// without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline: Option<BaselineSummary>,
}

impl CheckSummary {
    /// The summary of `scenes`, counted, which took `wall_time_s`.
    #[must_use]
    pub fn new(scenes: Vec<SceneOutcome>, wall_time_s: f64) -> Self {
        let mut summary = Self {
            passed: 0,
            failed: 0,
            bad_input: 0,
            scenes,
            wall_time_s,
            baseline: None,
        };
        summary.recount();
        summary
    }

    /// Counts the verdicts again (after a baseline failed some scenes).
    pub(crate) fn recount(&mut self) {
        let count = |v| self.scenes.iter().filter(|s| s.verdict == v).count();
        (self.passed, self.failed, self.bad_input) = (
            count(Verdict::Pass),
            count(Verdict::Fail),
            count(Verdict::BadInput),
        );
    }
}

/// Whether and where `check` records.
#[derive(Debug, Clone, PartialEq)]
pub enum Record {
    /// No recordings.
    Off,
    /// One per scene, in this folder (`None`: the default `runs/`).
    Into(Option<PathBuf>),
    /// Only the scenes that did not place the body, collided or failed,
    /// in this folder.
    Failures(PathBuf),
}

/// How [`check_with`] runs the scenes: [`CheckOptions::default`], changed
/// with the `with_` methods; new settings may be added without breaking
/// callers.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct CheckOptions {
    /// Scenes run in parallel (`None`: one per core).
    pub jobs: Option<usize>,
    /// Whether and where to record.
    pub record: Record,
    /// Give each run's event log to the check's [`Progress`], as it
    /// happens ([`Progress::event`]).
    pub trace: bool,
    /// Run every scene with this planner instead of its own
    /// `planner.algorithm` (a built-in one or the caller's
    /// [`CustomPlanner`](crate::planning::CustomPlanner)); `None`: each
    /// scene's. Failure recordings are then named after it.
    pub planner: Option<PlannerChoice>,
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self {
            jobs: None,
            record: Record::Off,
            trace: false,
            planner: None,
        }
    }
}

impl CheckOptions {
    with_setters! {
        /// Scenes run in parallel (`None`: one per core).
        with_jobs => jobs: Option<usize>;
        /// Whether and where to record.
        with_record => record: Record;
        /// Whether each run's event log goes to the check's [`Progress`].
        with_trace => trace: bool;
        /// Run every scene with this planner instead of its own (`None`: each scene's).
        with_planner => planner: Option<PlannerChoice>;
    }
}

/// Runs every scene of `files` against its expectations, `jobs` at a time,
/// telling `progress` of each scene as it finishes, and of each run's
/// events as they happen if `trace`. Each scene runs its
/// own planner: [`check_with`] runs them with another.
pub fn check(
    files: &[PathBuf],
    jobs: Option<usize>,
    record: &Record,
    trace: bool,
    progress: &dyn Progress,
) -> Result<CheckSummary, BatchError> {
    let options = CheckOptions {
        jobs,
        record: record.clone(),
        trace,
        planner: None,
    };
    check_with(files, &options, progress)
}

/// [`check`] as `options` say, with the planner they name if any.
pub fn check_with(
    files: &[PathBuf],
    options: &CheckOptions,
    progress: &dyn Progress,
) -> Result<CheckSummary, BatchError> {
    let CheckOptions {
        jobs,
        record,
        trace,
        planner,
    } = options;
    let (jobs, trace, planner) = (*jobs, *trace, planner.as_ref());
    let started = Instant::now();
    // Parsing is cheap and names the recordings, so it happens up front.
    let loaded: Vec<Result<LoadedScene, SceneError>> =
        files.iter().map(|f| scene::load(f)).collect();
    let recordings = recording::recording_paths(&loaded, record, planner);
    recording::create_folder(record)?;
    let pool = thread_pool(jobs)?;
    // Scenes with the same arm, table and goals share their tables.
    let tables = FreeSpaceTables::new();
    let how = Shared {
        trace,
        progress,
        tables: &tables,
        planner,
    };
    progress.start("check", files.len() as u64);
    let work: Vec<_> = files.iter().zip(loaded).zip(recordings).collect();
    let scenes: Vec<SceneOutcome> = pool.install(|| {
        work.into_par_iter()
            .map(|((file, loaded), recording)| {
                run::check_scene(file, &loaded, record, recording, &how)
            })
            .collect()
    });
    progress.finish();
    Ok(CheckSummary::new(scenes, started.elapsed().as_secs_f64()))
}
