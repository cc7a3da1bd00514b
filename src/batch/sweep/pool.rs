//! The runs of a sweep, on a pool of workers: each row appended to the
//! rows file as it finishes and told to the caller's progress.

use super::setup::Setup;
use super::stop;
use super::summary::slow_line;
use crate::batch::BatchError;
use crate::batch::journal::Journal;
use crate::batch::progress::{Collided, Progress};
use crate::batch::stats::RunRow;
use crate::planning::PlannerId;
use rayon::prelude::*;
use std::collections::HashSet;
use std::fmt::Write as _;
use std::sync::Mutex;

/// One run to do: the layout's index and seed, and the planner by its
/// place in the sweep's planners (a custom one is not `Copy`).
pub(super) type Work = (usize, u64, usize);

/// The runs of `layouts` still to do: every planner on every layout, but
/// those `done` (the rows file's) holds.
pub(super) fn work(setup: &Setup<'_>, layouts: &[(usize, u64)], done: &[RunRow]) -> Vec<Work> {
    let done: HashSet<(usize, &PlannerId)> = done.iter().map(|r| (r.layout, &r.planner)).collect();
    layouts
        .iter()
        .flat_map(|&(i, seed)| (0..setup.planners.len()).map(move |p| (i, seed, p)))
        .filter(|&(i, _, p)| !done.contains(&(i, &setup.ids[p])))
        .collect()
}

/// Runs `work` on `pool`, each row appended to `journal` if any and told
/// to `progress`: the rows of the runs that ran, and the first row that
/// could not be written. Once stopped or a write has failed, no new run
/// starts; those in flight finish.
pub(super) fn run(
    setup: &Setup<'_>,
    pool: &rayon::ThreadPool,
    work: Vec<Work>,
    journal: Option<&Journal>,
    progress: &dyn Progress,
) -> (Vec<RunRow>, Option<BatchError>) {
    let args = setup.args;
    let failed_write: Mutex<Option<BatchError>> = Mutex::new(None);
    let rows = pool.install(|| {
        work.into_par_iter()
            .filter_map(|(i, seed, planner)| {
                if stop::stopped(args) || failed_write.lock().is_ok_and(|e| e.is_some()) {
                    return None;
                }
                let recording = args
                    .record_dir
                    .as_ref()
                    .map(|dir| setup.recording_of(dir, i, &setup.ids[planner]));
                let row = setup.run_layout(
                    &setup.planners[planner],
                    (i, seed),
                    recording.as_deref(),
                    progress,
                );
                if let Some(journal) = journal
                    && let Err(e) = journal.append(&row)
                {
                    let mut first = failed_write.lock().unwrap_or_else(|e| e.into_inner());
                    first.get_or_insert(e);
                    return None;
                }
                tell(setup, &row, progress);
                Some(row)
            })
            .collect()
    });
    let failed_write = failed_write.into_inner().unwrap_or_else(|e| e.into_inner());
    (rows, failed_write)
}

/// Tells `progress` of a finished run: its outcome, whether it was slow
/// and, when it touched an obstacle, all it takes to run it again.
fn tell(setup: &Setup<'_>, row: &RunRow, progress: &dyn Progress) {
    let args = setup.args;
    let mut verdict = row.outcome.to_string();
    if row.is_slow() {
        let _ = write!(verdict, ", slow: {}", slow_line(row));
    }
    if row.collisions > 0 {
        let _ = write!(verdict, ", {} COLLISIONS", row.collisions);
        progress.collided(&Collided {
            layout: row.layout,
            planner: &row.planner,
            collisions: row.collisions,
            scene: &args.scene,
            seed: row.layout_seed,
            obstacles: args.obstacles,
            shape: &args.shape,
            drawn: &row.vary,
        });
    }
    progress.finished(&format!("layout {} {}", row.layout, row.planner), &verdict);
}
