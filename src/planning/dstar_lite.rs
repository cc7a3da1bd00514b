//! D* Lite (Koenig & Likhachev, 2002), the optimised version with the key
//! modifier `k_m`: it searches backwards from the goal and, when obstacles
//! are discovered, repairs only the part of its search they affect instead
//! of starting over.
//!
//! Edges are undirected (predecessors are successors). A cost that rises
//! (an obstacle found) matters to a state only if its `rhs` came through
//! the edge; one that falls (the occupancy map freed what blocked the
//! edge) can only lower an `rhs`, the paper's cost-decrease update.

use super::dense::Costs;
use super::lattice::{Lattice, Probe, StateId};
use super::oracle::{CollisionOracle, EdgeChange};
use super::queue::{Key, Queue};
use super::{COST_TIE, Goal, Outcome, Plan, Planner, timed};
use crate::scene::PlannerKind;

/// D* Lite on the lattice.
#[derive(Debug, Clone)]
pub struct DstarLite {
    lattice: Lattice,
    goal: Goal,
    max_expansions: u64,
    g: Costs,
    rhs: Costs,
    open: Queue,
    /// The start the keys were last computed for.
    start: Option<StateId>,
    /// The start, probed once for the heuristic of every key.
    start_probe: Probe,
    km: f64,
    expanded: Vec<StateId>,
    neighbors: Vec<StateId>,
    inner: Vec<StateId>,
    /// Expansions of the last search made from scratch.
    fresh_cost: u64,
    /// States whose rhs rose in updates since the last plan: each must be
    /// expanded again at least once, so this is a floor on the repair.
    damaged: u64,
    restarts: u64,
    /// Every state whose rhs became finite (possibly more than once):
    /// dropping the search resets just these, not the whole lattice.
    touched: Vec<StateId>,
}

/// A repair that must touch more than this share of what a fresh search
/// took is dropped for a fresh search: one big discovery (a whole box)
/// can cost a repair more than starting over.
const RESTART_SHARE: f64 = 0.5;

impl DstarLite {
    /// A planner towards `goal` on `lattice`.
    #[must_use]
    pub fn new(lattice: &Lattice, goal: Goal, max_expansions: u64) -> Self {
        let n = lattice.len();
        Self {
            lattice: lattice.clone(),
            goal,
            max_expansions,
            g: Costs::new(n),
            rhs: Costs::new(n),
            open: Queue::new(n),
            start: None,
            start_probe: lattice.probe(0),
            km: 0.0,
            expanded: Vec::new(),
            neighbors: Vec::with_capacity(26),
            inner: Vec::with_capacity(26),
            fresh_cost: 0,
            damaged: 0,
            restarts: 0,
            touched: Vec::new(),
        }
    }

    /// Sets `rhs(s)`, remembering the states it makes finite.
    fn set_rhs(&mut self, s: StateId, v: f64) {
        let i = s as usize;
        if v.is_finite() && !self.rhs.get(i).is_finite() {
            self.touched.push(s);
        }
        self.rhs.set(i, v);
    }

    fn h(&self, a: StateId, b: StateId) -> f64 {
        self.lattice.cost_lower_bound(a, b)
    }

    /// The key of `s` for the current start (whose probe is cached).
    fn key(&self, s: StateId) -> Key {
        let m = self.g.get(s as usize).min(self.rhs.get(s as usize));
        let h = self
            .lattice
            .bound(&self.start_probe, &self.lattice.probe(s));
        (m + h + self.km, m)
    }

    fn update_vertex(&mut self, u: StateId) {
        let i = u as usize;
        if self.g.get(i) != self.rhs.get(i) {
            let k = self.key(u);
            self.open.push(u, k);
        } else {
            self.open.remove(u);
        }
    }

