//! Min-priority queues of lattice states with lexicographic two-part keys:
//! [`Queue`], where re-inserting a state supersedes its older entries (D*
//! Lite moves states up and down), and the plain [`Heap`], which keeps
//! every entry (enough for A*, which skips a state once it is closed).

use super::dense::Zeroed;
use super::lattice::StateId;
use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

/// A two-part key, compared lexicographically.
pub type Key = (f64, f64);

#[derive(Debug, Clone, Copy)]
struct Entry {
    key: Key,
    state: StateId,
    version: u32,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    /// Reversed, so that std's max-heap pops the smallest key; ties go to
    /// the smaller state id so that runs are deterministic.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .key
            .0
            .total_cmp(&self.key.0)
            .then(other.key.1.total_cmp(&self.key.1))
            .then(other.state.cmp(&self.state))
    }
}

/// The open list. Per-state bookkeeping is dense and allocated once; it is
/// cleared by bumping versions, not by touching every state. Hand-written
/// rather than a keyed-heap crate, which keeps a hash map of its entries:
/// here a state's entry is an index into the dense arrays, and a new search
/// starts without clearing them.
#[derive(Debug, Clone)]
pub struct Queue {
    heap: BinaryHeap<Entry>,
    /// Version of each state's live entry; entries with another are stale.
    version: Zeroed<u32>,
    /// Whether the state has a live entry (0 or 1).
    queued: Zeroed<u8>,
}

impl Queue {
    /// An empty queue over `n` states.
    pub fn new(n: usize) -> Self {
        Self {
            heap: BinaryHeap::new(),
            version: Zeroed::new(n),
            queued: Zeroed::new(n),
        }
    }

    /// Inserts `s` with `key`, or changes its key if it is queued.
    pub fn push(&mut self, s: StateId, key: Key) {
        let i = s as usize;
        self.version[i] = self.version[i].wrapping_add(1);
        self.queued[i] = 1;
        self.heap.push(Entry {
            key,
            state: s,
            version: self.version[i],
        });
    }

    /// Removes `s` if it is queued.
    pub fn remove(&mut self, s: StateId) {
        let i = s as usize;
        if self.queued[i] != 0 {
            self.queued[i] = 0;
            self.version[i] = self.version[i].wrapping_add(1);
        }
    }

    fn drop_stale(&mut self) {
        while let Some(top) = self.heap.peek() {
            let i = top.state as usize;
            if self.queued[i] != 0 && self.version[i] == top.version {
                return;
            }
            self.heap.pop();
        }
    }

    /// The smallest key, or infinity when empty.
    pub fn top_key(&mut self) -> Key {
        self.drop_stale();
        self.heap
            .peek()
            .map_or((f64::INFINITY, f64::INFINITY), |e| e.key)
    }

    /// Removes and returns the state with the smallest key.
    pub fn pop(&mut self) -> Option<(StateId, Key)> {
        self.drop_stale();
        let e = self.heap.pop()?;
        self.queued[e.state as usize] = 0;
        Some((e.state, e.key))
    }

    /// Empties the queue, touching only the states in it (every queued
    /// state has its live entry in the heap).
    pub fn clear(&mut self) {
        for e in self.heap.drain() {
            self.queued[e.state as usize] = 0;
        }
    }
}

/// A plain min-heap of states: no per-state bookkeeping at all, so pushes
/// and pops touch nothing but the heap. Keys must not be negative: they are
/// kept as their bits, which order non-negative floats as the floats do and
/// compare as plain integers. The second part only breaks ties, so it is
/// kept in single precision: an entry is 16 bytes.
#[derive(Debug, Clone, Default)]
pub struct Heap {
    heap: BinaryHeap<Reverse<(u64, u32, StateId)>>,
}

impl Heap {
    /// Inserts `s` with `key` (older entries of `s` stay).
    pub fn push(&mut self, s: StateId, key: Key) {
        debug_assert!(key.0 >= 0.0 && key.1 >= 0.0, "negative key {key:?}");
        self.heap
            .push(Reverse((key.0.to_bits(), (key.1 as f32).to_bits(), s)));
    }

    /// Removes the entry with the smallest key (ties: the smaller second
    /// part, then the smaller state, for deterministic runs); returns its
    /// state and the key's first part.
    pub fn pop(&mut self) -> Option<(StateId, f64)> {
        self.heap
            .pop()
            .map(|Reverse((f, _, s))| (s, f64::from_bits(f)))
    }

    /// Empties the heap.
    pub fn clear(&mut self) {
        self.heap.clear();
    }

    /// The smallest key's first part, or infinity when empty.
    pub fn peek_key(&self) -> f64 {
        self.heap
            .peek()
            .map_or(f64::INFINITY, |Reverse((f, _, _))| f64::from_bits(*f))
    }

    /// Entries in it (stale ones included).
    pub fn len(&self) -> usize {
        self.heap.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_in_key_order_and_honours_updates_and_removals() {
        let mut q = Queue::new(10);
        q.push(1, (3.0, 0.0));
        q.push(2, (1.0, 5.0));
        q.push(3, (1.0, 2.0));
        q.push(4, (0.5, 0.0));
        q.push(1, (0.1, 0.0)); // decrease
        q.remove(4);
        assert_eq!(q.pop().map(|p| p.0), Some(1));
        assert_eq!(q.pop().map(|p| p.0), Some(3));
        assert_eq!(q.top_key(), (1.0, 5.0));
        assert_eq!(q.pop().map(|p| p.0), Some(2));
        assert!(q.pop().is_none());
        q.push(7, (1.0, 1.0));
        q.clear();
        assert!(q.pop().is_none());
    }

    #[test]
    fn the_plain_heap_pops_every_entry_in_key_order() {
        let mut h = Heap::default();
        h.push(1, (3.0, 0.0));
        h.push(2, (1.0, 5.0));
        h.push(1, (0.5, 0.0));
        h.push(3, (1.0, 2.0));
        let order: Vec<StateId> = std::iter::from_fn(|| h.pop().map(|p| p.0)).collect();
        assert_eq!(order, vec![1, 3, 2, 1]);
    }
}
