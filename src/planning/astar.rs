//! A* from scratch at every (re)plan: the source's method.
//!
//! Bookkeeping lives in dense arrays sized once per planner; a new search
//! invalidates the previous one by bumping a generation counter instead of
//! clearing the arrays, so a replan costs nothing proportional to the
//! lattice size.

use super::dense::Zeroed;
use super::lattice::{Lattice, StateId};
use super::oracle::{CollisionOracle, EdgeChange};
use super::queue::Heap;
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

/// A state's bookkeeping in one search, packed into two words: the cost
/// from the start (read only where `seen` is this search), and the parent,
/// the search that last wrote both (31 bits) and whether that search closed
/// the state (the top bit). Plain words, so that a planner's array is a
/// [`Zeroed`] one; 16 bytes, so that a cold search touches fewer pages.
pub(super) type Node = [u64; 2];

pub(super) const CLOSED: u64 = 1 << 63;
/// Searches are numbered 1..=MAX_GENERATION, then the array is reset.
pub(super) const MAX_GENERATION: u32 = (1 << 31) - 1;

pub(super) fn node(g: f64, parent: StateId, seen: u32) -> Node {
    [g.to_bits(), parent as u64 | (seen as u64) << 32]
}
pub(super) fn node_g(n: &Node) -> f64 {
    f64::from_bits(n[0])
}
pub(super) fn node_parent(n: &Node) -> StateId {
    n[1] as u32
}
pub(super) fn node_seen(n: &Node) -> u32 {
    ((n[1] & !CLOSED) >> 32) as u32
}
pub(super) fn node_closed(n: &Node, generation: u32) -> bool {
    n[1] & CLOSED != 0 && node_seen(n) == generation
}

/// A* on the lattice.
#[derive(Debug, Clone)]
pub struct Astar {
    /// A copy of the oracle's lattice (small: per-axis tables), so the
    /// search can read it while it asks the oracle.
    lattice: Lattice,
    goal: Goal,
    max_expansions: u64,
    /// Per-state bookkeeping, packed so that one state's fits one cache line.
    nodes: Zeroed<Node>,
    generation: u32,
    /// Entries of improved states stay behind; they pop after the state
    /// is closed and are skipped.
    open: Heap,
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
            nodes: Zeroed::new(n),
            generation: 0,
            open: Heap::default(),
            expanded: Vec::new(),
            neighbors: Vec::with_capacity(26),
        }
    }

    fn g(&self, s: StateId) -> f64 {
        let n = &self.nodes[s as usize];
        if node_seen(n) == self.generation {
            node_g(n)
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
        self.generation += 1;
        if self.generation > MAX_GENERATION {
            // After 2^31 searches the stamps could collide: reset once.
            self.nodes.fill([0; 2]);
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
        self.nodes[start as usize] = node(0.0, start, gen_);
        let h = target.heuristic(lattice, start);
        self.open.push(start, (h, h));
        while let Some((s, _)) = self.open.pop() {
            if node_closed(&self.nodes[s as usize], gen_) {
                continue;
            }
            self.nodes[s as usize][1] |= CLOSED;
            expansions += 1;
            self.expanded.push(s);
            if target.is_goal(s) {
                let mut path = vec![s];
                let mut cur = s;
                while cur != start {
                    cur = node_parent(&self.nodes[cur as usize]);
                    path.push(cur);
                }
                path.reverse();
                return Plan {
                    outcome: Outcome::Found,
                    path,
                    cost: node_g(&self.nodes[s as usize]),
                    expansions,
                    time_s: 0.0,
                };
            }
            if expansions >= self.max_expansions {
                return fail(Outcome::GaveUp, expansions);
            }
            let gs = node_g(&self.nodes[s as usize]);
            lattice.neighbors(s, &mut self.neighbors);
            for i in 0..self.neighbors.len() {
                let n = self.neighbors[i];
                if node_closed(&self.nodes[n as usize], gen_) || !target.allows(lattice, s, n) {
                    continue;
                }
                let c = oracle.edge_cost(s, n);
                if !c.is_finite() {
                    continue;
                }
                let tentative = gs + c;
                if tentative < self.g(n) {
                    self.nodes[n as usize] = node(tentative, s, gen_);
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
