//! The flags of `armtwin sweep` and where its results (and `merge`'s) go;
//! the sweep itself is [`armtwin::batch::sweep`]'s.

use super::CommandError;
use super::generate::ShapeArgs;
use super::interrupt::Interrupt;
use super::progress::Terminal;
use super::values::parse_count;
use super::values::{PlannerArg, SensorArg};
use armtwin::batch::BatchError;
use armtwin::batch::ompl::{self, Provenance};
use armtwin::batch::shard::Shard;
use armtwin::batch::sweep::{self, SweepOptions, SweepResult};
use armtwin::batch::{csv, journal, plot, vary};
use armtwin::export::{write_atomically, write_result_with};
use std::path::PathBuf;
use std::str::FromStr;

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
    pub fn check(&self) -> Result<(), CommandError> {
        for (flag, path) in [
            ("--out", &self.out),
            ("--csv", &self.csv),
            ("--plot", &self.plot),
            ("--ompl-log", &self.ompl_log),
        ] {
            if let Some(path) = path {
                super::writable(flag, path)?;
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
    pub planners: Vec<PlannerArg>,
    /// The sensor model (default: the scene's).
    #[arg(long, value_enum)]
    pub sensor: Option<SensorArg>,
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
    #[arg(long, value_name = "K/N", value_parser = Shard::from_str)]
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
    /// Append each finished run to FILE as it finishes (JSON Lines; by
    /// default beside the first of --out, --csv, --ompl-log and --plot:
    /// r.json -> r.rows.jsonl), so that a killed sweep keeps every run it
    /// finished.
    #[arg(long, value_name = "FILE.jsonl")]
    pub rows: Option<PathBuf>,
    /// Carry on from the runs the rows file holds (the same sweep only):
    /// run only those with no row yet. While the rows file does not exist
    /// yet it starts afresh, so a batch job can always pass it.
    #[arg(long)]
    pub resume: bool,
    /// Where the results go.
    #[command(flatten)]
    pub output: OutputArgs,
}

impl SweepArgs {
    /// The rows file: `--rows`, else beside the first output file.
    pub fn rows_file(&self) -> Option<PathBuf> {
        let o = &self.output;
        self.rows.clone().or_else(|| {
            [&o.out, &o.csv, &o.ompl_log, &o.plot]
                .into_iter()
                .flatten()
                .next()
                .map(|p| journal::default_path(p))
        })
    }

    /// The library's options for these flags (with the `--mesh` files
    /// read).
    pub fn options(&self) -> Result<SweepOptions, CommandError> {
        Ok(SweepOptions::new(self.scene.clone(), self.layouts)
            .with_seed(self.seed)
            .with_planners(self.planners.iter().map(|p| p.0.into()).collect())
            .with_sensor(self.sensor.map(|s| s.0))
            .with_obstacles(self.obstacles)
            .with_shape(self.shape.shape()?)
            .with_jobs(self.jobs)
            .with_record_dir(self.record_dir.clone())
            .with_record_failures(self.record_failures.clone())
            .with_vary(vary::parse(&self.vary)?)
            .with_trace(super::trace())
            .with_rows(self.rows_file())
            .with_resume(self.resume))
    }
}

/// `armtwin sweep`: runs the shard, writes the outputs; returns the exit
/// code.
pub fn main(args: &SweepArgs) -> Result<u8, CommandError> {
    let (shard, source) =
        super::shard::resolve(args.shard, args.shards, |v| std::env::var(v).ok())?;
    if !shard.is_whole() {
        eprintln!("sweep: shard {shard} (from {source})");
    }
    args.output.check()?;
    let rows = args.rows_file();
    if let Some(path) = &rows {
        super::writable("--rows", path)?;
    } else if args.resume {
        return Err(CommandError::flag(
            "--resume",
            "needs a rows file to carry on from: give --out (the rows go beside it) or --rows",
        ));
    }
    let provenance = Provenance::here_and_now();
    let interrupt = Interrupt::install().map_err(|e| {
        CommandError::flag("sweep", format!("cannot watch for SIGINT and SIGTERM: {e}"))
    })?;
    let options = args.options()?.with_stop(Some(interrupt.flag()));
    let result = match sweep::sweep(&options, shard, &Terminal::default()) {
        Ok(result) => result,
        Err(BatchError::Interrupted { done, total, rows }) => {
            let kept = rows.map_or_else(
                || "not kept (no rows file: give --out or --rows to keep them)".to_string(),
                |p| {
                    format!(
                        "kept in {}; carry on with the same command and --resume",
                        p.display()
                    )
                },
            );
            eprintln!("sweep: interrupted: {done} of {total} runs done, {kept}");
            return Ok(interrupt.exit_code());
        }
        Err(e) => return Err(e.into()),
    };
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
) -> Result<(), BatchError> {
    // Written as they are made: a long sweep's result is tens of megabytes.
    let pretty = |w: &mut dyn std::io::Write| -> std::io::Result<()> {
        serde_json::to_writer_pretty(&mut *w, result)?;
        w.write_all(b"\n")
    };
    if let Some(path) = &output.out {
        write_result_with(path, pretty)?;
        eprintln!("result: {}", path.display());
    }
    if let Some(path) = &output.csv {
        write_result_with(path, |w| csv::write_rows(&result.rows, &mut &mut *w))?;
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
        // A closed pipe is the reader's choice (as for `run --json`).
        let _ = pretty(&mut std::io::BufWriter::new(std::io::stdout().lock()));
    } else {
        print!("{result}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        sweep: SweepArgs,
    }

    /// The library's plain sweep is the command line's with no other flag,
    /// as `SweepOptions::new` says.
    #[test]
    fn the_plain_sweep_is_the_command_lines_default() {
        let cli = Cli::parse_from(["sweep", "scenes/seed.toml", "--layouts", "5"]);
        assert_eq!(
            format!("{:?}", cli.sweep.options().unwrap()),
            format!("{:?}", SweepOptions::new("scenes/seed.toml", 5))
        );
    }
}
