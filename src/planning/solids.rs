//! A set of solid boxes (plus the table) with a bounding-volume hierarchy,
//! and distance queries between it and the arm's parts. The planner's
//! [`KnownWorld`](super::KnownWorld) is one; the sensor's private truth
//! about the hidden obstacles is another.

use super::arm_shape::{Part, PartShape, segment_point_distance};
use super::footprint::Footprint;
use crate::convert::yaw_pose;
use crate::scene::{Obstacle, Table};
use nalgebra::Point3;
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose, Vector};
use parry3d::partitioning::{Bvh, BvhNode};
use parry3d::query::ClosestPoints;
use parry3d::shape::{Cuboid, Shape};
use std::ops::Range;

/// One solid box: a whole obstacle or a voxel.
#[derive(Debug, Clone)]
pub struct Solid {
    /// Its shape.
    pub cuboid: Cuboid,
    /// Where it is.
    pub pose: Pose,
    /// Its bounding box.
    pub aabb: Aabb,
}

impl Solid {
    /// A box of half extents `half` at `pose`.
    #[must_use]
    pub fn new(half: Vector, pose: Pose) -> Self {
        let cuboid = Cuboid::new(half);
        let aabb = cuboid.compute_aabb(&pose);
        Self { cuboid, pose, aabb }
    }

    /// The solid of an obstacle of the layout format.
    #[must_use]
    pub fn from_obstacle(o: &Obstacle) -> Self {
        let h = o.size.map(|v| (0.5 * v) as f32);
        Self::new(
            Vector::new(h[0], h[1], h[2]),
            yaw_pose(&Point3::from(o.center), o.yaw_deg.to_radians()),
        )
    }

    /// The table: a box whose top face is z = 0.
    pub fn table(table: &Table) -> Self {
        let center = Point3::new(
            0.5 * (table.x[0] + table.x[1]),
            0.5 * (table.y[0] + table.y[1]),
            -0.5 * table.thickness,
        );
        let half = Vector::new(
            (0.5 * (table.x[1] - table.x[0])) as f32,
            (0.5 * (table.y[1] - table.y[0])) as f32,
            (0.5 * table.thickness) as f32,
        );
        Self::new(half, yaw_pose(&center, 0.0))
    }
}

/// Whether a clearance query includes the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableRule {
    /// Every part but the column (which stands on it) must clear the table.
    Include,
    /// Ignore the table: for the vertical moves that set the body down on it.
    Ignore,
}

/// The table and a list of solids; a removed solid keeps its index (so
/// that indices stay names) but takes part in no query.
#[derive(Debug, Clone)]
pub struct SolidSet {
    table: Option<Solid>,
    solids: Vec<Solid>,
    live: Vec<bool>,
    bvh: Bvh,
}

impl SolidSet {
    /// The table alone.
    #[must_use]
    pub fn new(table: &Table) -> Self {
        Self {
            table: Some(Solid::table(table)),
            solids: Vec::new(),
            live: Vec::new(),
            bvh: Bvh::new(),
        }
    }

    /// Just `solids`, no table: to check motions against a few new solids.
    #[must_use]
    pub fn of(solids: &[Solid]) -> Self {
        let mut set = Self {
            table: None,
            solids: Vec::with_capacity(solids.len()),
            live: Vec::with_capacity(solids.len()),
            bvh: Bvh::new(),
        };
        for s in solids {
            set.push(s.clone());
        }
        set
    }

    /// The solids, in insertion order, removed ones included (the table
    /// is not among them).
    pub fn solids(&self) -> &[Solid] {
        &self.solids
    }

    /// Whether solid `i` is still in the set.
    pub fn is_live(&self, i: usize) -> bool {
        self.live[i]
    }

    /// How many solids are still in the set.
    pub fn live_count(&self) -> usize {
        self.live.iter().filter(|&&l| l).count()
    }

