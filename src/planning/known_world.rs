//! What the planner knows about the world: the table, and the obstacles (or
//! pieces of them) the sensor has reported. It starts with no obstacles: the
//! free-space assumption. Hidden obstacles never enter here except through
//! a [`Discovery`].

use super::arm_shape::Part;
use crate::convert::yaw_pose;
use crate::scene::{Obstacle, Table};
use nalgebra::Point3;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Pose, Vector};
use parry3d::partitioning::{Bvh, BvhNode};
use parry3d::shape::Cuboid;
use std::collections::HashSet;

/// What a sensor reports.
#[derive(Debug, Clone, PartialEq)]
pub enum Discovery {
    /// Voxels of seen obstacle surface, as integer grid coordinates of
    /// `voxel` edge length (voxel `k` spans `[k, k + 1) * voxel`).
    Voxels {
        /// Edge length of the voxels.
        voxel: f64,
        /// Grid coordinates.
        cells: Vec<[i32; 3]>,
    },
    /// A whole box.
    Box(Obstacle),
}

/// One known solid: a box, either a whole obstacle or a voxel.
#[derive(Debug, Clone)]
pub struct KnownSolid {
    /// Its shape.
    pub cuboid: Cuboid,
    /// Where it is.
    pub pose: Pose,
    /// Its bounding box.
    pub aabb: Aabb,
}

/// The table and the known obstacles, with a bounding-volume hierarchy so
/// that distance queries cost little more with many obstacles than with
/// few.
#[derive(Debug, Clone)]
pub struct KnownWorld {
    table: KnownSolid,
    solids: Vec<KnownSolid>,
    bvh: Bvh,
    voxels: HashSet<[i32; 3]>,
    boxes: Vec<Obstacle>,
}

impl KnownWorld {
    /// A world with the table and no obstacles.
    pub fn new(table: &Table) -> Self {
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
        Self {
            table: solid(Cuboid::new(half), yaw_pose(&center, 0.0)),
            solids: Vec::new(),
            bvh: Bvh::new(),
            voxels: HashSet::new(),
            boxes: Vec::new(),
        }
    }

    /// The known obstacle solids (boxes and voxels), in discovery order.
    pub fn solids(&self) -> &[KnownSolid] {
        &self.solids
    }

    /// The whole boxes reported so far.
    pub fn boxes(&self) -> &[Obstacle] {
        &self.boxes
    }

    /// Number of distinct voxels reported so far.
    pub fn voxel_count(&self) -> usize {
        self.voxels.len()
    }

    /// Adds what a sensor found; returns the indices of the solids that are
    /// new (a voxel seen again adds nothing).
    pub fn add(&mut self, discovery: &Discovery) -> std::ops::Range<usize> {
        let first = self.solids.len();
        match discovery {
            Discovery::Voxels { voxel, cells } => {
                let h = (0.5 * voxel) as f32;
                for &c in cells {
                    if self.voxels.insert(c) {
                        let center = Point3::new(
                            (c[0] as f64 + 0.5) * voxel,
                            (c[1] as f64 + 0.5) * voxel,
                            (c[2] as f64 + 0.5) * voxel,
                        );
                        self.push(solid(Cuboid::new(Vector::splat(h)), yaw_pose(&center, 0.0)));
                    }
                }
            }
            Discovery::Box(o) => {
                self.boxes.push(o.clone());
                self.push(obstacle_solid(o));
            }
        }
        first..self.solids.len()
    }

    fn push(&mut self, s: KnownSolid) {
        self.bvh.insert(s.aabb, self.solids.len() as u32);
        self.solids.push(s);
    }

    /// The smallest distance from any of `parts` to the table or a known
    /// solid, capped at `cap` (anything farther reads as `cap`). Parts that
    /// may touch the table (the column) are measured against obstacles only.
    pub fn clearance(&self, parts: &[Part], cap: f32) -> f32 {
        let mut best = cap;
        for part in parts {
            if !part.may_touch_table() {
                best = best.min(distance(part, &self.table, best));
            }
            if self.solids.is_empty() {
                continue;
            }
            let aabb = part.aabb();
            let found = self.bvh.find_best(
                best,
                |node: &BvhNode, _| aabb_gap(&aabb, &node.aabb()),
                |leaf, best_so_far| Some(distance(part, &self.solids[leaf as usize], best_so_far)),
            );
            if let Some((_, d)) = found {
                best = best.min(d);
            }
            if best <= 0.0 {
                return 0.0;
            }
        }
        best
    }

    /// The smallest distance from `parts` to the solids `range` only (the
    /// newly added ones), capped at `cap`.
    pub fn clearance_to(&self, parts: &[Part], range: std::ops::Range<usize>, cap: f32) -> f32 {
        let mut best = cap;
        for part in parts {
            let aabb = part.aabb();
            for s in &self.solids[range.clone()] {
                if aabb_gap(&aabb, &s.aabb) < best {
                    best = best.min(distance(part, s, best));
                }
            }
        }
        best
    }

    /// The bounding box of the solids `range`.
    pub fn aabb_of(&self, range: std::ops::Range<usize>) -> Option<Aabb> {
        let mut it = self.solids[range].iter();
        let first = it.next()?.aabb;
        Some(it.fold(first, |acc, s| acc.merged(&s.aabb)))
    }
}

/// The solid of a whole obstacle box.
pub fn obstacle_solid(o: &Obstacle) -> KnownSolid {
    let h = o.size.map(|v| (0.5 * v) as f32);
    solid(
        Cuboid::new(Vector::new(h[0], h[1], h[2])),
        yaw_pose(&Point3::from(o.center), o.yaw_deg.to_radians()),
    )
}

fn solid(cuboid: Cuboid, pose: Pose) -> KnownSolid {
    use parry3d::shape::Shape;
    let aabb = cuboid.compute_aabb(&pose);
    KnownSolid { cuboid, pose, aabb }
}

/// Exact distance between a part and a solid; `limit` lets the caller skip
/// work when the boxes already prove the pair is farther.
fn distance(part: &Part, s: &KnownSolid, limit: f32) -> f32 {
    if aabb_gap(&part.aabb(), &s.aabb) >= limit {
        return limit;
    }
    // Capsule-cuboid and cuboid-cuboid are supported pairs, so this never
    // fails; treat a failure as contact, the safe answer.
    parry3d::query::distance(&part.pose, part.shape(), &s.pose, &s.cuboid)
        .map(|d| d.distance)
        .unwrap_or(0.0)
}

/// A lower bound on the distance between anything in `a` and anything in `b`.
pub fn aabb_gap(a: &Aabb, b: &Aabb) -> f32 {
    let gap = (a.mins - b.maxs).max(b.mins - a.maxs).max(Vector::ZERO);
    gap.length()
}
