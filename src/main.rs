//! The `armtwin` command line: parse, call the library, print.

use armtwin::cli::{self, CommandError, record::RecordArgs};
use armtwin::error::Error;
use armtwin::kinematics::Arm;
use armtwin::report::{CalibrationReport, IkReport};
use armtwin::scene::{self, FieldError, SceneError};
use armtwin::scene::{PlannerKind, SensorModel};
use armtwin::twin::{self, RunOptions};
use armtwin::vision;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// A physics-simulated digital twin of a three-link pick-and-place arm.
#[derive(Debug, Parser)]
#[command(name = "armtwin", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the pick and place in the physics twin and report.
    Run {
        /// The scene file.
        scene: PathBuf,
        /// The planner (default: the scene's).
        #[arg(long, value_enum)]
        planner: Option<PlannerKind>,
        /// The sensor model (default: the scene's).
        #[arg(long, value_enum)]
        sensor: Option<SensorModel>,
        /// An obstacle layout file that replaces the scene's obstacles.
        #[arg(long, value_name = "LAYOUT.toml")]
        obstacles: Option<PathBuf>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
        /// Check every "no path" verdict with an independent exhaustive
        /// search on the same knowledge (`confirmed` in each plan's report).
        #[arg(long)]
        verify: bool,
        #[command(flatten)]
        record: RecordArgs,
    },
    /// Find A and B on the table: marker pixels -> homography -> table points.
    Calibrate {
        /// The scene file.
        scene: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Every joint configuration that puts the gripper at a point.
    Ik {
        /// The scene file (its arm is used).
        scene: PathBuf,
        /// The gripper point in the table frame, metres.
        #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
        target: [f64; 3],
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Write the scene's synthetic camera image (needs `camera.model`).
    Render {
        /// The scene file.
        scene: PathBuf,
        /// Where to write the PNG.
        #[arg(long, value_name = "FILE.png")]
        out: PathBuf,
    },
    /// Run every scene against its [expect] table (CI regression suite).
    Check(cli::check::CheckArgs),
    /// Write a random obstacle layout, reproducible from its seed.
    Gen(cli::generate::GenArgs),
    /// Run a scene against many generated layouts, per planner.
    // Boxed: its flags are by far the largest variant.
    Sweep(Box<cli::sweep::SweepArgs>),
    /// Combine the results of sweep shards into the whole sweep.
    Merge(cli::merge::MergeArgs),
    /// Write the scene's arm as a URDF robot description.
    Urdf(cli::urdf::UrdfArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version: clap's own output, exit 0.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // One line naming the flag; the usage block is what --help is for.
            eprintln!(
                "armtwin: {} (see `armtwin --help`)",
                one_line(&e.render().to_string())
            );
            return ExitCode::from(2);
        }
    };
    match run(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("armtwin: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

fn run(command: Command) -> Result<ExitCode, CommandError> {
    match command {
        Command::Run {
            scene,
            planner,
            sensor,
            obstacles,
            json,
            verify,
            record,
        } => {
            let loaded = scene::load(&scene)?;
            let mut options = RunOptions::from_scene(&loaded);
            options.trace = cli::trace();
            options.planner = planner.unwrap_or(options.planner);
            options.sensor = sensor.unwrap_or(options.sensor);
            options.verify_verdicts = verify;
            if let Some(layout) = &obstacles {
                options.obstacles = scene::load_layout(layout)?.obstacles;
                options.obstacles_file = Some(layout.clone());
            }
            let calibration = vision::calibrate(&loaded)?;
            let mission = twin::prepare(&loaded, &calibration, &options)?;
            let (recorder, path) = record.open(&loaded.scene.name)?;
            let mut report = mission.run(recorder);
            report.recording = path.map(|p| p.display().to_string());
            print(&report, json);
            if let Some(p) = &report.recording {
                eprintln!("recording: {p}");
            }
            let failed = report.failed_expectations(&loaded.scene.expect);
            for f in &failed {
                eprintln!("armtwin: {}: expectation failed: {f}", scene.display());
            }
            let ok = report.reached && failed.is_empty();
            Ok(if ok {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
        Command::Calibrate { scene, json } => {
            let loaded = scene::load(&scene)?;
            let calibration = vision::calibrate(&loaded)?;
            let report = CalibrationReport::new(&loaded.scene.name, &calibration);
            print(&report, json);
            Ok(ExitCode::SUCCESS)
        }
        Command::Ik {
            scene,
            target,
            json,
        } => {
            let loaded = scene::load(&scene)?;
            let arm = Arm::from_spec(&loaded.scene.arm);
            // Each physical pose once: the planner's goal states keep every
            // representation, the user needs to see a pose only once.
            let poses = arm.inverse(target.into()).distinct_poses();
            let report = IkReport::new(target, &poses);
            print(&report, json);
            if report.solutions.is_empty() {
                // The report says `none`; stderr says why, for scripts and humans.
                return Err(SceneError::new(
                    &scene,
                    FieldError::new("--target", report.unreachable_reason(&arm)),
                )
                .into());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Render { scene, out } => {
            let loaded = scene::load(&scene)?;
            let image = vision::render_scene(&loaded)?;
            image.save(&out).map_err(|e| Error::Write {
                path: out.clone(),
                source: e.into(),
            })?;
            println!("{}", out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Check(args) => Ok(cli::check::main(&args)?.into()),
        Command::Gen(args) => Ok(cli::generate::main(&args)?.into()),
        Command::Sweep(args) => Ok(cli::sweep::main(&args)?.into()),
        Command::Merge(args) => Ok(cli::merge::main(&args)?.into()),
        Command::Urdf(args) => Ok(cli::urdf::main(&args)?.into()),
    }
}

/// Clap's message without its usage block and tips, on one line.
fn one_line(rendered: &str) -> String {
    rendered
        .lines()
        .take_while(|l| !l.starts_with("Usage:"))
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with("tip:") && !l.starts_with("For more information")
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn print<T: serde::Serialize + std::fmt::Display>(report: &T, json: bool) {
    use std::io::Write;
    let text = if json {
        // Serialising our own plain structs cannot fail.
        format!(
            "{}\n",
            serde_json::to_string_pretty(report).expect("report serialises")
        )
    } else {
        report.to_string()
    };
    // A closed pipe (`armtwin run ... | head`) is the reader's choice, not
    // an error worth a panic.
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

fn parse_point(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || format!("expected X,Y,Z in metres (e.g. 0.2,0.1,0.05), got {s:?}");
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut p = [0.0; 3];
    for (dst, part) in p.iter_mut().zip(&parts) {
        *dst = part.parse::<f64>().map_err(|_| bad())?;
        if !dst.is_finite() {
            return Err(bad());
        }
    }
    Ok(p)
}
