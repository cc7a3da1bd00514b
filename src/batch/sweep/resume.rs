//! A sweep's rows file: opened (or resumed) before any run, so that every
//! finished run is on disk and a stopped sweep carries on where it was.

use super::SweepSpec;
use super::setup::Setup;
use crate::batch::BatchError;
use crate::batch::journal::{self, Header, Journal, Opened};
use crate::batch::progress::Progress;
use crate::batch::shard::Shard;
use crate::batch::stats::RunRow;
use crate::planning::PlannerId;
use std::path::Path;

/// The rows file of the sweep (`None` without `--rows`) and the rows it
/// already holds of `runs` (empty unless resuming), telling `progress`
/// when it carries on from them.
pub(super) fn open(
    setup: &Setup<'_>,
    shard: Shard,
    spec: &SweepSpec,
    runs: usize,
    progress: &dyn Progress,
) -> Result<(Option<Journal>, Vec<RunRow>), BatchError> {
    let args = setup.args;
    let Some(path) = &args.rows else {
        return Ok((None, Vec::new()));
    };
    let header = Header {
        armtwin_rows: journal::FORMAT,
        sweep: spec.clone(),
        shard: (!shard.is_whole()).then_some(shard),
        runs,
        build: crate::build::identity(),
    };
    let owns = |layout: usize, planner: &PlannerId| {
        layout < args.layouts && shard.owns(layout) && setup.ids.contains(planner)
    };
    let opened = Journal::open(path, &header, args.resume, owns)?;
    if !opened.done.is_empty() || opened.dropped_partial {
        progress.note(&resuming(path, &opened, runs));
    }
    Ok((Some(opened.journal), opened.done))
}

/// The line a resumed sweep begins with: how many of `runs` the rows file
/// at `path` holds, and how many are left.
fn resuming(path: &Path, opened: &Opened, runs: usize) -> String {
    format!(
        "sweep: resuming from {}: {} of {runs} runs done{}, {} to go",
        path.display(),
        opened.done.len(),
        if opened.dropped_partial {
            " (a half-written last row dropped: its run is done again)"
        } else {
            ""
        },
        runs - opened.done.len()
    )
}
