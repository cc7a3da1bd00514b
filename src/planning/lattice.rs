//! The joint lattice: a grid over (yaw, shoulder, elbow) inside the joint
//! limits, with 26 neighbours per state.
//!
//! States are dense integers so that searches keep their bookkeeping in
//! flat arrays: no hashing on the hot path.

use crate::kinematics::{Arm, Joints};
use nalgebra::Point3;

/// A lattice state: a dense index into the grid.
pub type StateId = u32;

/// Weight of the joint-space term of an edge's cost, metres per radian.
/// It makes every edge cost more than zero (a pure yaw step near the base
/// axis barely moves the gripper), which A*'s optimality proof needs, and it
/// breaks ties between Cartesian-equal paths towards less joint motion.
pub const JOINT_COST_WEIGHT: f64 = 0.01;

/// A state as the edges out of it see it (see [`Lattice::origin`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Origin {
    /// The state.
    pub id: StateId,
    coords: [usize; 3],
    gripper: Point3<f64>,
}

/// A state as the cost bound sees it: joint offsets from the grid's
/// origin, the gripper point, and the gripper's planar position relative
/// to the shoulder (`r` signed: which side of the base axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    q: [f64; 3],
    gripper: Point3<f64>,
    r: f64,
    h: f64,
}

/// The grid and the arm it moves.
#[derive(Debug, Clone)]
pub struct Lattice {
    arm: Arm,
    min: [f64; 3],
    step: [f64; 3],
    dims: [usize; 3],
    /// `(cos, sin)` of the absolute yaw (base yaw + joint yaw) per yaw index.
    yaw_trig: Vec<(f64, f64)>,
    /// Planar `(r, h)` of the gripper relative to the shoulder, per
    /// `(shoulder, elbow)` index pair: forward kinematics becomes a lookup.
    planar: Vec<(f64, f64)>,
    shoulder: Point3<f64>,
    /// The joint-space term of an edge's cost, per direction.
    joint_term: [f64; 26],
    /// `cos(yaw step / 2)`: an edge whose ends reach to opposite sides of
    /// the base axis is at least this share of the through-axis distance.
    axis_crossing: f64,
}

impl Lattice {
    /// The lattice of `arm` with joint steps `step` (radians): each joint
    /// takes the values `min + k * step` up to its upper limit.
    #[must_use]
    pub fn new(arm: &Arm, step: [f64; 3]) -> Self {
        let min = arm.limits.min;
        let dims: [usize; 3] = std::array::from_fn(|i| {
            let span = arm.limits.max[i] - min[i];
            // The tolerance keeps a limit that is a whole number of steps
            // away from being lost to rounding.
            (span / step[i] + 1e-9).floor() as usize + 1
        });
        let yaw_trig = (0..dims[0])
            .map(|k| {
                let a = arm.base_yaw + min[0] + k as f64 * step[0];
                (a.cos(), a.sin())
            })
            .collect();
        let mut planar = Vec::with_capacity(dims[1] * dims[2]);
        for j in 0..dims[2] {
            for i in 0..dims[1] {
                let b = min[1] + i as f64 * step[1];
                let g = min[2] + j as f64 * step[2];
                planar.push((
                    arm.upper_arm * b.cos() + arm.forearm * (b + g).cos(),
                    arm.upper_arm * b.sin() + arm.forearm * (b + g).sin(),
                ));
            }
        }
        let joint_term = std::array::from_fn(|dir| {
            let k = if dir >= 13 { dir + 1 } else { dir } as i64;
            let d = [k % 3 - 1, (k / 3) % 3 - 1, k / 9 - 1];
            let sq: f64 = (0..3).map(|i| (d[i] as f64 * step[i]).powi(2)).sum();
            JOINT_COST_WEIGHT * sq.sqrt()
        });
        Self {
            arm: arm.clone(),
            min,
            step,
            dims,
            yaw_trig,
            planar,
            shoulder: arm.shoulder(),
            joint_term,
            axis_crossing: (0.5 * step[0]).cos(),
        }
    }

    /// The arm this lattice moves.
    pub fn arm(&self) -> &Arm {
        &self.arm
    }

