//! Dense per-state arrays that cost only the pages a search touches.
//!
//! [`Zeroed`] keeps plain values in an anonymous memory map: the operating
//! system hands out zeroed pages as they are first touched, so a search
//! over a million-state lattice that touches a few thousand states pays
//! for a few pages, not for the whole array. (A zeroed `Vec` gives the same
//! only while the allocator takes fresh pages from the system: glibc's
//! malloc, once a large block has been freed, serves the next one from its
//! own memory and clears all of it, which made every run after the first
//! in a process (a batch, a benchmark) pay for whole arrays.)
//!
//! Hand-written (an anonymous map, not a `Vec` or a crate) for exactly that
//! reason: what a run after the first in the same process pays.
//!
//! [`Costs`] and [`Lazy32`] store values whose default is not zero so that
//! the default *is* all-zero bits.

use bytemuck::Pod;
use memmap2::MmapMut;
use std::marker::PhantomData;
use std::ops::{Deref, DerefMut};
use std::ptr::NonNull;

/// `n` values of a plain type, all zero bits until written.
pub struct Zeroed<T> {
    /// The start of the values: the map's first byte, or dangling (and
    /// aligned) for an empty array, which has no map.
    ptr: NonNull<T>,
    len: usize,
    /// Owns the memory `ptr` points into; never touched otherwise.
    _map: Option<MmapMut>,
    _values: PhantomData<T>,
}

// SAFETY: `Zeroed` owns its memory exclusively (like a `Vec<T>`), so it
// may move to or be shared with another thread when `T` may.
unsafe impl<T: Send> Send for Zeroed<T> {}
unsafe impl<T: Sync> Sync for Zeroed<T> {}

impl<T: Pod> Zeroed<T> {
    /// `n` zero values.
    pub fn new(n: usize) -> Self {
        let bytes = n.checked_mul(size_of::<T>()).expect("array size overflows");
        if bytes == 0 {
            return Self {
                ptr: NonNull::dangling(),
                len: n,
                _map: None,
                _values: PhantomData,
            };
        }
        // Failing to map is running out of memory, which a `Vec` would
        // abort on too.
        let mut map = MmapMut::map_anon(bytes).expect("out of memory for a lattice-sized array");
        // Maps are page-aligned, so this cast of the whole map cannot
        // fail; it checks what the pointer below relies on, once.
        let values: &mut [T] = bytemuck::cast_slice_mut(&mut map[..]);
        let ptr = NonNull::from(values).cast::<T>();
        Self {
            ptr,
            len: n,
            _map: Some(map),
            _values: PhantomData,
        }
    }
}

impl<T: Pod> Deref for Zeroed<T> {
    type Target = [T];
    #[inline]
    fn deref(&self) -> &[T] {
        // SAFETY: `ptr` is aligned and points to `len` values of `T` that
        // live in `_map` as long as `self` does (or `len * size_of::<T>()`
        // is zero); every bit pattern is a valid `T` (`Pod`); `&self`
        // rules out a live `&mut`.
        unsafe { std::slice::from_raw_parts(self.ptr.as_ptr(), self.len) }
    }
}

impl<T: Pod> DerefMut for Zeroed<T> {
    #[inline]
    fn deref_mut(&mut self) -> &mut [T] {
        // SAFETY: as in `deref`, and `&mut self` makes the borrow unique.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.as_ptr(), self.len) }
    }
}

impl<T: Pod> Clone for Zeroed<T> {
    fn clone(&self) -> Self {
        let mut copy = Self::new(self.len);
        copy.copy_from_slice(self);
        copy
    }
}

impl<T> std::fmt::Debug for Zeroed<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Zeroed({} values)", self.len)
    }
}

/// Per-state `f64` values, `+inf` until set.
#[derive(Debug, Clone)]
pub struct Costs {
    bits: Zeroed<u64>,
}

const INF_BITS: u64 = 0x7FF0_0000_0000_0000;

