//! The flags of `armtwin sweep` and where its results (and `merge`'s) go;
//! the sweep itself is [`crate::batch::sweep`]'s.

use super::generate::ShapeArgs;
use super::progress::Terminal;
use crate::batch::ompl::{self, Provenance};
use crate::batch::shard::{self, Shard};
use crate::batch::sweep::{self, SweepOptions, SweepResult};
use crate::batch::{csv, parse_count, plot};
use crate::error::Error;
use crate::export::{check_writable, write_atomically, write_result};
use crate::scene::{PlannerKind, SensorModel};
use std::path::PathBuf;

/// Where the results of a sweep (or a merge) go.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct OutputArgs {
    /// Print the result (statistics and per-run rows) as JSON instead of
    /// the table.
    #[arg(long)]
    pub json: bool,
    /// Also write the JSON result to FILE (what `merge` reads).
    #[arg(long, value_name = "FILE.json")]
    pub out: Option<PathBuf>,
    /// Also write one CSV row per (layout, planner) to FILE.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Also draw the distributions per planner into a PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Also write the runs as an OMPL benchmark log, for
    /// `ompl_benchmark_statistics` and Planner Arena.
    #[arg(long, value_name = "FILE.log")]
    pub ompl_log: Option<PathBuf>,
}

impl OutputArgs {
    /// Checks that every output file can be written, before the work
    /// (README, "Exit codes"): a mistyped path costs one line, not a sweep.
    pub fn check(&self) -> Result<(), Error> {
        for (flag, path) in [
            ("--out", &self.out),
            ("--csv", &self.csv),
            ("--plot", &self.plot),
            ("--ompl-log", &self.ompl_log),
        ] {
            if let Some(path) = path {
                check_writable(flag, path)?;
            }
        }
        Ok(())
    }
}

/// The flags of `armtwin sweep`.
#[derive(clap::Args, Debug, Clone)]
pub struct SweepArgs {
    /// The scene (its obstacles are replaced by each generated layout).
    pub scene: PathBuf,
    /// How many layouts.
    #[arg(long, value_name = "N")]
    pub layouts: usize,
    /// Layout i uses seed S + i.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Planners to compare, repeated or comma-separated (default: the
    /// scene's).
    #[arg(long = "planner", value_name = "P", value_enum, value_delimiter = ',')]
    pub planners: Vec<PlannerKind>,
    /// The sensor model (default: the scene's).
    #[arg(long, value_enum)]
    pub sensor: Option<SensorModel>,
    /// Boxes per layout.
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub obstacles: usize,
    /// Sizes and clearance of the boxes.
    #[command(flatten)]
    pub shape: ShapeArgs,
    /// Runs in parallel (default: one per core).
    #[arg(long, value_name = "N", value_parser = parse_count)]
    pub jobs: Option<usize>,
    /// Run only shard K of N (K from 1); default from JOB_COMPLETION_INDEX
    /// or SLURM_ARRAY_TASK_ID, else the whole sweep.
    #[arg(long, value_name = "K/N", value_parser = shard::parse_shard)]
    pub shard: Option<Shard>,
    /// The shard count when the index comes from the environment.
    #[arg(long, value_name = "N", value_parser = parse_count)]
    pub shards: Option<usize>,
    /// Record every run into DIR/<scene>-<layout>-<planner>.rrd (default:
    /// record nothing).
    #[arg(long, value_name = "DIR")]
    pub record_dir: Option<PathBuf>,
    /// Record only the runs that did not place the body or collided, into
    /// DIR/<scene>-<layout>-<planner>.rrd (each is run again with a
    /// recorder: runs are deterministic, so it is the same run).
    #[arg(long, value_name = "DIR", conflicts_with = "record_dir")]
    pub record_failures: Option<PathBuf>,
    /// Draw a numeric scene field per layout from the layout's seed, e.g.
    /// sensor.dropout=0..0.5 (repeatable; MIN..MAX inclusive, MIN = MAX
    /// a constant); each row carries the values drawn.
    #[arg(long = "vary", value_name = "FIELD=MIN..MAX")]
    pub vary: Vec<String>,
    /// Where the results go.
    #[command(flatten)]
    pub output: OutputArgs,
}

impl SweepArgs {
    /// The library's options for these flags.
    pub fn options(&self) -> SweepOptions {
        SweepOptions {
            scene: self.scene.clone(),
            layouts: self.layouts,
            seed: self.seed,
            planners: self.planners.clone(),
            sensor: self.sensor,
            obstacles: self.obstacles,
            shape: (&self.shape).into(),
            jobs: self.jobs,
            record_dir: self.record_dir.clone(),
            record_failures: self.record_failures.clone(),
            vary: self.vary.clone(),
            trace: super::trace(),
        }
    }
}

/// `armtwin sweep`: runs the shard, writes the outputs; returns the exit
/// code.
pub fn main(args: &SweepArgs) -> Result<u8, Error> {
    let (shard, source) = shard::resolve(args.shard, args.shards, |v| std::env::var(v).ok())?;
    if !shard.is_whole() {
        eprintln!("sweep: shard {shard} (from {source})");
    }
    args.output.check()?;
    let provenance = Provenance::here_and_now();
    let result = sweep::sweep(&args.options(), shard, &Terminal::default())?;
    emit(&result, &args.output, &provenance)?;
    Ok(exit_code(&result))
}

/// The exit code of a sweep (or a merge of one) that ran: 1 if any run
/// collided with an obstacle, else 0 (README, "Exit codes").
pub fn exit_code(result: &SweepResult) -> u8 {
    u8::from(result.rows.iter().any(|r| r.collisions > 0))
}

/// Writes `result` where `output` says, and the table or JSON to stdout;
/// `provenance` is where and when the OMPL log says the experiment ran.
pub fn emit(
    result: &SweepResult,
    output: &OutputArgs,
    provenance: &Provenance,
) -> Result<(), Error> {
    // Serialising our own plain structs cannot fail.
    let json = serde_json::to_string_pretty(result).expect("result serialises");
    if let Some(path) = &output.out {
        write_result(path, format!("{json}\n"))?;
        eprintln!("result: {}", path.display());
    }
    if let Some(path) = &output.csv {
        write_result(path, csv::rows(&result.rows))?;
        eprintln!("csv: {}", path.display());
    }
    if let Some(path) = &output.plot {
        plot::distributions(result, path)?;
        eprintln!("plot: {}", path.display());
    }
    // After the others, so that a log path that cannot be written (bad
    // input, exit 2) does not cost a long sweep's other results.
    if let Some(path) = &output.ompl_log {
        write_atomically(path, ompl::benchmark_log(result, provenance))?;
        eprintln!("ompl log: {}", path.display());
    }
    if output.json {
        println!("{json}");
    } else {
        print!("{result}");
    }
    Ok(())
}
