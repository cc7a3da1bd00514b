//! The mission loop: home -> above A -> down -> grasp -> lift -> above B ->
//! down -> release -> lift -> home, in physics.
//!
//! Every move between "above" poses is planned on the lattice under the
//! free-space assumption and replanned after each step that revealed
//! something. The short moves off the lattice (onto it, off it, straight
//! down and up) are checked against what is known before they are made.
//! The motors follow the plans continuously (see [`Follower`]); the
//! tracking error between the planned and the physical gripper is
//! measured throughout.

use super::preflight::{self, Waypoints};
use super::sensor::{Reading, Sensor};
use super::sensor_noise::{DelayLine, Imperfection};
use super::trajectory::{self, Follower};
use super::world::{RATE_HZ, TwinWorld};
use crate::error::Error;
use crate::kinematics::{Arm, Joints};
use crate::planning::{
    self, ArmGeometry, Blocker, CollisionOracle, Goal, KnownWorld, Lattice, Load, Outcome, Planner,
    StateId, StateSet, TableRule,
};
use crate::record::Recorder;
use crate::report::{MotionReport, PlanReport, RunOutcome, RunReport, SensingReport};
use crate::scene::{LoadedScene, Obstacle, PlannerKind, SensorModel};
use crate::vision::Calibration;
use nalgebra::{Point3, Vector3};
use std::time::Instant;

/// What to run: the scene's settings, possibly overridden on the command
/// line.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The planning algorithm.
    pub planner: PlannerKind,
    /// The sensor model.
    pub sensor: SensorModel,
    /// The hidden obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The layout file they came from, when not the scene (for errors).
    pub obstacles_file: Option<std::path::PathBuf>,
    /// Check every "no path" verdict with an independent exhaustive search
    /// on the same knowledge (slow where the lattice is open on both sides;
    /// for regression suites and tests).
    pub verify_verdicts: bool,
}

impl RunOptions {
    /// The scene's own settings.
    pub fn from_scene(loaded: &LoadedScene) -> Self {
        let s = &loaded.scene;
        Self {
            planner: s.planner.algorithm,
            sensor: s.sensor.model,
            obstacles: s.obstacles.clone(),
            obstacles_file: None,
            verify_verdicts: false,
        }
    }
}

/// Why a mission stopped short.
#[derive(Debug, Clone, PartialEq)]
enum Stop {
    /// No path exists in what the planner knows (or the search gave up).
    Unreachable {
        phase: &'static str,
        gave_up: bool,
        reason: String,
    },
    /// A move off the lattice is blocked by what the sensor found.
    Blocked { phase: &'static str },
    /// The suction cup found no body where the camera said it was.
    GraspFailed { distance_m: f64 },
}

/// Record every this many physics steps (60 Hz at 240 Hz physics).
const RECORD_EVERY: u64 = 4;
/// Spacing of the inverse-kinematics samples of a vertical move.
const VERTICAL_STEP: f64 = 0.005;

/// A mission ready to run: everything checked that can be checked before
/// the simulation starts, so that bad input fails before any output.
pub struct Mission<'a> {
    executor: Executor<'a>,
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
) -> Result<Mission<'a>, Error> {
    let executor = Executor::new(loaded, calibration, options)?;
    let planner = planning::planner(
        options.planner,
        &executor.lattice,
        Goal::default(),
        loaded.scene.planner.max_expansions,
    );
    Ok(Mission { executor, planner })
}

impl Mission<'_> {
    /// Runs the pick and place, recording into `recorder`, and reports.
    pub fn run(self, recorder: Recorder) -> RunReport {
        let started = Instant::now();
        let Mission {
            executor: mut ex,
            mut planner,
        } = self;
        ex.rec = recorder;
        let outcome = ex.mission(planner.as_mut());
        let report = ex.report(outcome, started.elapsed().as_secs_f64());
        ex.rec.finish();
        report
    }
}

