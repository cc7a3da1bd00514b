//! The replanning loop: plan, follow, sense, replan until the goal is
//! reached or no path is left, and the words for why none is.

use super::motion::{Hold, snap_all, vertical_points};
use super::{Descent, Executor, HOLD_STEP, NO_STEP_OFF, Stop};

use crate::kinematics::Joints;
use crate::planning::{self, Blocker, CollisionOracle, Goal, Outcome, Planner, StateId, TableRule};
use crate::report::{Level, MotionReport, Phase, PlanReport};
use crate::scene::SensorModel;
use crate::twin::sensor::Reading;
use crate::twin::trajectory::{self, Follower};
use nalgebra::Point3;
use std::time::Instant;

/// The most lattice moves one motion makes before the run gives up: a
/// whole run of the docs' sweeps makes at most 54, so only an arm sent
/// to and fro by a map that keeps changing comes near it.
const MAX_MOTION_MOVES: u64 = 500;

/// The most times one motion backs away from an obstacle that came within
/// the margin before it only holds (and, stopped between two states,
/// gives up): a box that follows the arm about cannot keep it moving for
/// ever. The docs' sweeps back away at most 3 times in a run.
const MAX_MOTION_RETREATS: u32 = 20;

impl Executor<'_> {
    /// Plans, follows and replans towards `goal` (its states, each with
    /// the target it steps off to) until it is reached; returns where,
    /// with the goal's states and targets as they were then.
    ///
    /// In a world that stays still, what the sensor finds can rule out
    /// the step off the lattice from a goal state. Before each plan (the
    /// first too: the reading where the arm stands may already show it),
    /// [`Executor::usable_goals`] drops such states, so the search aims at
    /// states the arm can use, and the motion stops with the verdict the
    /// object sensor gives at the outset when no state next to any target
    /// serves. Searching on for a state that could not be used had single
    /// plans expand 800,000 states on the way round a box.
    pub(super) fn follow_plans(
        &mut self,
        phase: Phase,
        start: StateId,
        (mut goal, mut exact): (Goal, Vec<(StateId, Joints)>),
        (targets, then): (&[Joints], Option<Descent>),
        planner: &mut dyn Planner,
    ) -> Result<(StateId, Vec<(StateId, Joints)>), Stop> {
        let mut motion = MotionReport::new(phase);
        let mut current = start;
        // The target's speed and direction when the last plan was left.
        let mut speed = 0.0;
        let mut heading: Option<(Joints, Joints)> = None;
        let mut first = true;
        let mut held = Hold::default();
        let mut retreats = 0;
        let original = exact.clone();
        self.cell.expanded_once.clear();
        // Sense where we stand before the first plan.
        if self.sense(planner) {
            motion.discoveries += 1;
        }
        loop {
            if !self.cell.changing {
                // From the motion's own goal each time: a map that weighs
                // evidence may free what ruled a state out.
                let imperfect = self.cell.sensor.imperfection().is_some();
                let now = match self.usable_goals(&original, targets, then) {
                    Usable::All => original.clone(),
                    Usable::Some(kept) => kept,
                    // What rules every target out may be noise or a
                    // phantom, which readings from nearer can free: the
                    // search goes on to the whole goal. Stopping here
                    // placed 9 % at 1.5-2 cm of noise, against 21 %.
                    Usable::NoDescent(_) | Usable::None if imperfect => original.clone(),
                    Usable::NoDescent(descent) => {
                        self.event(
                            Level::Warn,
                            &format!(
                                "{}: blocked by a known obstacle, seen before the arm got there",
                                descent.phase
                            ),
                        );
                        self.stats.motions.push(motion);
                        return Err(Stop::Blocked {
                            phase: descent.phase,
                        });
                    }
                    Usable::None => {
                        self.event(
                            Level::Error,
                            &format!("{phase}: goal unreachable: {NO_STEP_OFF}"),
                        );
                        self.stats.motions.push(motion);
                        return Err(Stop::Unreachable {
                            phase,
                            gave_up: false,
                            reason: NO_STEP_OFF.to_string(),
                        });
                    }
                };
                if now != exact {
                    exact = now;
                    let states: Vec<StateId> = exact.iter().map(|&(s, _)| s).collect();
                    goal = self.goal(&states, current);
                    planner.retarget(goal.clone());
                }
            }
            // Timed here, not taken from the plan: a planner's own
            // `time_s` may be anything (a custom one may leave it 0).
            let called = Instant::now();
            let mut plan = planner.plan(&mut self.cell.oracle, current);
            plan.time_s = called.elapsed().as_secs_f64();
            motion.expansions += plan.expansions;
            motion.plan_time_s += plan.time_s;
            if first {
                first = false;
            } else {
                motion.replans += 1;
                motion.replan_expansions += plan.expansions;
            }
            for &s in planner.expanded() {
                if self.cell.expanded_once.insert(s) {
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
                confirmed: (plan.outcome != Outcome::Found && self.cell.options.verify_verdicts)
                    .then(|| {
                        !planning::connectivity(&mut self.cell.oracle.clone(), current, &goal)
                            .connected()
                    }),
            });
            let expanded: Vec<Point3<f64>> = planner
                .expanded()
                .iter()
                .map(|&s| self.cell.lattice.gripper(s))
                .collect();
            self.rec.expanded(&expanded);
            if plan.outcome != Outcome::Found
                && let Some(s) = self.retreat_if_endangered(phase, &mut retreats)
            {
                // The start itself is what is blocked: where it can,
                // the arm backs away rather than wait there.
                current = s;
                speed = 0.0;
                heading = None;
                continue;
            }
            if plan.outcome != Outcome::Found && self.hold(planner, phase, &mut held) {
                motion.discoveries += 1;
                speed = 0.0;
                heading = None;
                if let Some(s) = self.retreat_if_endangered(phase, &mut retreats) {
                    current = s;
                }
                continue;
            }
            held.moving();
            if plan.outcome != Outcome::Found {
                let gave_up = plan.outcome == Outcome::GaveUp;
                let reason = self.why_no_path(current, &goal, gave_up);
                self.event(
                    Level::Error,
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
                self.stats.motions.push(motion);
                return Err(Stop::Unreachable {
                    phase,
                    gave_up,
                    reason,
                });
            }
            if motion.steps >= MAX_MOTION_MOVES {
                // Each plan is sound in what the map then says, but a map
                // that changes back and forth under the arm, or a planner
                // that paces, can send it to and fro for ever: a verdict,
                // not an endless run.
                let reason = format!(
                    "{} lattice moves without reaching the goal: what the sensor reports keeps changing the way",
                    motion.steps
                );
                return Err(self.give_up(phase, motion, reason));
            }
            self.event(
                Level::Info,
                &format!(
                    "{phase}: plan of {} moves, cost {:.3}, {} expansions",
                    plan.path.len() - 1,
                    plan.cost,
                    plan.expansions
                ),
            );
            let points: Vec<Point3<f64>> = plan
                .path
                .iter()
                .map(|&s| self.cell.lattice.gripper(s))
                .collect();
            self.rec.plan(&points);
            if plan.path.len() == 1 {
                break;
            }
            let joints: Vec<Joints> = plan
                .path
                .iter()
                .map(|&s| self.cell.lattice.joints(s))
                .collect();
            let v0 = trajectory::entry_speed(speed, heading, &joints);
            let mut f = Follower::new(&joints, self.cell.max_speed, self.cell.max_accel, v0);
            let mut replan = false;
            // A reading of the clock between states found something: the
            // next state replans whatever its own reading finds.
            let mut news = false;
            let mut stopped = false;
            let mut i = 0;
            // The contact sensor checks each move before it is made.
            if self.touches_next(planner, &joints, i, &plan.path) {
                motion.discoveries += 1;
                continue;
            }
            while !f.done() {
                if !self.tick(&mut f) {
                    if self.clocked_sense(planner) {
                        motion.discoveries += 1;
                        news = true;
                        let next = joints[(f.reached() + 1).min(joints.len() - 1)];
                        let here = self.cell.target;
                        if !self.cell.oracle.motion_free(here, next, TableRule::Include) {
                            stopped = true;
                            break;
                        }
                    }
                    continue;
                }
                i = f.reached();
                current = plan.path[i];
                self.stats.steps += 1;
                motion.steps += 1;
                if motion.steps >= MAX_MOTION_MOVES && !goal.contains(current) {
                    // Ends below, whatever a long plan has left.
                    replan = true;
                    break;
                }
                if self.sense(planner) || std::mem::take(&mut news) {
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
            if stopped {
                // Between two states, with the rest of the way to the
                // next no longer clear: off the edge to the clearest state
                // nearby, and plan on from there.
                // Where no such state can be reached yet, the arm holds
                // where it stopped while the world may change.
                retreats += 1;
                if retreats > MAX_MOTION_RETREATS {
                    // Boxes that keep coming at the arm would keep it
                    // backing away for ever: a verdict, not an endless run.
                    let reason = format!(
                        "stopped {} times on the way by an obstacle that moves without reaching the goal",
                        retreats
                    );
                    return Err(self.give_up(phase, motion, reason));
                }
                current = loop {
                    if let Some(s) = self.retreat(phase) {
                        break s;
                    }
                    if !self.hold(planner, phase, &mut held) {
                        self.stats.motions.push(motion);
                        return Err(Stop::Blocked { phase });
                    }
                };
                held.moving();
                speed = 0.0;
                heading = None;
                continue;
            }
            speed = f.speed();
            heading = (i > 0).then(|| (joints[i - 1], joints[i]));
            // A plan may end short of the goal (the seed rule's climb):
            // then plan on from where it ended.
            if !replan && goal.contains(current) {
                break;
            }
        }
        self.stats.motions.push(motion);
        Ok((current, exact))
    }

    /// Ends the motion `motion` with the verdict `gave_up`, for `reason`.
    fn give_up(&mut self, phase: Phase, motion: MotionReport, reason: String) -> Stop {
        self.event(Level::Error, &format!("{phase}: gave up after {reason}"));
        self.stats.motions.push(motion);
        Stop::Unreachable {
            phase,
            gave_up: true,
            reason,
        }
    }

    /// Backs the arm away ([`Executor::retreat`]) when something known
    /// came within the margin of it and the motion has `retreats` left
    /// below [`MAX_MOTION_RETREATS`]; the state it went to.
    fn retreat_if_endangered(&mut self, phase: Phase, retreats: &mut u32) -> Option<StateId> {
        if *retreats >= MAX_MOTION_RETREATS || !self.endangered() {
            return None;
        }
        let s = self.retreat(phase)?;
        *retreats += 1;
        Some(s)
    }

    /// Which of the goal states in `exact` (each with its target of
    /// `targets`) the arm can still use, by what is known now: all but
    /// those that are clear themselves while the step off the lattice to
    /// their target, or the descent `then` that follows from it, comes
    /// within the margin. A goal state that is itself blocked stays: the
    /// planner's verdict says so, and a verdict it gives can be checked
    /// (`--verify`). When no state is left: none if no target's descent is
    /// clear, or no state next to a target with a clear descent allows the
    /// step off to it; else the search goes on to the whole goal, as
    /// before. The executor's questions are not the planner's work: the
    /// oracle neither counts nor keeps their answers.
    fn usable_goals(
        &mut self,
        exact: &[(StateId, Joints)],
        targets: &[Joints],
        then: Option<Descent>,
    ) -> Usable {
        let (lattice, arm) = (&self.cell.lattice, &self.cell.arm);
        self.cell.oracle.uncounted(|oracle| {
            let descends = |oracle: &mut CollisionOracle, q: Joints| {
                then.is_none_or(|d| {
                    vertical_points(arm, q, d.to).is_some_and(|points| {
                        points.windows(2).all(|w| {
                            w[0].distance(w[1]) == 0.0 || oracle.motion_free(w[0], w[1], d.table)
                        })
                    })
                })
            };
            let kept: Vec<(StateId, Joints)> = exact
                .iter()
                .copied()
                .filter(|&(s, q)| {
                    !oracle.state_free_unkept(s)
                        || (oracle.motion_free(q, lattice.joints(s), TableRule::Include)
                            && descends(oracle, q))
                })
                .collect();
            if kept.len() == exact.len() {
                return Usable::All;
            }
            if !kept.is_empty() {
                return Usable::Some(kept);
            }
            let open: Vec<Joints> = targets
                .iter()
                .copied()
                .filter(|&q| descends(oracle, q))
                .collect();
            match then {
                Some(d) if open.is_empty() => Usable::NoDescent(d),
                _ if snap_all(lattice, oracle, &open, CollisionOracle::state_free_unkept)
                    .is_empty() =>
                {
                    Usable::None
                }
                _ => Usable::All,
            }
        })
    }

    /// Holds the arm still for [`HOLD_STEP`] and senses again, when an
    /// obstacle that moves may clear the way and the motion's hold time
    /// (`planner.max_hold_s`) is not used up; returns whether it held.
    pub(super) fn hold(
        &mut self,
        planner: &mut dyn Planner,
        phase: Phase,
        held: &mut Hold,
    ) -> bool {
        let budget = self.cell.loaded.scene.planner.max_hold_s;
        if !self.cell.changing || held.total + HOLD_STEP > budget + 1e-9 {
            return false;
        }
        if !held.holding {
            held.holding = true;
            self.stats.holds += 1;
            self.event(
                Level::Warn,
                &format!("{phase}: holding still: the way is blocked"),
            );
        }
        let start = self.cell.world.time();
        held.total += self.settle_watching(planner, HOLD_STEP);
        self.stats.held.push((start, self.cell.world.time()));
        // The clock read throughout; without one, a reading at the end.
        if self.cell.clock.is_none() {
            self.sense(planner);
        }
        true
    }

    /// Why a plan from `start` to `goal` found no path, in words: a blocked
    /// start, every goal state blocked, or no way between them.
    pub(super) fn why_no_path(&mut self, start: StateId, goal: &Goal, gave_up: bool) -> String {
        if let Some(b) = self.cell.oracle.blocker(start) {
            let margin = self.cell.loaded.scene.planner.margin;
            let mut why = format!("the start (the arm where it stands) is blocked: {b}");
            if b != Blocker::Contact {
                why += &format!(
                    " ({:.2} mm away, planner.margin is {:.2} mm)",
                    self.cell.oracle.clearance(start) * 1e3,
                    margin * 1e3
                );
            }
            if b == Blocker::Obstacle && self.cell.options.sensor == SensorModel::Proximity {
                why += &format!(
                    "; a perfect sensor's known surface stands at most {:.2} mm proud of the true one",
                    self.cell.sensor.cover() * 3f64.sqrt() * 1e3
                );
                if self.cell.sensor.imperfection().is_some() {
                    why += "; the sensor is imperfect: what blocks it may be displaced, a phantom or a late reading";
                }
            }
            return why;
        }
        let mut blockers: Vec<Blocker> = goal
            .states()
            .iter()
            .filter_map(|&g| self.cell.oracle.blocker(g))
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
                self.cell.loaded.scene.planner.max_expansions
            )
        } else {
            "start and goal are free, but no path joins them through what is known".to_string()
        }
    }

    /// Senses at the arm's actual configuration; tells the planner what
    /// changed. Returns whether anything new was found.
    pub(super) fn sense(&mut self, planner: &mut dyn Planner) -> bool {
        let q = self.cell.world.joints();
        // Moving obstacles are seen where they are now (the contact
        // sensor's checks until the next reading use the same time).
        self.cell.sensor.set_time(self.cell.world.time());
        let reading = self.cell.sensor.sense(self.cell.oracle.geometry(), q);
        self.rec.sensor(&reading.rays);
        if self.rec.is_enabled() {
            // The evidence behind what is known changes with every reading.
            let known = self.cell.oracle.world();
            let now: Vec<(usize, f64)> = (0..known.solids().len())
                .filter(|&i| known.solid_set().is_live(i))
                .map(|i| (i, self.probability(i)))
                .collect();
            self.rec.recolor(&now);
        }
        // The rays show when the sensor looked; the planner hears of it
        // `latency_steps` lattice moves later.
        let reading = match &mut self.cell.delay {
            Some(line) => {
                line.push(self.stats.steps, reading);
                Reading::merged(line.due(self.stats.steps))
            }
            None => reading,
        };
        let Some(discovery) = reading.discovery else {
            return false;
        };
        self.stats.first_news_step.get_or_insert(self.stats.steps);
        let t = Instant::now();
        let (world, changed) = self.cell.oracle.take_in(&discovery);
        self.stats.discover_time += t.elapsed().as_secs_f64();
        let solids = &self.cell.oracle.world().solids()[world.added.clone()];
        let probability: Vec<f64> = world.added.clone().map(|i| self.probability(i)).collect();
        // A replaced patch is drawn no more than a freed one: its grown
        // box is among the added.
        self.rec
            .freed(&[world.removed.as_slice(), &world.replaced].concat());
        self.rec.known(world.added.start, solids, &probability);
        if self.cell.sensor.imperfection().is_some() {
            self.rec
                .reported(world.added.start, &reading.reported, &reading.phantoms);
        }
        let freed = changed.iter().filter(|c| c.is_decrease()).count();
        if world.removed.is_empty() {
            self.event(
                Level::Warn,
                &format!(
                    "obstacle found: {} new solid(s), {} planned edge(s) blocked",
                    solids.len(),
                    changed.len()
                ),
            );
        } else {
            self.event(
                Level::Warn,
                &format!(
                    "map changed: {} solid(s) freed, {} new solid(s), {} planned edge(s) blocked, {} unblocked",
                    world.removed.len(),
                    solids.len(),
                    changed.len() - freed,
                    freed
                ),
            );
        }
        let t = Instant::now();
        planner.update(&mut self.cell.oracle, &changed);
        self.stats.update_time += t.elapsed().as_secs_f64();
        true
    }

    /// The occupancy probability of known solid `i`: its voxels' mean (1
    /// for a whole box).
    fn probability(&self, i: usize) -> f64 {
        let cells = self.cell.oracle.world().voxels_of(i);
        if cells.is_empty() {
            return 1.0;
        }
        let map = self.cell.sensor.map();
        cells.iter().map(|&c| map.probability(c)).sum::<f64>() / cells.len() as f64
    }

    /// The contact sensor's check of the move `path[i] -> path[i + 1]`;
    /// a touch removes the target state and returns true.
    pub(super) fn touches_next(
        &mut self,
        planner: &mut dyn Planner,
        joints: &[Joints],
        i: usize,
        path: &[StateId],
    ) -> bool {
        if self.cell.sensor.model() != SensorModel::Contact || i + 1 >= joints.len() {
            return false;
        }
        if !self
            .cell
            .sensor
            .would_touch(self.cell.oracle.geometry(), joints[i], joints[i + 1])
        {
            return false;
        }
        let t = Instant::now();
        let changed = self.cell.oracle.block(path[i + 1]);
        self.stats.discover_time += t.elapsed().as_secs_f64();
        let p = self.cell.lattice.gripper(path[i + 1]);
        self.rec.sensor(&[(self.cell.lattice.gripper(path[i]), p)]);
        self.event(
            Level::Warn,
            &format!("contact ahead: state {} removed", path[i + 1]),
        );
        let t = Instant::now();
        planner.contact(&mut self.cell.oracle, path[i + 1], &changed);
        self.stats.update_time += t.elapsed().as_secs_f64();
        true
    }
}

/// Which goal states the arm can still use ([`Executor::usable_goals`]).
enum Usable {
    /// The goal as it is.
    All,
    /// These of its states only.
    Some(Vec<(StateId, Joints)>),
    /// None: no state next to any target allows the step off to it.
    None,
    /// None: the descent that follows is ruled out from every target.
    NoDescent(Descent),
}
