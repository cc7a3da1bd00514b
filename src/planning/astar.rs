//! A* from scratch at every (re)plan: the source's method.
//!
//! Bookkeeping lives in dense arrays sized once per planner; a new search
//! invalidates the previous one by bumping a generation counter instead of
//! clearing the arrays, so a replan costs nothing proportional to the
//! lattice size.

use super::lattice::{Lattice, StateId};
use super::oracle::{CollisionOracle, EdgeChange};
use super::queue::Queue;
use super::{Goal, Outcome, Plan, Planner, timed};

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
}

impl Target for Goal {
    fn is_goal(&self, s: StateId) -> bool {
        self.contains(s)
    }
    fn heuristic(&self, lattice: &Lattice, s: StateId) -> f64 {
        Goal::heuristic(self, lattice, s)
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
    g: Vec<f64>,
    parent: Vec<StateId>,
    /// The search that last wrote `g` and `parent` of a state.
    seen: Vec<u32>,
    /// The search that closed a state.
    closed: Vec<u32>,
    generation: u32,
    open: Queue,
    expanded: Vec<StateId>,
    neighbors: Vec<StateId>,
}

impl Astar {
    /// A planner towards `goal` on `lattice`.
    pub fn new(lattice: &Lattice, goal: Goal, max_expansions: u64) -> Self {
        let n = lattice.len();
        Self {
            lattice: lattice.clone(),
            goal,
            max_expansions,
            // Read only where `seen` says this search wrote it.
            g: vec![0.0; n],
            parent: vec![0; n],
            seen: vec![0; n],
            closed: vec![0; n],
            generation: 0,
            open: Queue::new(n),
            expanded: Vec::new(),
            neighbors: Vec::with_capacity(26),
        }
    }

    fn g(&self, s: StateId) -> f64 {
        if self.seen[s as usize] == self.generation {
            self.g[s as usize]
        } else {
            f64::INFINITY
        }
    }

    /// A* from `start` to `target` (the planner's own goal or another).
    pub fn search_to<T: Target>(
        &mut self,
        oracle: &mut CollisionOracle,
        start: StateId,
        target: &T,
    ) -> Plan {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            // After 2^32 searches the stamps could collide: reset once.
            self.seen.fill(0);
            self.closed.fill(0);
            self.generation = 1;
        }
        self.open.clear();
        self.expanded.clear();
        let gen_ = self.generation;
        let mut expansions = 0;
        let fail = |outcome, expansions| Plan {
            outcome,
            path: Vec::new(),
            cost: f64::INFINITY,
            expansions,
            time_s: 0.0,
        };
        if !oracle.state_free(start) {
            return fail(Outcome::Unreachable, 0);
        }
        let lattice = &self.lattice;
        self.g[start as usize] = 0.0;
        self.seen[start as usize] = gen_;
        let h = target.heuristic(lattice, start);
        self.open.push(start, (h, h));
        while let Some((s, _)) = self.open.pop() {
            if self.closed[s as usize] == gen_ {
                continue;
            }
            self.closed[s as usize] = gen_;
            expansions += 1;
            self.expanded.push(s);
            if target.is_goal(s) {
                let mut path = vec![s];
                let mut cur = s;
                while cur != start {
                    cur = self.parent[cur as usize];
                    path.push(cur);
                }
                path.reverse();
                return Plan {
                    outcome: Outcome::Found,
                    path,
                    cost: self.g[s as usize],
                    expansions,
                    time_s: 0.0,
                };
            }
            if expansions >= self.max_expansions {
                return fail(Outcome::GaveUp, expansions);
            }
            let gs = self.g[s as usize];
            lattice.neighbors(s, &mut self.neighbors);
            for i in 0..self.neighbors.len() {
                let n = self.neighbors[i];
                if self.closed[n as usize] == gen_ || !target.allows(lattice, s, n) {
                    continue;
                }
                let c = oracle.edge_cost(s, n);
                if !c.is_finite() {
                    continue;
                }
                let tentative = gs + c;
                if tentative < self.g(n) {
                    self.g[n as usize] = tentative;
                    self.seen[n as usize] = gen_;
                    self.parent[n as usize] = s;
                    let h = target.heuristic(lattice, n);
                    self.open.push(n, (tentative + h, h));
                }
            }
        }
        fail(Outcome::Unreachable, expansions)
    }
}

impl Planner for Astar {
    fn name(&self) -> &'static str {
        "astar"
    }

    fn plan(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        let goal = self.goal.clone();
        timed(|| self.search_to(oracle, start, &goal))
    }

    fn update(&mut self, _oracle: &mut CollisionOracle, _changes: &[EdgeChange]) {
        // Every plan starts from scratch and asks the oracle afresh.
    }

    fn expanded(&self) -> &[StateId] {
        &self.expanded
    }
}
