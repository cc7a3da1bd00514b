//! The surface a noisy proximity sensor's map puts where the planner looks:
//! the mean of all the returns around a place, fitted with a plane.
//!
//! Keeping each return where noise put it makes the sensed surface stand
//! out by the noise's outliers (the box around a voxel's points holds the
//! worst of them), and more readings only add outliers. A return's
//! displacement is noise of mean zero, so the mean of the returns around
//! a piece of surface converges on it as readings accumulate: each voxel
//! keeps the count, sum and spread of every return that landed in it, over
//! all readings.
//!
//! For a voxel the estimate takes the returns of the voxel and its 26
//! neighbours (a window three voxels wide) and fits a plane: through their
//! mean, across their direction of least spread. On a flat face that
//! plane passes through a window centred on the surface, whose returns lie
//! either side of it alike; a window off the surface holds more of the
//! returns on the surface's side, and its mean lies between its centre and
//! the surface. So the distance `f` from a window's centre to its mean,
//! along the normal, is zero on the surface and changes sign across it:
//! the surface runs through the voxel where `f` there and at the
//! neighbour it points to straddle zero with the crossing within the
//! voxel. (Proximity sensing sees through obstacles, so rays from the arm,
//! which a depth camera's fusion weighs along, cross far faces and carve
//! near ones; the window needs no rays.) At a box's edge the window holds
//! two faces and the plane cuts the edge by a few millimetres.
//!
//! The told surface stands towards the arm by the standard error of the
//! window's mean (the noise over the square root of its count), which
//! falls as readings accumulate.

use parry3d::math::Vector;
use rustc_hash::FxHashMap as HashMap;

/// The standard error, in voxels, below which a window's mean is trusted:
/// its count is then at least `(noise / (this * voxel))^2`.
const TRUSTED_ERROR: f64 = 0.25;

/// Least count of a trusted window, whatever the noise.
const MIN_COUNT: f64 = 8.0;

/// How many standard errors of the mean the told surface stands towards
/// the arm from the estimate.
const CONFIDENCE: f64 = 1.0;

/// The cosine, between the normal and the way from the arm to a voxel,
/// below which the arm is taken to lie in the voxel's plane (60 degrees
/// and more off the normal): there a told normal keeps its side.
const EDGE_ON: f64 = 0.5;

/// The returns that landed in one voxel, over all readings.
#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    n: f64,
    s: [f64; 3],
    /// xx, xy, xz, yy, yz, zz.
    ss: [f64; 6],
}

impl Sums {
    fn add(&mut self, p: [f64; 3]) {
        self.n += 1.0;
        for (s, x) in self.s.iter_mut().zip(p) {
            *s += x;
        }
        self.ss[0] += p[0] * p[0];
        self.ss[1] += p[0] * p[1];
        self.ss[2] += p[0] * p[2];
        self.ss[3] += p[1] * p[1];
        self.ss[4] += p[1] * p[2];
        self.ss[5] += p[2] * p[2];
    }

    fn merge(&mut self, o: &Sums) {
        self.n += o.n;
        for k in 0..3 {
            self.s[k] += o.s[k];
        }
        for k in 0..6 {
            self.ss[k] += o.ss[k];
        }
    }
}

/// What the estimate puts in one voxel.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// Points of the surface in the voxel, half a voxel apart (where the
    /// voxel's eight sub-voxel centres fall on the surface's plane within
    /// it), moved towards the arm by the estimate's uncertainty.
    pub points: Vec<Vector>,
    /// Where the surface crosses the voxel, as told.
    pub at: Vector,
    /// The unit normal, pointing away from the arm into the obstacle.
    pub normal: Vector,
}

/// Where a voxel's window puts the surface.
#[derive(Debug, Clone, PartialEq)]
pub enum Crossing {
    /// Too few returns yet to tell.
    Untrusted,
    /// Through the voxel.
    Here(Surface),
    /// Beyond it, the first way into this neighbour.
    There([i32; 3]),
}

/// A plane fitted to a window's returns.
struct Fit {
    mean: [f64; 3],
    normal: [f64; 3],
    count: f64,
    /// The returns' variance across the plane.
    across: f64,
}

/// The returns of a noisy map, summed per voxel.
#[derive(Debug, Clone)]
pub struct Fusion {
    voxel: f64,
    noise_std: f64,
    trust: f64,
    index: HashMap<[i32; 3], usize>,
    sums: Vec<Sums>,
    /// The voxels whose window the current reading changed, in the order
    /// it first did.
    touched: Vec<[i32; 3]>,
    mark: HashMap<[i32; 3], u32>,
    reading: u32,
    /// The window's half width in voxels.
    reach: i32,
    /// The voxels the current reading's returns landed in (reused).
    landed: Vec<[i32; 3]>,
}

