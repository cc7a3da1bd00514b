//! Arm geometry, forward and inverse kinematics.
//!
//! The arm has three revolute joints: base yaw `alpha` about the vertical
//! axis, then shoulder pitch `beta` and elbow pitch `gamma` about horizontal
//! axes. Links: the column `a` (base to shoulder axis), the upper arm `b` and
//! the forearm `c` (elbow to the gripper point).
//!
//! Conventions (all angles in radians):
//! - `alpha = 0` points the arm along the base frame's +x; positive is
//!   counter-clockwise seen from above.
//! - `beta` is the elevation of the upper arm above the horizontal plane.
//! - `gamma` is the elbow angle relative to the upper arm: 0 is a straight arm,
//!   positive bends the forearm upwards.
//!
//! So in the vertical plane of the arm, with `r` the signed horizontal
//! distance from the base axis and `h` the height above the base:
//! `r = b cos(beta) + c cos(beta + gamma)`,
//! `h = a + b sin(beta) + c sin(beta + gamma)`.

use crate::scene::ArmSpec;
use nalgebra::{Point3, Rotation3, Vector3};
use std::f64::consts::{PI, TAU};

/// A joint configuration: base yaw, shoulder pitch and elbow pitch, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joints {
    /// Base yaw `alpha`.
    pub yaw: f64,
    /// Shoulder pitch `beta`: elevation of the upper arm.
    pub shoulder: f64,
    /// Elbow pitch `gamma`: forearm angle relative to the upper arm.
    pub elbow: f64,
}

impl Joints {
    /// Joints from radians.
    #[must_use]
    pub const fn new(yaw: f64, shoulder: f64, elbow: f64) -> Self {
        Self {
            yaw,
            shoulder,
            elbow,
        }
    }

    /// Joints from degrees.
    pub fn from_degrees(deg: [f64; 3]) -> Self {
        Self::from_array(deg.map(f64::to_radians))
    }

    /// Joints from `[yaw, shoulder, elbow]` in radians.
    #[must_use]
    pub const fn from_array(q: [f64; 3]) -> Self {
        Self::new(q[0], q[1], q[2])
    }

    /// `[yaw, shoulder, elbow]` in radians.
    pub const fn to_array(self) -> [f64; 3] {
        [self.yaw, self.shoulder, self.elbow]
    }

    /// `[yaw, shoulder, elbow]` in degrees.
    pub fn to_degrees(self) -> [f64; 3] {
        self.to_array().map(f64::to_degrees)
    }

    /// The sum of the squared joint values (radians squared).
    pub fn norm_squared(self) -> f64 {
        self.dot(self)
    }

    /// The Euclidean norm in joint space, radians.
    pub fn norm(self) -> f64 {
        self.norm_squared().sqrt()
    }

    /// The dot product in joint space.
    pub fn dot(self, other: Joints) -> f64 {
        self.yaw * other.yaw + self.shoulder * other.shoulder + self.elbow * other.elbow
    }

    /// The straight-line distance in joint space to `other`, radians.
    pub fn distance(self, other: Joints) -> f64 {
        (other - self).norm()
    }

    /// The configuration a share `t` of the way from `self` to `other`
    /// along the straight joint-space line (`self + t (other - self)`).
    pub fn lerp(self, other: Joints, t: f64) -> Joints {
        self + (other - self) * t
    }

    /// Halfway to `other`, as `(self + other) / 2`: exact where the two
    /// are equal, and symmetric.
    pub fn midpoint(self, other: Joints) -> Joints {
        (self + other) * 0.5
    }
}

impl std::ops::Add for Joints {
    type Output = Joints;
    fn add(self, o: Joints) -> Joints {
        Joints::new(
            self.yaw + o.yaw,
            self.shoulder + o.shoulder,
            self.elbow + o.elbow,
        )
    }
}

impl std::ops::Sub for Joints {
    type Output = Joints;
    fn sub(self, o: Joints) -> Joints {
        Joints::new(
            self.yaw - o.yaw,
            self.shoulder - o.shoulder,
            self.elbow - o.elbow,
        )
    }
}

impl std::ops::Div<f64> for Joints {
    type Output = Joints;
    fn div(self, k: f64) -> Joints {
        Joints::new(self.yaw / k, self.shoulder / k, self.elbow / k)
    }
}

