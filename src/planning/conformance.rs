//! A conformance check for [`Planner`]s: what a planner author runs on
//! their planner before they run the twin with it.
//!
//! [`Conformance::check`] drives a planner made by a factory the way a run
//! does ([`Planner`]'s contract, "What the twin does with a planner"), on
//! small lattices (about 3000 states) with boxes known before the first
//! plan and more found after it, and holds every call to the contract:
//! - **valid paths**: a found path starts at the state planned from, each
//!   move joins lattice neighbours by an edge the oracle reports free, its
//!   `cost` is the sum of those edges' costs, and it ends at a goal state
//!   (or, short of one, after at least one move: a plan that ends short
//!   is planned on from where it ended, as the seed rule's climb is);
//! - **honest verdicts**: "unreachable" only where an exhaustive search
//!   ([`connectivity`]) finds no path either, and "gave up" only at the
//!   expansion limit the factory was given;
//! - **determinism**: a second planner from the factory, given the same
//!   calls, returns the same plans (outcome, path, cost, expansions);
//! - **optimality**, where the planner claims it ([`Conformance::optimal`]):
//!   every complete path costs what Dijkstra's cheapest path costs in what
//!   the oracle knows at that moment.
//!
//! Between plans the check walks part of the path and then tells the
//! planner of something new, as the twin's sensors do: a box near the path
//! ahead, voxels of one, voxels the occupancy map forgets (freed edges:
//! costs fall), a box that moves away, and the contact sensor's removed
//! state ([`Planner::contact`]). One planner serves every case, retargeted
//! between them, as one serves every motion of a run. Some cases have
//! their goal walled off, so "unreachable" is tested too; some start at
//! the goal.
//!
//! ```no_run
//! use armtwin::planning::{Astar, Planner, conformance::Conformance};
//! let report = Conformance::new()
//!     .optimal(true)
//!     .check(&|lattice, goal, max| Box::new(Astar::new(lattice, goal, max)) as Box<dyn Planner>)
//!     .unwrap();
//! println!("{report}");
//! ```

use super::testing::{free_state, random_box, small_oracle};
use super::{
    CollisionOracle, Discovery, EdgeChange, Goal, Lattice, Outcome, Plan, Planner, PlannerChoice,
    StateId, connectivity,
};
use crate::rng::Rng;
use crate::scene::{Obstacle, Shape};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::fmt;

/// The expansion limit the check gives the factory: far above what a
/// search of the check's lattices needs.
pub const MAX_EXPANSIONS: u64 = 1_000_000;

/// Costs that differ by less than this (relative, and at least 1e-6 m)
/// are equal.
const TOLERANCE: f64 = 1e-6;

/// Which rule a planner broke.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// A found path is not a free lattice path from the start to the goal
    /// at the cost it states.
    ValidPath,
    /// "Unreachable" where a path exists, or "gave up" below the limit.
    Verdict,
    /// Two planners from the factory answered the same calls differently.
    Determinism,
    /// A planner that claims optimality returned a dearer path than the
    /// cheapest one.
    Optimality,
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Rule::ValidPath => "valid path",
            Rule::Verdict => "honest verdict",
            Rule::Determinism => "determinism",
            Rule::Optimality => "optimality",
        })
    }
}

/// How a planner failed the check: the rule, where (case and plan), and
/// what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("case {case}, plan {plan}: {rule}: {message}")]
pub struct ConformanceFailure {
    /// The rule broken.
    pub rule: Rule,
    /// The case (from 0).
    pub case: usize,
    /// The plan within the case (from 0).
    pub plan: usize,
    /// What was wrong.
    pub message: String,
}

/// What a planner that passed did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConformanceReport {
    /// Cases run.
    pub cases: usize,
    /// Plans made (in each of the two runs).
    pub plans: usize,
    /// Plans that found a path.
    pub found: usize,
    /// Plans that found none (each confirmed by the exhaustive search).
    pub unreachable: usize,
    /// Complete paths compared with the cheapest.
    pub compared: usize,
    /// The dearest path's cost over the cheapest path's (1 for an optimal
    /// planner).
    pub worst_cost_ratio: f64,
    /// The same, the mean over the compared paths.
    pub mean_cost_ratio: f64,
}

impl fmt::Display for ConformanceReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} cases, {} plans: {} found, {} unreachable (confirmed); cost over the cheapest: mean {:.4}, worst {:.4} ({} paths)",
            self.cases,
            self.plans,
            self.found,
            self.unreachable,
            self.mean_cost_ratio,
            self.worst_cost_ratio,
            self.compared
        )
    }
}

