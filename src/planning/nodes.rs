//! The per-state bookkeeping of a forward search (A* and MPAA*): the cost
//! from the start, the parent and whether the state is closed.
//!
//! It lives in one dense array sized once per planner; a new search
//! invalidates the previous one by bumping a generation counter instead of
//! clearing the array, so a replan costs nothing proportional to the
//! lattice size.

use super::dense::Zeroed;
use super::lattice::StateId;

/// A state's bookkeeping in one search, packed into two words: the cost
/// from the start (read only where `seen` is this search), and the parent,
/// the search that last wrote both (31 bits) and whether that search closed
/// the state (the top bit). Plain words, so that the array is a [`Zeroed`]
/// one; 16 bytes, so that a cold search touches fewer pages.
type Node = [u64; 2];

const CLOSED: u64 = 1 << 63;
/// Searches are numbered 1..=MAX_GENERATION, then the array is reset.
const MAX_GENERATION: u32 = (1 << 31) - 1;

/// Every state's cost, parent and closed flag in the current search.
#[derive(Debug, Clone)]
pub struct Nodes {
    nodes: Zeroed<Node>,
    generation: u32,
}

impl Nodes {
    /// Bookkeeping for `n` states.
    pub fn new(n: usize) -> Self {
        Self {
            nodes: Zeroed::new(n),
            generation: 0,
        }
    }

    /// Starts a new search: every state unseen.
    pub fn begin(&mut self) {
        self.generation += 1;
        if self.generation > MAX_GENERATION {
            // After 2^31 searches the stamps could collide: reset once.
            self.nodes.fill([0; 2]);
            self.generation = 1;
        }
    }

    fn seen(n: &Node) -> u32 {
        ((n[1] & !CLOSED) >> 32) as u32
    }

    /// The cost of `s` from the start; infinite if unseen in this search.
    #[inline]
    pub fn g(&self, s: StateId) -> f64 {
        let n = &self.nodes[s as usize];
        if Self::seen(n) == self.generation {
            f64::from_bits(n[0])
        } else {
            f64::INFINITY
        }
    }

    /// Whether this search closed `s`.
    #[inline]
    pub fn closed(&self, s: StateId) -> bool {
        let n = &self.nodes[s as usize];
        n[1] & CLOSED != 0 && Self::seen(n) == self.generation
    }

    /// Reaches `s` at cost `g` through `parent` (open).
    #[inline]
    pub fn set(&mut self, s: StateId, g: f64, parent: StateId) {
        self.nodes[s as usize] = [g.to_bits(), parent as u64 | (self.generation as u64) << 32];
    }

    /// Closes `s` (which must have been reached in this search).
    #[inline]
    pub fn close(&mut self, s: StateId) {
        self.nodes[s as usize][1] |= CLOSED;
    }

    /// The state `s` was reached through.
    #[inline]
    pub fn parent(&self, s: StateId) -> StateId {
        self.nodes[s as usize][1] as u32
    }

    /// The path from `start` to `end` along the parents, inclusive.
    pub fn path(&self, start: StateId, end: StateId) -> Vec<StateId> {
        let mut path = vec![end];
        let mut cur = end;
        while cur != start {
            cur = self.parent(cur);
            path.push(cur);
        }
        path.reverse();
        path
    }
}
