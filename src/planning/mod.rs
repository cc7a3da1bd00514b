//! Planning: a joint lattice, what the planner knows of the world, the
//! collision oracle, and the planners behind one trait.
//!
//! The planner only ever sees a [`CollisionOracle`], which holds the
//! [`KnownWorld`]: the table and what the sensor reported. Hidden obstacles
//! live in the twin and reach the planner only as a [`Discovery`].

pub(crate) mod arm_shape;
pub(crate) mod astar;
pub mod conformance;
pub(crate) mod custom;
mod dense;
pub(crate) mod dstar_lite;
pub(crate) mod footprint;
pub(crate) mod free_space;
pub(crate) mod known_world;
pub(crate) mod lattice;
pub(crate) mod motion_check;
pub(crate) mod mpaa;
mod nodes;
pub(crate) mod oracle;
pub(crate) mod patch;
mod queue;
pub(crate) mod seed_rule;
pub(crate) mod solids;
pub mod testing;
pub(crate) mod tile;
pub(crate) mod verify;

pub use arm_shape::{ArmGeometry, Load, Part, PartKind, PartShape};
pub use astar::Astar;
pub use custom::{CustomPlanner, PlannerChoice, PlannerFactory, PlannerId, PlannerNameError};
pub(crate) use dense::StateSet;
pub use dstar_lite::DstarLite;
pub use footprint::{Footprint, tilted_bounds};
pub use free_space::{CostToGo, FreeSpaceTables, TableStats, TablesStats};
pub use known_world::{Discovery, KnownWorld, SurfacePoint, WorldChange};
pub use lattice::{JOINT_COST_WEIGHT, Lattice, Probe, StateId};
pub use mpaa::Mpaa;
pub use oracle::{Blocker, CollisionOracle, EdgeChange, OracleStats};
pub use seed_rule::SeedRule;
pub use solids::{MeshSolid, Solid, SolidSet, SolidShape, TableRule};
pub(crate) use solids::{aabb_gap, box_box_distance};
pub use verify::{Connectivity, connectivity};

use crate::scene::PlannerKind;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// The goal of a motion: any of several lattice states (one per inverse
/// kinematics solution), with the heuristics that go with them.
#[derive(Debug, Clone, Default)]
pub struct Goal {
    states: Vec<StateId>,
    probes: Vec<Probe>,
    /// The free-space cost-to-go, when the motion has one.
    free_space: Option<Arc<Mutex<CostToGo>>>,
}

impl Goal {
    /// A goal made of `states` (duplicates are dropped).
    #[must_use]
    pub fn new(lattice: &Lattice, states: &[StateId]) -> Self {
        let mut states = states.to_vec();
        states.sort_unstable();
        states.dedup();
        let probes = states.iter().map(|&s| lattice.probe(s)).collect();
        Self {
            states,
            probes,
            free_space: None,
        }
    }

    /// The same goal with `table`, its free-space cost-to-go (made for
    /// these goal states), as [`Goal::cost_to_go`].
    #[must_use]
    pub fn with_free_space(mut self, table: Arc<Mutex<CostToGo>>) -> Self {
        self.free_space = Some(table);
        self
    }

    /// The goal states.
    pub fn states(&self) -> &[StateId] {
        &self.states
    }

    /// Whether `s` is a goal state.
    pub fn contains(&self, s: StateId) -> bool {
        self.states.binary_search(&s).is_ok()
    }

    /// The least [`Lattice::cost_lower_bound`] from `s` to a goal state:
    /// admissible and consistent, as a minimum of consistent bounds.
    pub fn heuristic(&self, lattice: &Lattice, s: StateId) -> f64 {
        let p = lattice.probe(s);
        self.probes
            .iter()
            .map(|g| lattice.bound(&p, g))
            .fold(f64::INFINITY, f64::min)
    }

    /// The best heuristic the goal has: its free-space cost-to-go where it
    /// has one (exact in free space; infinite where the table alone cuts
    /// `s` off), else [`Goal::heuristic`]. Admissible and consistent on
    /// every free edge in any world that holds the table.
    pub fn cost_to_go(&self, lattice: &Lattice, s: StateId) -> f64 {
        let bound = self.heuristic(lattice, s);
        match &self.free_space {
            // Never below the bound: rounding in the table's sums must not
            // make it the weaker of the two.
            Some(table) => free_space::lock(table).cost(s).max(bound),
            None => bound,
        }
    }
}

