//! Semantic checks of a parsed scene: every number finite and within a
//! range that keeps a run finite and its cost bounded, every range ordered,
//! every point where it must be.
//!
//! The ranges are physical (an arm of centimetres to metres, a sensor that
//! sees up to a metre) and each one bounds a cost: link and tool sizes keep
//! the physics' masses and inertias well conditioned, speeds keep the
//! simulated time short, steps keep the lattice in memory, the voxel keeps
//! the sensor's samples and readings few, the resolution keeps rendering
//! cheap. docs/scenes.md, "Sections and fields", lists them all.
//!
//! The checks run here in the order that decides which of several problems
//! a file is told of first; each large section's own checks are in a
//! sub-module.

mod arm;
mod camera;
mod numbers;
mod obstacles;
mod sensor;

use super::error::FieldError;
use super::model::{Expect, Scene, Table};
use arm::arm;
use camera::{camera, task_point};
use numbers::{WORLD, ordered, within};
use obstacles::{paths_on_table, sensor_samples_error};
use sensor::{map, sensor};

pub use arm::MAX_LATTICE_STATES;
pub(crate) use obstacles::mesh_scale;
pub use obstacles::{MAX_OBSTACLES, MAX_SENSOR_SAMPLES, layout_for, obstacles, sensor_samples};
pub use sensor::imperfections_fit;

type Check = Result<(), FieldError>;

/// Table thickness, metres.
const THICKNESS: (f64, f64) = (0.005, 1.0);
/// Each extent of the body, metres.
const BODY_SIZE: (f64, f64) = (0.005, 0.5);
/// Body mass, kilograms.
const BODY_MASS: (f64, f64) = (0.001, 10.0);
/// Body friction coefficient: 0 (ice) to well past rubber on wood.
const BODY_FRICTION: (f64, f64) = (0.0, 2.0);
/// Most solver or Gauss-Seidel iterations per physics step.
const MAX_ITERATIONS: usize = 16;
/// Physics steps per simulated second: below 60 the recording's 60 frames
/// a second would skip steps' worth of motion and the motors' lag grows
/// past the margin; above 960 a run costs four times the default's (240)
/// for no measured gain in fidelity.
const RATE_HZ: (u32, u32) = (60, 960);
/// Approach height above the body, metres.
const APPROACH: (f64, f64) = (0.005, 1.0);
/// Safety margin, metres.
const MARGIN: (f64, f64) = (0.001, 0.1);
/// Longest hold in one motion, simulated seconds.
const MAX_HOLD: (f64, f64) = (0.0, 600.0);
/// Expansions per plan: past the largest lattice, a search has nothing
/// left to gain from more.
const MAX_EXPANSIONS: u64 = MAX_LATTICE_STATES;
/// Error bounds of `[expect]`, metres.
const EXPECT_ERROR: (f64, f64) = (0.0, 1.0);

/// Checks `scene`; the first problem found is returned.
pub fn validate(scene: &Scene) -> Check {
    table(&scene.table)?;
    arm(&scene.arm)?;
    camera(&scene.camera)?;
    let direct = scene.camera.model.is_none() && scene.camera.image.is_none();
    task_point("task.a", &scene.task.a, &scene.table, &scene.camera, direct)?;
    task_point("task.b", &scene.task.b, &scene.table, &scene.camera, direct)?;
    for (i, &v) in scene.body.size.iter().enumerate() {
        within(&format!("body.size[{i}]"), v, BODY_SIZE, "m")?;
    }
    within("body.mass", scene.body.mass, BODY_MASS, "kg")?;
    within("body.friction", scene.body.friction, BODY_FRICTION, "")?;
    obstacles(&scene.obstacles)?;
    paths_on_table(&scene.obstacles, &scene.table)?;
    within(
        "task.approach_height",
        scene.task.approach_height,
        APPROACH,
        "m",
    )?;
    within("planner.margin", scene.planner.margin, MARGIN, "m")?;
    within(
        "planner.max_hold_s",
        scene.planner.max_hold_s,
        MAX_HOLD,
        "s",
    )?;
    sensor(&scene.sensor)?;
    map(&scene.map)?;
    for (field, n) in [
        ("physics.solver_iterations", scene.physics.solver_iterations),
        ("physics.pgs_iterations", scene.physics.pgs_iterations),
    ] {
        if !(1..=MAX_ITERATIONS).contains(&n) {
            return Err(FieldError::new(
                field,
                format!("must be between 1 and {MAX_ITERATIONS}, got {n}"),
            ));
        }
    }
    let rate = scene.physics.rate_hz;
    if !(RATE_HZ.0..=RATE_HZ.1).contains(&rate) {
        return Err(FieldError::new(
            "physics.rate_hz",
            format!(
                "must be between {} and {} Hz, got {rate}",
                RATE_HZ.0, RATE_HZ.1
            ),
        ));
    }
    if let Some(e) = sensor_samples_error(scene.sensor.voxel, &scene.obstacles) {
        return Err(FieldError::new(
            "sensor.voxel",
            format!("must be coarser for this scene's obstacles: {e}"),
        ));
    }
    let n = scene.planner.max_expansions;
    if !(1..=MAX_EXPANSIONS).contains(&n) {
        return Err(FieldError::new(
            "planner.max_expansions",
            format!("must be between 1 and {MAX_EXPANSIONS}, got {n}"),
        ));
    }
    expect(&scene.expect)
}

fn table(t: &Table) -> Check {
    ordered("table.x", t.x)?;
    ordered("table.y", t.y)?;
    for (path, v) in [("table.x", t.x), ("table.y", t.y)] {
        for (i, &x) in v.iter().enumerate() {
            within(&format!("{path}[{i}]"), x, (-WORLD, WORLD), "m")?;
        }
    }
    within("table.thickness", t.thickness, THICKNESS, "m")
}

fn expect(e: &Expect) -> Check {
    if let Some(v) = e.max_placement_error_m {
        within("expect.max_placement_error_m", v, EXPECT_ERROR, "m")?;
    }
    if let Some(v) = e.max_calibration_error_m {
        within("expect.max_calibration_error_m", v, EXPECT_ERROR, "m")?;
    }
    Ok(())
}
