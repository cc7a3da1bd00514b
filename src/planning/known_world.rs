//! What the planner knows about the world: the table, and the obstacles (or
//! pieces of them) the sensor has reported. It starts with no obstacles: the
//! free-space assumption. Hidden obstacles never enter here except through
//! a [`Discovery`].

use super::solids::{Solid, SolidSet};
use crate::convert::yaw_pose;
use crate::scene::{Obstacle, Table};
use nalgebra::Point3;
use parry3d::math::Vector;
use std::collections::HashSet;
use std::ops::Range;

/// The solids the planner knows are plain [`Solid`]s.
pub type KnownSolid = Solid;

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

/// The table and the known obstacles.
#[derive(Debug, Clone)]
pub struct KnownWorld {
    solids: SolidSet,
    voxels: HashSet<[i32; 3]>,
    boxes: Vec<Obstacle>,
}

impl KnownWorld {
    /// A world with the table and no obstacles.
    pub fn new(table: &Table) -> Self {
        Self {
            solids: SolidSet::new(table),
            voxels: HashSet::new(),
            boxes: Vec::new(),
        }
    }

    /// The known solids (boxes and voxels) with the table, for queries.
    pub fn solid_set(&self) -> &SolidSet {
        &self.solids
    }

    /// The known obstacle solids, in discovery order.
    pub fn solids(&self) -> &[Solid] {
        self.solids.solids()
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
    pub fn add(&mut self, discovery: &Discovery) -> Range<usize> {
        let first = self.solids.solids().len();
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
                        self.solids
                            .push(Solid::new(Vector::splat(h), yaw_pose(&center, 0.0)));
                    }
                }
            }
            Discovery::Box(o) => {
                self.boxes.push(o.clone());
                self.solids.push(Solid::from_obstacle(o));
            }
        }
        first..self.solids.solids().len()
    }
}
