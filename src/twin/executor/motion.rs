//! The motion primitives: onto and off the lattice, straight and vertical
//! moves checked against what is known, following a trajectory in physics,
//! holding still, the grasp; and what each physics step measures and
//! records.

use super::{Descent, Executor, NO_STEP_OFF, Stop, VERTICAL_STEP, record_every};
use crate::kinematics::{Arm, Joints};
use crate::planning::{CollisionOracle, Goal, Lattice, Load, Planner, StateId, TableRule};
use crate::report::{Level, Phase};
use crate::scene::SensorModel;
use crate::twin::trajectory::Follower;
use nalgebra::{Point3, Vector3};

impl Executor<'_> {
    /// Moves to the lattice state nearest an inverse-kinematics solution of
    /// `point`, then onto the exact solution. Returns it.
    pub(super) fn go_above(
        &mut self,
        planner: &mut dyn Planner,
        phase: Phase,
        point: Point3<f64>,
        then: Descent,
    ) -> Result<Joints, Stop> {
        let solutions = self.cell.arm.inverse(point).solutions;
        self.reach(planner, phase, &solutions, Some(then))
    }

    /// Moves to configuration `q` through the lattice.
    pub(super) fn go_to(
        &mut self,
        planner: &mut dyn Planner,
        phase: Phase,
        q: Joints,
    ) -> Result<Joints, Stop> {
        self.reach(planner, phase, &[q], None)
    }

    /// Snap onto the lattice, plan and follow to the states nearest any of
    /// `targets`, then step off onto the exact target reached.
    pub(super) fn reach(
        &mut self,
        planner: &mut dyn Planner,
        phase: Phase,
        targets: &[Joints],
        then: Option<Descent>,
    ) -> Result<Joints, Stop> {
        let exact = self.snap_targets(phase, targets)?;
        let here = self.cell.target;
        let start = self.snap(here).ok_or(Stop::Blocked { phase })?;
        self.straight(planner, phase, &[here, self.cell.lattice.joints(start)])?;
        let states: Vec<StateId> = exact.iter().map(|&(s, _)| s).collect();
        let goal = self.goal(&states, start);
        planner.retarget(goal.clone());
        let (end, exact) =
            self.follow_plans(phase, start, (goal, exact), (targets, then), planner)?;
        let q = exact
            .iter()
            .find(|(s, _)| *s == end)
            .map(|&(_, q)| q)
            .unwrap_or_else(|| self.cell.lattice.joints(end));
        self.straight(planner, phase, &[self.cell.lattice.joints(end), q])?;
        Ok(q)
    }

    /// The lattice state next to each of `targets` that the arm can step
    /// off onto it from ([`snap_onto`]), with the target; unreachable when
    /// no target has one.
    fn snap_targets(
        &mut self,
        phase: Phase,
        targets: &[Joints],
    ) -> Result<Vec<(StateId, Joints)>, Stop> {
        let exact = snap_all(
            &self.cell.lattice,
            &mut self.cell.oracle,
            targets,
            CollisionOracle::state_free,
        );
        if exact.is_empty() {
            return Err(Stop::Unreachable {
                phase,
                gave_up: false,
                reason: NO_STEP_OFF.to_string(),
            });
        }
        Ok(exact)
    }

    /// The goal of a motion from `start` to any of `states`, with its
    /// free-space cost-to-go if the planner uses one. The table is made for
    /// the empty arm even while it carries the body: a cost with less arm
    /// in the way is still a lower bound, and the body's pose in the
    /// gripper differs from run to run, which would make a table per run.
    pub(super) fn goal(&self, states: &[StateId], start: StateId) -> Goal {
        let lattice = &self.cell.lattice;
        let goal = Goal::new(lattice, states);
        let scene = &self.cell.loaded.scene;
        if !self.cell.options.planner.uses_free_space(&scene.planner) {
            return goal;
        }
        let table = self.cell.options.free_space.table(
            lattice,
            &self.cell.oracle.empty_geometry(),
            &scene.table,
            scene.planner.margin,
            goal.states(),
            start,
        );
        goal.with_free_space(table)
    }

    /// The lattice state next to `q` that the arm can reach from `q` in a
    /// straight move: the nearest, else the nearest corner of its cell.
    pub(super) fn snap(&mut self, q: Joints) -> Option<StateId> {
        snap_onto(
            &self.cell.lattice,
            &mut self.cell.oracle,
            q,
            CollisionOracle::state_free,
        )
    }

    /// A vertical move of the gripper from `from` (joints) to `to`
    /// (gripper point), through inverse-kinematics samples on the same
    /// branch. Returns the final joints.
    pub(super) fn vertical(
        &mut self,
        planner: &mut dyn Planner,
        phase: Phase,
        from: Joints,
        to: Point3<f64>,
        table: TableRule,
    ) -> Result<Joints, Stop> {
        let points = vertical_points(&self.cell.arm, from, to).ok_or(Stop::Blocked { phase })?;
        self.checked_move(planner, phase, &points, table)?;
        Ok(*points.last().unwrap_or(&from))
    }

    /// A checked straight joint move through `points`.
    pub(super) fn straight(
        &mut self,
        planner: &mut dyn Planner,
        phase: Phase,
        points: &[Joints],
    ) -> Result<(), Stop> {
        self.checked_move(planner, phase, points, TableRule::Include)
    }

    /// Makes the straight move through `points` once it keeps the margin
    /// from what is known ([`Executor::clear_or_hold`]); with a sensor
    /// clock, a reading that finds the rest of it no longer clear stops
    /// the arm where it is, to wait or give up from there.
    fn checked_move(
        &mut self,
        planner: &mut dyn Planner,
        phase: Phase,
        points: &[Joints],
        table: TableRule,
    ) -> Result<(), Stop> {
        let mut rest = points.to_vec();
        let mut backed = 0;
        // One hold budget for the whole move, however often it backs away.
        let mut held = Hold::default();
        loop {
            if !self.clear_or_hold(planner, phase, &rest, table, &mut held)? {
                // Something came within the margin of the arm holding on
                // the way: back to where the move began, and again from
                // there once it is clear.
                let here = self.cell.target;
                let done = points.len() - rest.len().min(points.len());
                let mut back = vec![here];
                back.extend(points[..=done.min(points.len() - 1)].iter().rev());
                let moved = here.distance(points[0]) > 0.0;
                if moved && backed < super::MAX_MOVE_RETREATS && self.back_off(phase, &back) {
                    backed += 1;
                    rest = points.to_vec();
                }
                continue;
            }
            match self.follow_watching(planner, &rest, table) {
                None => return Ok(()),
                Some(left) => {
                    self.event(
                        Level::Warn,
                        &format!("{phase}: stopped: the rest of the move is no longer clear"),
                    );
                    rest = left;
                }
            }
        }
    }

    /// Returns `Ok(true)` once the move through `points` keeps the margin
    /// from all that is known, holding still while an obstacle that moves
    /// may clear it (see [`Executor::hold`]); `Ok(false)` when, holding,
    /// something known came within the margin of the arm; blocked when the
    /// way does not clear.
    fn clear_or_hold(
        &mut self,
        planner: &mut dyn Planner,
        phase: Phase,
        points: &[Joints],
        table: TableRule,
        held: &mut Hold,
    ) -> Result<bool, Stop> {
        loop {
            let clear = self.known_clear(points, table);
            if clear && !self.felt_ahead(points) {
                return Ok(true);
            }
            if clear {
                self.event(
                    Level::Warn,
                    &format!("{phase}: the contact sensor felt an obstacle ahead"),
                );
                return Err(Stop::Blocked { phase });
            }
            if !self.hold(planner, phase, held) {
                self.event(
                    Level::Warn,
                    &format!("{phase}: blocked by a known obstacle"),
                );
                return Err(Stop::Blocked { phase });
            }
            if self.endangered() {
                held.moving();
                return Ok(false);
            }
        }
    }

    /// Whether the contact sensor finds that the straight move through
    /// `points` would bring the arm within the margin of a hidden
    /// obstacle. It checks every lattice move before it is made; a
    /// straight move (down to A or B, up, onto or off the lattice) is
    /// checked too, or a box beside A that no lattice move came near would
    /// be met on the way down. Nothing for the other sensors, whose
    /// knowledge the move was checked against.
    fn felt_ahead(&mut self, points: &[Joints]) -> bool {
        if self.cell.sensor.model() != SensorModel::Contact {
            return false;
        }
        let geometry = self.cell.oracle.geometry();
        points.windows(2).any(|w| {
            w[0].distance(w[1]) > 0.0 && self.cell.sensor.would_touch(geometry, w[0], w[1])
        })
    }

    /// Follows `points` to the end without sensing.
    pub(super) fn follow(&mut self, points: &[Joints]) {
        let mut f = Follower::new(points, self.cell.max_speed, self.cell.max_accel, 0.0);
        while !f.done() {
            self.tick(&mut f);
        }
    }

    /// One physics step along `f`; returns whether a vertex was reached.
    pub(super) fn tick(&mut self, f: &mut Follower) -> bool {
        let (q, qdot, hit) = f.advance(self.cell.world.dt());
        self.cell.target = q;
        self.cell.world.set_targets(q, qdot);
        self.cell.world.step();
        self.stats.ticks += 1;
        self.observe();
        hit
    }

    /// Holds the current target for `seconds`.
    pub(super) fn settle(&mut self, seconds: f64) {
        self.settle_until(seconds, |_| false);
    }

    /// Holds the current target for up to `seconds`, stopping after the
    /// first physics step at which `stop` says so; returns the time held.
    pub(super) fn settle_until(
        &mut self,
        seconds: f64,
        mut stop: impl FnMut(&mut Self) -> bool,
    ) -> f64 {
        self.cell
            .world
            .set_targets(self.cell.target, Joints::new(0.0, 0.0, 0.0));
        let n = (seconds * f64::from(self.cell.world.rate_hz())).round() as u64;
        for k in 1..=n {
            self.cell.world.step();
            self.stats.ticks += 1;
            self.observe();
            if stop(self) {
                return k as f64 * self.cell.world.dt();
            }
        }
        n as f64 * self.cell.world.dt()
    }

    /// Whether the straight move through `points` keeps the margin from
    /// what is known.
    pub(super) fn known_clear(&mut self, points: &[Joints], table: TableRule) -> bool {
        points
            .windows(2)
            .all(|w| w[0].distance(w[1]) == 0.0 || self.cell.oracle.motion_free(w[0], w[1], table))
    }

    /// Measures tracking and path length after a step; records.
    pub(super) fn observe(&mut self) {
        let actual = self.cell.world.joints();
        let gripper = self.cell.arm.forward(actual);
        let error = (gripper - self.cell.arm.forward(self.cell.target)).norm();
        self.stats.max_tracking = self.stats.max_tracking.max(error);
        self.stats.path_length += (gripper - self.stats.last_gripper).norm();
        self.stats.last_gripper = gripper;
        self.separate();
        if self
            .stats
            .ticks
            .is_multiple_of(record_every(self.cell.world.rate_hz()))
        {
            self.record(false);
        }
    }

    /// Measures how near the obstacles that move came to the arm at this
    /// step: the run's least distance, and the time within the margin.
    fn separate(&mut self) {
        let margin = self.cell.oracle.margin();
        let best = self.stats.min_separation.unwrap_or(f64::INFINITY);
        // Pairs farther than both the least distance so far and the margin
        // change neither.
        let Some(d) = self.cell.world.moving_separation(best.max(margin)) else {
            return;
        };
        self.stats.min_separation = Some(best.min(d));
        if d < margin {
            self.stats.under_margin += self.cell.world.dt();
        }
    }

    pub(super) fn record(&self, force: bool) {
        if !self.rec.is_enabled() && !force {
            return;
        }
        self.rec.set_time(self.stats.steps, self.cell.world.time());
        let actual = self.cell.world.joints();
        let mut parts = Vec::new();
        self.cell
            .oracle
            .geometry()
            .with_load(None)
            .parts(actual, &mut parts);
        self.rec.arm(&parts);
        let (center, yaw) = self.cell.world.body_pose();
        self.rec
            .body(center, yaw, self.cell.world.body_half_extents());
        let now = self.cell.world.time();
        for (i, o) in self.cell.options.obstacles.iter().enumerate() {
            if o.is_moving() {
                self.rec.moving_obstacle(i, o, o.pose_at(now));
            }
        }
        let error =
            (self.cell.arm.forward(actual) - self.cell.arm.forward(self.cell.target)).norm();
        self.rec.joints(self.cell.target, actual, error);
        self.rec.trail(self.cell.arm.forward(actual));
        if let Some(d) = self.cell.world.moving_separation(f64::INFINITY)
            && d.is_finite()
        {
            self.rec.separation(d);
        }
    }

    /// Attaches the body if the suction cup is on it.
    pub(super) fn grasp(&mut self) -> Result<(), Stop> {
        let geometry = self.cell.oracle.geometry().clone();
        let tip = self.cell.world.tool_tip(&geometry);
        let (center, _) = self.cell.world.body_pose();
        let top = center + Vector3::z() * self.cell.world.body_half_extents()[2];
        let distance = (tip - top).norm() - geometry.tool_radius;
        if distance > 0.01 {
            self.event(
                Level::Error,
                &format!(
                    "grasp failed: the body is {:.1} mm from the suction cup",
                    distance * 1e3
                ),
            );
            return Err(Stop::GraspFailed {
                distance_m: distance,
            });
        }
        self.cell.world.grasp();
        self.event(Level::Info, "grasp");
        Ok(())
    }

    /// The body as the arm now holds it, measured in the twin.
    pub(super) fn load(&self) -> Load {
        let (center, yaw) = self.cell.world.body_pose();
        let q = self.cell.world.joints();
        let geometry = self.cell.oracle.geometry();
        let d = center - geometry.tool_tip(q);
        let arm_yaw = self.cell.arm.base_yaw + q.yaw;
        let (s, c) = arm_yaw.sin_cos();
        Load {
            half_extents: self.cell.world.body_half_extents(),
            yaw_offset: yaw - arm_yaw,
            offset: [c * d.x + s * d.y, -s * d.x + c * d.y, d.z],
        }
    }
}

