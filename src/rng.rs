//! A small seeded random number generator.
//!
//! Everything random in armtwin (image noise, generated layouts, property
//! tests of our own) draws from this generator so that the same seed gives the
//! same bytes on every machine and every version of our dependencies.

/// FNV-1a, 64 bits, of `bytes`: the one hash armtwin names things by (a
/// scene file's fingerprint, the key of a `--vary` field's draws, a cached
/// free-space table's file). Fully specified, like [`Rng`], so that the
/// names never change with a dependency.
#[must_use]
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// SplitMix64: tiny, fast, and fully specified, so results never change with
/// a dependency upgrade. Hand-written rather than taken from `rand`, whose
/// generators and distributions may change their output between versions,
/// which would change every seeded layout and image.
#[derive(Debug, Clone)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// A generator whose whole sequence is fixed by `seed`.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// A generator fixed by `seed` and a list of counters, each mixed in
    /// in turn. A draw keyed by what it is about (a reading's index, a
    /// sample's index) is the same whatever else was drawn before it or on
    /// another thread, which a generator advanced in run order is not.
    #[must_use]
    pub fn keyed(seed: u64, keys: &[u64]) -> Self {
        let mut h = Rng::new(seed).next_u64();
        for &k in keys {
            h = Rng::new(h ^ k).next_u64();
        }
        Self::new(h)
    }

    /// The next 64 uniformly distributed bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`, with 53 bits of precision.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// Standard normal, by the Box-Muller transform.
    pub fn normal(&mut self) -> f64 {
        // 1 - u keeps the logarithm's argument in (0, 1].
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_sequence_and_uniform_range() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        for _ in 0..1000 {
            let x = a.next_f64();
            assert_eq!(x, b.next_f64());
            assert!((0.0..1.0).contains(&x));
        }
        assert_ne!(Rng::new(1).next_u64(), Rng::new(2).next_u64());
    }

    #[test]
    fn keyed_depends_on_every_key_and_their_order() {
        let draw = |seed, keys: &[u64]| Rng::keyed(seed, keys).next_u64();
        let base = draw(5, &[1, 2, 3]);
        assert_eq!(base, draw(5, &[1, 2, 3]));
        for other in [
            draw(6, &[1, 2, 3]),
            draw(5, &[1, 2, 4]),
            draw(5, &[2, 1, 3]),
        ] {
            assert_ne!(base, other);
        }
        // Seed and first key do not trade places (seed 3 with 1 against seed 2 with 0).
        assert_ne!(draw(3, &[1]), draw(2, &[0]));
    }

    #[test]
    fn normal_has_unit_variance() {
        let mut r = Rng::new(3);
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "variance {var}");
    }
}
