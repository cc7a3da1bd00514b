//! `check --record` and `--record-failures`: the folder made up front,
//! one recording path per scene, and a failed scene run again to record
//! it.

use super::run::{Shared, check_one};
use super::{Record, SceneOutcome, Verdict};
use crate::batch::{BatchError, Setting};
use crate::planning::PlannerChoice;
use crate::scene::{LoadedScene, SceneError};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Makes the folder `record` names, if any, before any run.
pub(super) fn create_folder(record: &Record) -> Result<(), BatchError> {
    match record {
        Record::Into(Some(dir)) => crate::batch::create_folder(Setting::RecordDir, dir),
        Record::Failures(dir) => crate::batch::create_folder(Setting::RecordFailures, dir),
        _ => Ok(()),
    }
}

/// Whether a scene's run is one `--record-failures` keeps: it did not
/// place the body, collided, or broke an expectation.
pub(super) fn failed(outcome: &SceneOutcome) -> bool {
    outcome.verdict == Verdict::Fail
        || outcome
            .report
            .as_ref()
            .is_some_and(|r| !r.reached || r.collisions > 0)
}

/// Runs the scene of `first` again, recording into `path`. Runs are
/// deterministic, so this is the same run; a difference is reported as
/// the bug it is.
pub(super) fn record_again(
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

/// One recording path per scene (none for unreadable scenes or when not
/// recording). Scenes sharing a name (a copied file) get `-2`, `-3`, ...
/// after the first, so that no two runs write the same file.
pub(super) fn recording_paths(
    loaded: &[Result<LoadedScene, SceneError>],
    record: &Record,
    planner: Option<&PlannerChoice>,
) -> Vec<Option<PathBuf>> {
    let (dir, planner_suffix) = match record {
        Record::Off => return vec![None; loaded.len()],
        Record::Into(dir) => (dir.clone(), false),
        Record::Failures(dir) => (Some(dir.clone()), true),
    };
    let mut seen: HashMap<&str, usize> = HashMap::new();
    loaded
        .iter()
        .map(|l| {
            let scene = &l.as_ref().ok()?.scene;
            let name = scene.name.as_str();
            let n = seen.entry(name).or_insert(0);
            *n += 1;
            let mut stem = if *n == 1 {
                name.to_string()
            } else {
                format!("{name}-{n}")
            };
            if planner_suffix {
                let name = planner.map_or(scene.planner.algorithm.name(), |p| p.name());
                stem = format!("{stem}-{name}");
            }
            Some(match &dir {
                Some(dir) => dir.join(format!("{stem}.rrd")),
                None => crate::record::default_path(&stem),
            })
        })
        .collect()
}