impl Fusion {
    /// An empty estimate for returns displaced with `noise_std` (metres).
    #[must_use]
    pub fn new(voxel: f64, noise_std: f64) -> Self {
        Self {
            voxel,
            noise_std,
            trust: (noise_std / (TRUSTED_ERROR * voxel)).powi(2).max(MIN_COUNT),
            index: HashMap::default(),
            sums: Vec::new(),
            touched: Vec::new(),
            mark: HashMap::default(),
            reading: 0,
            reach: 1,
            landed: Vec::new(),
        }
    }

    /// Takes in one reading's `returns`.
    pub fn add_reading(&mut self, returns: &[Vector]) {
        self.reading += 1;
        self.touched.clear();
        for &at in returns {
            let p = [f64::from(at.x), f64::from(at.y), f64::from(at.z)];
            let cell = [0, 1, 2].map(|k| (p[k] / self.voxel).floor() as i32);
            let next = self.sums.len();
            let i = *self.index.entry(cell).or_insert(next);
            if i == next {
                self.sums.push(Sums::default());
            }
            self.sums[i].add(p);
            self.landed.push(cell);
        }
        self.landed.sort_unstable();
        self.landed.dedup();
        // Every window these voxels are in changed.
        let r = self.reach;
        for &cell in &self.landed {
            for dx in -r..=r {
                for dy in -r..=r {
                    for dz in -r..=r {
                        let c = [cell[0] + dx, cell[1] + dy, cell[2] + dz];
                        let m = self.mark.entry(c).or_insert(0);
                        if *m != self.reading {
                            *m = self.reading;
                            self.touched.push(c);
                        }
                    }
                }
            }
        }
        self.landed.clear();
    }

    /// The voxels whose window the last reading changed.
    pub fn touched(&self) -> &[[i32; 3]] {
        &self.touched
    }

    fn window(&self, cell: [i32; 3]) -> Sums {
        let mut w = Sums::default();
        let r = self.reach;
        for dx in -r..=r {
            for dy in -r..=r {
                for dz in -r..=r {
                    let c = [cell[0] + dx, cell[1] + dy, cell[2] + dz];
                    if let Some(&i) = self.index.get(&c) {
                        w.merge(&self.sums[i]);
                    }
                }
            }
        }
        w
    }

    fn fit(&self, cell: [i32; 3]) -> Option<Fit> {
        let w = self.window(cell);
        if w.n < 3.0 {
            return None;
        }
        let n = w.n;
        let m = w.s.map(|v| v / n);
        let c = |a: usize, b: usize, k: usize| w.ss[k] / n - m[a] * m[b];
        let cov = nalgebra::Matrix3::new(
            c(0, 0, 0),
            c(0, 1, 1),
            c(0, 2, 2),
            c(0, 1, 1),
            c(1, 1, 3),
            c(1, 2, 4),
            c(0, 2, 2),
            c(1, 2, 4),
            c(2, 2, 5),
        );
        let eig = cov.symmetric_eigen();
        let k = eig.eigenvalues.imin();
        let v = eig.eigenvectors.column(k);
        Some(Fit {
            mean: m,
            normal: [v[0], v[1], v[2]],
            count: n,
            across: eig.eigenvalues[k],
        })
    }

    fn centre(&self, cell: [i32; 3]) -> [f64; 3] {
        cell.map(|k| (f64::from(k) + 0.5) * self.voxel)
    }

    /// The signed distance from `cell`'s centre to its window's mean along
    /// `normal`.
    fn offset(&self, cell: [i32; 3], normal: [f64; 3]) -> Option<f64> {
        let w = self.window(cell);
        if w.n < 3.0 {
            return None;
        }
        let c = self.centre(cell);
        Some((0..3).map(|k| (w.s[k] / w.n - c[k]) * normal[k]).sum())
    }