impl Costs {
    /// `n` values, all `+inf`.
    pub fn new(n: usize) -> Self {
        Self {
            bits: Zeroed::new(n),
        }
    }

    /// The value of state `i`.
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        f64::from_bits(self.bits[i] ^ INF_BITS)
    }

    /// Sets the value of state `i`.
    #[inline]
    pub fn set(&mut self, i: usize, v: f64) {
        self.bits[i] = v.to_bits() ^ INF_BITS;
    }
}

/// Per-state `f32` values, NaN ("not computed") until set.
#[derive(Debug, Clone)]
pub struct Lazy32 {
    bits: Zeroed<u32>,
}

const NAN_BITS: u32 = 0x7FC0_0000;

impl Lazy32 {
    /// `n` values, all NaN.
    pub fn new(n: usize) -> Self {
        Self {
            bits: Zeroed::new(n),
        }
    }

    /// The value of state `i` (NaN if never set).
    #[inline]
    pub fn get(&self, i: usize) -> f32 {
        f32::from_bits(self.bits[i] ^ NAN_BITS)
    }

    /// Sets the value of state `i`.
    #[inline]
    pub fn set(&mut self, i: usize, v: f32) {
        self.bits[i] = v.to_bits() ^ NAN_BITS;
    }
}

/// A set of states: one bit each, emptied in time proportional to what
/// it holds rather than to the lattice.
#[derive(Debug, Clone)]
pub struct StateSet {
    bits: Zeroed<u64>,
    members: Vec<u32>,
}

impl StateSet {
    /// An empty set over `n` states.
    #[must_use]
    pub fn new(n: usize) -> Self {
        Self {
            bits: Zeroed::new(n.div_ceil(64)),
            members: Vec::new(),
        }
    }

    /// Adds state `s`; returns whether it was new.
    #[inline]
    pub fn insert(&mut self, s: u32) -> bool {
        let (word, bit) = ((s / 64) as usize, 1u64 << (s % 64));
        let new = self.bits[word] & bit == 0;
        if new {
            self.bits[word] |= bit;
            self.members.push(s);
        }
        new
    }

    /// Whether it holds state `s`.
    #[inline]
    pub fn contains(&self, s: u32) -> bool {
        self.bits[(s / 64) as usize] & (1u64 << (s % 64)) != 0
    }

    /// How many states it holds.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// The states it holds, in the order they came.
    pub fn members(&self) -> &[u32] {
        &self.members
    }

    /// Empties it.
    pub fn clear(&mut self) {
        for s in self.members.drain(..) {
            self.bits[(s / 64) as usize] = 0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_round_trips() {
        let mut c = Costs::new(4);
        assert_eq!(c.get(2), f64::INFINITY);
        c.set(2, 0.0);
        assert_eq!(c.get(2), 0.0);
        c.set(1, -3.5);
        assert_eq!(c.get(1), -3.5);
        let mut l = Lazy32::new(3);
        assert!(l.get(0).is_nan());
        l.set(0, 0.25);
        assert_eq!(l.get(0), 0.25);
        let copy = l.clone();
        l.set(0, 1.0);
        assert_eq!(copy.get(0), 0.25);
        let mut z = Zeroed::<[u64; 3]>::new(1000);
        assert!(z.iter().all(|v| *v == [0; 3]));
        z[999][2] = 7;
        assert_eq!(z.len(), 1000);
        assert!(Zeroed::<u8>::new(0).is_empty());
    }

    #[test]
    fn state_set_counts_each_state_once_and_empties() {
        let mut set = StateSet::new(200);
        assert!(set.insert(3));
        assert!(set.insert(64));
        assert!(set.insert(199));
        assert!(!set.insert(64));
        // Same word as 3: emptying must not leave either behind.
        assert!(set.insert(5));
        assert_eq!(set.len(), 4);
        set.clear();
        assert_eq!(set.len(), 0);
        for s in [3, 5, 64, 199] {
            assert!(set.insert(s), "state {s} left behind by clear");
        }
    }
}