struct Executor<'a> {
    loaded: &'a LoadedScene,
    calibration: &'a Calibration,
    options: &'a RunOptions,
    rec: Recorder,
    arm: Arm,
    lattice: Lattice,
    oracle: CollisionOracle,
    /// The states the current motion's plans have expanded.
    expanded_once: StateSet,
    world: TwinWorld,
    sensor: Sensor,
    /// Readings on their way to the planner (`sensor.latency_steps` > 0).
    delay: Option<DelayLine<Reading>>,
    /// Lattice moves executed when the first reading with news reached
    /// the planner.
    first_news_step: Option<u64>,
    way: Waypoints,
    max_speed: f64,
    max_accel: f64,
    /// The motors' current target.
    target: Joints,
    steps: u64,
    ticks: u64,
    path_length: f64,
    last_gripper: Point3<f64>,
    max_tracking: f64,
    motions: Vec<MotionReport>,
    update_time: f64,
    discover_time: f64,
    /// Whether events also go to stderr as they happen (`ARMTWIN_TRACE`,
    /// read once per run).
    trace: bool,
}

impl<'a> Executor<'a> {
    fn new(
        loaded: &'a LoadedScene,
        calibration: &'a Calibration,
        options: &'a RunOptions,
    ) -> Result<Self, Error> {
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
        );
        let delay =
            (scene.sensor.latency_steps > 0).then(|| DelayLine::new(scene.sensor.latency_steps));
        let gripper = arm.forward(home);
        Ok(Self {
            loaded,
            calibration,
            options,
            rec: Recorder::disabled(),
            arm,
            expanded_once: StateSet::new(lattice.len()),
            lattice,
            oracle,
            world,
            sensor,
            delay,
            first_news_step: None,
            way,
            max_speed: scene.arm.max_speed_deg_s.to_radians(),
            max_accel: scene.arm.max_accel_deg_s2.to_radians(),
            target: home,
            steps: 0,
            ticks: 0,
            path_length: 0.0,
            last_gripper: gripper,
            max_tracking: 0.0,
            motions: Vec::new(),
            update_time: 0.0,
            discover_time: 0.0,
            trace: std::env::var_os("ARMTWIN_TRACE").is_some(),
        })
    }

    /// The whole pick and place.
    fn mission(&mut self, planner: &mut dyn Planner) -> Result<(), Stop> {
        self.rec.scene(&self.loaded.scene, &self.options.obstacles);
        self.rec.calibration(self.calibration);
        self.record(true);
        self.event("INFO", "phase: settle at home");
        self.world
            .set_targets(self.target, Joints::new(0.0, 0.0, 0.0));
        self.settle(0.25);

        let home = self.target;
        self.event("INFO", "phase: to A");
        let above_a = self.go_above(planner, "to A", self.way.above_a)?;
        let at_a = self.vertical("down to A", above_a, self.way.at_a, TableRule::Include)?;
        self.settle(0.2);
        self.grasp()?;
        self.settle(0.2);
        let load = self.load();
        self.oracle.set_load(Some(load));
        self.vertical("lift at A", at_a, self.way.above_a, TableRule::Ignore)?;

        self.event("INFO", "phase: to B");
        let above_b = self.go_above(planner, "to B", self.way.above_b)?;
        let at_b = self.vertical("down to B", above_b, self.way.at_b, TableRule::Ignore)?;
        self.settle(0.3);
        self.world.release();
        self.event("INFO", "release");
        self.settle(0.3);
        self.oracle.set_load(None);
        self.vertical("lift at B", at_b, self.way.above_b, TableRule::Include)?;

        self.event("INFO", "phase: home");
        self.go_to(planner, "home", home)?;
        self.settle(0.5);
        Ok(())
    }

    fn event(&self, level: &str, text: &str) {
        if self.trace {
            eprintln!("[{:8.3} s] {level:5} {text}", self.world.time());
        }
        self.rec.event(level, text);
    }

    /// Moves to the lattice state nearest an inverse-kinematics solution of
    /// `point`, then onto the exact solution. Returns it.
    fn go_above(
        &mut self,
        planner: &mut dyn Planner,
        phase: &'static str,
        point: Point3<f64>,
    ) -> Result<Joints, Stop> {
        let solutions = self.arm.inverse(point).solutions;
        self.reach(planner, phase, &solutions)
    }

    /// Moves to configuration `q` through the lattice.
    fn go_to(
        &mut self,
        planner: &mut dyn Planner,
        phase: &'static str,
        q: Joints,
    ) -> Result<Joints, Stop> {
        self.reach(planner, phase, &[q])
    }

    /// Snap onto the lattice, plan and follow to the states nearest any of
    /// `targets`, then step off onto the exact target reached.
    fn reach(
        &mut self,
        planner: &mut dyn Planner,
        phase: &'static str,
        targets: &[Joints],
    ) -> Result<Joints, Stop> {
        let mut goal_states = Vec::new();
        let mut exact = Vec::new();
        for &q in targets {
            if let Some(s) = self.snap(q) {
                goal_states.push(s);
                exact.push((s, q));
            }
        }
        if goal_states.is_empty() {
            return Err(Stop::Unreachable {
                phase,
                gave_up: false,
                reason:
                    "no lattice state next to the target can be reached from it in a straight move"
                        .to_string(),
            });
        }
        let here = self.target;
        let start = self.snap(here).ok_or(Stop::Blocked { phase })?;
        self.straight(phase, &[here, self.lattice.joints(start)])?;
        let goal = Goal::new(&self.lattice, &goal_states);
        planner.retarget(goal.clone());
        let end = self.follow_plans(phase, start, &goal, planner)?;
        let q = exact
            .iter()
            .find(|(s, _)| *s == end)
            .map(|&(_, q)| q)
            .unwrap_or_else(|| self.lattice.joints(end));
        self.straight(phase, &[self.lattice.joints(end), q])?;
        Ok(q)
    }

    /// The lattice state next to `q` that the arm can reach from `q` in a
    /// straight move: the nearest, else the nearest corner of its cell.
    fn snap(&mut self, q: Joints) -> Option<StateId> {
        let nearest = self.lattice.nearest(q)?;
        let mut candidates = vec![nearest];
        let mut around = Vec::new();
        self.lattice.neighbors(nearest, &mut around);
        let dist = |l: &Lattice, s: StateId| (l.joints(s) - q).norm_squared();
        around.sort_by(|&x, &y| dist(&self.lattice, x).total_cmp(&dist(&self.lattice, y)));
        candidates.extend(around);
        candidates.into_iter().find(|&s| {
            self.oracle.state_free(s)
                && self
                    .oracle
                    .motion_free(q, self.lattice.joints(s), TableRule::Include)
        })
    }

    /// A vertical move of the gripper from `from` (joints) to `to`
    /// (gripper point), through inverse-kinematics samples on the same
    /// branch. Returns the final joints.
    fn vertical(
        &mut self,
        phase: &'static str,
        from: Joints,
        to: Point3<f64>,
        table: TableRule,
    ) -> Result<Joints, Stop> {
        let start = self.arm.forward(from);
        let n = ((to - start).norm() / VERTICAL_STEP).ceil().max(1.0) as usize;
        let mut points = vec![from];
        let mut prev = from;
        for k in 1..=n {
            let p = start + (to - start) * (k as f64 / n as f64);
            let next = self
                .arm
                .inverse(p)
                .solutions
                .into_iter()
                .min_by(|a, b| a.distance(prev).total_cmp(&b.distance(prev)))
                .ok_or(Stop::Blocked { phase })?;
            points.push(next);
            prev = next;
        }
        for w in points.windows(2) {
            if !self.oracle.motion_free(w[0], w[1], table) {
                self.event("WARN", &format!("{phase}: blocked by a known obstacle"));
                return Err(Stop::Blocked { phase });
            }
        }
        self.follow(&points);
        Ok(prev)
    }

    /// A checked straight joint move through `points`.
    fn straight(&mut self, phase: &'static str, points: &[Joints]) -> Result<(), Stop> {
        for w in points.windows(2) {
            if w[0].distance(w[1]) > 0.0 && !self.oracle.motion_free(w[0], w[1], TableRule::Include)
            {
                self.event("WARN", &format!("{phase}: blocked by a known obstacle"));
                return Err(Stop::Blocked { phase });
            }
        }
        self.follow(points);
        Ok(())
    }

    /// Follows `points` to the end without sensing.
    fn follow(&mut self, points: &[Joints]) {
        let mut f = Follower::new(points, self.max_speed, self.max_accel, 0.0);
        while !f.done() {
            self.tick(&mut f);
        }
    }

    /// Plans, follows and replans towards `goal` until it is reached.
    fn follow_plans(
        &mut self,
        phase: &'static str,
        start: StateId,
        goal: &Goal,
        planner: &mut dyn Planner,
    ) -> Result<StateId, Stop> {
        let mut motion = MotionReport::new(phase);
        let mut current = start;
        // The target's speed and direction when the last plan was left.
        let mut speed = 0.0;
        let mut heading: Option<(Joints, Joints)> = None;
        let mut first = true;
        self.expanded_once.clear();
        // Sense where we stand before the first plan.
        if self.sense(planner) {
            motion.discoveries += 1;
        }
        loop {
            let plan = planner.plan(&mut self.oracle, current);
            motion.expansions += plan.expansions;
            motion.plan_time_s += plan.time_s;
            if first {
                first = false;
            } else {
                motion.replans += 1;
                motion.replan_expansions += plan.expansions;
            }
            for &s in planner.expanded() {
                if self.expanded_once.insert(s) {
                    motion.expanded_states += 1;
                }
            }
            motion.plans.push(PlanReport {
                outcome: plan.outcome,
                moves: plan.path.len().saturating_sub(1) as u64,
                cost: plan.cost.is_finite().then_some(plan.cost),
                expansions: plan.expansions,
                time_s: plan.time_s,
                // On a copy of the oracle: the check decides edges the
                // planner never asked about, and the run's oracle counts
                // are the planner's work.
                confirmed: (plan.outcome != Outcome::Found && self.options.verify_verdicts).then(
                    || !planning::connectivity(&mut self.oracle.clone(), current, goal).connected(),
                ),
            });
            let expanded: Vec<Point3<f64>> = planner
                .expanded()
                .iter()
                .map(|&s| self.lattice.gripper(s))
                .collect();
            self.rec.expanded(&expanded);
            if plan.outcome != Outcome::Found {
                let gave_up = plan.outcome == Outcome::GaveUp;
                let reason = self.why_no_path(current, goal, gave_up);
                self.event(
                    "ERROR",
                    &format!(
                        "{phase}: {} after {} expansions: {reason}",
                        if gave_up {
                            "search gave up"
                        } else {
                            "goal unreachable"
                        },
                        plan.expansions
                    ),
                );
                self.motions.push(motion);
                return Err(Stop::Unreachable {
                    phase,
                    gave_up,
                    reason,
                });
            }
            self.event(
                "INFO",
                &format!(
                    "{phase}: plan of {} moves, cost {:.3}, {} expansions",
                    plan.path.len() - 1,
                    plan.cost,
                    plan.expansions
                ),
            );
            let points: Vec<Point3<f64>> =
                plan.path.iter().map(|&s| self.lattice.gripper(s)).collect();
            self.rec.plan(&points);
            if plan.path.len() == 1 {
                break;
            }
            let joints: Vec<Joints> = plan.path.iter().map(|&s| self.lattice.joints(s)).collect();
            let v0 = trajectory::entry_speed(speed, heading, &joints);
            let mut f = Follower::new(&joints, self.max_speed, self.max_accel, v0);
            let mut replan = false;
            let mut i = 0;
            // The contact sensor checks each move before it is made.
            if self.touches_next(planner, &joints, i, &plan.path) {
                motion.discoveries += 1;
                continue;
            }
            while !f.done() {
                if !self.tick(&mut f) {
                    continue;
                }
                i = f.reached();
                current = plan.path[i];
                self.steps += 1;
                motion.steps += 1;
                if self.sense(planner) {
                    motion.discoveries += 1;
                    replan = true;
                    break;
                }
                if i + 1 < plan.path.len() && self.touches_next(planner, &joints, i, &plan.path) {
                    motion.discoveries += 1;
                    replan = true;
                    break;
                }
            }
            speed = f.speed();
            heading = (i > 0).then(|| (joints[i - 1], joints[i]));
            // A plan may end short of the goal (the seed rule's climb):
            // then plan on from where it ended.
            if !replan && goal.contains(current) {
                break;
            }
        }
        self.motions.push(motion);
        Ok(current)
    }

    /// Why a plan from `start` to `goal` found no path, in words: a blocked
    /// start, every goal state blocked, or no way between them.
    fn why_no_path(&mut self, start: StateId, goal: &Goal, gave_up: bool) -> String {
        if let Some(b) = self.oracle.blocker(start) {
            let margin = self.loaded.scene.planner.margin;
            let mut why = format!("the start (the arm where it stands) is blocked: {b}");
            if b != Blocker::Contact {
                why += &format!(
                    " ({:.2} mm away, planner.margin is {:.2} mm)",
                    self.oracle.clearance(start) * 1e3,
                    margin * 1e3
                );
            }
            if b == Blocker::Obstacle && self.options.sensor == SensorModel::Proximity {
                why += &format!(
                    "; the sensor reports whole voxels of sensor.voxel = {} m, which stand up to a voxel proud of the surface",
                    self.loaded.scene.sensor.voxel
                );
                if self.sensor.imperfection().is_some() {
                    why += "; the sensor is imperfect: what blocks it may be displaced, a phantom or a late reading";
                }
            }
            return why;
        }
        let mut blockers: Vec<Blocker> = goal
            .states()
            .iter()
            .filter_map(|&g| self.oracle.blocker(g))
            .collect();
        if blockers.len() == goal.states().len() {
            blockers.sort();
            blockers.dedup();
            let list: Vec<String> = blockers.iter().map(Blocker::to_string).collect();
            return format!(
                "every goal state ({} inverse-kinematics solution(s) on the lattice) is blocked: {}",
                goal.states().len(),
                list.join("; ")
            );
        }
        if gave_up {
            format!(
                "the search hit planner.max_expansions ({}) before finding a path",
                self.loaded.scene.planner.max_expansions
            )
        } else {
            "start and goal are free, but no path joins them through what is known".to_string()
        }
    }

    /// Senses at the arm's actual configuration; tells the planner what
    /// changed. Returns whether anything new was found.
    fn sense(&mut self, planner: &mut dyn Planner) -> bool {
        let q = self.world.joints();
        let reading = self.sensor.sense(self.oracle.geometry(), q);
        self.rec.sensor(&reading.rays);
        // The rays show when the sensor looked; the planner hears of it
        // `latency_steps` lattice moves later.
        let reading = match &mut self.delay {
            Some(line) => {
                line.push(self.steps, reading);
                Reading::merged(line.due(self.steps))
            }
            None => reading,
        };
        let Some(discovery) = reading.discovery else {
            return false;
        };
        self.first_news_step.get_or_insert(self.steps);
        let before = self.oracle.world().solids().len();
        let t = Instant::now();
        let changed = self.oracle.discover(&discovery);
        self.discover_time += t.elapsed().as_secs_f64();
        let solids = &self.oracle.world().solids()[before..];
        self.rec.known(before, solids);
        if self.sensor.imperfection().is_some() {
            self.rec
                .reported(before, &reading.reported, &reading.phantoms);
        }
        self.event(
            "WARN",
            &format!(
                "obstacle found: {} new solid(s), {} planned edge(s) blocked",
                solids.len(),
                changed.len()
            ),
        );
        let t = Instant::now();
        planner.update(&mut self.oracle, &changed);
        self.update_time += t.elapsed().as_secs_f64();
        true
    }

    /// The contact sensor's check of the move `path[i] -> path[i + 1]`;
    /// a touch removes the target state and returns true.
    fn touches_next(
        &mut self,
        planner: &mut dyn Planner,
        joints: &[Joints],
        i: usize,
        path: &[StateId],
    ) -> bool {
        if self.sensor.model() != SensorModel::Contact || i + 1 >= joints.len() {
            return false;
        }
        if !self
            .sensor
            .would_touch(self.oracle.geometry(), joints[i], joints[i + 1])
        {
            return false;
        }
        let t = Instant::now();
        let changed = self.oracle.block(path[i + 1]);
        self.discover_time += t.elapsed().as_secs_f64();
        let p = self.lattice.gripper(path[i + 1]);
        self.rec.sensor(&[(self.lattice.gripper(path[i]), p)]);
        self.event(
            "WARN",
            &format!("contact ahead: state {} removed", path[i + 1]),
        );
        let t = Instant::now();
        planner.contact(&mut self.oracle, path[i + 1], &changed);
        self.update_time += t.elapsed().as_secs_f64();
        true
    }

    /// One physics step along `f`; returns whether a vertex was reached.
    fn tick(&mut self, f: &mut Follower) -> bool {
        let dt = 1.0 / RATE_HZ as f64;
        let (q, qdot, hit) = f.advance(dt);
        self.target = q;
        self.world.set_targets(q, qdot);
        self.world.step();
        self.ticks += 1;
        self.observe();
        hit
    }

    /// Holds the current target for `seconds`.
    fn settle(&mut self, seconds: f64) {
        self.world
            .set_targets(self.target, Joints::new(0.0, 0.0, 0.0));
        let n = (seconds * RATE_HZ as f64).round() as u64;
        for _ in 0..n {
            self.world.step();
            self.ticks += 1;
            self.observe();
        }
    }

    /// Measures tracking and path length after a step; records.
    fn observe(&mut self) {
        let actual = self.world.joints();
        let gripper = self.arm.forward(actual);
        let error = (gripper - self.arm.forward(self.target)).norm();
        self.max_tracking = self.max_tracking.max(error);
        self.path_length += (gripper - self.last_gripper).norm();
        self.last_gripper = gripper;
        if self.ticks.is_multiple_of(RECORD_EVERY) {
            self.record(false);
        }
    }

    fn record(&self, force: bool) {
        if !self.rec.is_enabled() && !force {
            return;
        }
        self.rec.set_time(self.steps, self.world.time());
        let actual = self.world.joints();
        let mut parts = Vec::new();
        self.oracle
            .geometry()
            .with_load(None)
            .parts(actual, &mut parts);
        self.rec.arm(&parts);
        let (center, yaw) = self.world.body_pose();
        self.rec.body(center, yaw, self.world.body_half_extents());
        let error = (self.arm.forward(actual) - self.arm.forward(self.target)).norm();
        self.rec.joints(self.target, actual, error);
        self.rec.trail(self.arm.forward(actual));
    }

    /// Attaches the body if the suction cup is on it.
    fn grasp(&mut self) -> Result<(), Stop> {
        let geometry = self.oracle.geometry().clone();
        let tip = self.world.tool_tip(&geometry);
        let (center, _) = self.world.body_pose();
        let top = center + Vector3::z() * self.world.body_half_extents()[2];
        let distance = (tip - top).norm() - geometry.tool_radius;
        if distance > 0.01 {
            self.event(
                "ERROR",
                &format!(
                    "grasp failed: the body is {:.1} mm from the suction cup",
                    distance * 1e3
                ),
            );
            return Err(Stop::GraspFailed {
                distance_m: distance,
            });
        }
        self.world.grasp();
        self.event("INFO", "grasp");
        Ok(())
    }

    /// The body as the arm now holds it, measured in the twin.
    fn load(&self) -> Load {
        let (center, yaw) = self.world.body_pose();
        let q = self.world.joints();
        let geometry = self.oracle.geometry();
        let d = center - geometry.tool_tip(q);
        let arm_yaw = self.arm.base_yaw + q.yaw;
        let (s, c) = arm_yaw.sin_cos();
        Load {
            half_extents: self.world.body_half_extents(),
            yaw_offset: yaw - arm_yaw,
            offset: [c * d.x + s * d.y, -s * d.x + c * d.y, d.z],
        }
    }

    fn report(&mut self, outcome: Result<(), Stop>, wall_time_s: f64) -> RunReport {
        let scene = &self.loaded.scene;
        let (reached, outcome_name, failed_phase, reason) = match &outcome {
            Ok(()) => (true, RunOutcome::Placed, None, None),
            Err(Stop::Unreachable {
                phase,
                gave_up,
                reason,
            }) => (
                false,
                if *gave_up {
                    RunOutcome::GaveUp
                } else {
                    RunOutcome::Unreachable
                },
                Some(phase.to_string()),
                Some(reason.clone()),
            ),
            Err(Stop::Blocked { phase }) => (
                false,
                RunOutcome::Blocked,
                Some(phase.to_string()),
                Some(
                    "a straight move off the lattice (onto it, off it, down or up) comes within the margin of a known obstacle"
                        .to_string(),
                ),
            ),
            Err(Stop::GraspFailed { distance_m }) => (
                false,
                RunOutcome::GraspFailed,
                Some("grasp".into()),
                Some(format!(
                    "the body is {:.1} mm from the suction cup",
                    distance_m * 1e3
                )),
            ),
        };
        let (center, _) = self.world.body_pose();
        let b = self.calibration.b.truth.unwrap_or(self.calibration.b.table);
        let bottom = center - Vector3::z() * self.world.body_half_extents()[2];
        let placement = (bottom - Point3::new(b.x, b.y, 0.0)).norm();
        let collisions = self.world.collisions();
        let sum = |f: fn(&MotionReport) -> u64| self.motions.iter().map(f).sum::<u64>();
        let verdict = if reached { "placed" } else { "not placed" };
        self.event(
            if reached { "INFO" } else { "ERROR" },
            &format!(
                "verdict: {verdict} ({outcome_name}); {} collision(s); placement error {:.1} mm",
                collisions.len(),
                placement * 1e3
            ),
        );
        RunReport {
            scene: scene.name.clone(),
            planner: self.options.planner,
            sensor: self.options.sensor,
            reached,
            steps: self.steps,
            replans: sum(|m| m.replans),
            expansions: sum(|m| m.expansions),
            replan_expansions: sum(|m| m.replan_expansions),
            expanded_states: sum(|m| m.expanded_states),
            plan_time_s: self.motions.iter().map(|m| m.plan_time_s).sum::<f64>() + self.update_time,
            path_length_m: self.path_length,
            discovered_obstacles: self.sensor.discovered_obstacles() as u64,
            collisions: collisions.len() as u64,
            collision_log: collisions
                .iter()
                .map(|c| format!("{} touched {} at {:.3} s", c.ours, c.theirs, c.time_s))
                .collect(),
            placement_error_m: reached.then_some(placement),
            calibration_error_m: self.calibration.error_m(),
            sim_time_s: self.world.time(),
            wall_time_s,
            outcome: outcome_name,
            failed_phase,
            reason,
            max_tracking_error_m: self.max_tracking,
            oracle_state_queries: self.oracle.stats().state_queries,
            oracle_split_queries: self.oracle.stats().split_queries,
            update_time_s: self.update_time,
            known_solids: self.oracle.world().solids().len() as u64,
            obstacles: self.options.obstacles.len() as u64,
            discover_time_s: self.discover_time,
            sensing: self.sensor.imperfection().map(|_| {
                let stats = self.sensor.stats();
                SensingReport {
                    readings: stats.readings,
                    reported_cells: stats.reported_cells,
                    phantom_cells: stats.phantom_cells,
                    dropped_samples: stats.dropped_samples,
                    dead_zone_discards: stats.dead_zone_discards,
                    first_news_step: self.first_news_step,
                    undelivered_readings: self
                        .delay
                        .as_ref()
                        .map_or(0, |line| line.in_flight() as u64),
                }
            }),
            motions: std::mem::take(&mut self.motions),
            recording: None,
        }
    }
}
