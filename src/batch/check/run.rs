//! `check`'s runs: each scene run as far as it gets (run again to record
//! it when `--record-failures` keeps it), judged, and its verdict told to
//! the caller's progress.

use super::judge::{Attempt, judge};
use super::{Record, SceneOutcome, Verdict};
use crate::batch::BatchError;
use crate::batch::human_duration;
use crate::batch::progress::Progress;
use crate::planning::{FreeSpaceTables, PlannerChoice};
use crate::record::Recorder;
use crate::report::Event;
use crate::scene::{LoadedScene, SceneError};
use crate::twin::{self, RunOptions};
use crate::vision;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What every run of the batch shares: the trace, the free-space tables
/// and the planner, if one replaces each scene's.
pub(super) struct Shared<'a> {
    pub(super) trace: bool,
    /// Where the runs' events go when traced.
    pub(super) progress: &'a dyn Progress,
    pub(super) tables: &'a FreeSpaceTables,
    /// The planner instead of each scene's, if any.
    pub(super) planner: Option<&'a PlannerChoice>,
}

/// Checks the scene of `file` as `record` says: into `recording` if it
/// has one, or, for `--record-failures`, first without and then again
/// into it if the scene failed. Tells the batch's progress the verdict.
pub(super) fn check_scene(
    file: &Path,
    loaded: &Result<LoadedScene, SceneError>,
    record: &Record,
    recording: Option<PathBuf>,
    how: &Shared<'_>,
) -> SceneOutcome {
    let outcome = match (record, recording) {
        (Record::Failures(_), Some(path)) => {
            let first = check_one(file, loaded, None, how);
            if failed(&first) {
                record_again(file, loaded, first, path, how)
            } else {
                first
            }
        }
        (_, recording) => check_one(file, loaded, recording, how),
    };
    let mut verdict = outcome.verdict.word().to_string();
    if let Some(first) = outcome.reasons.first() {
        let _ = write!(verdict, " ({first})");
    }
    let _ = write!(verdict, " in {}", human_duration(outcome.wall_time_s));
    how.progress.finished(&outcome.name, &verdict);
    outcome
}

/// One scene's outcome, run into `recording` if given: bad input when it
/// could not be read, else judged against its expectations.
pub(super) fn check_one(
    file: &Path,
    loaded: &Result<LoadedScene, SceneError>,
    recording: Option<PathBuf>,
    how: &Shared<'_>,
) -> SceneOutcome {
    let started = Instant::now();
    let stem = file.file_stem().map_or_else(
        || file.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    let mut outcome = SceneOutcome {
        file: file.to_path_buf(),
        name: stem,
        verdict: Verdict::Pass,
        reasons: Vec::new(),
        note: None,
        report: None,
        recording: None,
        wall_time_s: 0.0,
        baseline: None,
    };
    match loaded {
        Err(e) => {
            outcome.verdict = Verdict::BadInput;
            outcome.reasons.push(e.to_string());
        }
        Ok(loaded) => {
            outcome.name = loaded.scene.name.clone();
            let attempt = attempt(loaded, recording, how);
            judge(&loaded.scene.expect, attempt, &mut outcome);
        }
    }
    outcome.wall_time_s = started.elapsed().as_secs_f64();
    outcome
}

/// Runs a loaded scene as far as it gets: refused, accepted when the
/// scene expects a rejection, or run (into `recording`, if given).
fn attempt(loaded: &LoadedScene, recording: Option<PathBuf>, how: &Shared<'_>) -> Attempt {
    let expect = &loaded.scene.expect;
    let mut options = RunOptions::from_scene(loaded).with_free_space(how.tables.clone());
    if let Some(planner) = how.planner {
        options.planner = planner.clone();
    }
    // The mission borrows the calibration, so it runs inside this match.
    match vision::calibrate(loaded) {
        Err(e) => Attempt::Refused(e.into()),
        Ok(calibration) => match twin::prepare(loaded, &calibration, &options) {
            Err(e) => Attempt::Refused(e.into()),
            Ok(_) if expect.error.is_some() => Attempt::Accepted,
            Ok(mission) => {
                let recorder = match &recording {
                    Some(path) => Recorder::to_file(path).map_err(BatchError::Recording),
                    None => Ok(Recorder::disabled()),
                };
                match recorder {
                    Err(e) => Attempt::Refused(e),
                    Ok(recorder) => {
                        let log = |event: &Event<'_>| {
                            if how.trace {
                                how.progress.event(event);
                            }
                        };
                        let mut report = mission.run_logged(recorder, &log);
                        report.recording = recording.as_ref().map(|p| p.display().to_string());
                        Attempt::Ran(Box::new(report), recording)
                    }
                }
            }
        },
    }
}

/// Whether a scene's run is one `--record-failures` keeps: it did not
/// place the body, collided, or broke an expectation.
fn failed(outcome: &SceneOutcome) -> bool {
    outcome.verdict == Verdict::Fail
        || outcome
            .report
            .as_ref()
            .is_some_and(|r| !r.reached || r.collisions > 0)
}

/// Runs the scene of `first` again, recording into `path`. Runs are
/// deterministic, so this is the same run; a difference is reported as
/// the bug it is.
fn record_again(
    file: &Path,
    loaded: &Result<LoadedScene, SceneError>,
    first: SceneOutcome,
    path: PathBuf,
    how: &Shared<'_>,
) -> SceneOutcome {
    let mut again = check_one(file, loaded, Some(path), how);
    let steps = |o: &SceneOutcome| o.report.as_ref().map(|r| (r.outcome, r.steps));
    if again.verdict != first.verdict || steps(&again) != steps(&first) {
        again.verdict = Verdict::Fail;
        again.reasons.push(format!(
            "the recorded run differs from the first ({:?} against {:?}): a determinism bug, please report it",
            steps(&again),
            steps(&first)
        ));
    }
    again.wall_time_s += first.wall_time_s;
    again
}