    /// Grid points per joint.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Joint steps, radians.
    pub fn step(&self) -> [f64; 3] {
        self.step
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Whether the lattice has no states (never, for a validated scene).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Grid coordinates of a state.
    pub fn coords(&self, s: StateId) -> [usize; 3] {
        // In 32 bits (state ids are): the divisions are the cost of every
        // edge lookup, and narrower ones are faster.
        let (d0, d1) = (self.dims[0] as u32, self.dims[1] as u32);
        let (row, x) = (s / d0, s % d0);
        [x as usize, (row % d1) as usize, (row / d1) as usize]
    }

    /// The state at grid coordinates `c` (which must be within the grid).
    pub fn id(&self, c: [usize; 3]) -> StateId {
        (c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])) as StateId
    }

    /// The joint angles of a state.
    pub fn joints(&self, s: StateId) -> Joints {
        let c = self.coords(s);
        Joints::from_array(std::array::from_fn(|i| {
            self.min[i] + c[i] as f64 * self.step[i]
        }))
    }

    /// The state nearest to `q` (per joint), or `None` when `q` is outside
    /// the joint limits.
    pub fn nearest(&self, q: Joints) -> Option<StateId> {
        if !self.arm.limits.contains(q) {
            return None;
        }
        let q = q.to_array();
        let c = std::array::from_fn(|i| {
            let k = ((q[i] - self.min[i]) / self.step[i]).round().max(0.0) as usize;
            k.min(self.dims[i] - 1)
        });
        Some(self.id(c))
    }

    /// The gripper point of a state, table frame.
    pub fn gripper(&self, s: StateId) -> Point3<f64> {
        self.gripper_at(self.coords(s))
    }

    fn gripper_at(&self, c: [usize; 3]) -> Point3<f64> {
        let (cos, sin) = self.yaw_trig[c[0]];
        let (r, h) = self.planar[c[1] + self.dims[1] * c[2]];
        let sh = &self.shoulder;
        Point3::new(sh.x + r * cos, sh.y + r * sin, sh.z + h)
    }

    /// The up to 26 neighbours of `s`: every state one step away in one,
    /// two or three joints. Written into `out` (cleared first) so a search
    /// reuses one buffer.
    pub fn neighbors(&self, s: StateId, out: &mut Vec<StateId>) {
        out.clear();
        let c = self.coords(s);
        for dz in -1i64..=1 {
            let z = c[2] as i64 + dz;
            if z < 0 || z >= self.dims[2] as i64 {
                continue;
            }
            for dy in -1i64..=1 {
                let y = c[1] as i64 + dy;
                if y < 0 || y >= self.dims[1] as i64 {
                    continue;
                }
                for dx in -1i64..=1 {
                    let x = c[0] as i64 + dx;
                    if x < 0 || x >= self.dims[0] as i64 || (dx == 0 && dy == 0 && dz == 0) {
                        continue;
                    }
                    out.push(self.id([x as usize, y as usize, z as usize]));
                }
            }
        }
    }

    /// The index (0..26) of the move from `a` to its neighbour `b`; the
    /// move back has index `25 - direction(a, b)`.
    pub fn direction(&self, a: StateId, b: StateId) -> usize {
        direction_of(self.coords(a), self.coords(b))
    }

    /// The direction of the edge `a -> b` and its free-space cost (see
    /// [`Lattice::edge_cost`]), with the grid arithmetic done once.
    pub fn edge(&self, a: StateId, b: StateId) -> (usize, f64) {
        self.edge_from(&self.origin(a), b)
    }

    /// What the edges out of `s` share, looked up once: a search asks for
    /// the edges of one state to each of its neighbours in turn.
    pub(crate) fn origin(&self, s: StateId) -> Origin {
        let coords = self.coords(s);
        Origin {
            id: s,
            coords,
            gripper: self.gripper_at(coords),
        }
    }

    /// [`Lattice::edge`] from an origin.
    pub(crate) fn edge_from(&self, a: &Origin, b: StateId) -> (usize, f64) {
        let cb = self.coords(b);
        let dir = direction_of(a.coords, cb);
        let cost = (a.gripper - self.gripper_at(cb)).norm() + self.joint_term[dir];
        (dir, cost)
    }

    /// The neighbour of `s` in direction `dir`, if it is within the grid.
    pub fn neighbor_in(&self, s: StateId, dir: usize) -> Option<StateId> {
        let k = if dir >= 13 { dir + 1 } else { dir } as i64;
        let d = [k % 3 - 1, (k / 3) % 3 - 1, k / 9 - 1];
        let c = self.coords(s);
        let mut out = [0usize; 3];
        for i in 0..3 {
            let v = c[i] as i64 + d[i];
            if v < 0 || v >= self.dims[i] as i64 {
                return None;
            }
            out[i] = v as usize;
        }
        Some(self.id(out))
    }

    /// A lower bound on the cost of any path between `a` and `b`, which
    /// makes an admissible and consistent heuristic obeying the triangle
    /// inequality (D* Lite's `k_m` relies on that).
    ///
    /// Its gripper part is the straight-line distance, raised when the two
    /// states reach to opposite sides of the base axis: a path between them
    /// must cross the axis, and so cover at least the through-axis distance
    /// (scaled by `cos(yaw step / 2)`, which every lattice edge that crosses
    /// the axis provably exceeds). Its joint part is [`JOINT_COST_WEIGHT`]
    /// times the straight-line joint distance, a bound on the sum of the
    /// edges' joint terms.
    ///
    /// Both parts matter for a goal made of several inverse kinematics
    /// branches: they put the gripper at the same point, so the
    /// straight-line distance alone cannot tell them apart and a search
    /// from the goal set would spread along every branch.
    pub fn cost_lower_bound(&self, a: StateId, b: StateId) -> f64 {
        self.bound(&self.probe(a), &self.probe(b))
    }

    /// What [`Lattice::bound`] needs of a state, looked up once: a search
    /// compares one state with several goals.
    pub fn probe(&self, s: StateId) -> Probe {
        let c = self.coords(s);
        let (r, h) = self.planar[c[1] + self.dims[1] * c[2]];
        Probe {
            q: std::array::from_fn(|i| c[i] as f64 * self.step[i]),
            gripper: self.gripper_at(c),
            r,
            h,
        }
    }

    /// [`Lattice::cost_lower_bound`] between two probed states.
    pub fn bound(&self, a: &Probe, b: &Probe) -> f64 {
        let joint = (0..3)
            .map(|i| (a.q[i] - b.q[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let mut gripper = (a.gripper - b.gripper).norm();
        if (a.r > 0.0) != (b.r > 0.0) {
            // Not `hypot`: its care for overflow costs more than the rest.
            let (dr, dh) = (a.r.abs() + b.r.abs(), a.h - b.h);
            let through = (dr * dr + dh * dh).sqrt();
            gripper = gripper.max(self.axis_crossing * through);
        }
        gripper + JOINT_COST_WEIGHT * joint
    }

    /// The cost of the edge between neighbours `a` and `b`: the gripper's
    /// straight-line distance plus [`JOINT_COST_WEIGHT`] times the joint
    /// distance. Symmetric, and at least `JOINT_COST_WEIGHT * min(step)`.
    pub fn edge_cost(&self, a: StateId, b: StateId) -> f64 {
        self.edge(a, b).1
    }
}

/// The index (0..26) of the move between neighbouring grid coordinates.
fn direction_of(ca: [usize; 3], cb: [usize; 3]) -> usize {
    let d = |i: usize| (cb[i] as i64 - ca[i] as i64 + 1) as usize;
    let k = d(0) + 3 * d(1) + 9 * d(2);
    // 13 is the state itself.
    if k > 13 { k - 1 } else { k }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::JointLimits;

    fn lattice() -> Lattice {
        let arm = Arm {
            base: Point3::new(0.19, 0.5, 0.0),
            base_yaw: -std::f64::consts::FRAC_PI_2,
            column: 0.25,
            upper_arm: 0.35,
            forearm: 0.35,
            link_radius: 0.02,
            limits: JointLimits {
                min: [-1.0, -0.5, -2.0],
                max: [1.0, 2.5, 2.0],
            },
        };
        Lattice::new(
            &arm,
            [2f64.to_radians(), 2f64.to_radians(), 3.4f64.to_radians()],
        )
    }

    #[test]
    fn ids_and_coordinates_round_trip() {
        let l = lattice();
        for s in [0, 1, 77, l.len() as StateId - 1] {
            assert_eq!(l.id(l.coords(s)), s);
            assert_eq!(l.nearest(l.joints(s)), Some(s));
        }
    }

    #[test]
    fn gripper_lookup_matches_forward_kinematics() {
        let l = lattice();
        for s in (0..l.len() as StateId).step_by(997) {
            let fk = l.arm().forward(l.joints(s));
            assert!((fk - l.gripper(s)).norm() < 1e-12);
        }
    }

    #[test]
    fn interior_states_have_26_neighbours_and_corners_7() {
        let l = lattice();
        let mut out = Vec::new();
        l.neighbors(l.id([5, 5, 5]), &mut out);
        assert_eq!(out.len(), 26);
        out.sort();
        out.dedup();
        assert_eq!(out.len(), 26);
        l.neighbors(0, &mut out);
        assert_eq!(out.len(), 7);
    }

    #[test]
    fn directions_are_consistent_with_neighbours() {
        let l = lattice();
        let mut out = Vec::new();
        let s = l.id([5, 5, 5]);
        l.neighbors(s, &mut out);
        for &n in &out {
            let d = l.direction(s, n);
            assert!(d < 26);
            assert_eq!(l.neighbor_in(s, d), Some(n));
            assert_eq!(l.direction(n, s), 25 - d);
        }
        assert_eq!(l.neighbor_in(0, 0), None);
    }

    #[test]
    fn edges_cost_more_than_a_positive_delta() {
        let l = lattice();
        let delta = JOINT_COST_WEIGHT * l.step().iter().cloned().fold(f64::INFINITY, f64::min);
        let mut out = Vec::new();
        for s in (0..l.len() as StateId).step_by(1009) {
            l.neighbors(s, &mut out);
            for &n in &out {
                let c = l.edge_cost(s, n);
                assert!(c >= delta * 0.999);
                assert!((c - l.edge_cost(n, s)).abs() < 1e-15);
                // The heuristic's consistency rests on this.
                assert!(c >= (l.gripper(s) - l.gripper(n)).norm());
                let (ca, cn) = (l.coords(s), l.coords(n));
                let joint: f64 = (0..3)
                    .map(|i| ((ca[i] as f64 - cn[i] as f64) * l.step()[i]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                let want = (l.gripper(s) - l.gripper(n)).norm() + JOINT_COST_WEIGHT * joint;
                assert!((c - want).abs() < 1e-12, "the per-direction table");
            }
        }
    }

    /// Whether the gripper of `s` reaches to the positive side of the axis.
    fn front(l: &Lattice, s: StateId) -> bool {
        let c = l.coords(s);
        l.planar[c[1] + l.dims[1] * c[2]].0 > 0.0
    }

    #[test]
    fn the_lower_bound_is_consistent_also_across_the_base_axis() {
        let l = lattice();
        let mut rng = crate::rng::Rng::new(7);
        let mut pick = || (rng.next_u64() % l.len() as u64) as StateId;
        let targets: Vec<StateId> = (0..40).map(|_| pick()).collect();
        assert!(targets.iter().any(|&t| front(&l, t)) && targets.iter().any(|&t| !front(&l, t)));
        let (mut out, mut crossing, mut raised) = (Vec::new(), 0, 0);
        for s in (0..l.len() as StateId).step_by(211) {
            l.neighbors(s, &mut out);
            for &n in &out {
                let c = l.edge_cost(s, n);
                crossing += usize::from(front(&l, s) != front(&l, n));
                for &t in &targets {
                    let (hs, hn) = (l.cost_lower_bound(s, t), l.cost_lower_bound(n, t));
                    assert!(hs <= c + hn + 1e-12, "consistent: {hs} > {c} + {hn}");
                    let plain = (l.gripper(s) - l.gripper(t)).norm();
                    raised += usize::from(hs > plain + 0.05);
                }
            }
        }
        assert!(crossing > 0, "some sampled edges cross the axis");
        // The tight case: every edge against its own bound, over the
        // whole lattice (an edge that crosses the axis with a yaw step
        // is shorter than the through-axis distance).
        let mut yawing = 0;
        for s in 0..l.len() as StateId {
            l.neighbors(s, &mut out);
            for &n in &out {
                let (c, h) = (l.edge_cost(s, n), l.cost_lower_bound(s, n));
                assert!(h <= c + 1e-12, "edge {s}->{n}: bound {h} > cost {c}");
                yawing +=
                    usize::from(front(&l, s) != front(&l, n) && l.coords(s)[0] != l.coords(n)[0]);
            }
        }
        assert!(yawing > 0);
        assert!(raised > 0, "the through-axis part raises some bounds");
        for _ in 0..2000 {
            let (a, b, c) = (pick(), pick(), pick());
            assert_eq!(l.cost_lower_bound(a, a), 0.0);
            assert!((l.cost_lower_bound(a, b) - l.cost_lower_bound(b, a)).abs() < 1e-12);
            let direct = l.cost_lower_bound(a, c);
            assert!(direct <= l.cost_lower_bound(a, b) + l.cost_lower_bound(b, c) + 1e-12);
        }
    }
}
