//! How a sweep stops early: asked to (`SweepOptions::stop`), or because a
//! row could not be written. Either way the rows on disk are kept and the
//! sweep's outputs are not written.

use super::SweepOptions;
use crate::batch::BatchError;
use crate::batch::journal::Journal;
use std::sync::atomic::Ordering;

/// Whether the caller has asked the sweep to stop taking new runs.
pub(super) fn stopped(args: &SweepOptions) -> bool {
    args.stop
        .as_ref()
        .is_some_and(|s| s.load(Ordering::Relaxed))
}

/// Whether the sweep ran to its end: `done` of its `runs` are done and no
/// row failed to be written (else the first `failed_write`). A sweep that
/// did not leaves its rows file marked `interrupted`.
pub(super) fn ended(
    journal: Option<&Journal>,
    failed_write: Option<BatchError>,
    done: usize,
    runs: usize,
) -> Result<(), BatchError> {
    if let Some(e) = failed_write {
        if let Some(journal) = journal {
            journal.close("interrupted");
        }
        return Err(e);
    }
    if done < runs {
        if let Some(journal) = journal {
            journal.close("interrupted");
        }
        return Err(BatchError::Interrupted {
            done,
            total: runs,
            rows: journal.map(|j| j.path().to_path_buf()),
        });
    }
    Ok(())
}
