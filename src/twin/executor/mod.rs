//! The mission loop: home -> above A -> down -> grasp -> lift -> above B ->
//! down -> release -> lift -> home, in physics.
//!
//! Every move between "above" poses is planned on the lattice under the
//! free-space assumption and replanned after each step that revealed
//! something. The short moves off the lattice (onto it, off it, straight
//! down and up) are checked against what is known before they are made.
//! The motors follow the plans continuously (see
//! [`Follower`](crate::twin::trajectory::Follower)); the tracking error
//! between the planned and the physical gripper is measured throughout.
//!
//! Here: the checks and building before a run ([`prepare`]),
//! and the mission's phases. The motion primitives are in `motion.rs`, the
//! plan-follow-sense-replan loop in `replan.rs`, the counts and the report
//! made of them in `report.rs`.

mod guard;
mod motion;
mod replan;
mod report;

use report::RunStats;

use super::RunError;
use super::options::RunOptions;
use super::preflight::{self, Waypoints};
use super::sensor::{Reading, Sensor};
use super::sensor_noise::{DelayLine, Imperfection};
use super::world::TwinWorld;
use crate::kinematics::{Arm, Joints};
use crate::planning::{
    self, ArmGeometry, CollisionOracle, Goal, KnownWorld, Lattice, Planner, StateSet, TableRule,
};
use crate::record::Recorder;
use crate::report::{Event, Level, Phase, RunReport};
use crate::scene::{LoadedScene, SensorModel};
use crate::vision::Calibration;
use nalgebra::Point3;
use std::time::Instant;

/// Why a mission stopped short.
#[derive(Debug, Clone, PartialEq)]
enum Stop {
    /// No path exists in what the planner knows (or the search gave up).
    Unreachable {
        phase: Phase,
        gave_up: bool,
        reason: String,
    },
    /// A move off the lattice is blocked by what the sensor found.
    Blocked { phase: Phase },
    /// The suction cup found no body where the camera said it was.
    GraspFailed { distance_m: f64 },
}

/// Recorded frames per simulated second: smooth to the eye, and a fixed
/// share of a run whatever the physics' rate.
const RECORD_HZ: u32 = 60;

/// Record every this many physics steps at `rate_hz` (every 4th at 240 Hz).
fn record_every(rate_hz: u32) -> u64 {
    u64::from((rate_hz / RECORD_HZ).max(1))
}
/// The most times one straight move on or off the lattice backs away
/// to where it began before it only holds.
const MAX_MOVE_RETREATS: u32 = 20;
/// Spacing of the inverse-kinematics samples of a vertical move.
const VERTICAL_STEP: f64 = 0.005;
/// How long the arm holds still before it senses and tries again, when an
/// obstacle that moves is in its way: a box at 5 cm/s moves 5 mm.
const HOLD_STEP: f64 = 0.1;

/// The vertical move that follows a motion to a point above A or B: a
/// goal state from which it is ruled out is of no use.
#[derive(Debug, Clone, Copy)]
pub(super) struct Descent {
    /// The move's phase.
    pub phase: Phase,
    /// Where it ends (gripper point).
    pub to: Point3<f64>,
    /// Whether it may touch the table (setting the body down may).
    pub table: TableRule,
}

/// Why a motion's targets cannot be reached when no lattice state next to
/// any of them allows the step off to it.
const NO_STEP_OFF: &str =
    "no lattice state next to the target can be reached from it in a straight move";

/// A mission ready to run: everything checked that can be checked before
/// the simulation starts, so that bad input fails before any output.
pub struct Mission<'a> {
    cell: WorkCell<'a>,
    /// One planner for the whole run, aimed at each motion's goal in turn
    /// (its arrays are made once).
    planner: Box<dyn planning::Planner>,
}

/// Checks the task against the arm and the sensor, builds the twin world.
/// Errors are bad input (exit code 2): a point out of reach, a sensor too
/// short-sighted for the lattice.
pub fn prepare<'a>(
    loaded: &'a LoadedScene,
    calibration: &'a Calibration,
    options: &'a RunOptions,
) -> Result<Mission<'a>, RunError> {
    let cell = WorkCell::new(loaded, calibration, options)?;
    let planner = options.planner.make(
        &cell.lattice,
        Goal::default(),
        loaded.scene.planner.max_expansions,
    );
    Ok(Mission { cell, planner })
}

impl Mission<'_> {
    /// Runs the pick and place, recording into `recorder`, and reports.
    pub fn run(self, recorder: Recorder) -> RunReport {
        self.run_logged(recorder, &|_| {})
    }

    /// [`run`](Mission::run), giving each entry of the event log to `log`
    /// as it happens (the library prints nothing itself).
    pub fn run_logged(self, recorder: Recorder, log: &dyn Fn(&Event<'_>)) -> RunReport {
        let started = Instant::now();
        let Mission { cell, mut planner } = self;
        let gripper = cell.arm.forward(cell.target);
        let mut ex = Executor {
            cell,
            rec: recorder,
            log,
            stats: RunStats::new(gripper),
        };
        let outcome = ex.mission(planner.as_mut());
        let report = ex.report(outcome, started.elapsed().as_secs_f64());
        ex.rec.finish();
        report
    }
}