    /// Adds a solid.
    pub fn push(&mut self, s: Solid) {
        self.bvh.insert(s.aabb, self.solids.len() as u32);
        self.solids.push(s);
        self.live.push(true);
    }

    /// Takes solid `i` out of every query; its index stays taken.
    pub fn remove(&mut self, i: usize) {
        if std::mem::replace(&mut self.live[i], false) {
            self.bvh.remove(i as u32);
        }
    }

    /// The smallest distance from any of `parts` to the table (per `table`)
    /// or a solid, capped at `cap` (anything farther reads as `cap`).
    pub fn clearance(&self, parts: &[Part], cap: f32, table: TableRule) -> f32 {
        let mut best = cap;
        for part in parts {
            if let Some(t) = &self.table
                && table == TableRule::Include
                && !part.may_touch_table()
            {
                best = best.min(distance(part, &part.aabb(), t, best));
            }
            if !self.solids.is_empty() {
                let aabb = part.aabb();
                // A link's bounding box is loose (a diagonal link's spans
                // most of its length in every axis), so for links the
                // search is also pruned by the distance from the link
                // itself to the ball around each node's box: cheaper than
                // to the box, and nearly as tight for the small boxes near
                // the leaves.
                let link = match &part.shape {
                    PartShape::Capsule(c) => Some((
                        part.pose.transform_point(c.segment.a),
                        part.pose.transform_point(c.segment.b),
                        c.radius,
                    )),
                    _ => None,
                };
                let node_gap = |node: &BvhNode, best: f32| {
                    let node = node.aabb();
                    let gap = aabb_gap(&aabb, &node);
                    match link {
                        Some((a, b, radius)) if gap < best => {
                            let (c, h) = (node.center(), node.half_extents());
                            gap.max(segment_point_distance(a, b, c) - h.length() - radius)
                        }
                        _ => gap,
                    }
                };
                let found = self.bvh.find_best(best, node_gap, |leaf, limit| {
                    Some(distance(part, &aabb, &self.solids[leaf as usize], limit))
                });
                if let Some((_, d)) = found {
                    best = best.min(d);
                }
            }
            if best <= 0.0 {
                return 0.0;
            }
        }
        best
    }

    /// The smallest distance from `parts` to the solids in `range` only,
    /// capped at `cap`.
    pub fn clearance_to(&self, parts: &[Part], range: Range<usize>, cap: f32) -> f32 {
        let mut best = cap;
        for part in parts {
            let aabb = part.aabb();
            for (s, _) in self.solids[range.clone()]
                .iter()
                .zip(&self.live[range.clone()])
                .filter(|(_, live)| **live)
            {
                if aabb_gap(&aabb, &s.aabb) < best {
                    best = best.min(distance(part, &aabb, s, best));
                }
            }
        }
        best
    }
}

/// Distance between a part (with its bounding box) and a solid, never
/// more than the true one; `limit` lets the caller skip work when the
/// boxes already prove the pair is farther.
fn distance(part: &Part, part_aabb: &Aabb, s: &Solid, limit: f32) -> f32 {
    if aabb_gap(part_aabb, &s.aabb) >= limit {
        return limit;
    }
    if let PartShape::Capsule(c) = &part.shape {
        // The common pair (a link against a box) has a cheap exact
        // answer; see `segment_box_distance`.
        let a = s
            .pose
            .inverse_transform_point(part.pose.transform_point(c.segment.a));
        let b = s
            .pose
            .inverse_transform_point(part.pose.transform_point(c.segment.b));
        let d = segment_box_distance(a, b, s.cuboid.half_extents);
        return (d - c.radius).max(0.0);
    }
    if let PartShape::Cuboid(c) = &part.shape
        && let Some(d) = prism_distance(c.half_extents, &part.pose, s.cuboid.half_extents, &s.pose)
    {
        return d;
    }
    // Only a tilted box gets here, and nothing the twin builds is tilted.
    // Not `query::distance`: for two cuboids it can overstate the gap by
    // centimetres (dimforge/parry#431, seen here with parry3d 0.31), which
    // would make the planner believe in room that is not there. The
    // closest points were within 4 mm of the truth in our tests, so that
    // much is taken off. Cuboid-cuboid is a supported pair, so this never
    // fails; were it to, contact is the safe answer.
    const CLOSEST_POINTS_SLACK: f32 = 0.005;
    match parry3d::query::closest_points(&part.pose, part.shape(), &s.pose, &s.cuboid, limit) {
        Ok(ClosestPoints::WithinMargin(a, b)) => ((a - b).length() - CLOSEST_POINTS_SLACK).max(0.0),
        Ok(ClosestPoints::Disjoint) => limit,
        _ => 0.0,
    }
}

