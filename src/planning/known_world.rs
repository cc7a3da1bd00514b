//! What the planner knows about the world: the table, and the obstacles (or
//! the surface points of them) the sensor has reported, less what its
//! occupancy map freed again. It starts with no obstacles: the free-space assumption.
//! Hidden obstacles never enter here except through a [`Discovery`].

use super::solids::{Solid, SolidSet};
use crate::scene::{Obstacle, Table};
use parry3d::math::{Pose, Rot3, Vector};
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

/// The upright box around `points`, turned to the yaw most of the lines
/// from each of them to its nearest neighbour among `near` (the points
/// with those of the voxels around) run along, grown by `cover` on every
/// side.
///
/// A perfect sensor samples a box's faces on a grid along its edges, so
/// a point's nearest neighbour is along one of the box's axes, and at that
/// yaw the box around a voxel's points lies inside the obstacle (the box
/// around points on a box's surface, in its frame): the known surface
/// stands no more than `cover` proud of the true one. The neighbouring
/// voxels' points are there because a voxel's own few can be too few to
/// tell. Not the smallest footprint: on a top face, a footprint clipped by
/// the voxel can be smallest at another yaw, and stand out of the face.
/// For noisy points any yaw is as good as another: the box holds them.
fn patch(points: &[Vector], near: &[Vector], cover: f32) -> Solid {
    const BINS: usize = 900;
    let quarter = std::f32::consts::FRAC_PI_2;
    let bin = |yaw: f32| ((yaw / quarter * BINS as f32) as usize).min(BINS - 1);
    let mut votes = [0u16; BINS];
    let mut yaws: Vec<f32> = Vec::new();
    for a in points {
        // Points stacked (along a vertical edge) say nothing of the yaw.
        let nearest = near
            .iter()
            .map(|b| (b.x - a.x, b.y - a.y))
            .filter(|(dx, dy)| dx * dx + dy * dy >= 1e-6)
            .min_by(|p, q| (p.0 * p.0 + p.1 * p.1).total_cmp(&(q.0 * q.0 + q.1 * q.1)));
        if let Some((dx, dy)) = nearest {
            let yaw = dy.atan2(dx).rem_euclid(quarter);
            votes[bin(yaw)] = votes[bin(yaw)].saturating_add(1);
            yaws.push(yaw);
        }
    }
    // A bin and its neighbours, so that rounding at a bin's edge does not
    // split one direction's votes.
    let around = |k: usize| [(k + BINS - 1) % BINS, k, (k + 1) % BINS];
    let score = |k: usize| around(k).iter().map(|&j| votes[j] as u32).sum::<u32>();
    let yaw = (0..BINS)
        .max_by_key(|&k| (score(k), std::cmp::Reverse(k)))
        .filter(|&k| score(k) > 0)
        .and_then(|k| yaws.iter().copied().find(|&y| around(k).contains(&bin(y))))
        .unwrap_or(0.0);
    let extent = |yaw: f32| {
        let (s, c) = yaw.sin_cos();
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in points {
            let local = [c * p.x + s * p.y, -s * p.x + c * p.y, p.z];
            for k in 0..3 {
                lo[k] = lo[k].min(local[k]);
                hi[k] = hi[k].max(local[k]);
            }
        }
        (lo, hi)
    };
    let (lo, hi) = extent(yaw);
    let (s, c) = yaw.sin_cos();
    let mid = [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]),
        0.5 * (lo[2] + hi[2]),
    ];
    let center = Vector::new(c * mid[0] - s * mid[1], s * mid[0] + c * mid[1], mid[2]);
    let half = Vector::new(
        0.5 * (hi[0] - lo[0]) + cover,
        0.5 * (hi[1] - lo[1]) + cover,
        0.5 * (hi[2] - lo[2]) + cover,
    );
    Solid::new(half, Pose::from_parts(center, Rot3::from_rotation_z(yaw)))
}

/// Whether solid `outer` holds all of solid `inner` (both boxes).
fn covers(outer: &Solid, inner: &Solid) -> bool {
    let h = inner.cuboid.half_extents;
    let slack = 1e-6;
    (0..8).all(|k| {
        let corner = Vector::new(
            if k & 1 == 0 { -h.x } else { h.x },
            if k & 2 == 0 { -h.y } else { h.y },
            if k & 4 == 0 { -h.z } else { h.z },
        );
        let local = outer
            .pose
            .inverse_transform_point(inner.pose.transform_point(corner));
        let o = outer.cuboid.half_extents;
        local.x.abs() <= o.x + slack && local.y.abs() <= o.y + slack && local.z.abs() <= o.z + slack
    })
}