/// The lattice state next to `q` that the arm can reach from `q` in a
/// straight move, by what `oracle` knows (a state's freedom by `free`):
/// the nearest, else the nearest corner of its cell.
pub(super) fn snap_onto(
    lattice: &Lattice,
    oracle: &mut CollisionOracle,
    q: Joints,
    free: fn(&mut CollisionOracle, StateId) -> bool,
) -> Option<StateId> {
    let nearest = lattice.nearest(q)?;
    let mut candidates = vec![nearest];
    let mut around = Vec::new();
    lattice.neighbors(nearest, &mut around);
    let dist = |s: StateId| (lattice.joints(s) - q).norm_squared();
    around.sort_by(|&x, &y| dist(x).total_cmp(&dist(y)));
    candidates.extend(around);
    candidates
        .into_iter()
        .find(|&s| free(oracle, s) && oracle.motion_free(q, lattice.joints(s), TableRule::Include))
}

/// Each of `targets` with its state from [`snap_onto`], where it has one.
pub(super) fn snap_all(
    lattice: &Lattice,
    oracle: &mut CollisionOracle,
    targets: &[Joints],
    free: fn(&mut CollisionOracle, StateId) -> bool,
) -> Vec<(StateId, Joints)> {
    targets
        .iter()
        .filter_map(|&q| snap_onto(lattice, oracle, q, free).map(|s| (s, q)))
        .collect()
}

