//! Distances between the arm's parts and solids, in closed form where
//! parry's general queries are slow or overstate.

use super::{Solid, SolidShape};
use crate::planning::arm_shape::{Part, PartShape, segment_point_distance};
use crate::planning::footprint::Footprint;
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose, Vector};
use parry3d::query::PointQuery;
use parry3d::shape::{Capsule, Cuboid, Cylinder, Shape, TriMesh};

/// Distance between a part (with its bounding box) and a solid, never
/// more than the true one; `limit` lets the caller skip work when the
/// boxes already prove the pair is farther.
pub(super) fn distance(part: &Part, part_aabb: &Aabb, s: &Solid, limit: f32) -> f32 {
    if aabb_gap(part_aabb, &s.aabb) >= limit {
        return limit;
    }
    match &s.shape {
        SolidShape::Cuboid(cuboid) => box_distance(part, s, cuboid),
        SolidShape::Ball(ball) => {
            let (core, radius) = core_of(part);
            let c = s.pose.translation;
            let d = match core {
                Core::Segment(a, b) => segment_point_distance(a, b, c),
                Core::Box(h, pose) => {
                    let p = pose.inverse_transform_point(c);
                    segment_box_distance(p, p, h)
                }
            };
            (d - radius - ball.radius).max(0.0)
        }
        SolidShape::Capsule(capsule) => {
            let (core, radius) = core_of(part);
            let (a, b) = (
                s.pose.transform_point(capsule.segment.a),
                s.pose.transform_point(capsule.segment.b),
            );
            let d = match core {
                Core::Segment(p, q) => segment_segment_distance(p, q, a, b),
                Core::Box(h, pose) => segment_box_distance(
                    pose.inverse_transform_point(a),
                    pose.inverse_transform_point(b),
                    h,
                ),
            };
            (d - radius - capsule.radius).max(0.0)
        }
        SolidShape::Cylinder(cylinder) => cylinder_distance(part, s, cylinder, limit),
        SolidShape::Mesh(mesh) => {
            let d = surface_distance(&part.shape, &part.pose, &mesh.trimesh, &s.pose, limit);
            // Clear of a closed mesh's surface, a part is wholly inside or
            // wholly outside it: one point of it tells which.
            let on_part = match core_of(part).0 {
                Core::Segment(a, _) => a,
                Core::Box(_, pose) => pose.translation,
            };
            if d > 0.0 && mesh.closed && mesh.trimesh.contains_point(&s.pose, on_part) {
                0.0
            } else {
                d
            }
        }
    }
}

/// What a part is around: its segment (a link, the tool) or its box (the
/// carried body, with its own pose), and how far it reaches past it.
enum Core {
    Segment(Vector, Vector),
    Box(Vector, Pose),
}

fn core_of(part: &Part) -> (Core, f32) {
    match &part.shape {
        PartShape::Capsule(c) => (
            Core::Segment(
                part.pose.transform_point(c.segment.a),
                part.pose.transform_point(c.segment.b),
            ),
            c.radius,
        ),
        PartShape::Cuboid(c) => (Core::Box(c.half_extents, part.pose), 0.0),
    }
}

/// The axis of link `c` (part `part`'s capsule) in solid `s`'s frame.
fn link_in(part: &Part, c: &Capsule, s: &Solid) -> (Vector, Vector) {
    let to_solid = |p: Vector| s.pose.inverse_transform_point(part.pose.transform_point(p));
    (to_solid(c.segment.a), to_solid(c.segment.b))
}

/// The 12 edges of the box of half extents `h` centred at the origin, each
/// as its two corners after `to`.
fn box_edges(h: Vector, to: impl Fn(Vector) -> Vector) -> impl Iterator<Item = (Vector, Vector)> {
    let corners: [Vector; 8] = std::array::from_fn(|k| {
        to(Vector::new(
            if k & 1 == 0 { -h.x } else { h.x },
            if k & 2 == 0 { -h.y } else { h.y },
            if k & 4 == 0 { -h.z } else { h.z },
        ))
    });
    (0..8).flat_map(move |k| {
        [1, 2, 4]
            .into_iter()
            .filter(move |bit| k & bit == 0)
            .map(move |bit| (corners[k], corners[k | bit]))
    })
}

