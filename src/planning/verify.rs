//! An independent check of a planner's "no path" verdict: an exhaustive
//! search over the free edges of what the oracle knows, with no heuristic,
//! no expansion limit and nothing shared with the planners.
//!
//! It grows the start's component and the goal's together, one state each
//! in turn, and stops as soon as either is exhausted (no path) or they meet
//! (a path). So an enclosed start or an enclosed goal is settled in about
//! twice the size of the smaller side, not the size of the lattice.

use super::Goal;
use super::dense::StateSet;
use super::lattice::StateId;
use super::oracle::CollisionOracle;
use std::collections::VecDeque;

/// What the exhaustive search found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Connectivity {
    /// Some goal state is reachable from the start through free edges.
    Connected,
    /// None is: the side named is the component that was exhausted.
    Disconnected {
        /// States of the exhausted component.
        component: usize,
        /// Whether it was the goal's side (else the start's).
        goal_side: bool,
    },
}

impl Connectivity {
    /// Whether a path exists.
    pub fn connected(self) -> bool {
        self == Connectivity::Connected
    }
}

/// States reached from some roots through free edges, grown breadth
/// first one state at a time: each side of [`connectivity`], and MPAA*'s
/// goal side.
#[derive(Debug, Clone)]
pub(super) struct Reach {
    seen: StateSet,
    queue: VecDeque<StateId>,
    neighbors: Vec<StateId>,
}

impl Reach {
    /// Nothing reached yet, over `n` states.
    pub fn new(n: usize) -> Self {
        Self {
            seen: StateSet::new(n),
            queue: VecDeque::new(),
            neighbors: Vec::with_capacity(26),
        }
    }

    /// Forgets everything reached.
    pub fn clear(&mut self) {
        self.seen.clear();
        self.queue.clear();
    }

    /// Adds a root.
    pub fn add(&mut self, s: StateId) {
        if self.seen.insert(s) {
            self.queue.push_back(s);
        }
    }

    /// Whether `s` has been reached.
    pub fn contains(&self, s: StateId) -> bool {
        self.seen.contains(s)
    }

    /// How many states have been reached.
    pub fn len(&self) -> usize {
        self.seen.len()
    }

    /// Whether every state reached has been expanded.
    pub fn is_done(&self) -> bool {
        self.queue.is_empty()
    }

    /// Expands the next state: each neighbour not reached yet joins if the
    /// edge to it is free, and `reached` is told of it. Returns the state
    /// expanded, or `None` when none is left.
    pub fn step(
        &mut self,
        oracle: &mut CollisionOracle,
        mut reached: impl FnMut(StateId),
    ) -> Option<StateId> {
        let s = self.queue.pop_front()?;
        oracle.lattice().neighbors(s, &mut self.neighbors);
        for k in 0..self.neighbors.len() {
            let m = self.neighbors[k];
            if !self.seen.contains(m) && oracle.edge_free(s, m) {
                self.seen.insert(m);
                self.queue.push_back(m);
                reached(m);
            }
        }
        Some(s)
    }
}

/// Whether `goal` is reachable from `start` through the free edges `oracle`
/// knows of now (a blocked start or goal state has no free edge).
pub fn connectivity(oracle: &mut CollisionOracle, start: StateId, goal: &Goal) -> Connectivity {
    let n = oracle.lattice().len();
    let free_goals: Vec<StateId> = goal
        .states()
        .iter()
        .copied()
        .filter(|&s| oracle.state_free(s))
        .collect();
    if !oracle.state_free(start) || free_goals.is_empty() {
        let goal_side = oracle.state_free(start);
        return Connectivity::Disconnected {
            component: 0,
            goal_side,
        };
    }
    if goal.contains(start) {
        return Connectivity::Connected;
    }
    let mut sides = [Reach::new(n), Reach::new(n)];
    sides[0].add(start);
    for g in free_goals {
        sides[1].add(g);
    }
    let mut turn = 0;
    loop {
        if sides[turn].is_done() {
            return Connectivity::Disconnected {
                component: sides[turn].len(),
                goal_side: turn == 1,
            };
        }
        let (first, second) = sides.split_at_mut(1);
        let (this, other) = if turn == 0 {
            (&mut first[0], &second[0])
        } else {
            (&mut second[0], &first[0])
        };
        let mut met = false;
        this.step(oracle, |m| met |= other.contains(m));
        if met {
            return Connectivity::Connected;
        }
        // A side that has run dry ends the search on its next turn.
        turn = 1 - turn;
    }
}
