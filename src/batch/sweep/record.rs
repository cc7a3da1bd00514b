//! A sweep's recordings: every run's (`record_dir`) as it runs, or only
//! the failures' (`record_failures`), each run again with a recorder once
//! the sweep has run.

use super::setup::Setup;
use super::{SweepOptions, stop};
use crate::batch::progress::Progress;
use crate::batch::stats::RunRow;
use crate::batch::{BatchError, Setting};
use crate::planning::PlannerId;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Makes the folders the sweep records into, before any run, so that one
/// that cannot be made is one error naming its flag.
pub(super) fn create_folders(args: &SweepOptions) -> Result<(), BatchError> {
    for (setting, dir) in [
        (Setting::RecordDir, &args.record_dir),
        (Setting::RecordFailures, &args.record_failures),
    ] {
        if let Some(dir) = dir {
            crate::batch::create_folder(setting, dir)?;
        }
    }
    Ok(())
}

impl Setup<'_> {
    /// Where the run of layout `i` with `planner` is recorded in `dir`.
    pub(super) fn recording_of(&self, dir: &Path, i: usize, planner: &PlannerId) -> PathBuf {
        dir.join(format!(
            "{}-{i}-{}.rrd",
            self.loaded.scene.name,
            planner.name()
        ))
    }
}

/// Records into `dir` the runs of `rows` that did not place the body or
/// collided, on `pool`. Only the failures pay for a recording: each runs
/// again with one, and a run that differs from its row is reported as the
/// determinism bug it is.
pub(super) fn failures(
    setup: &Setup<'_>,
    pool: &rayon::ThreadPool,
    dir: &Path,
    rows: &[RunRow],
    progress: &dyn Progress,
) {
    let failed: Vec<_> = rows
        .iter()
        .filter(|r| r.error.is_none() && (!r.reached || r.collisions > 0))
        .collect();
    pool.install(|| {
        failed.into_par_iter().for_each(|row| {
            if stop::stopped(setup.args) {
                return;
            }
            let path = setup.recording_of(dir, row.layout, &row.planner);
            let Some(planner) = setup.planners.iter().find(|p| p.id() == row.planner) else {
                return;
            };
            let again = setup.run_layout(planner, (row.layout, row.layout_seed), Some(&path), progress);
            if let Some(e) = &again.error {
                progress.note(&format!("sweep: layout {} ({}): {e}", row.layout, row.planner));
            } else if (&again.outcome, again.steps, again.expansions)
                != (&row.outcome, row.steps, row.expansions)
            {
                progress.note(&format!(
                    "sweep: layout {} ({}): the recorded run differs from the first ({} in {} steps, was {} in {}): a determinism bug, please report it",
                    row.layout, row.planner, again.outcome, again.steps, row.outcome, row.steps
                ));
            } else {
                progress.note(&format!(
                    "sweep: layout {} ({}) {}: recorded {}",
                    row.layout,
                    row.planner,
                    row.outcome,
                    path.display()
                ));
            }
        })
    });
}
