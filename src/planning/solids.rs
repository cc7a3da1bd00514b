//! A set of solid boxes (plus the table) with a bounding-volume hierarchy,
//! and distance queries between it and the arm's parts. The planner's
//! [`KnownWorld`](super::KnownWorld) is one; the sensor's private truth
//! about the hidden obstacles is another.

use super::arm_shape::{Part, PartShape, segment_point_distance};
use super::footprint::Footprint;
use crate::convert::{obstacle_pose, yaw_pose};
use crate::scene::mesh::MeshData;
use crate::scene::{Obstacle, Shape as ObstacleShape, Table};
use nalgebra::Point3;
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose, Vector};
use parry3d::partitioning::{Bvh, BvhNode};
use parry3d::query::PointQuery;
use parry3d::shape::{Ball, Capsule, Cuboid, Cylinder, Shape, TriMesh, TriMeshFlags};
use std::ops::Range;
use std::sync::Arc;

/// What a solid is: a box (every voxel, patch and plate the sensor makes,
/// and box obstacles), or an obstacle of another shape as the object
/// sensor reports it.
#[derive(Debug, Clone)]
pub enum SolidShape {
    /// A box.
    Cuboid(Cuboid),
    /// A sphere.
    Ball(Ball),
    /// A capsule (its segment in the solid's frame).
    Capsule(Capsule),
    /// A cylinder, parry's: about the frame's y (the solid's pose turns
    /// an obstacle's z onto it).
    Cylinder(Cylinder),
    /// A triangle mesh: a solid when it is closed, a surface when not.
    Mesh(Arc<MeshSolid>),
}

/// A triangle mesh as the planner queries it.
#[derive(Debug)]
pub struct MeshSolid {
    /// parry's mesh, with pseudo-normals when closed (for its inside).
    pub trimesh: TriMesh,
    /// Whether its inside is solid: a closed mesh's is.
    pub closed: bool,
}

