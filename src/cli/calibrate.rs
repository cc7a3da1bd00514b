//! `armtwin calibrate` (where the camera puts A and B) and `armtwin
//! render` (the image it would see); the vision itself is
//! [`armtwin::vision`]'s.

use super::CommandError;
use armtwin::export::WriteError;
use armtwin::export::{self, write_atomically};
use armtwin::report::CalibrationReport;
use armtwin::scene;
use armtwin::vision;
use std::path::PathBuf;

/// The flags of `armtwin calibrate`.
#[derive(clap::Args, Debug, Clone)]
pub struct CalibrateArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `armtwin calibrate`: marker pixels -> homography -> A and B; prints
/// the report.
pub fn main(args: &CalibrateArgs) -> Result<u8, CommandError> {
    let loaded = scene::load(&args.scene)?;
    let calibration = vision::calibrate(&loaded)?;
    let report = CalibrationReport::new(&loaded.scene.name, &calibration);
    super::print(&report, args.json);
    Ok(0)
}

/// The flags of `armtwin render`.
#[derive(clap::Args, Debug, Clone)]
pub struct RenderArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// Where to write the PNG.
    #[arg(long, value_name = "FILE.png")]
    pub out: PathBuf,
}

/// `armtwin render`: writes the scene's synthetic camera image, whole or
/// not at all, and prints its path.
pub fn render(args: &RenderArgs) -> Result<u8, CommandError> {
    super::writable("--out", &args.out)?;
    let loaded = scene::load(&args.scene)?;
    let image = vision::render_scene(&loaded)?;
    let png = export::png(&image).map_err(|e| WriteError::Write {
        path: args.out.clone(),
        source: e.into(),
    })?;
    write_atomically(&args.out, png)?;
    println!("{}", args.out.display());
    Ok(0)
}