/// The joints of a vertical move of the gripper from `from` (joints) to
/// `to` (gripper point): inverse-kinematics samples every
/// [`VERTICAL_STEP`], each on the branch nearest the one before; `None`
/// where a sample has no solution.
pub(super) fn vertical_points(arm: &Arm, from: Joints, to: Point3<f64>) -> Option<Vec<Joints>> {
    let start = arm.forward(from);
    let n = ((to - start).norm() / VERTICAL_STEP).ceil().max(1.0) as usize;
    let mut points = vec![from];
    let mut prev = from;
    for k in 1..=n {
        let p = start + (to - start) * (k as f64 / n as f64);
        let next = arm
            .inverse(p)
            .solutions
            .into_iter()
            .min_by(|a, b| a.distance(prev).total_cmp(&b.distance(prev)))?;
        points.push(next);
        prev = next;
    }
    Some(points)
}

/// A motion's holding so far: how long it held, and whether it holds now.
#[derive(Debug, Default)]
pub(super) struct Hold {
    /// Simulated seconds held in all.
    pub(super) total: f64,
    /// Whether the arm holds now.
    pub(super) holding: bool,
}

impl Hold {
    /// The arm moves again: a later hold is a new one.
    pub(super) fn moving(&mut self) {
        self.holding = false;
    }
}