/// The distance between two boxes (half extents and poses) that are both
/// turned about the vertical only, as the carried body, the obstacles and
/// the voxels are; `None` for any other pair. Such a box is a rectangle
/// (seen from above) times a height interval, so the distance is exactly
/// `hypot(d_xy, d_z)`: the distance between the rectangles and the gap
/// between the intervals. Much cheaper than a general 3D query, and the
/// body is in every clearance query of a transfer. Hand-written, not
/// parry's: its cuboid-cuboid distance can overstate the gap (see the
/// private `distance` above), and this one is exact.
pub fn prism_distance(ha: Vector, pa: &Pose, hb: Vector, pb: &Pose) -> Option<f32> {
    let footprint = |h: Vector, p: &Pose| {
        let q = p.rotation;
        // Upright: the rotation is about z alone, by the angle whose cosine
        // and sine (up to scale) follow from the quaternion.
        (q.x.abs() < 1e-6 && q.y.abs() < 1e-6).then(|| {
            let (z, w) = (q.z as f64, q.w as f64);
            let center = [p.translation.x as f64, p.translation.y as f64];
            Footprint::turned(center, [h.x as f64, h.y as f64], w * w - z * z, 2.0 * w * z)
        })
    };
    let (fa, fb) = (footprint(ha, pa)?, footprint(hb, pb)?);
    let gap_xy = fa.distance(&fb);
    let gap_z = ((pa.translation.z - pb.translation.z).abs() - ha.z - hb.z).max(0.0) as f64;
    // A hair below the exact value, so that rounding never overstates it.
    Some(((gap_xy * gap_xy + gap_z * gap_z).sqrt() as f32 - 1e-6).max(0.0))
}

/// The distance between the segment `a b` and the box of half extents `h`
/// centred at the origin, a hair below the exact value so that rounding
/// never overstates it.
///
/// Along the segment, the squared distance to the box is a sum over the
/// axes of `max(|a_i + t d_i| - h_i, 0)^2`: a quadratic in `t` between the
/// (at most six) parameters where the point crosses a face plane. So the
/// minimum is exact: on each piece, at the vertex of its quadratic, clamped
/// to the piece; the distance is then measured at that parameter directly,
/// not read off the expanded quadratic, whose cancellation near contact
/// would cost precision.
pub fn segment_box_distance(a: Vector, b: Vector, h: Vector) -> f32 {
    let d = b - a;
    let (a, d, h) = (a.to_array(), d.to_array(), h.to_array());
    let mut breaks = [0.0f32; 8];
    breaks[1] = 1.0;
    let mut n = 2;
    for i in 0..3 {
        if d[i] != 0.0 {
            for face in [-h[i], h[i]] {
                let t = (face - a[i]) / d[i];
                if t > 0.0 && t < 1.0 {
                    breaks[n] = t;
                    n += 1;
                }
            }
        }
    }
    let breaks = &mut breaks[..n];
    breaks.sort_unstable_by(f32::total_cmp);
    let at = |t: f32| {
        (0..3)
            .map(|i| {
                let out = ((a[i] + t * d[i]).abs() - h[i]).max(0.0);
                out * out
            })
            .sum::<f32>()
    };
    let mut best = f32::INFINITY;
    for w in breaks.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        let mid = 0.5 * (t0 + t1);
        // The piece's quadratic: the axes outside the box there, each
        // contributing (c_i + t d_i)^2 with c_i = a_i -+ h_i.
        let (mut qa, mut qb) = (0.0f32, 0.0f32);
        for i in 0..3 {
            let p = a[i] + mid * d[i];
            let c = if p > h[i] {
                a[i] - h[i]
            } else if p < -h[i] {
                a[i] + h[i]
            } else {
                continue;
            };
            qa += d[i] * d[i];
            qb += c * d[i];
        }
        let t = if qa > 0.0 {
            (-qb / qa).clamp(t0, t1)
        } else {
            // Inside the box's slabs on every axis at once: touching.
            mid
        };
        best = best.min(at(t));
    }
    (best.sqrt() - 1e-6).max(0.0)
}

