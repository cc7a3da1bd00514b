//! `armtwin ik`: every joint configuration that puts the gripper at a
//! point; the kinematics is [`armtwin::kinematics`]'s.

use super::CommandError;
use super::values::parse_point;
use armtwin::kinematics::Arm;
use armtwin::report::IkReport;
use armtwin::scene::{self, FieldError, SceneError};
use std::path::PathBuf;

/// The flags of `armtwin ik`.
#[derive(clap::Args, Debug, Clone)]
pub struct IkArgs {
    /// The scene file (its arm is used).
    pub scene: PathBuf,
    /// The gripper point in the table frame, metres.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
    pub target: [f64; 3],
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `armtwin ik`: prints the distinct poses; a point out of reach is bad
/// input naming `--target`.
pub fn main(args: &IkArgs) -> Result<u8, CommandError> {
    let loaded = scene::load(&args.scene)?;
    let arm = Arm::from_spec(&loaded.scene.arm);
    // Each physical pose once: the planner's goal states keep every
    // representation, the user needs to see a pose only once.
    let poses = arm.inverse(args.target.into()).distinct_poses();
    let report = IkReport::new(args.target, &poses);
    super::print(&report, args.json);
    if report.solutions.is_empty() {
        // The report says `none`; stderr says why, for scripts and humans.
        return Err(SceneError::new(
            &args.scene,
            FieldError::new("--target", report.unreachable_reason(&arm)),
        )
        .into());
    }
    Ok(0)
}
