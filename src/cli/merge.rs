//! The flags of `armtwin merge`; the merge itself is
//! [`armtwin::batch::merge`]'s.

use super::sweep::{OutputArgs, emit};
use armtwin::batch::BatchError;
use armtwin::batch::merge;
use armtwin::batch::ompl::Provenance;
use std::path::PathBuf;

/// The flags of `armtwin merge`.
#[derive(clap::Args, Debug, Clone)]
pub struct MergeArgs {
    /// Shard results (`armtwin sweep --shard K/N --out FILE.json`, or its
    /// `--json` output), or the rows files of shards (`FILE.rows.jsonl`);
    /// status files (`FILE.status.json`) are skipped with a note.
    #[arg(value_name = "SHARD.json", required = true)]
    pub shards: Vec<PathBuf>,
    /// Merge the shards given even when some of the set are missing, or a
    /// rows file holds only some of its shard's runs (they are named, on
    /// stderr and in the result's `missing_shards` and `missing_runs`).
    #[arg(long)]
    pub allow_partial: bool,
    /// Where the merged result goes.
    #[command(flatten)]
    pub output: OutputArgs,
}

/// `armtwin merge`: reads, checks and merges the shards, writes the
/// outputs; returns the exit code (as `sweep`'s).
pub fn main(args: &MergeArgs) -> Result<u8, super::CommandError> {
    args.output.check()?;
    let files = args
        .shards
        .iter()
        .map(|p| merge::read_file(p).map(|f| (p.clone(), f)))
        .collect::<Result<Vec<_>, BatchError>>()?;
    let merge::Selected { parts, skipped } = merge::select(files);
    for (path, why) in &skipped {
        eprintln!("merge: skipped {}: {why}", path.display());
    }
    let merged = merge::merge_selected(parts, args.allow_partial)?;
    if !merged.missing_shards.is_empty() {
        let names: Vec<String> = merged
            .missing_shards
            .iter()
            .map(|s| s.to_string())
            .collect();
        eprintln!(
            "merge: partial: without shard {} ({} runs merged of the sweep's {})",
            names.join(", "),
            merged.rows.len(),
            merged.sweep.layouts * merged.sweep.planners.len()
        );
    }
    if !merged.missing_runs.is_empty() {
        eprintln!(
            "merge: partial: {} runs of unfinished shards missing: {}",
            merged.missing_runs.len(),
            missing_runs(&merged.missing_runs)
        );
    }
    // Shards do not carry where and when they ran, so the log says where
    // and when they were merged.
    emit(&merged, &args.output, &Provenance::here_and_now())?;
    Ok(super::sweep::exit_code(&merged))
}

/// The missing runs by layout (`layout 3: astar, mpaa; layout 7: mpaa`),
/// the first 50 layouts of them (all are in the result's `missing_runs`).
fn missing_runs(runs: &[armtwin::batch::sweep::RunKey]) -> String {
    const SHOWN: usize = 50;
    let mut by_layout: Vec<(usize, Vec<String>)> = Vec::new();
    for run in runs {
        match by_layout.last_mut() {
            Some((layout, planners)) if *layout == run.layout => {
                planners.push(run.planner.to_string());
            }
            _ => by_layout.push((run.layout, vec![run.planner.to_string()])),
        }
    }
    let mut text: Vec<String> = by_layout
        .iter()
        .take(SHOWN)
        .map(|(layout, planners)| format!("layout {layout}: {}", planners.join(", ")))
        .collect();
    if by_layout.len() > SHOWN {
        text.push(format!(
            "and {} more layouts (all in the result's missing_runs)",
            by_layout.len() - SHOWN
        ));
    }
    text.join("; ")
}