impl std::ops::Mul<f64> for Joints {
    type Output = Joints;
    fn mul(self, k: f64) -> Joints {
        Joints::new(self.yaw * k, self.shoulder * k, self.elbow * k)
    }
}

/// Inclusive lower and upper bounds per joint, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower bounds, `[yaw, shoulder, elbow]`.
    pub min: [f64; 3],
    /// Upper bounds, `[yaw, shoulder, elbow]`.
    pub max: [f64; 3],
}

impl JointLimits {
    /// Whether every joint of `q` is within its bounds.
    pub fn contains(&self, q: Joints) -> bool {
        q.to_array()
            .iter()
            .enumerate()
            .all(|(i, &v)| v >= self.min[i] && v <= self.max[i])
    }
}

/// The geometry of the arm, placed in the table frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    /// Foot of the base column, table frame, metres.
    pub base: Point3<f64>,
    /// Rotation of the base frame about z: where `alpha = 0` points.
    pub base_yaw: f64,
    /// `a`: height of the shoulder axis above the base.
    pub column: f64,
    /// `b`: shoulder axis to elbow axis.
    pub upper_arm: f64,
    /// `c`: elbow axis to the gripper point.
    pub forearm: f64,
    /// Radius of the links' capsules, for collision checks.
    pub link_radius: f64,
    /// Joint limits.
    pub limits: JointLimits,
}

/// How many configurations reach a target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum IkKind {
    /// The target is outside the workspace (or every solution violates a limit).
    None,
    /// Finitely many: 4 in general, 2 on the workspace boundary (fewer when
    /// joint limits exclude some, more when a limit range exceeds a full turn).
    Finite,
    /// Infinitely many: the target is on a singular axis (the base axis: yaw
    /// is free). The returned solutions are representatives.
    Infinite,
}

/// The result of inverse kinematics.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolutions {
    /// The classification of the solution set.
    pub kind: IkKind,
    /// The solutions within the joint limits; for [`IkKind::Infinite`], one
    /// representative per branch with the free joint at a fixed value.
    pub solutions: Vec<Joints>,
}

/// Joint values closer than this (radians, modulo a whole turn) are the same
/// physical pose in [`IkSolutions::distinct_poses`].
const SAME_POSE_TOL: f64 = 1e-9;

impl IkSolutions {
    /// The solutions with each physical pose once. Joint values that differ
    /// by whole turns put every link in the same place (yaw -180 and +180
    /// degrees with the default limits), and only the first of them is
    /// kept. The full list stays in `solutions`: every representation is a
    /// separate lattice state, and each is a valid goal for the planner.
    pub fn distinct_poses(&self) -> IkSolutions {
        let mut solutions: Vec<Joints> = Vec::with_capacity(self.solutions.len());
        for &q in &self.solutions {
            let same = |o: &Joints| {
                o.to_array().iter().zip(q.to_array()).all(|(&a, b)| {
                    let d = (a - b).rem_euclid(TAU);
                    d.min(TAU - d) < SAME_POSE_TOL
                })
            };
            if !solutions.iter().any(same) {
                solutions.push(q);
            }
        }
        IkSolutions {
            kind: self.kind,
            solutions,
        }
    }
}

/// Relative tolerance of the boundary test on the elbow's cosine: inside it
/// the two elbow branches coincide (a straight or fully folded arm). Picking
/// the boundary solution there moves the gripper by about `1e-13` m.
const BOUNDARY_TOL: f64 = 1e-12;
/// Beyond this the target is out of reach rather than on the boundary.
const REACH_TOL: f64 = 1e-9;

impl Arm {
    /// The arm a scene describes (degrees become radians).
    #[must_use]
    pub fn from_spec(spec: &ArmSpec) -> Self {
        let limits = |r: [f64; 2]| [r[0].to_radians(), r[1].to_radians()];
        let (y, s, e) = (
            limits(spec.yaw_limits_deg),
            limits(spec.shoulder_limits_deg),
            limits(spec.elbow_limits_deg),
        );
        Arm {
            base: Point3::from(spec.base),
            base_yaw: spec.base_yaw_deg.to_radians(),
            column: spec.column,
            upper_arm: spec.upper_arm,
            forearm: spec.forearm,
            link_radius: spec.link_radius,
            limits: JointLimits {
                min: [y[0], s[0], e[0]],
                max: [y[1], s[1], e[1]],
            },
        }
    }

