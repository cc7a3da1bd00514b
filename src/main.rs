//! The `armtwin` command line: parses the flags and hands each command to
//! its module in `src/cli/`, which calls the library and prints.

mod cli;

use clap::{Parser, Subcommand};
use cli::CommandError;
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
    Run(cli::run::RunArgs),
    /// Find A and B on the table: marker pixels -> homography -> table points.
    Calibrate(cli::calibrate::CalibrateArgs),
    /// Every joint configuration that puts the gripper at a point.
    Ik(cli::ik::IkArgs),
    /// Write the scene's synthetic camera image (needs `camera.model`).
    Render(cli::calibrate::RenderArgs),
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
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("armtwin: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

fn run(command: Command) -> Result<u8, CommandError> {
    match command {
        Command::Run(args) => cli::run::main(&args),
        Command::Calibrate(args) => cli::calibrate::main(&args),
        Command::Ik(args) => cli::ik::main(&args),
        Command::Render(args) => cli::calibrate::render(&args),
        Command::Check(args) => Ok(cli::check::main(&args)?),
        Command::Gen(args) => Ok(cli::generate::main(&args)?),
        Command::Sweep(args) => Ok(cli::sweep::main(&args)?),
        Command::Merge(args) => Ok(cli::merge::main(&args)?),
        Command::Urdf(args) => Ok(cli::urdf::main(&args)?),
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
