//! Multipath Adaptive A* (Hernández, Baier and Asín, ICAPS 2014): a
//! forward A* that keeps what its earlier searches towards the same goal
//! learned.
//!
//! - *Adaptive*: after a search that found a path of cost `C`, every state
//!   it expanded knows it is at least `C - g(s)` from the goal. While costs
//!   only rise (obstacles found) that stays admissible and consistent, and
//!   each replan starts from a heuristic that is exact along the last path
//!   and tight around it. When the occupancy map frees an edge, what was
//!   learned behind it may overestimate: a Dijkstra-like pass from the
//!   freed edges lowers it until it is consistent again (Multipath
//!   Generalized Adaptive A*, Hernández, Baier and Asín, 2015).
//! - *Multipath*: every path found leaves `next` pointers behind. A search
//!   that expands a state whose pointers still lead to the goal along
//!   edges whose heuristic is exact stops there: the rest of the path is
//!   already known to be optimal. Discovered edges cut the pointers that
//!   cross them.
//! - *Lazy edges*: a neighbour is queued at its free-space edge cost and
//!   the oracle is asked about the edge only when the neighbour comes out
//!   of the queue (Cohen, Phillips and Likhachev's lazy evaluation). Most
//!   queued states never come out, so most edges are never checked.
//! - *Goal side*: a search that runs long also grows the goal's component
//!   (breadth first, one state per [`BACK_EVERY`] of its own), so a goal
//!   that is walled in is proven unreachable from its small side instead
//!   of by exhausting the lattice from the start's.

use super::dense::{Costs, StateSet, Zeroed};
use super::lattice::{Lattice, StateId};
use super::nodes::Nodes;
use super::oracle::{CollisionOracle, EdgeChange};
use super::queue::Heap;
use super::verify::Reach;
use super::{COST_TIE, Goal, Outcome, Plan, Planner, timed};
use crate::scene::PlannerKind;

/// Forward expansions in one search before the goal side starts to grow.
const BACK_AFTER: u64 = 2048;
/// Past that, one goal-side expansion per this many forward ones.
const BACK_EVERY: u64 = 4;

/// The goal's component, grown breadth first across the plans of a motion.
/// While costs only rise, once it is exhausted it holds every state that
/// can still reach the goal (and maybe some that no longer can); freed
/// edges start it again.
#[derive(Debug, Clone)]
struct GoalSide {
    reach: Reach,
    started: bool,
    exhausted: bool,
}

impl GoalSide {
    fn new(n: usize) -> Self {
        Self {
            reach: Reach::new(n),
            started: false,
            exhausted: false,
        }
    }

    fn reset(&mut self) {
        self.reach.clear();
        self.started = false;
        self.exhausted = false;
    }

    /// Whether `s` may still reach the goal.
    fn admits(&self, s: StateId) -> bool {
        !self.exhausted || self.reach.contains(s)
    }

    /// Expands one state; returns the expanded state, if any.
    fn step(&mut self, oracle: &mut CollisionOracle, goal: &Goal) -> Option<StateId> {
        if !self.started {
            self.started = true;
            for &g in goal.states() {
                if oracle.state_free(g) {
                    self.reach.add(g);
                }
            }
        }
        let expanded = self.reach.step(oracle, |_| {});
        if self.reach.is_done() {
            self.exhausted = true;
        }
        expanded
    }
}

/// Multipath Adaptive A* on the lattice.
#[derive(Debug, Clone)]
pub struct Mpaa {
    lattice: Lattice,
    goal: Goal,
    max_expansions: u64,
    /// Per-state bookkeeping of the current search (as A*'s).
    nodes: Nodes,
    open: Heap,
    /// Each state's heuristic in this motion: the goal's (the free-space
    /// cost-to-go, else the lattice's bound), raised by what earlier
    /// searches learned; infinite where not yet computed
    /// (kept, since the bound against several goal states is the cost of
    /// every push).
    h: Costs,
    /// Per state, the next state of a path found earlier, plus one (0:
    /// none).
    next: Zeroed<u32>,
    /// States whose `h` or `next` is set, to reset at a new goal.
    touched: Vec<StateId>,
    marked: StateSet,
    back: GoalSide,
    expanded: Vec<StateId>,
    neighbors: Vec<StateId>,
    reroute: Vec<(f64, StateId)>,
}