/// Distance between a part and a box solid.
fn box_distance(part: &Part, s: &Solid, cuboid: &Cuboid) -> f32 {
    match &part.shape {
        PartShape::Capsule(c) => {
            // The common pair (a link against a box) has a cheap exact
            // answer; see `segment_box_distance`.
            let (a, b) = link_in(part, c, s);
            let d = segment_box_distance(a, b, cuboid.half_extents);
            (d - c.radius).max(0.0)
        }
        // The carried body against an upright box (the cheap exact case),
        // or against a tilted obstacle or a patch fitted to a slanting
        // surface.
        PartShape::Cuboid(c) => {
            prism_distance(c.half_extents, &part.pose, cuboid.half_extents, &s.pose).unwrap_or_else(
                || box_box_distance(c.half_extents, &part.pose, cuboid.half_extents, &s.pose),
            )
        }
    }
}

/// The distance between two boxes of any rotation (half extents and
/// poses): the nearest of every edge of each to the other box, each exact
/// ([`segment_box_distance`]). Two convex boxes' nearest points lie on an
/// edge of one of them, and boxes that meet have an edge of one inside the
/// other. Not parry's: its cuboid-cuboid distance can overstate the gap
/// by centimetres (dimforge/parry#431, seen here with parry3d 0.31), which
/// would make the planner believe in room that is not there.
pub(crate) fn box_box_distance(ha: Vector, pa: &Pose, hb: Vector, pb: &Pose) -> f32 {
    let edges_to = |h: Vector, from: &Pose, other_h: Vector, other: &Pose| {
        let to_other = other.inv_mul(from);
        box_edges(h, |p| to_other.transform_point(p))
            .map(|(a, b)| segment_box_distance(a, b, other_h))
            .fold(f32::INFINITY, f32::min)
    };
    edges_to(ha, pa, hb, pb).min(edges_to(hb, pb, ha, pa))
}

/// The distance from point `p` to a solid cylinder about `y` (parry's) of
/// `radius` and `half_height`, in the cylinder's frame.
fn point_cylinder_distance(p: Vector, radius: f32, half_height: f32) -> f32 {
    // sqrt, not hypot: hypot's care for overflow costs here (it was 7 % of
    // a clearance bench) and buys nothing at a workcell's scale.
    let radial = ((p.x * p.x + p.z * p.z).sqrt() - radius).max(0.0);
    let axial = (p.y.abs() - half_height).max(0.0);
    (radial * radial + axial * axial).sqrt()
}

/// Distance between a part and a cylinder, never more than the true one
/// and `limit` or more when the pair is at least that far apart. A link's
/// is exact. Where the link is nearest the cylinder's axis at a point
/// between its ends, the distance is the link's to the axis less the
/// radius (the capsule about the axis holds the cylinder, and the point
/// of its side facing the link is on the cylinder). Elsewhere, along the
/// link the distance to a convex solid is a convex function, whose minimum
/// a golden-section search finds to a micrometre. The carried body's is a
/// lower bound, the larger of two: to the capsule about the cylinder's
/// axis (exact beside it) and to the box around it (exact above or below
/// it). Not parry's: its cylinder distance overstated the gap by a
/// millimetre in our tests (`cylinder_clearance_never_overstates_the_gap`).
fn cylinder_distance(part: &Part, s: &Solid, cylinder: &Cylinder, limit: f32) -> f32 {
    let (r, h) = (cylinder.radius, cylinder.half_height);
    let (bottom, top) = (Vector::new(0.0, -h, 0.0), Vector::new(0.0, h, 0.0));
    match &part.shape {
        PartShape::Capsule(c) => {
            let (a, b) = link_in(part, c, s);
            let (u, v) = segment_segment_closest(a, b, bottom, top);
            let to_axis = (a + (b - a) * u - (bottom + (top - bottom) * v)).length();
            let beside = to_axis - r - c.radius - 1e-6;
            if (v > 0.0 && v < 1.0) || beside >= limit {
                return beside.max(0.0);
            }
            let f = |t: f32| point_cylinder_distance(a + (b - a) * t, r, h);
            const PHI: f32 = 0.618_034;
            let (mut lo, mut hi) = (0.0f32, 1.0f32);
            let (mut x1, mut x2) = (hi - PHI * (hi - lo), lo + PHI * (hi - lo));
            let (mut f1, mut f2) = (f(x1), f(x2));
            let steps = ((b - a).length() / 1e-6).max(1.0).log(1.0 / PHI).ceil() as usize;
            for _ in 0..steps.min(60) {
                if f1 <= f2 {
                    hi = x2;
                    (x2, f2) = (x1, f1);
                    x1 = hi - PHI * (hi - lo);
                    f1 = f(x1);
                } else {
                    lo = x1;
                    (x1, f1) = (x2, f2);
                    x2 = lo + PHI * (hi - lo);
                    f2 = f(x2);
                }
            }
            let best = f1.min(f2).min(f(0.0)).min(f(1.0));
            (best - c.radius - 1e-6).max(0.0)
        }
        PartShape::Cuboid(c) => {
            if let Some(d) =
                upright_box_cylinder_distance(c.half_extents, &part.pose, r, h, &s.pose)
            {
                return d;
            }
            let axis_a = s.pose.transform_point(bottom);
            let axis_b = s.pose.transform_point(top);
            let to_box = |p: Vector| part.pose.inverse_transform_point(p);
            let capsule = segment_box_distance(to_box(axis_a), to_box(axis_b), c.half_extents) - r;
            if capsule >= limit {
                return capsule;
            }
            let around =
                box_box_distance(c.half_extents, &part.pose, Vector::new(r, h, r), &s.pose);
            capsule.max(around).max(0.0)
        }
    }
}

