//! The source's modification of repeated A*, kept for comparison: at a
//! collision, go up and over the obstacle with one joint frozen, then plain
//! A* again.
//!
//! The report leaves details open; we read it as follows. The frozen joint
//! is the base yaw (the report's "G", the base-side joint), so the arm
//! climbs in its current vertical plane. How high depends on what the
//! sensor tells:
//! - the source's contact sensor reports a state the arm must not enter,
//!   not a solid: the climb goes until the gripper is one safety margin
//!   above the gripper at that state (the source's "up and over" the
//!   collision);
//! - sensors that report solids: until everything hanging below the
//!   gripper is one margin above the top of everything known.
//!
//! When a discovery arrives in normal mode, the next plan is such a climb;
//! once the arm stands that high (or no climb exists), plans are plain A*
//! to the goal again.

use super::astar::{Astar, Target};
use super::lattice::{Lattice, StateId};
use super::oracle::{CollisionOracle, EdgeChange};
use super::{Goal, Outcome, Plan, Planner, timed};
use crate::scene::PlannerKind;

/// Whether the next plan climbs.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    Normal,
    /// Climb, yaw frozen, until the gripper is at least this high.
    Climb {
        height: f64,
    },
}

/// The climb: stay at one yaw, get the gripper above `height`.
struct Climb<'a> {
    lattice: &'a Lattice,
    yaw: usize,
    height: f64,
}

impl Target for Climb<'_> {
    fn is_goal(&self, s: StateId) -> bool {
        self.lattice.gripper(s).z >= self.height
    }
    fn heuristic(&self, lattice: &Lattice, s: StateId) -> f64 {
        // Rising by dz moves the gripper at least dz.
        (self.height - lattice.gripper(s).z).max(0.0)
    }
    fn allows(&self, lattice: &Lattice, _from: StateId, to: StateId) -> bool {
        lattice.coords(to)[0] == self.yaw
    }
}

/// Repeated A* with the source's up-and-over rule.
#[derive(Debug, Clone)]
pub struct SeedRule {
    astar: Astar,
    lattice: Lattice,
    mode: Mode,
}

impl SeedRule {
    /// A planner towards `goal` on `lattice`.
    #[must_use]
    pub fn new(lattice: &Lattice, goal: Goal, max_expansions: u64) -> Self {
        Self {
            astar: Astar::new(lattice, goal, max_expansions),
            lattice: lattice.clone(),
            mode: Mode::Normal,
        }
    }

    fn replan(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        if let Mode::Climb { height } = std::mem::replace(&mut self.mode, Mode::Normal)
            && self.lattice.gripper(start).z < height
        {
            let climb = Climb {
                lattice: &self.lattice,
                yaw: self.lattice.coords(start)[0],
                height,
            };
            let plan = self.astar.search_to(oracle, start, &climb);
            if plan.outcome == Outcome::Found && plan.path.len() > 1 {
                return plan;
            }
            // No way up in this plane: plain A*, the climb's work counted.
            let mut fallback = self.astar.plan(oracle, start);
            fallback.expansions += plan.expansions;
            return fallback;
        }
        self.astar.plan(oracle, start)
    }
}

impl Planner for SeedRule {
    fn name(&self) -> &str {
        PlannerKind::UpAndOver.name()
    }

    fn plan(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        timed(|| self.replan(oracle, start))
    }

    fn update(&mut self, oracle: &mut CollisionOracle, changes: &[EdgeChange]) {
        // Freed space alone is no obstacle to climb over.
        if changes.iter().all(EdgeChange::is_decrease) || self.mode != Mode::Normal {
            return;
        }
        let top = oracle
            .world()
            .live_solids()
            .map(|s| s.aabb.maxs.z as f64)
            .fold(f64::NEG_INFINITY, f64::max);
        if top.is_finite() {
            // Everything hanging below the gripper point must clear the top.
            let g = oracle.geometry();
            let below = g.tool_length + g.load.map_or(0.0, |l| l.half_extents[2] - l.offset[2]);
            self.mode = Mode::Climb {
                height: top + below + oracle.margin(),
            };
        }
    }

    fn contact(&mut self, oracle: &mut CollisionOracle, s: StateId, changes: &[EdgeChange]) {
        if self.mode == Mode::Normal {
            self.mode = Mode::Climb {
                height: self.lattice.gripper(s).z + oracle.margin(),
            };
        }
        self.astar.update(oracle, changes);
    }

    fn expanded(&self) -> &[StateId] {
        self.astar.expanded()
    }

    fn retarget(&mut self, goal: Goal) {
        self.astar.retarget(goal);
        self.mode = Mode::Normal;
    }
}
