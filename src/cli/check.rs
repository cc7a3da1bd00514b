//! The flags of `armtwin check` and what it prints; the checking itself
//! is [`armtwin::batch::check`]'s.

use super::progress::Terminal;
use super::values::parse_count;
use armtwin::batch::baseline::{self, Baseline};
use armtwin::batch::check::{self, CheckSummary, DEFAULT_SCENES_DIR, Record, Verdict};
use armtwin::batch::junit;
use armtwin::export::{write_atomically, write_result};
use std::path::PathBuf;

/// The flags of `armtwin check`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct CheckArgs {
    /// Scene files, or folders whose *.toml files are scenes (not
    /// recursive). Default: scenes/.
    #[arg(value_name = "SCENE|DIR")]
    pub paths: Vec<PathBuf>,
    /// Scenes run in parallel (default: one per core).
    #[arg(long, value_name = "N", value_parser = parse_count)]
    pub jobs: Option<usize>,
    /// Also write a JUnit XML report (one test case per scene) to FILE.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Folder of the recordings, one per scene: DIR/<scene name>.rrd
    /// (default: runs/, as for `run`).
    #[arg(long, value_name = "DIR")]
    pub record_dir: Option<PathBuf>,
    /// Record nothing.
    #[arg(long, conflicts_with = "record_dir")]
    pub no_record: bool,
    /// Record only the scenes that did not place the body, collided or
    /// broke an expectation, into DIR/<scene>-<planner>.rrd (each runs
    /// again with a recorder: runs are deterministic, so it is the same
    /// run).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["record_dir", "no_record"])]
    pub record_failures: Option<PathBuf>,
    /// Print the results as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Compare each scene with a baseline saved by --save-baseline: a
    /// changed outcome or a number beyond the file's tolerance fails the
    /// scene; improvements, new scenes and scenes not run are reported.
    #[arg(long, value_name = "FILE.toml")]
    pub baseline: Option<PathBuf>,
    /// Save each scene's outcome and numbers as a baseline for --baseline.
    #[arg(long, value_name = "FILE.toml")]
    pub save_baseline: Option<PathBuf>,
}

impl CheckArgs {
    /// Whether and where these flags record.
    pub fn record(&self) -> Record {
        if let Some(dir) = &self.record_failures {
            Record::Failures(dir.clone())
        } else if self.no_record {
            Record::Off
        } else {
            Record::Into(self.record_dir.clone())
        }
    }
}

/// `armtwin check`: runs, prints, writes the JUnit file; returns the exit
/// code.
pub fn main(args: &CheckArgs) -> Result<u8, super::CommandError> {
    let paths = if args.paths.is_empty() {
        vec![PathBuf::from(DEFAULT_SCENES_DIR)]
    } else {
        args.paths.clone()
    };
    // Before the run, so that a bad baseline or an output path that
    // cannot be written costs no time.
    for (flag, path) in [
        ("--junit", &args.junit),
        ("--save-baseline", &args.save_baseline),
    ] {
        if let Some(path) = path {
            super::writable(flag, path)?;
        }
    }
    let baseline = match &args.baseline {
        Some(path) => Some((path, Baseline::read(path)?)),
        None => None,
    };
    let files = check::collect_scenes(&paths)?;
    let mut summary = check::check(
        &files,
        args.jobs,
        &args.record(),
        super::trace(),
        &Terminal::default(),
    )?;
    if let Some((path, baseline)) = &baseline {
        baseline.compare(path, &mut summary);
    }

    if let Some(path) = &args.junit {
        write_result(path, junit::check_suite(&summary).to_xml())?;
    }
    if let Some(path) = &args.save_baseline {
        write_atomically(path, Baseline::of(&summary).to_toml())?;
    }
    for s in &summary.scenes {
        if let Some(rec) = &s.recording {
            eprintln!("recording: {}", rec.display());
        }
        for r in &s.reasons {
            match s.verdict {
                // Input errors already name the file and the field.
                Verdict::BadInput => eprintln!("armtwin: {r}"),
                _ => eprintln!("armtwin: {}: expectation failed: {r}", s.file.display()),
            }
        }
        if let (Some(b), Some(path)) = (&s.baseline, &args.baseline) {
            for c in &b.regressions {
                eprintln!(
                    "armtwin: {}: {}: regressed against {}: {c}",
                    s.file.display(),
                    s.name,
                    path.display()
                );
            }
        }
    }
    if args.json {
        // Serialising our own plain structs cannot fail.
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).expect("summary serialises")
        );
    } else {
        print!("{summary}");
        if let Some(report) = baseline::report(&summary) {
            print!("{report}");
        }
        for s in summary.scenes.iter().filter(|s| s.verdict != Verdict::Pass) {
            if let Some(rec) = &s.recording {
                println!("replay {}: rerun {}", s.name, rec.display());
            }
        }
    }
    if let Some(path) = &args.junit {
        eprintln!("junit: {}", path.display());
    }
    if let Some(path) = &args.save_baseline {
        eprintln!("baseline: {}", path.display());
    }
    Ok(exit_code(&summary))
}

/// The exit code of a check that ran (README, "Exit codes"): 2 if any
/// scene was bad input, else 1 if any failed, else 0.
pub fn exit_code(summary: &CheckSummary) -> u8 {
    if summary.bad_input > 0 {
        2
    } else if summary.failed > 0 {
        1
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use armtwin::batch::check::SceneOutcome;

    #[test]
    fn bad_input_outranks_failure_in_the_exit_code() {
        let outcome = |verdict| SceneOutcome {
            file: "x.toml".into(),
            name: "x".into(),
            verdict,
            reasons: vec![],
            note: None,
            report: None,
            recording: None,
            wall_time_s: 0.0,
            baseline: None,
        };
        let code = |v: Vec<Verdict>| {
            exit_code(&CheckSummary::new(
                v.into_iter().map(outcome).collect(),
                0.0,
            ))
        };
        assert_eq!(code(vec![Verdict::Pass, Verdict::Pass]), 0);
        assert_eq!(code(vec![Verdict::Pass, Verdict::Fail]), 1);
        assert_eq!(code(vec![Verdict::Fail, Verdict::BadInput]), 2);
    }
}