/// The distance between a box turned about the vertical only (half
/// extents `h`, pose `pb`) and an upright cylinder (parry's, about its
/// `y`, pose `pc`), exact; `None` for any other pair. Each is a plane
/// figure times a height interval, so the distance is `hypot(d_xy, d_z)`:
/// the rectangle's to the disc (its centre's to the rectangle, less the
/// radius) and the gap between the intervals, as [`prism_distance`] has it
/// for two boxes. The carried body beside a pillar is this case.
fn upright_box_cylinder_distance(
    h: Vector,
    pb: &Pose,
    radius: f32,
    half_height: f32,
    pc: &Pose,
) -> Option<f32> {
    let q = pb.rotation;
    let axis = pc.rotation * Vector::Y;
    if q.x.abs() >= 1e-6 || q.y.abs() >= 1e-6 || axis.x.abs() >= 1e-6 || axis.y.abs() >= 1e-6 {
        return None;
    }
    let c = pb.inverse_transform_point(pc.translation);
    let d_xy = ((c.x.abs() - h.x).max(0.0).hypot((c.y.abs() - h.y).max(0.0)) - radius).max(0.0);
    let d_z = (c.z.abs() - h.z - half_height).max(0.0);
    Some((d_xy.hypot(d_z) - 1e-6).max(0.0))
}

/// The distance between segment `[p, q]` and triangle `t`: 0 where the
/// segment crosses it, else the nearest of the segment to the triangle's
/// edges and of its ends to the triangle (Ericson's closest point on a
/// triangle), each exact.
fn segment_triangle_distance(p: Vector, q: Vector, t: &parry3d::shape::Triangle) -> f32 {
    let (a, b, c) = (t.a, t.b, t.c);
    let n = (b - a).cross(c - a);
    let (dp, dq) = ((p - a).dot(n), (q - a).dot(n));
    if dp * dq <= 0.0 && dp != dq {
        let x = p + (q - p) * (dp / (dp - dq));
        let inside = [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(u, v)| (v - u).cross(x - u).dot(n) >= 0.0);
        if inside {
            return 0.0;
        }
    }
    let edges = [(a, b), (b, c), (c, a)]
        .iter()
        .map(|&(u, v)| segment_segment_distance(p, q, u, v))
        .fold(f32::INFINITY, f32::min);
    let ends = [p, q]
        .iter()
        .map(|&x| (t.project_local_point(x, true).point - x).length())
        .fold(f32::INFINITY, f32::min);
    edges.min(ends)
}

/// The distance between a box (half extents `h`, centred at the origin)
/// and triangle `t` in the box's frame: two convex polytopes' nearest
/// points lie on an edge of one of them, so the nearest of the box's
/// edges to the triangle and of the triangle's edges to the box.
fn box_triangle_distance(h: Vector, t: &parry3d::shape::Triangle) -> f32 {
    let triangle_edges = [(t.a, t.b), (t.b, t.c), (t.c, t.a)]
        .iter()
        .map(|&(u, v)| segment_box_distance(u, v, h))
        .fold(f32::INFINITY, f32::min);
    if triangle_edges <= 0.0 {
        return 0.0;
    }
    box_edges(h, |p| p)
        .map(|(a, b)| segment_triangle_distance(a, b, t))
        .fold(triangle_edges, f32::min)
}