impl Mpaa {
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
            h: Costs::new(n),
            next: Zeroed::new(n),
            touched: Vec::new(),
            marked: StateSet::new(n),
            back: GoalSide::new(n),
            expanded: Vec::new(),
            neighbors: Vec::with_capacity(26),
            reroute: Vec::with_capacity(26),
        }
    }

    /// The heuristic: the goal's, raised by what was learned.
    fn h(&mut self, s: StateId) -> f64 {
        let known = self.h.get(s as usize);
        if known.is_finite() {
            return known;
        }
        let base = self.goal.cost_to_go(&self.lattice, s);
        self.h.set(s as usize, base);
        self.touch(s);
        base
    }

    /// The goal's own heuristic at `s`, before anything was learned.
    fn base(&self, s: StateId) -> f64 {
        self.goal.cost_to_go(&self.lattice, s)
    }

    fn next_of(&self, s: StateId) -> Option<StateId> {
        self.next[s as usize].checked_sub(1)
    }

    fn touch(&mut self, s: StateId) {
        if self.marked.insert(s) {
            self.touched.push(s);
        }
    }

    /// The states after `s` along earlier paths, if they lead to the goal
    /// with the heuristic exact on every edge (so that they are a shortest
    /// way on from `s`).
    fn reaches_goal(&mut self, s: StateId) -> Option<Vec<StateId>> {
        let mut chain = Vec::new();
        let mut t = s;
        while !self.goal.contains(t) {
            let n = self.next_of(t)?;
            let exact = self.h(n) + self.lattice.edge_cost(t, n);
            if (self.h(t) - exact).abs() > COST_TIE || chain.len() >= self.lattice.len() {
                return None;
            }
            chain.push(n);
            t = n;
        }
        Some(chain)
    }

    /// Queues `s` again through the best closed neighbour whose edge to it
    /// is free, after the edge it was queued through proved blocked.
    fn reroute(&mut self, oracle: &mut CollisionOracle, s: StateId) {
        self.lattice.neighbors(s, &mut self.neighbors);
        self.reroute.clear();
        for k in 0..self.neighbors.len() {
            let c = self.neighbors[k];
            if self.nodes.closed(c) {
                self.reroute
                    .push((self.nodes.g(c) + self.lattice.edge_cost(c, s), c));
            }
        }
        self.reroute
            .sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        self.nodes.set(s, f64::INFINITY, s);
        for k in 0..self.reroute.len() {
            let (g, c) = self.reroute[k];
            if oracle.edge_free(c, s) {
                self.nodes.set(s, g, c);
                let h = self.h(s);
                self.open.push(s, (g + h, h));
                return;
            }
        }
    }

    /// Lowers the learned heuristic where the freed edges among `changes`
    /// made it overestimate, so that it is consistent again: from each
    /// freed edge `(u, v)` with `h(u) > c(u, v) + h(v)`, a Dijkstra-like
    /// pass in order of `h` carries the lower values back to every state
    /// whose `h` now exceeds an edge plus its neighbour's. Only states with
    /// a learned value can exceed: the goal's own heuristic is consistent,
    /// and no value is lowered below it. (The free-space cost-to-go is
    /// consistent on the edges the table leaves free, the only ones a path
    /// can take; on an edge the table blocks it may exceed, and keeping
    /// it there loses nothing.) An edge known blocked constrains nothing;
    /// any other is taken at its free-space cost, which is at most its
    /// real one.
    fn restore_consistency(&mut self, oracle: &CollisionOracle, changes: &[EdgeChange]) {
        let mut open = Heap::default();
        for c in changes.iter().filter(|c| c.is_decrease()) {
            for (u, v) in [(c.a, c.b), (c.b, c.a)] {
                if self.goal.contains(u) {
                    continue;
                }
                let via = (c.new_cost + self.h(v)).max(self.base(u));
                if self.h(u) > via + COST_TIE {
                    self.h.set(u as usize, via);
                    open.push(u, (via, 0.0));
                }
            }
        }
        while let Some((u, hu)) = open.pop() {
            if hu != self.h.get(u as usize) {
                continue;
            }
            let origin = self.lattice.origin(u);
            self.lattice.neighbors(u, &mut self.neighbors);
            for k in 0..self.neighbors.len() {
                let p = self.neighbors[k];
                let learned = self.h.get(p as usize);
                if !learned.is_finite() || self.goal.contains(p) {
                    continue;
                }
                let (dir, cost) = self.lattice.edge_from(&origin, p);
                if oracle.edge_known_blocked(u, dir) {
                    continue;
                }
                let via = (cost + hu).max(self.base(p));
                if learned > via + COST_TIE {
                    self.h.set(p as usize, via);
                    open.push(p, (via, 0.0));
                }
            }
        }
    }

    fn search(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        self.nodes.begin();
        self.open.clear();
        self.expanded.clear();
        let fail = Plan::failed;
        // A goal with no state free is settled without a search.
        let goal_open = self.goal.states().iter().any(|&g| oracle.state_free(g));
        if !goal_open || !oracle.state_free(start) || !self.back.admits(start) {
            return fail(Outcome::Unreachable, 0);
        }
        self.nodes.set(start, 0.0, start);
        let h = self.h(start);
        self.open.push(start, (h, h));
        let (mut forward, mut backward) = (0u64, 0u64);
        loop {
            let Some((s, f)) = self.open.pop() else {
                return fail(Outcome::Unreachable, forward + backward);
            };
            if self.nodes.closed(s) {
                continue;
            }
            let gs = self.nodes.g(s);
            // An entry left behind by a route that was replaced.
            if f != gs + self.h(s) {
                continue;
            }
            let parent = self.nodes.parent(s);
            if s != start && !oracle.edge_free(parent, s) {
                self.reroute(oracle, s);
                continue;
            }
            self.nodes.close(s);
            forward += 1;
            self.expanded.push(s);
            let chain = if self.goal.contains(s) {
                Some(Vec::new())
            } else {
                self.reaches_goal(s)
            };
            if let Some(chain) = chain {
                return self.found(start, s, chain, forward + backward);
            }
            if forward >= BACK_AFTER
                && forward.is_multiple_of(BACK_EVERY)
                && !self.back.exhausted
                && let Some(b) = self.back.step(oracle, &self.goal)
            {
                backward += 1;
                self.expanded.push(b);
                if !self.back.admits(start) {
                    return fail(Outcome::Unreachable, forward + backward);
                }
            }
            if forward + backward >= self.max_expansions {
                return fail(Outcome::GaveUp, forward + backward);
            }
            let origin = self.lattice.origin(s);
            self.lattice.neighbors(s, &mut self.neighbors);
            for k in 0..self.neighbors.len() {
                let n = self.neighbors[k];
                if self.nodes.closed(n) || !self.back.admits(n) {
                    continue;
                }
                let (dir, cost) = self.lattice.edge_from(&origin, n);
                if oracle.edge_known_blocked(s, dir) {
                    continue;
                }
                let tentative = gs + cost;
                if tentative < self.nodes.g(n) {
                    let h = self.h(n);
                    // The table alone keeps `n` from the goal.
                    if h.is_infinite() {
                        continue;
                    }
                    self.nodes.set(n, tentative, s);
                    self.open.push(n, (tentative + h, h));
                }
            }
        }
    }

    /// The path through `reached` (expanded, with `chain` the known rest
    /// of the way), and what the search learned.
    fn found(
        &mut self,
        start: StateId,
        reached: StateId,
        chain: Vec<StateId>,
        expansions: u64,
    ) -> Plan {
        let mut path = self.nodes.path(start, reached);
        let cost = self.nodes.g(reached) + self.h(reached);
        // Adaptive A*'s update: every expanded state is at least this far
        // from the goal. (Each has its heuristic cached: it was pushed.)
        for k in 0..self.expanded.len() {
            let s = self.expanded[k];
            if !self.nodes.closed(s) {
                // A goal-side state.
                continue;
            }
            let learned = cost - self.nodes.g(s);
            if learned > self.h.get(s as usize) {
                self.h.set(s as usize, learned);
            }
        }
        path.extend(chain);
        for w in path.windows(2) {
            self.next[w[0] as usize] = w[1] + 1;
            self.touch(w[0]);
        }
        Plan {
            outcome: Outcome::Found,
            path,
            cost,
            expansions,
            time_s: 0.0,
        }
    }
}

impl Planner for Mpaa {
    fn name(&self) -> &str {
        PlannerKind::Mpaa.name()
    }

    fn plan(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        timed(|| self.search(oracle, start))
    }

    fn update(&mut self, oracle: &mut CollisionOracle, changes: &[EdgeChange]) {
        // What was learned stays admissible where costs rose; paths
        // through a blocked edge are cut there.
        for c in changes.iter().filter(|c| !c.is_decrease()) {
            if self.next_of(c.a) == Some(c.b) {
                self.next[c.a as usize] = 0;
            }
            if self.next_of(c.b) == Some(c.a) {
                self.next[c.b as usize] = 0;
            }
        }
        if changes.iter().any(EdgeChange::is_decrease) {
            self.back.reset();
            self.restore_consistency(oracle, changes);
        }
    }

    fn expanded(&self) -> &[StateId] {
        &self.expanded
    }

    fn retarget(&mut self, goal: Goal) {
        for s in self.touched.drain(..) {
            self.h.set(s as usize, f64::INFINITY);
            self.next[s as usize] = 0;
        }
        self.marked.clear();
        self.back.reset();
        self.goal = goal;
        self.expanded.clear();
    }
}