/// A lower bound on the distance between anything in `a` and anything in `b`.
pub fn aabb_gap(a: &Aabb, b: &Aabb) -> f32 {
    let gap = (a.mins - b.maxs).max(b.mins - a.maxs).max(Vector::ZERO);
    gap.length()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use parry3d::shape::Capsule;

    /// The upright box-box distance, over separated, overlapping and
    /// crossing pairs, against an independent reference: the nearest of
    /// every edge of each box to the other box (two convex boxes are
    /// nearest, or meet, at an edge of one of them), by the segment-box
    /// distance. Not against parry's cuboid-cuboid queries: `distance`
    /// overstates some pairs by centimetres (dimforge/parry#431) and
    /// `closest_points` by millimetres.
    #[test]
    fn prism_distance_matches_an_edge_by_edge_reference() {
        let mut rng = Rng::new(11);
        let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
        let mut overlapping = 0;
        for _ in 0..5000 {
            let ha = Vector::new(r(0.005, 0.2), r(0.005, 0.2), r(0.005, 0.2));
            let hb = Vector::new(r(0.005, 0.2), r(0.005, 0.2), r(0.005, 0.2));
            let pose = |x: f32, y: f32, z: f32, yaw: f32| {
                Pose::from_parts(
                    Vector::new(x, y, z),
                    parry3d::math::Rot3::from_rotation_z(yaw),
                )
            };
            let pa = pose(r(-0.3, 0.3), r(-0.3, 0.3), r(-0.3, 0.3), r(-3.2, 3.2));
            let pb = pose(r(-0.3, 0.3), r(-0.3, 0.3), r(-0.3, 0.3), r(-3.2, 3.2));
            let ours = prism_distance(ha, &pa, hb, &pb).expect("upright boxes");
            let edges_to = |h: Vector, p: &Pose, oh: Vector, op: &Pose| {
                let corner = |k: usize| {
                    let s = |bit: usize| if k & bit != 0 { 1.0 } else { -1.0 };
                    let local = Vector::new(s(1) * h.x, s(2) * h.y, s(4) * h.z);
                    op.inverse_transform_point(p.transform_point(local))
                };
                let mut best = f32::INFINITY;
                for k in 0..8 {
                    for bit in [1, 2, 4] {
                        if k & bit == 0 {
                            let d = segment_box_distance(corner(k), corner(k | bit), oh);
                            best = best.min(d);
                        }
                    }
                }
                best
            };
            let reference = edges_to(ha, &pa, hb, &pb).min(edges_to(hb, &pb, ha, &pa));
            assert!(
                (ours - reference).abs() < 1e-4,
                "ours {ours} vs reference {reference}"
            );
            overlapping += usize::from(reference == 0.0);
        }
        assert!(overlapping > 100, "overlapping pairs are tested too");
        // A tilted box is left to parry.
        let tilted = Pose::from_parts(Vector::ZERO, parry3d::math::Rot3::from_rotation_x(0.3));
        assert!(prism_distance(Vector::ONE, &tilted, Vector::ONE, &Pose::IDENTITY).is_none());
    }

    /// The broad phase prunes only what cannot be nearer: the clearance
    /// through the BVH equals the nearest of all solids, one by one, for a
    /// loaded arm among voxels and turned boxes.
    #[test]
    fn bvh_clearance_equals_the_nearest_solid_checked_one_by_one() {
        use crate::kinematics::Joints;
        let geometry = crate::planning::arm_shape::tests::geometry();
        let mut rng = Rng::new(5);
        let mut parts = Vec::new();
        let mut near = 0;
        for _ in 0..300 {
            let n = 20 + (rng.uniform(0.0, 150.0) as usize);
            let solids: Vec<Solid> = (0..n)
                .map(|k| {
                    let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
                    let at = Vector::new(r(-0.7, 0.7), r(-0.7, 0.7), r(0.0, 0.9));
                    if k % 10 == 0 {
                        let half = Vector::new(r(0.01, 0.1), r(0.01, 0.1), r(0.01, 0.1));
                        let turn = parry3d::math::Rot3::from_rotation_z(r(-3.0, 3.0));
                        Solid::new(half, Pose::from_parts(at, turn))
                    } else {
                        Solid::new(Vector::splat(0.005), Pose::from_translation(at))
                    }
                })
                .collect();
            let set = SolidSet::of(&solids);
            let q = Joints::new(
                rng.uniform(-3.0, 3.0),
                rng.uniform(-0.5, 2.5),
                rng.uniform(-2.5, 2.5),
            );
            geometry.parts(q, &mut parts);
            let cap = 0.3;
            let fast = set.clearance(&parts, cap, TableRule::Ignore);
            let each = set.clearance_to(&parts, 0..n, cap);
            assert_eq!(fast, each, "q {q:?}, {n} solids");
            if each < 0.05 {
                near += 1;
            }
        }
        assert!(near > 30, "only {near} cases near a solid");
    }

    /// The segment-box distance never exceeds the true distance (nor
    /// parry's GJK answer) and is within the sampling error of the true
    /// one, found here by dense sampling of the segment (an upper bound).
    #[test]
    fn segment_box_distance_is_exact_and_never_above_the_truth() {
        let mut rng = Rng::new(9);
        let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
        let mut touching = 0;
        for k in 0..3000 {
            let h = Vector::new(r(0.005, 0.2), r(0.005, 0.2), r(0.005, 0.2));
            let a = Vector::new(r(-0.5, 0.5), r(-0.5, 0.5), r(-0.5, 0.5));
            // Every third segment runs parallel to an axis, as links over
            // voxels often nearly do.
            let b = match k % 3 {
                0 => Vector::new(a.x, a.y, r(-0.5, 0.5)),
                _ => Vector::new(r(-0.5, 0.5), r(-0.5, 0.5), r(-0.5, 0.5)),
            };
            let ours = segment_box_distance(a, b, h);
            let sampled = (0..=20_000)
                .map(|k| {
                    let p = a + (b - a) * (k as f32 / 20_000.0);
                    (p.abs() - h).max(Vector::ZERO).length()
                })
                .fold(f32::INFINITY, f32::min);
            let seg = Capsule::new(a, b, 0.0);
            let parry =
                parry3d::query::distance(&Pose::IDENTITY, &seg, &Pose::IDENTITY, &Cuboid::new(h))
                    .unwrap()
                    .distance;
            assert!(ours <= sampled + 1e-6, "ours {ours} > sampled {sampled}");
            assert!(ours <= parry + 1e-6, "ours {ours} > parry {parry}");
            // Sampling every 1/20000 of a segment up to 1.7 m long
            // overshoots the minimum by at most 85 um.
            assert!(sampled - ours < 9e-5, "ours {ours} vs sampled {sampled}");
            if sampled == 0.0 {
                touching += 1;
                assert_eq!(ours, 0.0);
            }
        }
        assert!(touching > 100, "only {touching} segments touch their box");
    }
}