/// The distance between a part (a link's capsule or the body's box,
/// `shape` at `pose`) and the surface of `trimesh` at `mesh_pose`, exact
/// and capped at `limit`: the mesh's own tree of triangles searched for
/// the nearest, each triangle's distance to the link's segment or the
/// body's box worked out in closed form (less a micrometre). Not parry's:
/// its distances between convex shapes can overstate the gap (see
/// [`cylinder_distance`]). The surface only: a part wholly inside a
/// closed mesh is far from it.
pub(crate) fn surface_distance(
    shape: &PartShape,
    pose: &Pose,
    trimesh: &TriMesh,
    mesh_pose: &Pose,
    limit: f32,
) -> f32 {
    let to_mesh = mesh_pose.inv_mul(pose);
    let to_part = pose.inv_mul(mesh_pose);
    // The part as the search needs it: a link's segment in the mesh's
    // frame, or the body's half extents and its box in the mesh's frame.
    enum Near {
        Link(Vector, Vector, f32),
        Body(Vector, Aabb),
    }
    let near = match shape {
        PartShape::Capsule(c) => Near::Link(
            to_mesh.transform_point(c.segment.a),
            to_mesh.transform_point(c.segment.b),
            c.radius,
        ),
        PartShape::Cuboid(c) => Near::Body(c.half_extents, c.compute_aabb(&to_mesh)),
    };
    // A node's bound is the part's distance to the node's box, not the
    // gap between the two boxes: a slanting link's box can hold most of a
    // mesh, and a bound of zero for every node would visit every triangle.
    let node_gap = |node: &Aabb| {
        let (centre, half) = (node.center(), node.half_extents());
        match near {
            Near::Link(a, b, radius) => segment_box_distance(a - centre, b - centre, half) - radius,
            Near::Body(h, aabb) => {
                let c = to_part.transform_point(centre);
                aabb_gap(&aabb, node).max(segment_box_distance(c, c, h) - half.length())
            }
        }
    };
    let leaf = |i: u32, limit: f32| {
        let t = trimesh.triangle(i);
        Some(match near {
            Near::Link(a, b, radius) => segment_triangle_distance(a, b, &t) - radius,
            Near::Body(h, _) => {
                let local = parry3d::shape::Triangle::new(
                    to_part.transform_point(t.a),
                    to_part.transform_point(t.b),
                    to_part.transform_point(t.c),
                );
                // The triangle's box in the body's frame first: the exact
                // distance costs some forty segment queries.
                let around = Aabb::from_points([local.a, local.b, local.c]);
                let gap = aabb_gap(&Aabb::new(-h, h), &around);
                if gap >= limit {
                    gap
                } else {
                    box_triangle_distance(h, &local)
                }
            }
        })
    };
    // Both at least zero: once a triangle touches the part, nothing can
    // be nearer and the search stops, where negative depths would have
    // it visit every node the part overlaps.
    let found = trimesh.bvh().find_best(
        limit,
        |node, _| node_gap(&node.aabb()).max(0.0),
        |i, limit| leaf(i, limit).map(|d| d.max(0.0)),
    );
    found.map_or(limit, |(_, d)| (d - 1e-6).clamp(0.0, limit))
}

/// The distance between segments `[p, q]` and `[a, b]` (Ericson,
/// Real-Time Collision Detection, 5.1.9), less a micrometre for rounding.
pub(crate) fn segment_segment_distance(p: Vector, q: Vector, a: Vector, b: Vector) -> f32 {
    let (s, t) = segment_segment_closest(p, q, a, b);
    ((p + (q - p) * s - (a + (b - a) * t)).length() - 1e-6).max(0.0)
}

/// Where segments `[p, q]` and `[a, b]` are nearest each other: the
/// parameters `(s, t)` of a closest pair, `p + s (q - p)` and
/// `a + t (b - a)`, each in `0..=1`.
fn segment_segment_closest(p: Vector, q: Vector, a: Vector, b: Vector) -> (f32, f32) {
    let (d1, d2, r) = (q - p, b - a, p - a);
    let (l1, l2, f) = (d1.length_squared(), d2.length_squared(), d2.dot(r));
    const TINY: f32 = 1e-12;
    if l1 <= TINY && l2 <= TINY {
        (0.0, 0.0)
    } else if l1 <= TINY {
        (0.0, (f / l2).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if l2 <= TINY {
            ((-c / l1).clamp(0.0, 1.0), 0.0)
        } else {
            let bb = d1.dot(d2);
            let denom = l1 * l2 - bb * bb;
            let mut s = if denom > TINY {
                ((bb * f - c * l2) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (bb * s + f) / l2;
            if t < 0.0 {
                t = 0.0;
                s = (-c / l1).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((bb - c) / l1).clamp(0.0, 1.0);
            }
            (s, t)
        }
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
pub(crate) fn prism_distance(ha: Vector, pa: &Pose, hb: Vector, pb: &Pose) -> Option<f32> {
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
pub(crate) fn segment_box_distance(a: Vector, b: Vector, h: Vector) -> f32 {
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
pub(crate) fn aabb_gap(a: &Aabb, b: &Aabb) -> f32 {
    let gap = (a.mins - b.maxs).max(b.mins - a.maxs).max(Vector::ZERO);
    gap.length()
}