impl SolidShape {
    /// The same shape: equal dimensions (a mesh: the very same mesh).
    #[must_use]
    pub fn same_as(&self, other: &SolidShape) -> bool {
        match (self, other) {
            (SolidShape::Cuboid(a), SolidShape::Cuboid(b)) => a.half_extents == b.half_extents,
            (SolidShape::Ball(a), SolidShape::Ball(b)) => a.radius == b.radius,
            (SolidShape::Capsule(a), SolidShape::Capsule(b)) => {
                a.radius == b.radius && a.segment.a == b.segment.a && a.segment.b == b.segment.b
            }
            (SolidShape::Cylinder(a), SolidShape::Cylinder(b)) => {
                a.radius == b.radius && a.half_height == b.half_height
            }
            (SolidShape::Mesh(a), SolidShape::Mesh(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

/// One solid: a whole obstacle or a voxel.
#[derive(Debug, Clone)]
pub struct Solid {
    /// Its shape.
    pub shape: SolidShape,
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
        Self {
            shape: SolidShape::Cuboid(cuboid),
            pose,
            aabb,
        }
    }

    /// A solid of `shape` at `pose`.
    #[must_use]
    pub fn with_shape(shape: SolidShape, pose: Pose) -> Self {
        let aabb = match &shape {
            SolidShape::Cuboid(c) => c.compute_aabb(&pose),
            SolidShape::Ball(b) => b.compute_aabb(&pose),
            SolidShape::Capsule(c) => c.compute_aabb(&pose),
            SolidShape::Cylinder(c) => c.compute_aabb(&pose),
            SolidShape::Mesh(m) => m.trimesh.compute_aabb(&pose),
        };
        Self { shape, pose, aabb }
    }

    /// Its box, if it is one.
    #[must_use]
    pub fn cuboid(&self) -> Option<&Cuboid> {
        match &self.shape {
            SolidShape::Cuboid(c) => Some(c),
            _ => None,
        }
    }

    /// A box's half extents; for another shape, those of the box about
    /// the solid's frame (centred on it) that holds it.
    #[must_use]
    pub fn half_extents(&self) -> Vector {
        match &self.shape {
            SolidShape::Cuboid(c) => c.half_extents,
            SolidShape::Ball(b) => Vector::splat(b.radius),
            SolidShape::Capsule(c) => {
                (c.segment.a.abs().max(c.segment.b.abs())) + Vector::splat(c.radius)
            }
            SolidShape::Cylinder(c) => Vector::new(c.radius, c.half_height, c.radius),
            SolidShape::Mesh(m) => {
                let b = m.trimesh.local_aabb();
                b.mins.abs().max(b.maxs.abs())
            }
        }
    }

    /// The shape as parry's (to use with `pose`).
    #[must_use]
    pub fn parry_shape(&self) -> &dyn Shape {
        match &self.shape {
            SolidShape::Cuboid(c) => c,
            SolidShape::Ball(b) => b,
            SolidShape::Capsule(c) => c,
            SolidShape::Cylinder(c) => c,
            SolidShape::Mesh(m) => &m.trimesh,
        }
    }

    /// The solid of an obstacle of the layout format, where it stands (a
    /// mesh obstacle's mesh must have been read: one not read is an empty
    /// solid far away, which no query meets).
    #[must_use]
    pub fn from_obstacle(o: &Obstacle) -> Self {
        let pose = obstacle_pose(o, o.center, o.yaw_deg);
        match &o.shape {
            ObstacleShape::Box { size } => {
                let h = size.map(|v| (0.5 * v) as f32);
                Self::new(Vector::new(h[0], h[1], h[2]), pose)
            }
            ObstacleShape::Sphere { radius } => {
                Self::with_shape(SolidShape::Ball(Ball::new(*radius as f32)), pose)
            }
            ObstacleShape::Capsule { radius, height } => Self::with_shape(
                SolidShape::Capsule(Capsule::new_z(0.5 * *height as f32, *radius as f32)),
                pose,
            ),
            ObstacleShape::Cylinder { radius, height } => Self::with_shape(
                SolidShape::Cylinder(Cylinder::new(0.5 * *height as f32, *radius as f32)),
                pose * Pose::rotation(Vector::new(std::f32::consts::FRAC_PI_2, 0.0, 0.0)),
            ),
            ObstacleShape::Mesh(m) => match &m.data {
                Some(data) => Self::with_shape(SolidShape::Mesh(mesh_solid(data)), pose),
                None => Self::new(Vector::ZERO, Pose::from_translation(Vector::splat(1e6))),
            },
        }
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

/// The planner's mesh of `data`, built once per mesh and shared (the
/// twin's collider is a copy of it).
pub(crate) fn mesh_solid(data: &MeshData) -> Arc<MeshSolid> {
    let built = data.built.get_or_init(|| {
        let vertices = data
            .vertices
            .iter()
            .map(|v| Vector::new(v[0], v[1], v[2]))
            .collect();
        let flags = if data.closed {
            TriMeshFlags::ORIENTED
        } else {
            TriMeshFlags::empty()
        };
        // Loading keeps only meshes with triangles, so this cannot fail.
        let trimesh = TriMesh::with_flags(vertices, data.triangles.clone(), flags)
            .expect("a loaded mesh has triangles");
        Arc::new(Arc::new(MeshSolid {
            trimesh,
            closed: data.closed,
        }))
    });
    built
        .downcast_ref::<Arc<MeshSolid>>()
        .expect("only a MeshSolid is built")
        .clone()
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
pub fn box_box_distance(ha: Vector, pa: &Pose, hb: Vector, pb: &Pose) -> f32 {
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
pub fn surface_distance(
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
pub fn segment_segment_distance(p: Vector, q: Vector, a: Vector, b: Vector) -> f32 {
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
    use parry3d::math::Rot3;
    use parry3d::shape::Capsule;

    /// The upright box-box distance, over separated, overlapping and
    /// crossing pairs, against an independent reference: the nearest of
    /// every edge of each box to the other box (two convex boxes are
    /// nearest, or meet, at an edge of one of them), by the segment-box
    /// distance. Not against parry's cuboid-cuboid queries: `distance`
    /// overstates some pairs by centimetres (dimforge/parry#431) and
    /// `closest_points` by millimetres.
    /// Points on the faces of the box of half extents `h` (centred at the
    /// origin): an `(n + 1) x (n + 1)` grid on each face, edges included.
    fn face_grid(h: Vector, n: usize) -> Vec<Vector> {
        let mut out = Vec::with_capacity(6 * (n + 1) * (n + 1));
        for axis in 0..3 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for side in [-1.0f32, 1.0] {
                for i in 0..=n {
                    for j in 0..=n {
                        let mut p = Vector::ZERO;
                        p[axis] = side * h[axis];
                        p[u] = h[u] * (2.0 * i as f32 / n as f32 - 1.0);
                        p[v] = h[v] * (2.0 * j as f32 / n as f32 - 1.0);
                        out.push(p);
                    }
                }
            }
        }
        out
    }

    /// Boxes of any rotation: the edge-by-edge distance is never above a
    /// dense sampling of either box's faces against the other (each
    /// sample's distance exact, so the sampled minimum is above the truth
    /// by at most a little), and within half a millimetre of it; 0 when a
    /// sample of one lies inside the other.
    #[test]
    fn box_box_distance_is_the_nearest_of_dense_samples() {
        let mut rng = Rng::new(431);
        let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
        let point_box = |p: Vector, h: Vector| (p.abs() - h).max(Vector::ZERO).length();
        let sampled = |ha: Vector, pa: &Pose, hb: Vector, pb: &Pose| {
            let to_b = pb.inv_mul(pa);
            face_grid(ha, 24)
                .into_iter()
                .map(|p| point_box(to_b.transform_point(p), hb))
                .fold(f32::INFINITY, f32::min)
        };
        let (mut apart, mut meeting) = (0, 0);
        for _ in 0..400 {
            let mut random_pose = |spread: f32| {
                let axis = Vector::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0));
                let axis = if axis.length() > 1e-3 {
                    axis.normalize()
                } else {
                    Vector::Z
                };
                Pose::from_parts(
                    Vector::new(r(-spread as f64, spread as f64), r(-0.1, 0.1), r(-0.1, 0.1)),
                    Rot3::from_axis_angle(axis, r(-3.2, 3.2)),
                )
            };
            let (pa, pb) = (random_pose(0.0), random_pose(0.3));
            let ha = Vector::new(r(0.005, 0.08), r(0.005, 0.08), r(0.005, 0.08));
            let hb = Vector::new(r(0.005, 0.08), r(0.005, 0.08), r(0.005, 0.08));
            let ours = box_box_distance(ha, &pa, hb, &pb);
            let reference = sampled(ha, &pa, hb, &pb).min(sampled(hb, &pb, ha, &pa));
            if reference <= 0.0 {
                meeting += 1;
                assert_eq!(ours, 0.0, "{ha:?} {pa:?} {hb:?} {pb:?}");
            } else {
                apart += 1;
                assert!(
                    ours <= reference + 1e-6 && ours >= reference - 5e-4,
                    "{ours} against {reference}"
                );
            }
        }
        assert!(
            apart > 100 && meeting > 50,
            "{apart} apart, {meeting} meeting"
        );
    }

    /// A link (a capsule) against a cylinder at any rotation: what the
    /// planner reads is never above the distance from points along the
    /// link's axis to the cylinder (each exact) less the link's radius, a
    /// sampled minimum that is itself at or above the truth.
    #[test]
    fn cylinder_clearance_never_overstates_the_gap() {
        let mut rng = Rng::new(36);
        let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
        let mut worst = f32::NEG_INFINITY;
        for _ in 0..2000 {
            let axis = Vector::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0));
            let axis = if axis.length() > 1e-3 {
                axis.normalize()
            } else {
                Vector::Z
            };
            let (o, radius, height) = random_cylinder(&mut r, true);
            let solid = Solid::from_obstacle(&o);
            let a = Vector::new(r(-0.3, 0.3), r(-0.3, 0.3), r(-0.3, 0.3));
            let b = a + axis * r(0.05, 0.4);
            let link = r(0.005, 0.03);
            let part = Part {
                kind: crate::planning::PartKind::UpperArm,
                shape: PartShape::Capsule(Capsule::new(a, b, link)),
                pose: Pose::IDENTITY,
            };
            let ours = distance(&part, &part.aabb(), &solid, 10.0);
            let to_cylinder = |p: Vector| {
                let local = crate::convert::obstacle_pose(&o, o.center, o.yaw_deg)
                    .inverse_transform_point(p);
                let radial = (local.x.hypot(local.y) - radius).max(0.0);
                let axial = (local.z.abs() - 0.5 * height).max(0.0);
                radial.hypot(axial)
            };
            let sampled = (0..=2000)
                .map(|k| to_cylinder(a + (b - a) * (k as f32 / 2000.0)))
                .fold(f32::INFINITY, f32::min);
            let reference = (sampled - link).max(0.0);
            worst = worst.max(ours - reference);
            assert!(
                ours <= reference + 1e-5,
                "{ours} above {reference}: {o:?} {a:?} {b:?}"
            );
        }
        assert!(
            worst > -0.002,
            "never within 2 mm of the reference: {worst}"
        );
    }

    /// A cylinder at the origin of radius 1-8 cm, height 2-20 cm and any
    /// yaw, tilted any way when `tilted`, with its radius and height.
    fn random_cylinder(r: &mut impl FnMut(f64, f64) -> f32, tilted: bool) -> (Obstacle, f32, f32) {
        let (radius, height) = (r(0.01, 0.08), r(0.02, 0.2));
        let yaw = f64::from(r(-180.0, 180.0));
        let tilt_deg = if tilted {
            [f64::from(r(-90.0, 90.0)), f64::from(r(-90.0, 90.0))]
        } else {
            [0.0; 2]
        };
        let o = Obstacle {
            center: [0.0, 0.0, 0.0],
            shape: ObstacleShape::Cylinder {
                radius: f64::from(radius),
                height: f64::from(height),
            },
            yaw_deg: yaw,
            tilt_deg,
            ..Obstacle::default()
        };
        (o, radius, height)
    }

    /// The carried body (turned about the vertical) beside, above and
    /// below an upright cylinder: never above a dense sampling of the
    /// cylinder's surface against the box (each point's distance exact),
    /// and within the sampling's step of it.
    #[test]
    fn upright_body_to_cylinder_is_exact() {
        let mut rng = Rng::new(35);
        let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
        let mut worst = 0.0f32;
        for _ in 0..400 {
            let (o, radius, height) = random_cylinder(&mut r, false);
            let solid = Solid::from_obstacle(&o);
            let h = Vector::new(r(0.01, 0.05), r(0.01, 0.05), r(0.01, 0.05));
            let pose = Pose::from_parts(
                Vector::new(r(-0.25, 0.25), r(-0.25, 0.25), r(-0.25, 0.25)),
                parry3d::math::Rot3::from_rotation_z(r(-3.2, 3.2)),
            );
            let part = Part {
                kind: crate::planning::PartKind::Body,
                shape: PartShape::Cuboid(Cuboid::new(h)),
                pose,
            };
            let ours = distance(&part, &part.aabb(), &solid, 10.0);
            let to_box = |p: Vector| {
                let p = pose.inverse_transform_point(p);
                segment_box_distance(p, p, h)
            };
            let (hh, mut sampled) = (0.5 * height, f32::INFINITY);
            for k in 0..720 {
                let (s, c) = (k as f32 * std::f32::consts::TAU / 720.0).sin_cos();
                for j in 0..=80 {
                    let z = -hh + height * j as f32 / 80.0;
                    sampled = sampled.min(to_box(Vector::new(radius * c, radius * s, z)));
                }
                for j in 0..=40 {
                    let rho = radius * j as f32 / 40.0;
                    for z in [-hh, hh] {
                        sampled = sampled.min(to_box(Vector::new(rho * c, rho * s, z)));
                    }
                }
            }
            assert!(
                ours <= sampled + 1e-5,
                "{ours} above {sampled}: {o:?} {pose:?} {h:?}"
            );
            worst = worst.max(sampled - ours);
        }
        assert!(
            worst < 0.002,
            "the body's distance {worst} m under the sampled one"
        );
    }

    /// A link and the carried body against a mesh (an open one: its
    /// surface alone) at any pose: the exact triangle distance is never
    /// above a dense sampling of the part's surface against the triangles
    /// (each exact), and within a millimetre of it.
    #[test]
    fn mesh_clearance_is_the_nearest_triangle() {
        use crate::scene::mesh;
        let mut rng = Rng::new(37);
        // A wavy open sheet of 200 triangles.
        let mut v = Vec::new();
        for i in 0..11 {
            for j in 0..11 {
                let (x, y) = (i as f32 * 0.02 - 0.1, j as f32 * 0.02 - 0.1);
                v.push([x, y, 0.02 * (8.0 * x).sin() * (6.0 * y).cos()]);
            }
        }
        let mut f = Vec::new();
        for i in 0..10u64 {
            for j in 0..10u64 {
                let k = i * 11 + j;
                f.push([k, k + 11, k + 12]);
                f.push([k, k + 12, k + 1]);
            }
        }
        let data = std::sync::Arc::new(mesh::from_triangles(&v, &f, [1.0; 3]).unwrap());
        assert!(!data.closed);
        let o = Obstacle {
            shape: ObstacleShape::Mesh(crate::scene::MeshRef {
                file: "sheet".into(),
                scale: [1.0; 3],
                data: Some(data),
                resolved: None,
            }),
            tilt_deg: [25.0, -10.0],
            yaw_deg: 40.0,
            ..Obstacle::default()
        };
        let solid = Solid::from_obstacle(&o);
        let SolidShape::Mesh(m) = &solid.shape else {
            panic!("a mesh");
        };
        let triangles: Vec<_> = (0..m.trimesh.num_triangles() as u32)
            .map(|i| m.trimesh.triangle(i).transformed(&solid.pose))
            .collect();
        let to_triangles = |p: Vector| {
            triangles
                .iter()
                .map(|t| (t.project_local_point(p, true).point - p).length())
                .fold(f32::INFINITY, f32::min)
        };
        let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
        let mut near = 0;
        for case in 0..300 {
            let a = Vector::new(r(-0.15, 0.15), r(-0.15, 0.15), r(-0.08, 0.08));
            let (part, reference) = if case % 2 == 0 {
                let b = a + Vector::new(r(-0.1, 0.1), r(-0.1, 0.1), r(-0.1, 0.1));
                let link = r(0.005, 0.02);
                let part = Part {
                    kind: crate::planning::PartKind::Forearm,
                    shape: PartShape::Capsule(Capsule::new(a, b, link)),
                    pose: Pose::IDENTITY,
                };
                let sampled = (0..=400)
                    .map(|k| to_triangles(a + (b - a) * (k as f32 / 400.0)))
                    .fold(f32::INFINITY, f32::min);
                (part, (sampled - link).max(0.0))
            } else {
                let h = Vector::new(r(0.01, 0.03), r(0.01, 0.03), r(0.01, 0.03));
                let pose = Pose::from_parts(a, Rot3::from_rotation_z(r(-3.0, 3.0)));
                let part = Part {
                    kind: crate::planning::PartKind::Body,
                    shape: PartShape::Cuboid(Cuboid::new(h)),
                    pose,
                };
                let sampled = face_grid(h, 16)
                    .into_iter()
                    .map(|p| to_triangles(pose.transform_point(p)))
                    .fold(f32::INFINITY, f32::min);
                (part, sampled)
            };
            let ours = distance(&part, &part.aabb(), &solid, 10.0);
            assert!(
                ours <= reference + 1e-5,
                "case {case}: {ours} above {reference}"
            );
            assert!(
                ours >= reference - 0.001 || reference > 0.5,
                "case {case}: {ours} far below {reference}"
            );
            near += usize::from(reference < 0.02);
        }
        assert!(near > 30, "{near} cases near the sheet");
    }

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
