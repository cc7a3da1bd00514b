//! The flags of `armtwin run` and what it prints; the run itself is
//! [`armtwin::twin`]'s.

use super::CommandError;
use super::record::RecordArgs;
use super::values::{PlannerArg, SensorArg};
use armtwin::scene;
use armtwin::twin::{self, RunOptions};
use armtwin::vision;
use std::path::PathBuf;

/// The flags of `armtwin run`.
#[derive(clap::Args, Debug, Clone)]
pub struct RunArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// The planner (default: the scene's).
    #[arg(long, value_enum)]
    pub planner: Option<PlannerArg>,
    /// The sensor model (default: the scene's).
    #[arg(long, value_enum)]
    pub sensor: Option<SensorArg>,
    /// An obstacle layout file that replaces the scene's obstacles.
    #[arg(long, value_name = "LAYOUT.toml")]
    pub obstacles: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Check every "no path" verdict with an independent exhaustive
    /// search on the same knowledge (`confirmed` in each plan's report).
    #[arg(long)]
    pub verify: bool,
    /// Where the recording goes.
    #[command(flatten)]
    pub record: RecordArgs,
}

/// `armtwin run`: runs the pick and place, prints the report; returns the
/// exit code (1 if the body was not placed or an expectation failed).
pub fn main(args: &RunArgs) -> Result<u8, CommandError> {
    let loaded = scene::load(&args.scene)?;
    let mut options = RunOptions::from_scene(&loaded);
    options.free_space = super::free_space_tables();
    if let Some(p) = args.planner {
        options.planner = p.0.into();
    }
    options.sensor = args.sensor.map_or(options.sensor, |s| s.0);
    options.verify_verdicts = args.verify;
    if let Some(layout) = &args.obstacles {
        options.obstacles = scene::load_layout(layout)?.obstacles;
        options.obstacles_file = Some(layout.clone());
    }
    let calibration = vision::calibrate(&loaded)?;
    let mission = twin::prepare(&loaded, &calibration, &options)?;
    let (recorder, path) = args.record.open(&loaded.scene.name)?;
    let trace = super::trace();
    let mut report = mission.run_logged(recorder, &|event| {
        if trace {
            eprintln!("{event}");
        }
    });
    // A cache: a table that cannot be written is searched again next time.
    let _ = options.free_space.save();
    report.recording = path.map(|p| p.display().to_string());
    super::print(&report, args.json);
    if let Some(p) = &report.recording {
        eprintln!("recording: {p}");
    }
    let failed = report.failed_expectations(&loaded.scene.expect);
    for f in &failed {
        eprintln!("armtwin: {}: expectation failed: {f}", args.scene.display());
    }
    Ok(u8::from(!(report.reached && failed.is_empty())))
}
