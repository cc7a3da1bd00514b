//! The arm's solid shape at a joint configuration: the parts that must stay
//! clear of obstacles. The planner, the sensor and the twin all use these
//! shapes, so what is planned is what is simulated.

use crate::convert::{to_glam, yaw_pose};
use crate::kinematics::{Arm, Joints};
use nalgebra::{Point3, Vector3};
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose, Vector};
use parry3d::shape::{Capsule, Cuboid, Shape};

/// The carried body, as the arm holds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Load {
    /// Half extents of the body box.
    pub half_extents: [f64; 3],
    /// The body's yaw minus the arm's absolute yaw, fixed at the grasp (the
    /// tool keeps pointing down and turns with the base).
    pub yaw_offset: f64,
    /// The body's centre relative to the tool tip, in the frame turned by
    /// the arm's absolute yaw (x along the arm), fixed at the grasp.
    pub offset: [f64; 3],
}

impl Load {
    /// A body of `half_extents` held centred below the tool tip, touching it.
    #[must_use]
    pub fn centred(half_extents: [f64; 3]) -> Self {
        Self {
            half_extents,
            yaw_offset: 0.0,
            offset: [0.0, 0.0, -half_extents[2]],
        }
    }
}

/// Which part of the arm a shape is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PartKind {
    /// The base column (does not move).
    Column,
    /// Shoulder to elbow.
    UpperArm,
    /// Elbow to the gripper point.
    Forearm,
    /// The suction tool hanging below the gripper point.
    Tool,
    /// The carried body.
    Body,
}

/// One solid part at one configuration.
#[derive(Debug, Clone)]
pub struct Part {
    /// What it is.
    pub kind: PartKind,
    /// Its shape.
    pub shape: PartShape,
    /// Where it is, table frame.
    pub pose: Pose,
}

/// The two shapes arm parts have.
#[derive(Debug, Clone)]
pub enum PartShape {
    /// Links and the tool.
    Capsule(Capsule),
    /// The carried body.
    Cuboid(Cuboid),
}

impl Part {
    /// The part as a parry shape (to use with `pose`).
    pub fn shape(&self) -> &dyn Shape {
        match &self.shape {
            PartShape::Capsule(c) => c,
            PartShape::Cuboid(c) => c,
        }
    }

    /// Its bounding box, table frame.
    pub fn aabb(&self) -> Aabb {
        self.shape().compute_aabb(&self.pose)
    }

    /// The distance from `p` to the part (0 inside it): what parry's point
    /// query gives, written out for the two shapes, because the sensor
    /// asks it of every surface sample near the arm.
    pub fn distance_to_point(&self, p: Vector) -> f32 {
        match &self.shape {
            PartShape::Capsule(c) => {
                let a = self.pose.transform_point(c.segment.a);
                let b = self.pose.transform_point(c.segment.b);
                (segment_point_distance(a, b, p) - c.radius).max(0.0)
            }
            PartShape::Cuboid(c) => {
                let local = self.pose.inverse_transform_point(p);
                (local.abs() - c.half_extents).max(Vector::ZERO).length()
            }
        }
    }

    /// Whether this part may touch the table: the column stands on it.
    pub fn may_touch_table(&self) -> bool {
        self.kind == PartKind::Column
    }
}

/// The distance from `p` to the segment `a b`.
pub fn segment_point_distance(a: Vector, b: Vector, p: Vector) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
    (a + ab * t - p).length()
}

/// The arm's solid geometry: link capsules, tool and optional load.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmGeometry {
    /// The kinematic arm.
    pub arm: Arm,
    /// Length of the suction tool below the gripper point.
    pub tool_length: f64,
    /// Radius of the tool.
    pub tool_radius: f64,
    /// The carried body, if any.
    pub load: Option<Load>,
}

impl ArmGeometry {
    /// The geometry of `arm` with a tool of `tool_length`, empty-handed.
    #[must_use]
    pub fn new(arm: &Arm, tool_length: f64) -> Self {
        Self {
            arm: arm.clone(),
            tool_length,
            tool_radius: 0.6 * arm.link_radius,
            load: None,
        }
    }

    /// The same arm carrying `load`.
    #[must_use]
    pub fn with_load(&self, load: Option<Load>) -> Self {
        Self {
            load,
            ..self.clone()
        }
    }

    /// The tip of the tool (where the body's top face is held), table frame.
    pub fn tool_tip(&self, q: Joints) -> Point3<f64> {
        self.arm.forward(q) - Vector3::z() * self.tool_length
    }