    /// Where the estimate puts the surface, seen from `cell`. The normal
    /// points into the obstacle, away from `arm` (the nearest point of the
    /// arm now), except where the arm lies nearly in the plane: there it
    /// points the way `told` (the normal the voxel told before) does. The
    /// nearest point of an arm passing over a box lies just beyond the
    /// plane of a side face as often as just before it, and a normal
    /// flipped by that would move the told surface by twice its lift at
    /// every reading; an arm clearly on one side decides, so the surface
    /// stands proud towards the arm wherever the arm can meet it.
    pub fn crossing(&self, cell: [i32; 3], arm: Vector, told: Option<Vector>) -> Crossing {
        let Some(fit) = self.fit(cell).filter(|f| f.count >= self.trust) else {
            return Crossing::Untrusted;
        };
        let v = self.voxel;
        let c = self.centre(cell);
        let mut nrm = fit.normal;
        // Into the obstacle, away from the arm.
        let to_c = [0, 1, 2].map(|k| c[k] - f64::from(arm[k]));
        let reach = to_c.iter().map(|x| x * x).sum::<f64>().sqrt();
        let ahead: f64 = (0..3).map(|k| to_c[k] * nrm[k]).sum();
        let inward = match told {
            Some(t) if ahead.abs() < EDGE_ON * reach => {
                (0..3).map(|k| f64::from(t[k]) * nrm[k]).sum()
            }
            _ => ahead,
        };
        if inward < 0.0 {
            nrm = nrm.map(|x| -x);
        }
        let f0 = (0..3).map(|k| (fit.mean[k] - c[k]) * nrm[k]).sum::<f64>();
        if f0 == 0.0 {
            return Crossing::Here(self.told(c, nrm, 0.0, &fit));
        }
        // The neighbour along the axis nearest the normal, on the side the
        // mean lies.
        let axis = (0..3)
            .max_by(|&a, &b| nrm[a].abs().total_cmp(&nrm[b].abs()))
            .unwrap_or(2);
        let step = if (f0 >= 0.0) == (nrm[axis] >= 0.0) {
            1
        } else {
            -1
        };
        let mut next = cell;
        next[axis] += step;
        // The crossing along the axis, as a fraction of the way to `next`.
        let t = match self.offset(next, nrm) {
            Some(f1) if f1.signum() != f0.signum() => f0 / (f0 - f1),
            _ => return Crossing::There(next),
        };
        if t > 0.5 {
            return Crossing::There(next);
        }
        // From the centre to the crossing, measured along the normal.
        let along = t * v * nrm[axis].abs() * f64::from(step).signum() * nrm[axis].signum();
        Crossing::Here(self.told(c, nrm, along, &fit))
    }

    /// The returns' variance across a flat face's plane in a window
    /// centred on it: the noise's, cut at the window's half width.
    fn flat_variance(&self) -> f64 {
        let sigma = self.noise_std;
        let a = (f64::from(self.reach) + 0.5) * self.voxel / sigma;
        let phi = (-0.5 * a * a).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let inside = erf(a / std::f64::consts::SQRT_2);
        sigma * sigma * (1.0 - 2.0 * a * phi / inside)
    }

    fn told(&self, c: [f64; 3], nrm: [f64; 3], along: f64, fit: &Fit) -> Surface {
        let v = self.voxel;
        // The mean's standard error, and, where the window's returns lie
        // thicker across the plane than the noise alone makes them (a
        // box's edge or corner, which the plane cuts), that excess.
        let bent = (fit.across - self.flat_variance()).max(0.0).sqrt();
        let lift = CONFIDENCE * self.noise_std / fit.count.sqrt() + bent;
        let on = [0, 1, 2].map(|k| c[k] + nrm[k] * along);
        let q = 0.25 * v;
        let mut points: Vec<Vector> = Vec::with_capacity(8);
        for sx in [-q, q] {
            for sy in [-q, q] {
                for sz in [-q, q] {
                    let s = [c[0] + sx, c[1] + sy, c[2] + sz];
                    let d: f64 = (0..3).map(|k| (on[k] - s[k]) * nrm[k]).sum();
                    let p = [0, 1, 2].map(|k| s[k] + nrm[k] * d);
                    let inside = (0..3).all(|k| (p[k] - c[k]).abs() <= 0.5 * v + 1e-7);
                    let pv = Vector::new(
                        (p[0] - nrm[0] * lift) as f32,
                        (p[1] - nrm[1] * lift) as f32,
                        (p[2] - nrm[2] * lift) as f32,
                    );
                    if inside && !points.iter().any(|k| k.distance(pv) < 1e-4) {
                        points.push(pv);
                    }
                }
            }
        }
        let at = Vector::new(
            (on[0] - nrm[0] * lift) as f32,
            (on[1] - nrm[1] * lift) as f32,
            (on[2] - nrm[2] * lift) as f32,
        );
        if points.is_empty() {
            points.push(at);
        }
        Surface {
            points,
            at,
            normal: Vector::new(nrm[0] as f32, nrm[1] as f32, nrm[2] as f32),
        }
    }
}