    /// Maximum distance from the shoulder the gripper can reach.
    pub fn reach(&self) -> f64 {
        self.upper_arm + self.forearm
    }

    /// The shoulder axis point, table frame.
    pub fn shoulder(&self) -> Point3<f64> {
        self.base + Vector3::z() * self.column
    }

    fn base_rotation(&self, yaw: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::z_axis(), self.base_yaw + yaw)
    }

    /// Elbow axis point, table frame.
    pub fn elbow(&self, q: Joints) -> Point3<f64> {
        let (s, c) = q.shoulder.sin_cos();
        let planar = Vector3::new(self.upper_arm * c, 0.0, self.upper_arm * s);
        self.shoulder() + self.base_rotation(q.yaw) * planar
    }

    /// Forward kinematics: the gripper point for joints `q`, table frame.
    pub fn forward(&self, q: Joints) -> Point3<f64> {
        let (s1, c1) = q.shoulder.sin_cos();
        let (s2, c2) = (q.shoulder + q.elbow).sin_cos();
        let r = self.upper_arm * c1 + self.forearm * c2;
        let h = self.upper_arm * s1 + self.forearm * s2;
        self.shoulder() + self.base_rotation(q.yaw) * Vector3::new(r, 0.0, h)
    }

    /// Inverse kinematics: every joint configuration within the limits whose
    /// gripper point is `target` (table frame).
    pub fn inverse(&self, target: Point3<f64>) -> IkSolutions {
        let local = self.base_rotation(0.0).inverse() * (target - self.shoulder());
        let rho = local.x.hypot(local.y);
        let h = local.z;
        let (b, c) = (self.upper_arm, self.forearm);
        let scale = b + c;

        let on_axis = rho <= BOUNDARY_TOL * scale;
        // Each yaw branch sees the target at signed radius +rho or -rho.
        let branches: Vec<(f64, f64)> = if on_axis {
            let yaw = self.representative_yaw();
            vec![(yaw, 0.0)]
        } else {
            let yaw = local.y.atan2(local.x);
            vec![(yaw, rho), (yaw + PI, -rho)]
        };

        let d2 = rho * rho + h * h;
        let cos_elbow = (d2 - b * b - c * c) / (2.0 * b * c);
        if cos_elbow.abs() > 1.0 + REACH_TOL {
            return IkSolutions {
                kind: IkKind::None,
                solutions: Vec::new(),
            };
        }
        let elbows: Vec<f64> = if cos_elbow.abs() >= 1.0 - BOUNDARY_TOL {
            vec![if cos_elbow > 0.0 { 0.0 } else { PI }]
        } else {
            let g = cos_elbow.acos();
            vec![g, -g]
        };
        // A folded arm with equal links puts the gripper on the shoulder axis:
        // then the shoulder is free as well.
        let shoulder_free = d2.sqrt() <= BOUNDARY_TOL * scale;

        let mut solutions = Vec::new();
        for &(yaw, r) in &branches {
            for &elbow in &elbows {
                let shoulder = if shoulder_free {
                    0.0
                } else {
                    h.atan2(r) - (c * elbow.sin()).atan2(b + c * elbow.cos())
                };
                self.push_within_limits(Joints::new(yaw, shoulder, elbow), &mut solutions);
            }
        }
        let kind = match (solutions.is_empty(), on_axis || shoulder_free) {
            (true, _) => IkKind::None,
            (false, true) => IkKind::Infinite,
            (false, false) => IkKind::Finite,
        };
        IkSolutions { kind, solutions }
    }

    /// On the base axis any yaw works; we report 0 when the limits allow it
    /// so the answer is stable, else the middle of the range.
    fn representative_yaw(&self) -> f64 {
        let (lo, hi) = (self.limits.min[0], self.limits.max[0]);
        if lo <= 0.0 && 0.0 <= hi {
            0.0
        } else {
            0.5 * (lo + hi)
        }
    }

    /// Adds every representation of `q` (each joint shifted by whole turns)
    /// that lies within the limits, skipping duplicates.
    fn push_within_limits(&self, q: Joints, out: &mut Vec<Joints>) {
        let per_joint: Vec<Vec<f64>> = q
            .to_array()
            .iter()
            .enumerate()
            .map(|(i, &v)| turns_within(v, self.limits.min[i], self.limits.max[i]))
            .collect();
        for &yaw in &per_joint[0] {
            for &shoulder in &per_joint[1] {
                for &elbow in &per_joint[2] {
                    let cand = Joints::new(yaw, shoulder, elbow);
                    let dup = out.iter().any(|o| {
                        o.to_array()
                            .iter()
                            .zip(cand.to_array())
                            .all(|(a, b)| (a - b).abs() < 1e-12)
                    });
                    if !dup {
                        out.push(cand);
                    }
                }
            }
        }
    }
}

