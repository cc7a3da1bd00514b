//! Headless batch runs: regression suites for CI (`armtwin check`) and
//! bulk trials of obstacle layouts (`armtwin gen`, `sweep`, `merge`).
//!
//! Every command here is a thin layer over the single-run library
//! ([`crate::twin`]): a run is deterministic, so a batch is just many runs
//! in parallel plus bookkeeping. Each command's flags and what it prints
//! are the command layer's (the binary's `src/cli/`); `docs/design.md` shows where
//! this fits. The pieces:
//!
//! | module | what |
//! |---|---|
//! | [`check`] | every scene against its `[expect]` table, summary table, exit code |
//! | [`junit`] | the JUnit XML that CI systems display |
//! | [`baseline`] | check's numbers saved, and a later run compared with them |
//! | [`generate`] | seeded random obstacle layouts that keep clear of the base, A and B |
//! | [`shard`] | which share of a sweep this process runs (flag or batch-system variables) |
//! | [`sweep`] | one scene against many generated layouts, per planner |
//! | [`journal`] | a sweep's rows file: each run on disk as it finishes, for `--resume` |
//! | [`stats`] | success rates and percentiles, recomputed from per-run rows |
//! | [`merge`] | shard results back into one sweep |
//! | [`csv`] | one CSV row per run |
//! | [`plot`] | a PNG of the distributions |
//! | [`ompl`] | the sweep as an OMPL benchmark log (Planner Arena) |
//! | [`vary`] | `sweep --vary`: scene fields drawn per layout, by their dotted path |
//! | [`progress`] | what a batch tells its caller as it runs (the command layer shows it) |

pub mod baseline;
pub(crate) mod bins;
pub mod check;
pub(crate) mod comparison;
pub mod csv;
mod error;
pub mod generate;
pub mod journal;
pub mod junit;
pub mod merge;
pub mod ompl;
pub mod plot;
pub mod progress;
pub(crate) mod result;
pub(crate) mod round_trip;
pub mod shard;
pub mod stats;
pub mod sweep;
pub mod vary;

pub use error::{BatchError, Crowded, Refusal, Remedies, Setting};
use std::path::Path;

/// A local rayon pool of `jobs` threads (default: one per core). Local, not
/// the global pool, so a library user's own rayon configuration is left
/// alone and `--jobs` means exactly what it says.
pub(crate) fn thread_pool(jobs: Option<usize>) -> Result<rayon::ThreadPool, BatchError> {
    let jobs = jobs.unwrap_or_else(default_jobs);
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("armtwin-batch-{i}"))
        .build()
        .map_err(|source| BatchError::Workers { jobs, source })
}

/// One job per core, as the OS reports them (1 if it cannot say).
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// A plain text table for a terminal: no borders, two spaces between
/// columns, the columns in `right` aligned right and the others left, and
/// no trailing blanks (so a long last cell pushes nothing after it).
pub(crate) fn text_table<R: AsRef<[String]>>(
    header: &[&str],
    rows: &[R],
    right: std::ops::Range<usize>,
) -> String {
    use comfy_table::{CellAlignment, Table, presets::NOTHING};
    let mut table = Table::new();
    table.load_preset(NOTHING).force_no_tty().set_header(header);
    for row in rows {
        table.add_row(row.as_ref());
    }
    let last = header.len().saturating_sub(1);
    for (i, column) in table.column_iter_mut().enumerate() {
        column.set_padding((0, if i == last { 0 } else { 2 }));
        if right.contains(&i) {
            column.set_cell_alignment(CellAlignment::Right);
        }
    }
    let mut text = table.trim_fmt();
    text.push('\n');
    text
}

/// Seconds to a short human string (`0.84 s`, `2 m 05 s`).
pub(crate) fn human_duration(seconds: f64) -> String {
    if seconds < 120.0 {
        format!("{seconds:.2} s")
    } else {
        let s = seconds.round() as u64;
        format!("{} m {:02} s", s / 60, s % 60)
    }
}

/// Makes the folder `dir` that a batch records into, before any run: one
/// that cannot be made is one error naming `setting`, not a failure of
/// every run.
pub(crate) fn create_folder(setting: Setting, dir: &Path) -> Result<(), BatchError> {
    std::fs::create_dir_all(dir).map_err(|e| {
        BatchError::setting(
            setting,
            format!("{}: cannot create the folder: {e}", dir.display()),
        )
    })
}
