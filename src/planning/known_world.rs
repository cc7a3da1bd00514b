//! What the planner knows about the world: the table, and the obstacles (or
//! pieces of them) the sensor has reported, less what its occupancy map
//! freed again. It starts with no obstacles: the free-space assumption.
//! Hidden obstacles never enter here except through a [`Discovery`].

use super::solids::{Solid, SolidSet};
use crate::convert::yaw_pose;
use crate::scene::{Obstacle, Table};
use nalgebra::Point3;
use parry3d::math::Vector;
use std::collections::{HashMap, HashSet};
use std::ops::Range;

/// The solids the planner knows are plain [`Solid`]s.
pub type KnownSolid = Solid;

/// What a sensor reports.
#[derive(Debug, Clone, PartialEq)]
pub enum Discovery {
    /// What changed in the sensor's occupancy map, as integer grid
    /// coordinates of `voxel` edge length (voxel `k` spans
    /// `[k, k + 1) * voxel`).
    Voxels {
        /// Edge length of the voxels.
        voxel: f64,
        /// Voxels that are now occupied.
        cells: Vec<[i32; 3]>,
        /// Voxels known before that the map no longer holds occupied.
        freed: Vec<[i32; 3]>,
    },
    /// A whole box.
    Box(Obstacle),
}

/// How one discovery changed the known solids.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WorldChange {
    /// The indices of the solids it added.
    pub added: Range<usize>,
    /// The first of `added` that holds newly known space: those before it
    /// are what stays of the removed solids, meshed again.
    pub new_from: usize,
    /// The indices of the solids it removed (the pieces of them that stay
    /// occupied are among the added ones).
    pub removed: Vec<usize>,
}

/// The table and the known obstacles.
#[derive(Debug, Clone)]
pub struct KnownWorld {
    solids: SolidSet,
    /// The solid each known voxel is part of, so that one seen again adds
    /// nothing and a freed one takes its solid apart.
    voxels: HashMap<[i32; 3], usize>,
    /// The voxels of each solid (empty for whole boxes).
    members: Vec<Vec<[i32; 3]>>,
}

impl KnownWorld {
    /// A world with the table and no obstacles.
    pub fn new(table: &Table) -> Self {
        Self {
            solids: SolidSet::new(table),
            voxels: HashMap::new(),
            members: Vec::new(),
        }
    }

    /// The known solids (boxes and voxels) with the table, for queries.
    pub fn solid_set(&self) -> &SolidSet {
        &self.solids
    }

    /// The known obstacle solids, in discovery order, removed ones
    /// included (see [`SolidSet::is_live`]).
    pub fn solids(&self) -> &[Solid] {
        self.solids.solids()
    }

    /// The known obstacle solids still known (not removed).
    pub fn live_solids(&self) -> impl Iterator<Item = &Solid> {
        let set = &self.solids;
        set.solids()
            .iter()
            .enumerate()
            .filter(|(i, _)| set.is_live(*i))
            .map(|(_, s)| s)
    }

    /// The voxels of solid `i` (none for a whole box).
    pub fn voxels_of(&self, i: usize) -> &[[i32; 3]] {
        &self.members[i]
    }

    /// Adds what a sensor found and takes out what it freed. A freed
    /// voxel's solid is removed and the rest of its voxels come back as new
    /// solids.
    pub fn add(&mut self, discovery: &Discovery) -> WorldChange {
        let first = self.solids.solids().len();
        let mut new_from = first;
        let mut removed = Vec::new();
        match discovery {
            Discovery::Voxels {
                voxel,
                cells,
                freed,
            } => {
                for c in freed {
                    if let Some(i) = self.voxels.remove(c)
                        && self.solids.is_live(i)
                    {
                        self.solids.remove(i);
                        removed.push(i);
                    }
                }
                removed.sort_unstable();
                // What stays of the removed solids, then what is new, meshed
                // apart: what stays can block nothing it did not block.
                let mut kept: Vec<[i32; 3]> = Vec::new();
                for &i in &removed {
                    for &c in &self.members[i] {
                        if self.voxels.remove(&c).is_some() {
                            kept.push(c);
                        }
                    }
                }
                self.push_voxels(&kept, *voxel);
                new_from = self.solids.solids().len();
                let mut taken = HashSet::new();
                let fresh: Vec<[i32; 3]> = cells
                    .iter()
                    .copied()
                    .filter(|c| !self.voxels.contains_key(c) && taken.insert(*c))
                    .collect();
                self.push_voxels(&fresh, *voxel);
            }
            Discovery::Box(o) => {
                self.members.push(Vec::new());
                self.solids.push(Solid::from_obstacle(o));
            }
        }
        WorldChange {
            added: first..self.solids.solids().len(),
            new_from,
            removed,
        }
    }

