//! A* from scratch at every (re)plan: the source's method.
//!
//! Its bookkeeping ([`Nodes`]) is sized once per planner and reset in
//! constant time by each search.

use super::lattice::{Lattice, StateId};
use super::nodes::Nodes;
use super::oracle::{CollisionOracle, EdgeChange};
use super::queue::Heap;
use super::{Goal, Outcome, Plan, Planner, timed};
use crate::scene::PlannerKind;

/// What a search looks for: the goal of a motion, or another target (the
/// seed rule's climb). Generic, so the common case costs no indirection.
pub trait Target {
    /// Whether `s` ends the search.
    fn is_goal(&self, s: StateId) -> bool;
    /// An admissible, consistent estimate of the cost from `s` to a goal.
    fn heuristic(&self, lattice: &Lattice, s: StateId) -> f64;
    /// Whether the search may move from `from` to its neighbour `to`.
    fn allows(&self, _lattice: &Lattice, _from: StateId, _to: StateId) -> bool {
        true
    }
    /// Whether any state can end the search by what `oracle` knows; when
    /// none can, the search ends at once with no path.
    fn open(&self, _oracle: &mut CollisionOracle) -> bool {
        true
    }
}

impl Target for Goal {
    fn is_goal(&self, s: StateId) -> bool {
        self.contains(s)
    }
    fn heuristic(&self, lattice: &Lattice, s: StateId) -> f64 {
        self.cost_to_go(lattice, s)
    }
    /// A goal with every state blocked: a search for it would expand every
    /// state it can reach (1.4 million round a box beside B) to learn so.
    fn open(&self, oracle: &mut CollisionOracle) -> bool {
        self.states().iter().any(|&g| oracle.state_free(g))
    }
}

/// A* on the lattice.
#[derive(Debug, Clone)]
pub struct Astar {
    /// A copy of the oracle's lattice (small: per-axis tables), so the
    /// search can read it while it asks the oracle.
    lattice: Lattice,
    goal: Goal,
    max_expansions: u64,
    /// Per-state bookkeeping of the current search.
    nodes: Nodes,
    /// Entries of improved states stay behind; they pop after the state
    /// is closed and are skipped.
    open: Heap,
    expanded: Vec<StateId>,
    neighbors: Vec<StateId>,
}

impl Astar {
    /// A planner towards `goal` on `lattice`.
    #[must_use]
    pub fn new(lattice: &Lattice, goal: Goal, max_expansions: u64) -> Self {
        let n = lattice.len();
        Self {
            lattice: lattice.clone(),
            goal,
            max_expansions,
            nodes: Nodes::new(n),
            open: Heap::default(),
            expanded: Vec::new(),
            neighbors: Vec::with_capacity(26),
        }
    }

    /// A* from `start` to `target` (the planner's own goal or another).
    pub(crate) fn search_to<T: Target>(
        &mut self,
        oracle: &mut CollisionOracle,
        start: StateId,
        target: &T,
    ) -> Plan {
        self.nodes.begin();
        self.open.clear();
        self.expanded.clear();
        let mut expansions = 0;
        if !oracle.state_free(start) || !target.open(oracle) {
            return Plan::failed(Outcome::Unreachable, 0);
        }
        let lattice = &self.lattice;
        self.nodes.set(start, 0.0, start);
        let h = target.heuristic(lattice, start);
        self.open.push(start, (h, h));
        while let Some((s, _)) = self.open.pop() {
            if self.nodes.closed(s) {
                continue;
            }
            self.nodes.close(s);
            expansions += 1;
            self.expanded.push(s);
            if target.is_goal(s) {
                return Plan {
                    outcome: Outcome::Found,
                    path: self.nodes.path(start, s),
                    cost: self.nodes.g(s),
                    expansions,
                    time_s: 0.0,
                };
            }
            if expansions >= self.max_expansions {
                return Plan::failed(Outcome::GaveUp, expansions);
            }
            let gs = self.nodes.g(s);
            lattice.neighbors(s, &mut self.neighbors);
            for i in 0..self.neighbors.len() {
                let n = self.neighbors[i];
                if self.nodes.closed(n) || !target.allows(lattice, s, n) {
                    continue;
                }
                let c = oracle.edge_cost(s, n);
                if !c.is_finite() {
                    continue;
                }
                let tentative = gs + c;
                if tentative < self.nodes.g(n) {
                    let h = target.heuristic(lattice, n);
                    // Only the free-space table is ever infinite: the
                    // table alone keeps `n` from the goal.
                    if h.is_infinite() {
                        continue;
                    }
                    self.nodes.set(n, tentative, s);
                    self.open.push(n, (tentative + h, h));
                }
            }
        }
        Plan::failed(Outcome::Unreachable, expansions)
    }
}

impl Planner for Astar {
    fn name(&self) -> &str {
        PlannerKind::Astar.name()
    }

    fn plan(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        // Lent out for the search and put back: no copy per replan.
        let goal = std::mem::take(&mut self.goal);
        let plan = timed(|| self.search_to(oracle, start, &goal));
        self.goal = goal;
        plan
    }

    fn update(&mut self, _oracle: &mut CollisionOracle, _changes: &[EdgeChange]) {
        // Every plan starts from scratch and asks the oracle afresh.
    }

    fn expanded(&self) -> &[StateId] {
        &self.expanded
    }

    fn retarget(&mut self, goal: Goal) {
        // Each search starts a new generation: nothing else to reset.
        self.goal = goal;
        self.expanded.clear();
    }
}