/// How a plan ended (in reports: `found`, `unreachable`, `gave_up`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// A path was found.
    Found,
    /// Every state reachable from the start was searched: no path exists
    /// in what the planner knows.
    Unreachable,
    /// The search hit the expansion limit first.
    GaveUp,
}

/// The result of one (re)plan.
#[derive(Debug, Clone)]
pub struct Plan {
    /// How it ended.
    pub outcome: Outcome,
    /// Start to goal, inclusive; empty unless found.
    pub path: Vec<StateId>,
    /// Cost of the path (sum of edge costs); infinite unless found.
    pub cost: f64,
    /// Node expansions this plan took.
    pub expansions: u64,
    /// Wall time this plan took, seconds, as the planner measured it.
    /// The twin measures each call itself and reports that instead, so a
    /// planner may leave it 0.
    pub time_s: f64,
}

impl Plan {
    /// A plan that found no path (`outcome` is not [`Outcome::Found`]).
    pub fn failed(outcome: Outcome, expansions: u64) -> Self {
        Self {
            outcome,
            path: Vec::new(),
            cost: f64::INFINITY,
            expansions,
            time_s: 0.0,
        }
    }
}

/// A planner over a lattice: A*, D* Lite, MPAA*, the seed rule, or one
/// of yours ([`CustomPlanner`]).
///
/// # The contract
///
/// What the twin does with a planner (`src/twin/executor/`):
/// 0. It makes one planner per run, with the run's lattice, an empty goal
///    and the scene's `planner.max_expansions` ([`PlannerChoice::make`];
///    for a custom planner its factory), and uses it for every motion of
///    the run, on the thread that made it.
///
/// Then one motion at a time (home to above A, down to A, and so on;
/// `src/twin/executor/replan.rs`):
/// 1. [`retarget`](Planner::retarget) with the motion's goal (every goal
///    state of the inverse kinematics), then a reading of the sensor from
///    where the arm stands.
/// 2. [`plan`](Planner::plan) from the state the arm stands at, with an
///    oracle that holds everything the sensor has reported so far.
/// 3. The arm follows the path move by move, reading the sensor after
///    each move. A reading that changes what the oracle knows ends the
///    move there: [`update`](Planner::update) with the changed edges, then
///    `plan` again from the state reached (a replan). The contact sensor
///    instead checks each move before it is made; a touch removes the next
///    state and calls [`contact`](Planner::contact) before the replan.
/// 4. A plan that finds no path ends the run, unless an obstacle that
///    moves may clear the way: then the arm holds still, the sensor reads
///    again and `plan` is called again (for at most `planner.max_hold_s`).
/// 5. The motion ends when the arm stands at a goal state. A plan that
///    ends short of the goal (the seed rule's climb) is planned on from
///    where it ended.
///
/// What a planner must do in return:
/// - `plan` returns [`Outcome::Found`] with a path from `start` to a goal
///   state, both inclusive, whose consecutive states are lattice
///   neighbours ([`Lattice::neighbors`]) joined by edges the oracle
///   reports free ([`CollisionOracle::edge_cost`] finite), and `cost`
///   their summed cost; a path of one state when `start` is a goal state.
///   (A path may end short of the goal after at least one move; the twin
///   plans on from its end.) It returns [`Outcome::Unreachable`] only when
///   no such path exists in what the oracle knows (`run --verify` checks
///   every such verdict with an exhaustive search, [`connectivity`]), and
///   [`Outcome::GaveUp`] when its own expansion limit stopped it first.
///   `expansions` counts the states it expanded, and
///   [`expanded`](Planner::expanded) lists them. `time_s` may be left 0:
///   the twin times each `plan` call itself (reports and the OMPL log's
///   `time`; nothing else reads it).
/// - `update` receives the edges a discovery changed, among those any
///   search asked the oracle about: blocked ones (`new_cost` infinite)
///   first, then freed ones (`old_cost` infinite, when the occupancy map
///   forgets a voxel or a box moves away; see [`EdgeChange::is_decrease`]).
///   Costs only change through these calls, so a planner that keeps
///   earlier searches (D* Lite, MPAA*) must bring them up to date here,
///   decreases included, before the next `plan`. An edge no search asked
///   about is not reported: its cost is whatever the oracle answers when
///   asked. A planner that searches afresh each time may ignore `update`.
/// - `contact` is `update` for a state the contact sensor removed.
/// - `retarget` drops whatever was learned about the previous goal. The
///   goal it gets carries the motion's heuristics: [`Goal::heuristic`],
///   and [`Goal::cost_to_go`], the free-space cost-to-go where the run
///   gave the goal one (`planner.free_space_heuristic`, or
///   [`CustomPlanner::with_free_space_heuristic`]), else the same.
///   Both are admissible and consistent on every free edge, whatever the
///   sensor finds or the occupancy map forgets.
/// - The same calls in the same order give the same plans: runs, and so
///   sweeps, are deterministic (no wall clock, no unseeded randomness, no
///   state shared between planners).
///
/// What the twin guarantees in return: the oracle passed to `plan`,
/// `update` and `contact` is the run's one oracle, and what it knows
/// changes only between these calls, each change reported as above; a
/// planner serves one run and is never shared between runs or threads
/// (so it need not be `Send`); its paths are followed by the physics
/// against the hidden world, which counts every contact, so a planner
/// that breaks the contract shows up in the report as a collision or a
/// wrong verdict, not as a silent success. A custom planner's runs get
/// the same report, rows, CSV, statistics, recording and OMPL log entries
/// as a built-in planner's, under its name.
///
/// An optimal planner ([`Astar`], [`DstarLite`], [`Mpaa`]) also returns a
/// cheapest path in what the oracle knows; the tests check these against
/// Dijkstra and against A* from scratch across replans.
/// [`conformance::Conformance`] checks all of this on any planner.
pub trait Planner {
    /// Its name, for messages (reports name a run's planner by the name
    /// it was chosen under: [`PlannerChoice::name`]).
    fn name(&self) -> &str;
    /// Plans (or replans) from `start` to the goal given what `oracle`
    /// knows now.
    fn plan(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan;
    /// Tells the planner which edges the last discovery changed (as
    /// returned by [`CollisionOracle::discover`] and
    /// [`CollisionOracle::block`]).
    fn update(&mut self, oracle: &mut CollisionOracle, changes: &[EdgeChange]);
    /// Tells the planner the contact sensor removed state `s`, blocking
    /// `changes` (as returned by [`CollisionOracle::block`]). By default
    /// the same as [`Planner::update`].
    fn contact(&mut self, oracle: &mut CollisionOracle, s: StateId, changes: &[EdgeChange]) {
        let _ = s;
        self.update(oracle, changes);
    }
    /// The states the last plan expanded, in order (for the recording).
    fn expanded(&self) -> &[StateId];
    /// Aims at a new goal (the next motion), dropping the previous search
    /// but keeping its arrays: a run allocates them once, not per motion.
    fn retarget(&mut self, goal: Goal);
}

/// A built-in planner of kind `kind` towards `goal`, giving up after
/// `max_expansions` expansions in one plan.
pub fn planner(
    kind: PlannerKind,
    lattice: &Lattice,
    goal: Goal,
    max_expansions: u64,
) -> Box<dyn Planner> {
    custom::builtin(kind, lattice, goal, max_expansions)
}

/// Costs (and keys, and heuristic values) closer than this, in metres, are
/// equal: far below any real cost difference (an edge costs at least
/// `JOINT_COST_WEIGHT` times the smallest joint step), far above rounding.
/// Exact comparisons broke D* Lite's ties with the start the wrong way.
const COST_TIE: f64 = 1e-9;

/// Times `f` and fills in the plan's `time_s`.
fn timed(f: impl FnOnce() -> Plan) -> Plan {
    let t = Instant::now();
    let mut plan = f();
    plan.time_s = t.elapsed().as_secs_f64();
    plan
}

/// The cost of `path` under the oracle's current knowledge (infinite if
/// any edge is blocked).
pub fn path_cost(oracle: &mut CollisionOracle, path: &[StateId]) -> f64 {
    path.windows(2).map(|w| oracle.edge_cost(w[0], w[1])).sum()
}
