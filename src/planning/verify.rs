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

/// One side of the search: the states reached and those to expand.
struct Side {
    seen: StateSet,
    frontier: VecDeque<StateId>,
}

impl Side {
    fn new(n: usize, roots: impl IntoIterator<Item = StateId>) -> Self {
        let mut side = Side {
            seen: StateSet::new(n),
            frontier: VecDeque::new(),
        };
        for s in roots {
            if side.seen.insert(s) {
                side.frontier.push_back(s);
            }
        }
        side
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
    let mut sides = [Side::new(n, [start]), Side::new(n, free_goals)];
    let mut neighbors = Vec::with_capacity(26);
    let lattice = oracle.lattice().clone();
    let mut turn = 0;
    loop {
        let other = 1 - turn;
        let Some(s) = sides[turn].frontier.pop_front() else {
            return Connectivity::Disconnected {
                component: sides[turn].seen.len(),
                goal_side: turn == 1,
            };
        };
        lattice.neighbors(s, &mut neighbors);
        for &m in &neighbors {
            if sides[turn].seen.contains(m) || !oracle.edge_free(s, m) {
                continue;
            }
            if sides[other].seen.contains(m) {
                return Connectivity::Connected;
            }
            sides[turn].seen.insert(m);
            sides[turn].frontier.push_back(m);
        }
        // A side that has run dry ends the search on its next turn.
        turn = other;
    }
}