/// All values `v + k * 2pi` within `[lo, hi]`, ascending. A tiny tolerance
/// keeps a solution that sits exactly on a limit from being lost to rounding.
fn turns_within(v: f64, lo: f64, hi: f64) -> Vec<f64> {
    const EPS: f64 = 1e-12;
    // Start one turn early so rounding in floor cannot skip the first match.
    let mut x = v + ((lo - v) / TAU).floor() * TAU - TAU;
    let mut out = Vec::new();
    while x <= hi + EPS {
        if x >= lo - EPS {
            out.push(x.clamp(lo, hi));
        }
        x += TAU;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn arm() -> Arm {
        Arm {
            base: Point3::new(0.19, 0.45, 0.0),
            base_yaw: 0.3,
            column: 0.25,
            upper_arm: 0.35,
            forearm: 0.32,
            link_radius: 0.02,
            limits: JointLimits {
                min: [-PI, -PI, -PI],
                max: [PI, PI, PI],
            },
        }
    }

    fn assert_reaches(arm: &Arm, sols: &IkSolutions, target: Point3<f64>) {
        for q in &sols.solutions {
            let err = (arm.forward(*q) - target).norm();
            assert!(err < 1e-9, "solution {q:?} misses target by {err} m");
        }
    }

    fn angle_diff(a: f64, b: f64) -> f64 {
        let d = (a - b).rem_euclid(TAU);
        d.min(TAU - d)
    }

    #[test]
    fn general_target_has_four_solutions() {
        let arm = arm();
        let target = arm.forward(Joints::from_degrees([20.0, 60.0, -30.0]));
        let sols = arm.inverse(target);
        assert_eq!(sols.kind, IkKind::Finite);
        assert_eq!(sols.solutions.len(), 4, "{sols:?}");
        assert_reaches(&arm, &sols, target);
    }

    #[test]
    fn source_example_round_trips_exactly() {
        let arm = arm();
        let q = Joints::from_degrees([20.0, 60.0, -30.0]);
        let sols = arm.inverse(arm.forward(q));
        let best = sols
            .solutions
            .iter()
            .map(|s| {
                (0..3)
                    .map(|i| angle_diff(s.to_array()[i], q.to_array()[i]))
                    .fold(0.0, f64::max)
            })
            .fold(f64::INFINITY, f64::min);
        assert!(best < 1e-9, "round trip error {best} rad");
    }

    #[test]
    fn boundary_target_has_two_solutions() {
        let arm = arm();
        let target = arm.forward(Joints::from_degrees([35.0, 10.0, 0.0]));
        let sols = arm.inverse(target);
        assert_eq!(sols.kind, IkKind::Finite);
        assert_eq!(sols.solutions.len(), 2, "{sols:?}");
        assert_reaches(&arm, &sols, target);
    }

    #[test]
    fn target_on_base_axis_is_infinite() {
        let arm = arm();
        let target = arm.shoulder() + Vector3::new(0.0, 0.0, -0.3);
        let sols = arm.inverse(target);
        assert_eq!(sols.kind, IkKind::Infinite);
        assert!(!sols.solutions.is_empty());
        assert_reaches(&arm, &sols, target);
        // Any yaw works: spinning a representative keeps the gripper in place.
        let mut q = sols.solutions[0];
        q.yaw += 1.234;
        assert!((arm.forward(q) - target).norm() < 1e-9);
    }

    #[test]
    fn target_out_of_reach_has_none() {
        let arm = arm();
        let target = arm.shoulder() + Vector3::new(0.5, 0.5, 0.1);
        let sols = arm.inverse(target);
        assert_eq!(sols.kind, IkKind::None);
        assert!(sols.solutions.is_empty());
    }

    #[test]
    fn joint_limits_filter_solutions() {
        let mut arm = arm();
        let target = arm.forward(Joints::from_degrees([20.0, 60.0, -30.0]));
        arm.limits.min[2] = 0.0; // elbow may only bend upwards
        let sols = arm.inverse(target);
        assert_eq!(sols.solutions.len(), 2);
        assert!(sols.solutions.iter().all(|q| arm.limits.contains(*q)));
        arm.limits.min[2] = 0.0;
        arm.limits.max[2] = 0.0;
        assert_eq!(arm.inverse(target).kind, IkKind::None);
    }

    #[test]
    fn limits_wider_than_a_turn_give_every_representation() {
        let mut arm = arm();
        arm.limits.min[0] = -1.5 * PI;
        arm.limits.max[0] = 1.5 * PI;
        let target = arm.forward(Joints::from_degrees([20.0, 60.0, -30.0]));
        let sols = arm.inverse(target);
        // Within +-270 deg, the 200 deg branch is also reachable as -160 deg
        // (20 deg has no second representation: -340 is beyond the limit).
        assert_eq!(sols.solutions.len(), 6, "{sols:?}");
        assert_reaches(&arm, &sols, target);
    }

    #[test]
    fn a_pose_on_the_yaw_limit_is_listed_once() {
        // Limits of exactly one turn: a solution at yaw pi is also one at -pi.
        let arm = arm();
        let target = arm.forward(Joints::new(PI, 1.0, 0.5));
        let sols = arm.inverse(target);
        assert_eq!(sols.solutions.len(), 6, "{sols:?}");
        let poses = sols.distinct_poses();
        assert_eq!(poses.kind, IkKind::Finite);
        assert_eq!(poses.solutions.len(), 4, "{poses:?}");
        assert_reaches(&arm, &poses, target);
        // Representations a turn apart are the same pose; other solutions stay.
        let mut wide = arm.clone();
        wide.limits.min[0] = -1.5 * PI;
        wide.limits.max[0] = 1.5 * PI;
        let target = wide.forward(Joints::from_degrees([20.0, 60.0, -30.0]));
        assert_eq!(wide.inverse(target).solutions.len(), 6);
        assert_eq!(wide.inverse(target).distinct_poses().solutions.len(), 4);
    }

    #[test]
    fn random_configurations_round_trip() {
        let arm = arm();
        let mut rng = Rng::new(42);
        for _ in 0..20_000 {
            let q = Joints::new(
                rng.uniform(-PI, PI),
                rng.uniform(-PI, PI),
                rng.uniform(-PI, PI),
            );
            let target = arm.forward(q);
            let sols = arm.inverse(target);
            let rho = {
                let l = target - arm.shoulder();
                l.x.hypot(l.y)
            };
            // Near a singularity the joints are ill-determined by the point;
            // the position round trip is what holds there.
            let singular = q.elbow.sin().abs() < 1e-3 || rho < 1e-3;
            assert_ne!(sols.kind, IkKind::None, "{q:?}");
            assert_reaches(&arm, &sols, target);
            if !singular {
                assert_eq!(sols.kind, IkKind::Finite);
                let found = sols
                    .solutions
                    .iter()
                    .any(|s| (0..3).all(|i| angle_diff(s.to_array()[i], q.to_array()[i]) < 1e-9));
                assert!(found, "{q:?} not among {:?}", sols.solutions);
            }
        }
    }

    #[test]
    fn turns_within_finds_every_turn() {
        assert_eq!(turns_within(0.5, -PI, PI), vec![0.5]);
        assert_eq!(turns_within(0.5 + TAU, -PI, PI).len(), 1);
        assert_eq!(turns_within(0.5, -3.0 * PI, 3.0 * PI).len(), 3);
        assert!(turns_within(2.0, -1.0, 1.0).is_empty());
        assert_eq!(turns_within(PI, -PI, PI).len(), 2);
    }
}