/// The check's settings: how many cases, from which seed, and whether the
/// planner claims optimality.
#[derive(Debug, Clone, PartialEq)]
pub struct Conformance {
    cases: usize,
    seed: u64,
    optimal: bool,
}

impl Default for Conformance {
    fn default() -> Self {
        Self::new()
    }
}

/// One plan as the determinism rule compares it.
#[derive(Debug, Clone, PartialEq)]
struct Seen {
    case: usize,
    plan: usize,
    outcome: Outcome,
    path: Vec<StateId>,
    cost_bits: u64,
    expansions: u64,
}

/// What one pass over the cases collects.
#[derive(Default)]
struct Pass {
    seen: Vec<Seen>,
    report: ConformanceReport,
    ratio_sum: f64,
}

impl Conformance {
    /// 24 cases from seed 1, no optimality claimed.
    #[must_use]
    pub fn new() -> Self {
        Self {
            cases: 24,
            seed: 1,
            optimal: false,
        }
    }

    /// With `n` cases (at least 1).
    #[must_use]
    pub fn cases(mut self, n: usize) -> Self {
        self.cases = n.max(1);
        self
    }

    /// With cases drawn from `seed`.
    #[must_use]
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Holding the planner to optimal paths, or not.
    #[must_use]
    pub fn optimal(mut self, claims: bool) -> Self {
        self.optimal = claims;
        self
    }

    /// Checks the planner `choice` makes, holding it to optimality where
    /// it claims it ([`PlannerChoice::claims_optimal`]).
    pub fn check_choice(
        &self,
        choice: &PlannerChoice,
    ) -> Result<ConformanceReport, ConformanceFailure> {
        self.clone()
            .optimal(choice.claims_optimal())
            .check(&|lattice: &Lattice, goal, max| choice.make(lattice, goal, max))
    }

    /// Checks the planners `factory` makes (given a lattice, a goal and
    /// [`MAX_EXPANSIONS`]): the first rule broken, or what they did.
    pub fn check(
        &self,
        factory: &dyn Fn(&Lattice, Goal, u64) -> Box<dyn Planner>,
    ) -> Result<ConformanceReport, ConformanceFailure> {
        let first = self.pass(factory)?;
        let second = self.pass(factory)?;
        for (a, b) in first.seen.iter().zip(&second.seen) {
            if a != b {
                return Err(ConformanceFailure {
                    rule: Rule::Determinism,
                    case: a.case,
                    plan: a.plan,
                    message: format!(
                        "the same calls, two planners: {} then {} ({} expansions then {}, {} moves then {})",
                        a_word(a.outcome),
                        a_word(b.outcome),
                        a.expansions,
                        b.expansions,
                        a.path.len().saturating_sub(1),
                        b.path.len().saturating_sub(1)
                    ),
                });
            }
        }
        if first.seen.len() != second.seen.len() {
            return Err(ConformanceFailure {
                rule: Rule::Determinism,
                case: 0,
                plan: first.seen.len().min(second.seen.len()),
                message: format!("{} plans then {}", first.seen.len(), second.seen.len()),
            });
        }
        let mut report = first.report;
        report.mean_cost_ratio = if report.compared > 0 {
            first.ratio_sum / report.compared as f64
        } else {
            1.0
        };
        Ok(report)
    }

    /// Every case once, with one planner.
    fn pass(
        &self,
        factory: &dyn Fn(&Lattice, Goal, u64) -> Box<dyn Planner>,
    ) -> Result<Pass, ConformanceFailure> {
        let mut rng = Rng::new(self.seed);
        let lattice = small_oracle(false).lattice().clone();
        let mut planner = factory(&lattice, Goal::default(), MAX_EXPANSIONS);
        let mut pass = Pass {
            report: ConformanceReport {
                worst_cost_ratio: 1.0,
                ..ConformanceReport::default()
            },
            ..Pass::default()
        };
        for case in 0..self.cases {
            self.case(case, &mut rng, planner.as_mut(), &mut pass)?;
            pass.report.cases += 1;
        }
        Ok(pass)
    }

