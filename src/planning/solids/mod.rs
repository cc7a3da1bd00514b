//! A set of solid boxes (plus the table) with a bounding-volume hierarchy,
//! and distance queries between it and the arm's parts. The planner's
//! [`KnownWorld`](super::KnownWorld) is one; the sensor's private truth
//! about the hidden obstacles is another.

use super::arm_shape::{Part, PartShape, segment_point_distance};
use crate::convert::{obstacle_pose, yaw_pose};
use crate::scene::mesh::MeshData;
use crate::scene::{Obstacle, Shape as ObstacleShape, Table};
use nalgebra::Point3;
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose, Vector};
use parry3d::partitioning::{Bvh, BvhNode};
use parry3d::shape::{Ball, Capsule, Cuboid, Cylinder, Shape, TriMesh, TriMeshFlags};
use std::ops::Range;
use std::sync::Arc;

mod distance;
#[cfg(test)]
mod tests;

use distance::distance;
pub(crate) use distance::{aabb_gap, box_box_distance, prism_distance, surface_distance};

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
