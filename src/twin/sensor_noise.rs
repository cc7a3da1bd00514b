//! The proximity sensor's imperfections: noise on each reported surface
//! sample, samples dropped, phantom returns, and readings that reach the
//! planner late.
//!
//! Every draw is keyed by the scene's `sensor.seed` and the run's own
//! counters (the reading's index in the run, the sample's obstacle and
//! index, the phantom's index) through [`Rng::keyed`], never taken from a
//! generator advanced in run order. So a draw is the same whatever was
//! drawn before it, and a run gives the same report alone, in a sweep on
//! any number of threads, and on any machine.

use crate::rng::Rng;
use crate::scene;
use std::collections::VecDeque;

/// What a return the imperfections produce may come no closer to the arm
/// than, beyond `planner.margin`, metres: the arm's tracking error (under
/// 2 mm) with room to spare, so that a return the sensor keeps never
/// blocks the lattice state the arm stands at.
pub const DEAD_ZONE_PAD: f64 = 0.005;

/// Draws of at most this many attempts place a phantom within range of
/// the arm; a phantom that finds no place is not reported.
const PHANTOM_ATTEMPTS: u64 = 64;

/// The kinds of draw, so that two kinds never share a key.
#[derive(Clone, Copy)]
#[repr(u64)]
enum Stream {
    Dropout = 1,
    Noise = 2,
    PhantomCount = 3,
    PhantomPlace = 4,
}

/// The imperfections of one run's proximity sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Imperfection {
    /// Gaussian displacement of each reported sample, per axis, metres.
    pub noise_std: f64,
    /// Probability that a sample within range is not reported.
    pub dropout: f64,
    /// Mean number of phantom returns per reading (Poisson).
    pub false_positive_rate: f64,
    /// Lattice moves a reading takes to reach the planner.
    pub latency_steps: u32,
    /// Seed of every draw.
    pub seed: u64,
}

impl Imperfection {
    /// The scene's `[sensor]` imperfections.
    #[must_use]
    pub fn of(sensor: &scene::SensorSettings) -> Self {
        Self {
            noise_std: sensor.noise_std,
            dropout: sensor.dropout,
            false_positive_rate: sensor.false_positive_rate,
            latency_steps: sensor.latency_steps,
            seed: sensor.seed,
        }
    }

    /// A perfect sensor: everything within range, exact and at once.
    pub fn none() -> Self {
        Self {
            noise_std: 0.0,
            dropout: 0.0,
            false_positive_rate: 0.0,
            latency_steps: 0,
            seed: 0,
        }
    }

    /// Whether nothing is imperfect: no noise, dropout, phantoms or
    /// latency (the sensor then reports exactly what it samples).
    pub fn is_perfect(&self) -> bool {
        self.noise_std == 0.0
            && self.dropout == 0.0
            && self.false_positive_rate == 0.0
            && self.latency_steps == 0
    }

    /// Whether sample `sample` of obstacle `obstacle` is dropped from
    /// reading `reading`.
    pub fn drops(&self, reading: u64, obstacle: usize, sample: usize) -> bool {
        self.dropout > 0.0
            && Rng::keyed(
                self.seed,
                &[
                    Stream::Dropout as u64,
                    reading,
                    obstacle as u64,
                    sample as u64,
                ],
            )
            .next_f64()
                < self.dropout
    }

    /// The displacement of sample `sample` of obstacle `obstacle` in
    /// reading `reading`: each axis normal with `noise_std`.
    pub fn displacement(&self, reading: u64, obstacle: usize, sample: usize) -> [f64; 3] {
        if self.noise_std == 0.0 {
            return [0.0; 3];
        }
        let mut rng = Rng::keyed(
            self.seed,
            &[
                Stream::Noise as u64,
                reading,
                obstacle as u64,
                sample as u64,
            ],
        );
        [0; 3].map(|_| self.noise_std * rng.normal())
    }

    /// How many phantom returns reading `reading` has: Poisson with mean
    /// `false_positive_rate` (Knuth's product of uniforms; the rate is at
    /// most 100, so `exp(-rate)` stays a normal float).
    pub fn phantom_count(&self, reading: u64) -> u64 {
        if self.false_positive_rate <= 0.0 {
            return 0;
        }
        let mut rng = Rng::keyed(self.seed, &[Stream::PhantomCount as u64, reading]);
        let floor = (-self.false_positive_rate).exp();
        let mut product = 1.0;
        let mut k = 0;
        loop {
            product *= rng.next_f64();
            if product <= floor {
                return k;
            }
            k += 1;
        }
    }

