//! Dense per-state arrays whose default is not zero, stored so that the
//! default *is* all-zero bits: the allocation is then a zeroed one, which
//! the operating system hands out lazily, page by page, as states are
//! touched. A search over a million-state lattice that touches a few
//! thousand states pays for a few pages, not for the whole array.

/// Per-state `f64` values, `+inf` until set.
#[derive(Debug, Clone)]
pub struct Costs {
    bits: Vec<u64>,
}

const INF_BITS: u64 = 0x7FF0_0000_0000_0000;

impl Costs {
    /// `n` values, all `+inf`.
    pub fn new(n: usize) -> Self {
        Self { bits: vec![0; n] }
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
    bits: Vec<u32>,
}

const NAN_BITS: u32 = 0x7FC0_0000;

impl Lazy32 {
    /// `n` values, all NaN.
    pub fn new(n: usize) -> Self {
        Self { bits: vec![0; n] }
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
    }
}
