//! The sections of a scene file, as they are written in TOML.
//!
//! Lengths are metres in the table frame (origin at calibration marker 1,
//! x towards marker 2, z up; the table top is z = 0). Angles appear only in
//! fields whose names end in `_deg`. Unknown fields are rejected so that a
//! typo is an error, not a silently ignored setting.
//!
//! Each section's types live in a sub-module of their own, so that one can
//! be read without the others; [`Scene`] is the whole file.

mod expect;
mod obstacle;
mod physics;
mod planner;
mod sensor;
mod setup;

pub use expect::Expect;
pub use obstacle::{Obstacle, Waypoint};
pub use physics::Physics;
pub use planner::{PlannerKind, PlannerSettings};
pub use sensor::{DEFAULT_RATE_HZ, OccupancyMapSettings, SensorModel, SensorSettings};
pub use setup::{ArmSpec, Body, Camera, CameraModel, Marker, Table, Task, TaskPoint};

use serde::{Deserialize, Serialize};

/// A whole scene: the set-up of one pick-and-place task.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short name; used for recordings (`runs/<name>.rrd`). Defaults to the
    /// file's stem.
    #[serde(default)]
    pub name: String,
    /// One line for humans.
    #[serde(default)]
    pub description: String,
    /// The table the camera watches.
    pub table: Table,
    /// The arm's geometry, limits and lattice.
    pub arm: ArmSpec,
    /// Calibration markers and where their pixels come from.
    pub camera: Camera,
    /// The pick point A and the place point B.
    pub task: Task,
    /// The carried body.
    #[serde(default)]
    pub body: Body,
    /// Hidden obstacles (layout format; `--obstacles FILE` replaces them).
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// The proximity sensor.
    #[serde(default)]
    pub sensor: SensorSettings,
    /// The occupancy map behind the proximity sensor.
    #[serde(default)]
    pub map: OccupancyMapSettings,
    /// The planner.
    #[serde(default)]
    pub planner: PlannerSettings,
    /// How the physics world is integrated.
    #[serde(default)]
    pub physics: Physics,
    /// What a run of this scene must achieve (`armtwin check`).
    #[serde(default)]
    pub expect: Expect,
}
