//! A set of solid boxes (plus the table) with a bounding-volume hierarchy,
//! and distance queries between it and the arm's parts. The planner's
//! [`KnownWorld`](super::KnownWorld) is one; the sensor's private truth
//! about the hidden obstacles is another.

use super::arm_shape::Part;
use crate::convert::yaw_pose;
use crate::scene::{Obstacle, Table};
use nalgebra::Point3;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Pose, Vector};
use parry3d::partitioning::{Bvh, BvhNode};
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
    pub fn new(half: Vector, pose: Pose) -> Self {
        let cuboid = Cuboid::new(half);
        let aabb = cuboid.compute_aabb(&pose);
        Self { cuboid, pose, aabb }
    }

    /// The solid of an obstacle of the layout format.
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

/// The table and a growing list of solids.
#[derive(Debug, Clone)]
pub struct SolidSet {
    table: Option<Solid>,
    solids: Vec<Solid>,
    bvh: Bvh,
}

impl SolidSet {
    /// The table alone.
    pub fn new(table: &Table) -> Self {
        Self {
            table: Some(Solid::table(table)),
            solids: Vec::new(),
            bvh: Bvh::new(),
        }
    }

    /// Just `solids`, no table: to check motions against a few new solids.
    pub fn of(solids: &[Solid]) -> Self {
        let mut set = Self {
            table: None,
            solids: Vec::with_capacity(solids.len()),
            bvh: Bvh::new(),
        };
        for s in solids {
            set.push(s.clone());
        }
        set
    }

    /// The solids, in insertion order (the table is not among them).
    pub fn solids(&self) -> &[Solid] {
        &self.solids
    }

    /// Adds a solid.
    pub fn push(&mut self, s: Solid) {
        self.bvh.insert(s.aabb, self.solids.len() as u32);
        self.solids.push(s);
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
                best = best.min(distance(part, t, best));
            }
            if !self.solids.is_empty() {
                let aabb = part.aabb();
                let found = self.bvh.find_best(
                    best,
                    |node: &BvhNode, _| aabb_gap(&aabb, &node.aabb()),
                    |leaf, limit| Some(distance(part, &self.solids[leaf as usize], limit)),
                );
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
            for s in &self.solids[range.clone()] {
                if aabb_gap(&aabb, &s.aabb) < best {
                    best = best.min(distance(part, s, best));
                }
            }
        }
        best
    }

    /// The bounding box of the solids in `range`.
    pub fn aabb_of(&self, range: Range<usize>) -> Option<Aabb> {
        let mut it = self.solids[range].iter();
        let first = it.next()?.aabb;
        Some(it.fold(first, |acc, s| acc.merged(&s.aabb)))
    }
}

/// Exact distance between a part and a solid; `limit` lets the caller skip
/// work when the boxes already prove the pair is farther.
fn distance(part: &Part, s: &Solid, limit: f32) -> f32 {
    if aabb_gap(&part.aabb(), &s.aabb) >= limit {
        return limit;
    }
    // Capsule-cuboid and cuboid-cuboid are supported pairs, so this never
    // fails; were it to, contact is the safe answer.
    parry3d::query::distance(&part.pose, part.shape(), &s.pose, &s.cuboid)
        .map(|d| d.distance)
        .unwrap_or(0.0)
}

/// A lower bound on the distance between anything in `a` and anything in `b`.
pub fn aabb_gap(a: &Aabb, b: &Aabb) -> f32 {
    let gap = (a.mins - b.maxs).max(b.mins - a.maxs).max(Vector::ZERO);
    gap.length()
}