    /// Adds `cells` (none of them known) as few boxes.
    fn push_voxels(&mut self, cells: &[[i32; 3]], voxel: f64) {
        // Fewer, larger boxes make every later distance query cheaper;
        // their union is exactly the cells.
        for (lo, hi) in merge_cells(cells) {
            let corner = |c: [i32; 3]| Point3::new(c[0] as f64, c[1] as f64, c[2] as f64) * voxel;
            let (a, b) = (corner(lo), corner([hi[0] + 1, hi[1] + 1, hi[2] + 1]));
            let center = nalgebra::center(&a, &b);
            let half = (b - a) * 0.5;
            let index = self.solids.solids().len();
            let mut members = Vec::new();
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        self.voxels.insert([x, y, z], index);
                        members.push([x, y, z]);
                    }
                }
            }
            self.members.push(members);
            self.solids.push(Solid::new(
                Vector::new(half.x as f32, half.y as f32, half.z as f32),
                yaw_pose(&center, 0.0),
            ));
        }
    }
}

/// Greedy meshing: covers `cells` exactly with few boxes, each given by its
/// lowest and highest cell (inclusive). Deterministic: cells are taken in
/// sorted order and every box grows along x, then y, then z.
fn merge_cells(cells: &[[i32; 3]]) -> Vec<([i32; 3], [i32; 3])> {
    let mut sorted = cells.to_vec();
    sorted.sort_unstable_by_key(|c| [c[2], c[1], c[0]]);
    let mut left: HashSet<[i32; 3]> = sorted.iter().copied().collect();
    let mut boxes = Vec::new();
    for &start in &sorted {
        if !left.contains(&start) {
            continue;
        }
        let mut hi = start;
        while left.contains(&[hi[0] + 1, start[1], start[2]]) {
            hi[0] += 1;
        }
        let x_end = hi[0];
        let row = |y: i32, z: i32, left: &HashSet<[i32; 3]>| {
            (start[0]..=x_end).all(|x| left.contains(&[x, y, z]))
        };
        while row(hi[1] + 1, start[2], &left) {
            hi[1] += 1;
        }
        let y_end = hi[1];
        while (start[1]..=y_end).all(|y| row(y, hi[2] + 1, &left)) {
            hi[2] += 1;
        }
        for z in start[2]..=hi[2] {
            for y in start[1]..=hi[1] {
                for x in start[0]..=hi[0] {
                    left.remove(&[x, y, z]);
                }
            }
        }
        boxes.push((start, hi));
    }
    boxes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merged_boxes_cover_exactly_the_cells() {
        let mut cells = Vec::new();
        for x in 0..5 {
            for y in 0..3 {
                cells.push([x, y, 0]);
            }
        }
        cells.push([7, 7, 7]);
        cells.push([0, 0, 1]);
        let boxes = merge_cells(&cells);
        let mut covered = HashSet::new();
        for (lo, hi) in &boxes {
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        assert!(covered.insert([x, y, z]), "boxes overlap");
                    }
                }
            }
        }
        let want: HashSet<[i32; 3]> = cells.iter().copied().collect();
        assert_eq!(covered, want);
        assert_eq!(boxes.len(), 3);
    }
}