    /// The place of phantom `k` of reading `reading`: the first of up to
    /// `PHANTOM_ATTEMPTS` points uniform in the box `[lo, hi]` that
    /// `accept` takes (the caller's "within range of the arm").
    pub fn phantom_place(
        &self,
        reading: u64,
        k: u64,
        lo: [f64; 3],
        hi: [f64; 3],
        mut accept: impl FnMut([f64; 3]) -> bool,
    ) -> Option<[f64; 3]> {
        let mut rng = Rng::keyed(self.seed, &[Stream::PhantomPlace as u64, reading, k]);
        (0..PHANTOM_ATTEMPTS)
            .map(|_| std::array::from_fn(|i| rng.uniform(lo[i], hi[i])))
            .find(|&p| accept(p))
    }
}

/// Readings on their way to the planner: each is due a fixed number of
/// lattice moves after it was taken.
#[derive(Debug, Clone)]
pub struct DelayLine<T> {
    latency: u64,
    queue: VecDeque<(u64, T)>,
}

impl<T> DelayLine<T> {
    /// A line that delivers `latency` lattice moves late.
    #[must_use]
    pub fn new(latency: u32) -> Self {
        Self {
            latency: latency.into(),
            queue: VecDeque::new(),
        }
    }

    /// Takes `item`, read after `step` lattice moves.
    pub fn push(&mut self, step: u64, item: T) {
        self.queue.push_back((step + self.latency, item));
    }

    /// What is due after `step` lattice moves, oldest first.
    pub fn due(&mut self, step: u64) -> Vec<T> {
        let mut out = Vec::new();
        while self.queue.front().is_some_and(|&(due, _)| due <= step) {
            out.extend(self.queue.pop_front().map(|(_, item)| item));
        }
        out
    }

    /// How many items are still on their way.
    pub fn in_flight(&self) -> usize {
        self.queue.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noisy() -> Imperfection {
        Imperfection {
            noise_std: 0.005,
            dropout: 0.3,
            false_positive_rate: 2.0,
            latency_steps: 0,
            seed: 42,
        }
    }

    #[test]
    fn draws_depend_only_on_their_keys() {
        let a = noisy();
        // The same key twice, with other draws between: the same draw.
        let first = a.displacement(3, 0, 17);
        let _ = (
            a.drops(3, 0, 17),
            a.phantom_count(9),
            a.displacement(4, 0, 17),
        );
        assert_eq!(first, a.displacement(3, 0, 17));
        assert_ne!(first, a.displacement(4, 0, 17));
        assert_ne!(first, a.displacement(3, 1, 17));
        let other = Imperfection { seed: 43, ..a };
        assert_ne!(first, other.displacement(3, 0, 17));
    }

    #[test]
    fn rates_are_what_the_fields_say() {
        let a = noisy();
        let n = 20_000;
        let dropped = (0..n).filter(|&j| a.drops(1, 0, j)).count() as f64 / n as f64;
        assert!((dropped - 0.3).abs() < 0.02, "dropout {dropped}");
        let mean = (0..n as u64).map(|r| a.phantom_count(r)).sum::<u64>() as f64 / n as f64;
        assert!((mean - 2.0).abs() < 0.05, "phantoms per reading {mean}");
        let xs: Vec<f64> = (0..n).map(|j| a.displacement(1, 0, j)[0]).collect();
        let std = (xs.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
        assert!((std - 0.005).abs() < 0.0002, "noise std {std}");
        // Off means off, and never drops everything short of 1.
        let perfect = Imperfection::none();
        assert!(perfect.is_perfect());
        assert!(!(0..1000).any(|j| perfect.drops(1, 0, j)));
        assert_eq!(perfect.phantom_count(1), 0);
        assert_eq!(perfect.displacement(1, 0, 5), [0.0; 3]);
        let all = Imperfection {
            dropout: 1.0,
            ..perfect
        };
        assert!((0..1000).all(|j| all.drops(1, 0, j)));
    }

    #[test]
    fn phantoms_land_where_accepted() {
        let a = noisy();
        let p = a
            .phantom_place(2, 0, [0.0; 3], [1.0; 3], |p| p[2] > 0.5)
            .unwrap();
        assert!(p[2] > 0.5 && p.iter().all(|&x| (0.0..1.0).contains(&x)));
        assert_eq!(a.phantom_place(2, 0, [0.0; 3], [1.0; 3], |_| false), None);
    }

    #[test]
    fn the_delay_line_delivers_latency_moves_late() {
        let mut line = DelayLine::new(3);
        line.push(0, 'a');
        line.push(1, 'b');
        line.push(1, 'c');
        assert!(line.due(2).is_empty());
        assert_eq!(line.due(3), vec!['a']);
        assert_eq!(line.in_flight(), 2);
        assert_eq!(line.due(10), vec!['b', 'c']);
        let mut now = DelayLine::new(0);
        now.push(5, 'x');
        assert_eq!(now.due(5), vec!['x']);
    }
}