/// The work cell a mission runs in, checked and built before the run:
/// the arm, its lattice and collision oracle, the physics world, the
/// sensor, the task's waypoints.
struct WorkCell<'a> {
    loaded: &'a LoadedScene,
    calibration: &'a Calibration,
    options: &'a RunOptions,
    arm: Arm,
    lattice: Lattice,
    oracle: CollisionOracle,
    /// The states the current motion's plans have expanded.
    expanded_once: StateSet,
    world: TwinWorld,
    sensor: Sensor,
    /// Readings on their way to the planner (`sensor.latency_steps` > 0).
    delay: Option<DelayLine<Reading>>,
    way: Waypoints,
    max_speed: f64,
    max_accel: f64,
    /// The motors' current target.
    target: Joints,
    /// Whether any hidden obstacle moves, appears or vanishes: only then
    /// can holding still open a way.
    changing: bool,
    /// Physics steps between the readings of the sensor's clock
    /// (`sensor.rate_hz`); `None`: readings at lattice states only.
    clock: Option<u64>,
}

/// A mission running: the cell, what is recorded, what is counted.
struct Executor<'a> {
    cell: WorkCell<'a>,
    rec: Recorder,
    /// Where each event goes as it happens ([`Mission::run_logged`]).
    log: &'a dyn Fn(&Event<'_>),
    stats: RunStats,
}

impl<'a> WorkCell<'a> {
    fn new(
        loaded: &'a LoadedScene,
        calibration: &'a Calibration,
        options: &'a RunOptions,
    ) -> Result<Self, RunError> {
        let scene = &loaded.scene;
        let arm = Arm::from_spec(&scene.arm);
        let steps = scene.arm.step_deg.map(f64::to_radians);
        let lattice = Lattice::new(&arm, steps);
        let geometry = ArmGeometry::new(&arm, scene.arm.tool_length);
        let margin = scene.planner.margin;

        let way = preflight::waypoints(loaded, &arm, &geometry, calibration)?;
        let oracle = CollisionOracle::new(
            lattice.clone(),
            geometry.clone(),
            KnownWorld::new(&scene.table),
            margin,
        );
        preflight::sensor_range(loaded, &oracle, &geometry, options)?;
        let home = Joints::from_degrees(scene.arm.home_deg);
        let body_at = preflight::body_at(calibration);
        preflight::obstacles(loaded, &geometry, home, body_at, &way, options)?;
        let world = TwinWorld::new(scene, &geometry, home, body_at, &options.obstacles);
        let sensor = Sensor::new(
            options.sensor,
            scene.sensor.range,
            scene.sensor.voxel,
            margin,
            &options.obstacles,
            &scene.table,
            Imperfection::of(&scene.sensor),
            &scene.map,
        );
        let delay =
            (scene.sensor.latency_steps > 0).then(|| DelayLine::new(scene.sensor.latency_steps));
        let changing = options.obstacles.iter().any(|o| o.is_moving());
        // The contact sensor feels each move before it is made: it has no
        // readings to take.
        let rate = scene.sensor.rate_hz_for(changing);
        Ok(Self {
            loaded,
            calibration,
            options,
            arm,
            expanded_once: StateSet::new(lattice.len()),
            lattice,
            oracle,
            world,
            sensor,
            delay,
            way,
            max_speed: scene.arm.max_speed_deg_s.to_radians(),
            max_accel: scene.arm.max_accel_deg_s2.to_radians(),
            target: home,
            changing,
            clock: (rate > 0.0 && options.sensor != SensorModel::Contact)
                .then(|| ((f64::from(scene.physics.rate_hz) / rate).round() as u64).max(1)),
        })
    }
}

impl Executor<'_> {
    /// The whole pick and place.
    fn mission(&mut self, planner: &mut dyn Planner) -> Result<(), Stop> {
        self.rec
            .scene(&self.cell.loaded.scene, &self.cell.options.obstacles);
        self.rec.calibration(self.cell.calibration);
        self.record(true);
        self.event(Level::Info, "phase: settle at home");
        self.cell
            .world
            .set_targets(self.cell.target, Joints::new(0.0, 0.0, 0.0));
        self.settle(0.25);

        let home = self.cell.target;
        self.event(Level::Info, "phase: to A");
        let down_to_a = Descent {
            phase: Phase::DownToA,
            to: self.cell.way.at_a,
            table: TableRule::Include,
        };
        let above_a = self.go_above(planner, Phase::ToA, self.cell.way.above_a, down_to_a)?;
        let at_a = self.vertical(
            planner,
            Phase::DownToA,
            above_a,
            self.cell.way.at_a,
            TableRule::Include,
        )?;
        self.settle(0.2);
        self.grasp()?;
        self.settle(0.2);
        let load = self.load();
        self.cell.oracle.set_load(Some(load));
        self.vertical(
            planner,
            Phase::LiftAtA,
            at_a,
            self.cell.way.above_a,
            TableRule::Ignore,
        )?;

        self.event(Level::Info, "phase: to B");
        let down_to_b = Descent {
            phase: Phase::DownToB,
            to: self.cell.way.at_b,
            table: TableRule::Ignore,
        };
        let above_b = self.go_above(planner, Phase::ToB, self.cell.way.above_b, down_to_b)?;
        let at_b = self.vertical(
            planner,
            Phase::DownToB,
            above_b,
            self.cell.way.at_b,
            TableRule::Ignore,
        )?;
        self.settle(0.3);
        self.cell.world.release();
        self.event(Level::Info, "release");
        self.settle(0.3);
        self.cell.oracle.set_load(None);
        self.vertical(
            planner,
            Phase::LiftAtB,
            at_b,
            self.cell.way.above_b,
            TableRule::Include,
        )?;

        self.event(Level::Info, "phase: home");
        self.go_to(planner, Phase::Home, home)?;
        self.settle(0.5);
        Ok(())
    }

    fn event(&self, level: Level, text: &str) {
        (self.log)(&Event {
            time_s: self.cell.world.time(),
            level,
            text,
        });
        self.rec.event(level, text);
    }
}
