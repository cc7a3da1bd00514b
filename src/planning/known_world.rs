//! What the planner knows about the world: the table, and the obstacles (or
//! the surface points of them) the sensor has reported, less what its
//! occupancy map freed again. It starts with no obstacles: the free-space assumption.
//! Hidden obstacles never enter here except through a [`Discovery`].

use super::patch::{covers, patch};
use super::solids::{Solid, SolidSet};
use crate::scene::{Obstacle, Table};
use parry3d::math::Vector;
use rustc_hash::FxHashMap as HashMap;
use std::ops::Range;

/// The solids the planner knows are plain [`Solid`]s.
pub type KnownSolid = Solid;

/// A point of sensed surface: where a return landed, and the voxel of the
/// sensor's occupancy map it landed in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// The voxel, as integer grid coordinates (see [`Discovery::Voxels`]).
    pub cell: [i32; 3],
    /// Where, in the table frame.
    pub at: Vector,
}

/// What a sensor reports.
#[derive(Debug, Clone, PartialEq)]
pub enum Discovery {
    /// What changed in the sensor's occupancy map, as integer grid
    /// coordinates of `voxel` edge length (voxel `k` spans
    /// `[k, k + 1) * voxel`), and the sensed surface in the occupied
    /// voxels, which is what the planner knows of them.
    Voxels {
        /// Edge length of the voxels.
        voxel: f64,
        /// Voxels that are now occupied.
        cells: Vec<[i32; 3]>,
        /// Voxels known before that the map no longer holds occupied: the
        /// planner forgets their points.
        freed: Vec<[i32; 3]>,
        /// Surface points occupied voxels gained.
        points: Vec<SurfacePoint>,
        /// How far the box around a voxel's points is grown on every
        /// side: chosen by the sensor so that keeping the margin from the
        /// boxes keeps it from the surface between the points.
        cover: f64,
    },
    /// A whole box.
    Box(Obstacle),
}

impl Discovery {
    /// What a sensor that knew whole voxels would report: `cells` occupied
    /// and `freed` freed, each occupied voxel as one point at its centre
    /// grown by half a voxel, which is the cube of the voxel itself.
    pub fn whole_voxels(voxel: f64, cells: Vec<[i32; 3]>, freed: Vec<[i32; 3]>) -> Self {
        let points = cells
            .iter()
            .map(|&cell| SurfacePoint {
                cell,
                at: Vector::from_array(cell.map(|k| ((k as f64 + 0.5) * voxel) as f32)),
            })
            .collect();
        Discovery::Voxels {
            voxel,
            cells,
            freed,
            points,
            cover: 0.5 * voxel,
        }
    }
}

/// How one discovery changed the known solids.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WorldChange {
    /// The indices of the solids it added.
    pub added: Range<usize>,
    /// The indices of the solids it removed whose space no added solid
    /// covers: costs near them may fall.
    pub removed: Vec<usize>,
    /// The indices of the solids it replaced by a larger one (a voxel's
    /// box grown by new points): nothing they blocked becomes free.
    pub replaced: Vec<usize>,
}

/// One voxel the planner knows: the sensed points in it, and the solid
/// around them.
#[derive(Debug, Clone)]
struct KnownVoxel {
    points: Vec<Vector>,
    solid: usize,
}

/// The table and the known obstacles.
#[derive(Debug, Clone)]
pub struct KnownWorld {
    solids: SolidSet,
    /// The known voxels, so that new points grow a voxel's solid and a
    /// freed voxel takes it out.
    voxels: HashMap<[i32; 3], KnownVoxel>,
    /// The voxel of each solid (none for whole boxes).
    cells: Vec<Option<[i32; 3]>>,
}

impl KnownWorld {
    /// A world with the table and no obstacles.
    pub fn new(table: &Table) -> Self {
        Self {
            solids: SolidSet::new(table),
            voxels: HashMap::default(),
            cells: Vec::new(),
        }
    }

    /// The known solids (boxes and surface patches) with the table, for
    /// queries.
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

    /// The voxel solid `i` is the surface patch of (none for a whole box).
    pub fn voxels_of(&self, i: usize) -> &[[i32; 3]] {
        self.cells[i].as_slice()
    }

    /// Adds what a sensor found and takes out what it freed. A voxel is
    /// known as the box around its points (see [`patch`]): new points
    /// replace it by the box around them all, a freed voxel takes it out.
    pub fn add(&mut self, discovery: &Discovery) -> WorldChange {
        let first = self.solids.solids().len();
        let mut removed = Vec::new();
        let mut replaced = Vec::new();
        match discovery {
            Discovery::Voxels {
                freed,
                points,
                cover,
                ..
            } => {
                for c in freed {
                    if let Some(v) = self.voxels.remove(c)
                        && self.solids.is_live(v.solid)
                    {
                        self.solids.remove(v.solid);
                        removed.push(v.solid);
                    }
                }
                // Each voxel's new points, in the order the voxels came.
                let mut grown: Vec<([i32; 3], Vec<Vector>)> = Vec::new();
                for p in points {
                    match grown.iter_mut().find(|(c, _)| *c == p.cell) {
                        Some((_, list)) => list.push(p.at),
                        None => grown.push((p.cell, vec![p.at])),
                    }
                }
                for (cell, new_points) in grown {
                    let index = self.solids.solids().len();
                    let old = self.voxels.get(&cell).map(|v| v.solid);
                    let v = self.voxels.entry(cell).or_insert(KnownVoxel {
                        points: Vec::new(),
                        solid: index,
                    });
                    v.points.extend(new_points);
                    v.solid = index;
                    let own = v.points.clone();
                    let mut near = own.clone();
                    for axis in 0..3 {
                        for side in [-1, 1] {
                            let mut c = cell;
                            c[axis] += side;
                            if let Some(n) = self.voxels.get(&c) {
                                near.extend_from_slice(&n.points);
                            }
                        }
                    }
                    let solid = patch(&own, &near, *cover as f32);
                    if let Some(old) = old {
                        let covered = covers(&solid, &self.solids.solids()[old]);
                        self.solids.remove(old);
                        if covered {
                            replaced.push(old);
                        } else {
                            removed.push(old);
                        }
                    }
                    self.cells.push(Some(cell));
                    self.solids.push(solid);
                }
                removed.sort_unstable();
                replaced.sort_unstable();
            }
            Discovery::Box(o) => {
                self.cells.push(None);
                self.solids.push(Solid::from_obstacle(o));
            }
        }
        WorldChange {
            added: first..self.solids.solids().len(),
            removed,
            replaced,
        }
    }
}