    /// One case: boxes, a start and a goal, then plans and discoveries.
    fn case(
        &self,
        case: usize,
        rng: &mut Rng,
        planner: &mut dyn Planner,
        pass: &mut Pass,
    ) -> Result<(), ConformanceFailure> {
        let mut o = small_oracle(case % 3 == 1);
        for _ in 0..(case % 4) {
            o.discover(&Discovery::Box(random_box(rng)));
        }
        let start = free_state(&mut o, rng);
        let goal_states: Vec<StateId> = if case % 8 == 5 {
            vec![start]
        } else {
            (0..1 + case % 2).map(|_| free_state(&mut o, rng)).collect()
        };
        let goal = Goal::new(o.lattice(), &goal_states);
        if case % 8 == 3 {
            // The goal walled off: every neighbour of every goal state
            // removed, as the contact sensor removes a state.
            let lattice = o.lattice().clone();
            let mut around = Vec::new();
            for &g in goal.states() {
                lattice.neighbors(g, &mut around);
                for &n in &around {
                    if !goal.contains(n) && n != start {
                        let _ = o.block(n);
                    }
                }
            }
        }
        planner.retarget(goal.clone());
        let lattice = o.lattice().clone();
        let mut current = start;
        let mut moved: Vec<Obstacle> = Vec::new();
        let mut known_cells: Vec<[i32; 3]> = Vec::new();
        for step in 0..10 {
            let fail = |rule, message: String| ConformanceFailure {
                rule,
                case,
                plan: step,
                message,
            };
            let plan = planner.plan(&mut o, current);
            pass.report.plans += 1;
            pass.seen.push(Seen {
                case,
                plan: step,
                outcome: plan.outcome,
                path: plan.path.clone(),
                cost_bits: plan.cost.to_bits(),
                expansions: plan.expansions,
            });
            if let Some(&bad) = planner
                .expanded()
                .iter()
                .find(|&&s| s as usize >= lattice.len())
            {
                return Err(fail(
                    Rule::ValidPath,
                    format!("expanded() lists state {bad}, not a lattice state"),
                ));
            }
            // The checks ask the oracle about edges the planner may not
            // have: on a copy, so the planner is told of exactly what a
            // run would tell it.
            let mut judge = o.clone();
            match plan.outcome {
                Outcome::Found => {}
                Outcome::GaveUp => {
                    if plan.expansions < MAX_EXPANSIONS {
                        return Err(fail(
                            Rule::Verdict,
                            format!(
                                "gave up after {} expansions, below the limit of {MAX_EXPANSIONS}",
                                plan.expansions
                            ),
                        ));
                    }
                    return Ok(());
                }
                Outcome::Unreachable => {
                    if connectivity(&mut judge, current, &goal).connected() {
                        return Err(fail(
                            Rule::Verdict,
                            format!(
                                "unreachable from state {current}, but the exhaustive search finds a path (cheapest {:.6})",
                                dijkstra(&mut judge, current, &goal).unwrap_or(f64::NAN)
                            ),
                        ));
                    }
                    pass.report.unreachable += 1;
                    return Ok(());
                }
            }
            pass.report.found += 1;
            let complete = valid_path(&mut judge, &plan, current, &goal)
                .map_err(|m| fail(Rule::ValidPath, m))?;
            if complete && let Some(best) = dijkstra(&mut judge, current, &goal) {
                let ratio = if best > 0.0 { plan.cost / best } else { 1.0 };
                pass.report.compared += 1;
                pass.ratio_sum += ratio;
                pass.report.worst_cost_ratio = pass.report.worst_cost_ratio.max(ratio);
                if self.optimal && plan.cost > best + TOLERANCE * best.max(1.0) {
                    return Err(fail(
                        Rule::Optimality,
                        format!(
                            "a path of cost {:.6} where the cheapest costs {best:.6}",
                            plan.cost
                        ),
                    ));
                }
            }
            if plan.path.len() == 1 {
                return Ok(());
            }
            // Walk up to two moves, then learn something near the path
            // ahead.
            let walked = plan.path.len().min(3) - 1;
            current = plan.path[walked];
            let ahead = plan.path[(plan.path.len() / 2).max(walked).min(plan.path.len() - 1)];
            let p = lattice.gripper(ahead);
            match step % 5 {
                0 => {
                    let b = Obstacle {
                        center: [
                            p.x + rng.uniform(-0.05, 0.05),
                            p.y + rng.uniform(-0.05, 0.05),
                            p.z,
                        ],
                        shape: Shape::Box {
                            size: [0.06, 0.06, 0.06],
                        },
                        yaw_deg: 0.0,
                        ..Obstacle::default()
                    };
                    moved.push(b.clone());
                    let changes = o.discover(&Discovery::Box(b));
                    planner.update(&mut o, &changes);
                }
                1 => {
                    let v = 0.02;
                    let k = |x: f64| (x / v).floor() as i32;
                    let cells: Vec<[i32; 3]> = (-1..=1)
                        .flat_map(|dx| (-1..=1).map(move |dy| [k(p.x) + dx, k(p.y) + dy, k(p.z)]))
                        .collect();
                    known_cells.extend(cells.iter().copied());
                    let changes = o.discover(&Discovery::whole_voxels(v, cells, Vec::new()));
                    planner.update(&mut o, &changes);
                }
                2 => {
                    // The occupancy map forgets every other voxel: freed
                    // edges, costs fall.
                    let freed: Vec<[i32; 3]> = known_cells.iter().copied().step_by(2).collect();
                    known_cells.retain(|c| !freed.contains(c));
                    let changes = o.discover(&Discovery::whole_voxels(0.02, Vec::new(), freed));
                    planner.update(&mut o, &changes);
                }
                3 => {
                    // A box seen before moves away (or is gone).
                    if let Some(was) = moved.pop() {
                        let now = (rng.uniform(0.0, 1.0) < 0.5).then(|| Obstacle {
                            center: [was.center[0], was.center[1] + 0.3, was.center[2]],
                            ..was.clone()
                        });
                        let changes = o.discover(&Discovery::Moved { was, now });
                        planner.update(&mut o, &changes);
                    }
                }
                _ => {
                    // The contact sensor: the next state of the path is
                    // removed before the arm enters it.
                    if let Some(&next) = plan.path.get(walked + 1)
                        && !goal.contains(next)
                    {
                        let changes: Vec<EdgeChange> = o.block(next);
                        planner.contact(&mut o, next, &changes);
                    }
                }
            }
        }
        Ok(())
    }
}

