//! What the planner knows about the world: the table, and the obstacles (or
//! the surface points of them) the sensor has reported, less what its
//! occupancy map freed again. It starts with no obstacles: the free-space assumption.
//! Hidden obstacles never enter here except through a [`Discovery`].

use super::patch::{covers, patch_at, yaw_of};
use super::solids::{Solid, SolidSet};
use super::tile::{VoxelPatch, cells_of, merge, tile_of};
use crate::scene::{Obstacle, Table};
use parry3d::math::Vector;
use rustc_hash::FxHashMap as HashMap;
use std::ops::Range;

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
    /// A whole box reported before (`was`, as it was reported) that has
    /// moved: it stands at `now`, or is gone (`None`).
    Moved {
        /// The box as the planner knew it.
        was: Obstacle,
        /// Where it stands now.
        now: Option<Obstacle>,
    },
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

/// One voxel the planner knows: the sensed points in it, and the patch
/// around them (which merging may join to others of its tile).
#[derive(Debug, Clone)]
struct KnownVoxel {
    points: Vec<Vector>,
    yaw: f32,
    patch: Solid,
}

/// The table and the known obstacles.
#[derive(Debug, Clone)]
pub struct KnownWorld {
    solids: SolidSet,
    /// The known voxels, so that new points grow a voxel's patch and a
    /// freed voxel takes it out.
    voxels: HashMap<[i32; 3], KnownVoxel>,
    /// The live solids of each tile of voxels (see [`tile`](super::tile)).
    tiles: HashMap<[i32; 3], Vec<usize>>,
    /// The voxels each solid stands for (none for whole boxes).
    cells: Vec<Vec<[i32; 3]>>,
}

impl KnownWorld {
    /// A world with the table and no obstacles.
    #[must_use]
    pub fn new(table: &Table) -> Self {
        Self {
            solids: SolidSet::new(table),
            voxels: HashMap::default(),
            tiles: HashMap::default(),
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

    /// The voxels solid `i` stands for (none for a whole box).
    pub fn voxels_of(&self, i: usize) -> &[[i32; 3]] {
        &self.cells[i]
    }

    /// Adds what a sensor found and takes out what it freed. A voxel is
    /// known by the box around its points; the boxes of a tile of voxels
    /// merge where they make one plate. A tile whose voxels gained points or were
    /// freed has its boxes made again.
    pub fn add(&mut self, discovery: &Discovery) -> WorldChange {
        let first = self.solids.solids().len();
        let mut removed = Vec::new();
        let mut replaced = Vec::new();
        match discovery {
            Discovery::Voxels {
                voxel,
                freed,
                points,
                cover,
                ..
            } => {
                let cover = *cover as f32;
                let mut touched: Vec<[i32; 3]> = Vec::new();
                let mut touch = |cell: [i32; 3]| {
                    let t = tile_of(cell);
                    if !touched.contains(&t) {
                        touched.push(t);
                    }
                };
                for c in freed {
                    if self.voxels.remove(c).is_some() {
                        touch(*c);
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
                    let mut own = self
                        .voxels
                        .remove(&cell)
                        .map(|v| v.points)
                        .unwrap_or_default();
                    own.extend(new_points);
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
                    let yaw = yaw_of(&own, &near);
                    let patch = patch_at(&own, &near, *voxel as f32, yaw, cover);
                    self.voxels.insert(
                        cell,
                        KnownVoxel {
                            points: own,
                            yaw,
                            patch,
                        },
                    );
                    touch(cell);
                }
                for t in touched {
                    self.remake(t, cover, 0.5 * *voxel as f32, &mut removed, &mut replaced);
                }
                removed.sort_unstable();
                replaced.sort_unstable();
            }
            Discovery::Box(o) => {
                self.cells.push(Vec::new());
                self.solids.push(Solid::from_obstacle(o));
            }
            Discovery::Moved { was, now } => {
                let old = Solid::from_obstacle(was);
                let known = (0..self.cells.len()).find(|&i| {
                    self.cells[i].is_empty()
                        && self.solids.is_live(i)
                        && same_box(&self.solids.solids()[i], &old)
                });
                if let Some(i) = known {
                    self.solids.remove(i);
                    removed.push(i);
                }
                if let Some(o) = now {
                    self.cells.push(Vec::new());
                    self.solids.push(Solid::from_obstacle(o));
                }
            }
        }
        WorldChange {
            added: first..self.solids.solids().len(),
            removed,
            replaced,
        }
    }

    /// Makes the boxes of `tile` again from its voxels' patches. A box
    /// that comes out as it was keeps its index; one that an added box
    /// covers is `replaced`, any other `removed`.
    fn remake(
        &mut self,
        tile: [i32; 3],
        cover: f32,
        gap: f32,
        removed: &mut Vec<usize>,
        replaced: &mut Vec<usize>,
    ) {
        let patches: Vec<VoxelPatch> = cells_of(tile)
            .filter_map(|cell| {
                self.voxels.get(&cell).map(|v| VoxelPatch {
                    cell,
                    points: &v.points,
                    yaw: v.yaw,
                    solid: &v.patch,
                })
            })
            .collect();
        let plates = merge(&patches, cover, gap);
        let old = self.tiles.remove(&tile).unwrap_or_default();
        let mut kept = vec![false; old.len()];
        let mut now = Vec::with_capacity(plates.len());
        let first = self.solids.solids().len();
        for plate in plates {
            let same = old.iter().enumerate().position(|(k, &i)| {
                !kept[k]
                    && self.cells[i] == plate.cells
                    && same_box(&self.solids.solids()[i], &plate.solid)
            });
            match same {
                Some(k) => {
                    kept[k] = true;
                    now.push(old[k]);
                }
                None => {
                    now.push(self.solids.solids().len());
                    self.cells.push(plate.cells);
                    self.solids.push(plate.solid);
                }
            }
        }
        for (&i, _) in old.iter().zip(&kept).filter(|(_, kept)| !**kept) {
            let all = self.solids.solids();
            let covered = (first..all.len()).any(|j| covers(&all[j], &all[i]));
            self.solids.remove(i);
            if covered {
                replaced.push(i);
            } else {
                removed.push(i);
            }
        }
        if !now.is_empty() {
            self.tiles.insert(tile, now);
        }
    }
}

/// Whether two solids are the same solid.
fn same_box(a: &Solid, b: &Solid) -> bool {
    a.shape.same_as(&b.shape) && a.pose == b.pose
}