    /// `min over successors s' of c(u, s') + g(s')`.
    fn best_rhs(&mut self, oracle: &mut CollisionOracle, u: StateId) -> f64 {
        self.lattice.neighbors(u, &mut self.inner);
        let mut best = f64::INFINITY;
        for k in 0..self.inner.len() {
            let s = self.inner[k];
            let gs = self.g.get(s as usize);
            if gs.is_finite() {
                // Cheap lower bound first: the edge can cost no less than
                // its free-space cost, so skip the oracle when that loses.
                if gs + self.lattice.edge_cost(u, s) < best {
                    best = best.min(gs + oracle.edge_cost(u, s));
                }
            }
        }
        best
    }

    /// How often a repair was dropped for a fresh search.
    pub fn restarts(&self) -> u64 {
        self.restarts
    }

    /// Drops the search, so that the next plan starts from scratch. Only
    /// `g` values that were once `rhs` values can be finite, so resetting
    /// the touched states resets everything.
    fn forget(&mut self) {
        for s in self.touched.drain(..) {
            self.g.set(s as usize, f64::INFINITY);
            self.rhs.set(s as usize, f64::INFINITY);
        }
        self.open.clear();
        self.start = None;
    }

    fn initialize(&mut self, start: StateId) {
        self.start = Some(start);
        self.start_probe = self.lattice.probe(start);
        self.km = 0.0;
        for i in 0..self.goal.states().len() {
            let s = self.goal.states()[i];
            self.set_rhs(s, 0.0);
            let k = self.key(s);
            self.open.push(s, k);
        }
    }

    fn compute_shortest_path(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Outcome {
        let mut expansions = 0;
        loop {
            let top = self.open.top_key();
            let si = start as usize;
            let start_key = self.key(start);
            // Every state whose key ties the start's must be expanded too:
            // the heuristic equals the cost of a single edge, so the first
            // state of the path ties the start exactly, and rounding can
            // put its key an ulp above. Left inconsistent, its stale g
            // sends the path round in a cycle (a false "unreachable").
            if !(top.0 <= start_key.0 + COST_TIE || self.rhs.get(si) > self.g.get(si)) {
                return Outcome::Found;
            }
            let Some((u, k_old)) = self.open.pop() else {
                return Outcome::Unreachable;
            };
            let k_new = self.key(u);
            let ui = u as usize;
            if lt(k_old, k_new) {
                self.open.push(u, k_new);
                continue;
            }
            expansions += 1;
            self.expanded.push(u);
            if self.g.get(ui) > self.rhs.get(ui) {
                self.g.set(ui, self.rhs.get(ui));
                let gu = self.g.get(ui);
                self.lattice.neighbors(u, &mut self.neighbors);
                for k in 0..self.neighbors.len() {
                    let s = self.neighbors[k];
                    if self.goal.contains(s) {
                        continue;
                    }
                    // Lower bound first: skip the oracle when it cannot help.
                    if gu + self.lattice.edge_cost(s, u) < self.rhs.get(s as usize) {
                        let c = oracle.edge_cost(s, u);
                        if gu + c < self.rhs.get(s as usize) {
                            self.set_rhs(s, gu + c);
                            self.update_vertex(s);
                        }
                    }
                }
            } else {
                let g_old = self.g.get(ui);
                self.g.set(ui, f64::INFINITY);
                self.lattice.neighbors(u, &mut self.neighbors);
                let mut affected = std::mem::take(&mut self.neighbors);
                affected.push(u);
                for &s in &affected {
                    if self.goal.contains(s) {
                        continue;
                    }
                    let si = s as usize;
                    let depends = if s == u {
                        true
                    } else {
                        // rhs(s) came through u only if it equals c(s,u) + g_old.
                        let c = oracle.edge_cost(s, u);
                        (self.rhs.get(si) - (c + g_old)).abs()
                            <= 1e-12 * self.rhs.get(si).abs().max(1.0)
                    };
                    if depends {
                        let best = self.best_rhs(oracle, s);
                        self.set_rhs(s, best);
                    }
                    self.update_vertex(s);
                }
                affected.pop();
                self.neighbors = affected;
            }
            if expansions >= self.max_expansions {
                return Outcome::GaveUp;
            }
        }
    }

    /// Follows the cheapest successor from `start` to a goal.
    fn extract_path(
        &mut self,
        oracle: &mut CollisionOracle,
        start: StateId,
    ) -> Option<(Vec<StateId>, f64)> {
        if !self.g.get(start as usize).is_finite() && !self.rhs.get(start as usize).is_finite() {
            return None;
        }
        let mut path = vec![start];
        let mut cost = 0.0;
        let mut cur = start;
        // A consistent search descends strictly; the bound only guards
        // against a bug turning into a hang.
        for _ in 0..self.lattice.len() {
            if self.goal.contains(cur) {
                return Some((path, cost));
            }
            self.lattice.neighbors(cur, &mut self.inner);
            let mut best = (f64::INFINITY, cur, 0.0);
            for k in 0..self.inner.len() {
                let s = self.inner[k];
                let gs = self.g.get(s as usize);
                if !gs.is_finite() {
                    continue;
                }
                let c = oracle.edge_cost(cur, s);
                if c + gs < best.0 {
                    best = (c + gs, s, c);
                }
            }
            if !best.0.is_finite() {
                return None;
            }
            cost += best.2;
            cur = best.1;
            path.push(cur);
        }
        None
    }

    fn replan(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        self.expanded.clear();
        if self.start.is_some() && self.damaged as f64 > RESTART_SHARE * self.fresh_cost as f64 {
            self.forget();
            self.restarts += 1;
        }
        let fresh = self.start.is_none();
        self.damaged = 0;
        match self.start {
            None => self.initialize(start),
            Some(last) if last != start => {
                self.km += self.h(last, start);
                self.start = Some(start);
                self.start_probe = self.lattice.probe(start);
            }
            Some(_) => {}
        }
        let outcome = if oracle.state_free(start) {
            self.compute_shortest_path(oracle, start)
        } else {
            Outcome::Unreachable
        };
        let expansions = self.expanded.len() as u64;
        if fresh {
            self.fresh_cost = expansions;
        }
        let found = match outcome {
            Outcome::Found => self.extract_path(oracle, start),
            _ => None,
        };
        match found {
            Some((path, cost)) => Plan {
                outcome: Outcome::Found,
                path,
                cost,
                expansions,
                time_s: 0.0,
            },
            None => Plan::failed(
                if outcome == Outcome::GaveUp {
                    Outcome::GaveUp
                } else {
                    Outcome::Unreachable
                },
                expansions,
            ),
        }
    }
}

fn lt(a: Key, b: Key) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

impl Planner for DstarLite {
    fn name(&self) -> &str {
        PlannerKind::DstarLite.name()
    }

