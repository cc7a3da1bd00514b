//! The flags of `armtwin merge`; the merge itself is
//! [`armtwin::batch::merge`]'s.

use super::sweep::{OutputArgs, emit};
use armtwin::batch::merge;
use armtwin::batch::ompl::Provenance;
use armtwin::error::Error;
use std::path::PathBuf;

/// The flags of `armtwin merge`.
#[derive(clap::Args, Debug, Clone)]
pub struct MergeArgs {
    /// Shard results (`armtwin sweep --shard K/N --out FILE.json`, or its
    /// `--json` output).
    #[arg(value_name = "SHARD.json", required = true)]
    pub shards: Vec<PathBuf>,
    /// Merge the shards given even when some of the set are missing (they
    /// are named, on stderr and in the result's `missing_shards`).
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
    let parts = args
        .shards
        .iter()
        .map(|p| merge::read(p).map(|r| (p.clone(), r)))
        .collect::<Result<Vec<_>, Error>>()?;
    let merged = merge::merge(parts, args.allow_partial)?;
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
    // Shards do not carry where and when they ran, so the log says where
    // and when they were merged.
    emit(&merged, &args.output, &Provenance::here_and_now())?;
    Ok(super::sweep::exit_code(&merged))
}