    /// The body's centre and yaw when held at configuration `q`.
    pub fn body_pose(&self, q: Joints, load: &Load) -> (Point3<f64>, f64) {
        let yaw = self.arm.base_yaw + q.yaw;
        let (s, c) = yaw.sin_cos();
        let [x, y, z] = load.offset;
        let center = self.tool_tip(q) + Vector3::new(c * x - s * y, s * x + c * y, z);
        (center, yaw + load.yaw_offset)
    }

    /// Every solid part at `q`, into `out` (cleared first).
    pub fn parts(&self, q: Joints, out: &mut Vec<Part>) {
        out.clear();
        let arm = &self.arm;
        let r = arm.link_radius as f32;
        let (base, shoulder, elbow, grip) = (
            to_glam(&arm.base),
            to_glam(&arm.shoulder()),
            to_glam(&arm.elbow(q)),
            to_glam(&arm.forward(q)),
        );
        let capsule = |kind, a: Vector, b: Vector, radius: f32| Part {
            kind,
            shape: PartShape::Capsule(Capsule::new(a, b, radius)),
            pose: Pose::IDENTITY,
        };
        out.push(capsule(PartKind::Column, base, shoulder, r));
        out.push(capsule(PartKind::UpperArm, shoulder, elbow, r));
        out.push(capsule(PartKind::Forearm, elbow, grip, r));
        let tip = to_glam(&self.tool_tip(q));
        out.push(capsule(PartKind::Tool, grip, tip, self.tool_radius as f32));
        if let Some(load) = &self.load {
            let (center, yaw) = self.body_pose(q, load);
            let h = load.half_extents.map(|v| v as f32);
            out.push(Part {
                kind: PartKind::Body,
                shape: PartShape::Cuboid(Cuboid::new(Vector::new(h[0], h[1], h[2]))),
                pose: yaw_pose(&center, yaw),
            });
        }
    }

    /// The farthest any point of the tool or the body is from the vertical
    /// through the gripper point, seen from above.
    fn hanging_radius(&self) -> f64 {
        let body = self.load.map_or(0.0, |l| {
            let [x, y, _] = l.half_extents;
            let [ox, oy, _] = l.offset;
            ox.hypot(oy) + x.hypot(y)
        });
        self.tool_radius.max(body)
    }