    fn plan(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        timed(|| self.replan(oracle, start))
    }

    fn update(&mut self, oracle: &mut CollisionOracle, changes: &[EdgeChange]) {
        if self.start.is_none() {
            // Nothing searched yet: the first plan will ask the oracle.
            return;
        }
        // An edge that got dearer matters to an end only if that end's rhs
        // came through it (the optimised version's test); one that got
        // cheaper may give an end a better rhs through it.
        for change in changes {
            for (u, v) in [(change.a, change.b), (change.b, change.a)] {
                let ui = u as usize;
                if change.is_decrease() {
                    let via = change.new_cost + self.g.get(v as usize);
                    if !self.goal.contains(u) && via < self.rhs.get(ui) {
                        self.set_rhs(u, via);
                        self.update_vertex(u);
                    }
                    continue;
                }
                if self.goal.contains(u) || !self.rhs.get(ui).is_finite() {
                    continue;
                }
                let via = change.old_cost + self.g.get(v as usize);
                if (self.rhs.get(ui) - via).abs() <= 1e-12 * self.rhs.get(ui).abs().max(1.0) {
                    let best = self.best_rhs(oracle, u);
                    if best > self.rhs.get(ui) {
                        self.damaged += 1;
                    }
                    self.set_rhs(u, best);
                    self.update_vertex(u);
                }
            }
        }
    }

    fn expanded(&self) -> &[StateId] {
        &self.expanded
    }

    fn retarget(&mut self, goal: Goal) {
        self.forget();
        self.goal = goal;
        self.expanded.clear();
        self.fresh_cost = 0;
        self.damaged = 0;
    }
}