/// The error function (Abramowitz and Stegun 7.1.26, within 1.5e-7).
fn erf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let y = 1.0 - poly * (-x * x).exp();
    if x >= 0.0 { y } else { -y }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// Returns of a level face at `z = 0.05`, each sample of a 6 x 6 cm
    /// patch displaced by `sigma` on every axis.
    fn face_returns(rng: &mut Rng, sigma: f32) -> Vec<Vector> {
        let mut out = Vec::new();
        for i in 0..12 {
            for j in 0..12 {
                let p = Vector::new(0.003 + 0.005 * i as f32, 0.003 + 0.005 * j as f32, 0.05);
                let d = Vector::new(
                    rng.normal() as f32 * sigma,
                    rng.normal() as f32 * sigma,
                    rng.normal() as f32 * sigma,
                );
                out.push(p + d);
            }
        }
        out
    }

    const ABOVE: Vector = Vector::new(0.03, 0.03, 0.2);

    /// How far the told surface of the middle of the face stands above it
    /// (positive: towards the arm), worst over the middle voxels that
    /// tell one; and how many of them do.
    fn proud(f: &Fusion) -> (f32, usize) {
        let mut worst = f32::NEG_INFINITY;
        let mut told = 0;
        for x in 2..4 {
            for y in 2..4 {
                for z in 0..10 {
                    if let Crossing::Here(s) = f.crossing([x, y, z], ABOVE, None) {
                        told += 1;
                        for p in &s.points {
                            worst = worst.max(p.z - 0.05);
                        }
                    }
                }
            }
        }
        (worst, told)
    }

    #[test]
    fn the_surface_converges_on_the_true_one_as_readings_accumulate() {
        for sigma in [0.005, 0.01, 0.02] {
            let mut rng = Rng::new(7);
            let mut fusion = Fusion::new(0.01, f64::from(sigma));
            fusion.add_reading(&face_returns(&mut rng, sigma));
            let (early, _) = proud(&fusion);
            for _ in 0..40 {
                fusion.add_reading(&face_returns(&mut rng, sigma));
            }
            let (late, told) = proud(&fusion);
            // One voxel per column tells the surface (two where it runs
            // along the voxels' boundary, as here).
            assert!((4..=8).contains(&told), "sigma {sigma}: {told}");
            // The worst raw return of a reading stands about 2.5 sigma
            // proud; the fused surface ends within a fifth of one, or
            // half of one where the noise is twice the voxel and the
            // window, three voxels wide, cuts its returns short along
            // the face as across it.
            let bound = if sigma > 0.015 { 0.5 } else { 0.2 };
            assert!(
                late < bound * sigma && late > -0.1 * sigma,
                "sigma {sigma}: late {late}"
            );
            assert!(
                late <= early || early == f32::NEG_INFINITY,
                "sigma {sigma}: early {early} late {late}"
            );
        }
    }

    /// The normal a voxel of the face tells with the arm at `arm`, given
    /// the one it told before.
    fn normal_z(f: &Fusion, arm: Vector, told: Option<Vector>) -> f32 {
        for z in 0..10 {
            if let Crossing::Here(s) = f.crossing([3, 3, z], arm, told) {
                return s.normal.z;
            }
        }
        panic!("no voxel of the column tells the face");
    }

    #[test]
    fn a_told_side_holds_while_the_arm_passes_edge_on_and_yields_to_an_arm_beyond() {
        let mut rng = Rng::new(11);
        let mut fusion = Fusion::new(0.01, 0.003);
        for _ in 0..20 {
            fusion.add_reading(&face_returns(&mut rng, 0.003));
        }
        let down = Vector::new(0.0, 0.0, -1.0);
        assert!(normal_z(&fusion, ABOVE, None) < -0.99);
        // Level with the face, a little below its plane and far to the
        // side: the arm alone would turn the normal up, which moves the
        // told surface by twice its lift.
        let edge_on = Vector::new(0.4, 0.03, 0.03);
        assert!(normal_z(&fusion, edge_on, None) > 0.99);
        assert!(normal_z(&fusion, edge_on, Some(down)) < -0.99);
        // Clearly below the face, the arm decides.
        let below = Vector::new(0.03, 0.03, -0.1);
        assert!(normal_z(&fusion, below, Some(down)) > 0.99);
    }
}