fn a_word(o: Outcome) -> &'static str {
    match o {
        Outcome::Found => "found",
        Outcome::Unreachable => "unreachable",
        Outcome::GaveUp => "gave up",
    }
}

/// Whether `plan`'s path is a free lattice path from `start` at its cost:
/// `Ok(true)` if it ends at a goal state, `Ok(false)` if it ends short
/// after at least one move, else what is wrong.
fn valid_path(
    o: &mut CollisionOracle,
    plan: &Plan,
    start: StateId,
    goal: &Goal,
) -> Result<bool, String> {
    let path = &plan.path;
    let (Some(&first), Some(&last)) = (path.first(), path.last()) else {
        return Err("found, with an empty path".into());
    };
    if first != start {
        return Err(format!(
            "the path starts at state {first}, not at the start {start}"
        ));
    }
    let lattice = o.lattice().clone();
    let mut around = Vec::new();
    let mut cost = 0.0;
    for (i, w) in path.windows(2).enumerate() {
        if w[1] as usize >= lattice.len() {
            return Err(format!("move {i} goes to {}, not a lattice state", w[1]));
        }
        lattice.neighbors(w[0], &mut around);
        if !around.contains(&w[1]) {
            return Err(format!(
                "move {i}, {} to {}, joins states that are not lattice neighbours",
                w[0], w[1]
            ));
        }
        let c = o.edge_cost(w[0], w[1]);
        if !c.is_finite() {
            return Err(format!(
                "move {i}, {} to {}, crosses an edge the oracle knows is blocked",
                w[0], w[1]
            ));
        }
        cost += c;
    }
    if !(plan.cost - cost).abs().le(&(TOLERANCE * cost.max(1.0))) {
        return Err(format!(
            "the plan states cost {:.9}, its edges sum to {cost:.9}",
            plan.cost
        ));
    }
    let complete = goal.contains(last);
    if !complete && path.len() < 2 {
        return Err(format!(
            "a path of one state, {last}, which is not a goal state"
        ));
    }
    Ok(complete)
}

/// The cheapest path's cost from `start` to `goal` in what `o` knows
/// (Dijkstra), if there is a path.
fn dijkstra(o: &mut CollisionOracle, start: StateId, goal: &Goal) -> Option<f64> {
    if !o.state_free(start) {
        return None;
    }
    let lattice = o.lattice().clone();
    let mut dist = vec![f64::INFINITY; lattice.len()];
    let mut heap = BinaryHeap::new();
    let mut around = Vec::new();
    dist[start as usize] = 0.0;
    // Costs are non-negative, so their bits order as they do.
    heap.push(Reverse((0f64.to_bits(), start)));
    while let Some(Reverse((bits, s))) = heap.pop() {
        let d = f64::from_bits(bits);
        if d > dist[s as usize] {
            continue;
        }
        if goal.contains(s) {
            return Some(d);
        }
        lattice.neighbors(s, &mut around);
        for &n in &around {
            let c = o.edge_cost(s, n);
            if !c.is_finite() {
                continue;
            }
            let nd = d + c;
            if nd < dist[n as usize] {
                dist[n as usize] = nd;
                heap.push(Reverse((nd.to_bits(), n)));
            }
        }
    }
    None
}
