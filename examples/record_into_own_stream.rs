//! armtwin as a library, recording into a Rerun stream the program owns.
//!
//! Runs a shipped scene the way `armtwin run` does (load and validate the
//! scene, calibrate the camera, prepare the twin, run the mission), but the
//! recording goes into a `rerun::RecordingStream` that this program made:
//! here a file, and any other sink Rerun offers works the same way
//! (`.spawn()` for a viewer of its own, `.connect_grpc()` for a running
//! one, `.memory()` in a test). Run it from the repository's root with
//!
//!     cargo run --release --example record_into_own_stream [SCENE.toml] [OUT.rrd]
//!
//! (by default `scenes/seed.toml` into `runs/example.rrd`), then open the
//! file with `rerun runs/example.rrd`: it comes with the same layout as a
//! recording of `armtwin run`.

use armtwin::record::Recorder;
use armtwin::twin::{self, RunOptions};
use armtwin::{scene, vision};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args_os().skip(1);
    let scene_file = args
        .next()
        .map_or_else(|| PathBuf::from("scenes/seed.toml"), PathBuf::from);
    let out = args
        .next()
        .map_or_else(|| PathBuf::from("runs/example.rrd"), PathBuf::from);

    let loaded = scene::load(&scene_file)?;
    let calibration = vision::calibrate(&loaded)?;
    let options = RunOptions::from_scene(&loaded);
    let mission = twin::prepare(&loaded, &calibration, &options)?;

    // Rerun's file sink does not create folders.
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let stream = rerun::RecordingStreamBuilder::new("armtwin-example")
        .recording_name(&loaded.scene.name)
        .save(&out)?;

    // The run flushes the stream when it ends; the file is complete once the
    // last handle of the stream is dropped.
    let report = mission.run(Recorder::new(stream));
    println!(
        "{}: {} after {} steps and {} replans; recording {}",
        report.scene,
        report.outcome,
        report.steps,
        report.replans,
        out.display()
    );
    Ok(())
}