    /// An upper bound on how far any point of the solid parts moves when
    /// the joints move linearly from `a` to `b`. Each joint's rotation moves
    /// a point by at most its distance from that joint's axis times the
    /// angle; the bound adds them up (the triangle inequality), part by
    /// part, and takes the largest.
    /// - The links turn with their joints. Distances are bounded over the
    ///   whole motion: from the shoulder (which is on the yaw axis too) by
    ///   the longest the arm gets for the elbow angles passed, from the
    ///   elbow by the forearm.
    /// - The tool and the body hang from the gripper point, kept upright by
    ///   the tool joint: they move with the gripper point, plus their turn
    ///   about the vertical with the yaw. Shoulder and elbow do not turn
    ///   them, so their length below the gripper does not count.
    pub fn sweep_bound(&self, a: Joints, b: Joints) -> f64 {
        let arm = &self.arm;
        let r = arm.link_radius;
        let (lo, hi) = if a.elbow <= b.elbow {
            (a.elbow, b.elbow)
        } else {
            (b.elbow, a.elbow)
        };
        // |gripper - shoulder| is largest where the elbow is straightest.
        let straightest = 0.0f64.clamp(lo, hi);
        let (u, f) = (arm.upper_arm, arm.forearm);
        let reach = (u * u + f * f + 2.0 * u * f * straightest.cos())
            .max(0.0)
            .sqrt();
        let (dy, ds, de) = (
            (a.yaw - b.yaw).abs(),
            (a.shoulder - b.shoulder).abs(),
            (a.elbow - b.elbow).abs(),
        );
        let upper_arm = (dy + ds) * (u + r);
        let forearm = (dy + ds) * (reach + r) + de * (f + r);
        let hanging = dy * (reach + self.hanging_radius()) + ds * reach + de * f;
        upper_arm.max(forearm).max(hanging)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::kinematics::JointLimits;
    use crate::rng::Rng;

    /// A reference-sized arm with free joints, carrying a turned body a
    /// little off the tool's axis (also used by the solids' tests).
    pub(crate) fn geometry() -> ArmGeometry {
        let arm = Arm {
            base: Point3::new(0.0, 0.0, 0.0),
            base_yaw: 0.0,
            column: 0.25,
            upper_arm: 0.35,
            forearm: 0.35,
            link_radius: 0.02,
            limits: JointLimits {
                min: [-3.0; 3],
                max: [3.0; 3],
            },
        };
        ArmGeometry::new(&arm, 0.05).with_load(Some(Load {
            half_extents: [0.02, 0.03, 0.02],
            yaw_offset: 0.3,
            offset: [0.004, -0.003, -0.035],
        }))
    }

    /// Sampled support points of every part never move farther than the
    /// sweep bound: a check that the bound is an upper bound. Random small
    /// motions, and the tight case for the hanging parts: the arm stretched
    /// out level, turning by the yaw alone, where the far corner of the
    /// body is the point that moves most.
    #[test]
    fn sweep_bound_covers_sampled_motion() {
        let g = geometry();
        let mut rng = Rng::new(5);
        let (mut pa, mut pb) = (Vec::new(), Vec::new());
        let d = 0.06;
        let random = (0..2000).map(|_| {
            let a = Joints::new(
                rng.uniform(-3.0, 3.0),
                rng.uniform(-3.0, 3.0),
                rng.uniform(-3.0, 3.0),
            );
            let b = Joints::new(
                a.yaw + rng.uniform(-d, d),
                a.shoulder + rng.uniform(-d, d),
                a.elbow + rng.uniform(-d, d),
            );
            (a, b)
        });
        let level = (0..60).map(|k| {
            let a = Joints::new(-3.0 + 0.1 * k as f64, 0.0, 0.0);
            (a, Joints::new(a.yaw + d, 0.0, 0.0))
        });
        let motions: Vec<(Joints, Joints)> = random.chain(level).collect();
        for (a, b) in motions {
            g.parts(a, &mut pa);
            g.parts(b, &mut pb);
            let bound = g.sweep_bound(a, b);
            for (x, y) in pa.iter().zip(&pb) {
                // The body's corners are points of it: how far they move is
                // exactly known.
                if let (PartShape::Cuboid(c), PartShape::Cuboid(_)) = (&x.shape, &y.shape) {
                    for k in 0..8 {
                        let s = |bit: usize| if k & bit != 0 { 1.0 } else { -1.0 };
                        let h = c.half_extents;
                        let local = Vector::new(s(1) * h.x, s(2) * h.y, s(4) * h.z);
                        let moved = (x.pose.transform_point(local) - y.pose.transform_point(local))
                            .length() as f64;
                        assert!(
                            moved <= bound + 1e-5,
                            "a body corner moved {moved} > {bound}"
                        );
                    }
                }
                // Support points in 14 directions stand in for "every point".
                for dir in [
                    Vector::X,
                    -Vector::X,
                    Vector::Y,
                    -Vector::Y,
                    Vector::Z,
                    -Vector::Z,
                    Vector::new(1.0, 1.0, 1.0).normalize(),
                    Vector::new(-1.0, 1.0, 1.0).normalize(),
                    Vector::new(1.0, -1.0, 1.0).normalize(),
                    Vector::new(1.0, 1.0, -1.0).normalize(),
                    Vector::new(-1.0, -1.0, 1.0).normalize(),
                    Vector::new(-1.0, 1.0, -1.0).normalize(),
                    Vector::new(1.0, -1.0, -1.0).normalize(),
                    Vector::new(-1.0, -1.0, -1.0).normalize(),
                ] {
                    let sa = x
                        .shape()
                        .as_support_map()
                        .unwrap()
                        .support_point(&x.pose, dir);
                    let sb = y
                        .shape()
                        .as_support_map()
                        .unwrap()
                        .support_point(&y.pose, dir);
                    // Support points of a rotated box can jump between
                    // corners; compare the support values instead, which
                    // move no more than any point does.
                    let moved = (sa.dot(dir) - sb.dot(dir)).abs() as f64;
                    assert!(
                        moved <= bound + 1e-5,
                        "{:?} moved {moved} > bound {bound}",
                        x.kind
                    );
                }
            }
        }
    }

    #[test]
    fn parts_follow_the_kinematics() {
        let g = geometry();
        let q = Joints::new(0.4, 0.8, -1.2);
        let mut parts = Vec::new();
        g.parts(q, &mut parts);
        assert_eq!(parts.len(), 5);
        let tip = to_glam(&g.tool_tip(q));
        let PartShape::Capsule(tool) = &parts[3].shape else {
            panic!("the tool is a capsule")
        };
        assert!((tool.segment.b - tip).length() < 1e-6);
        let body_top = parts[4].aabb().maxs.z;
        // Offset -0.035 and half height 0.02 put the top 15 mm below the tip.
        assert!(
            (body_top - (tip.z - 0.015)).abs() < 1e-5,
            "the body hangs where the load says: top {body_top}, tip {}",
            tip.z
        );
    }
}
