//! A sensed voxel's patch: the box the planner knows in place of the
//! voxel, around the points where the sensor's returns landed in it.

use super::solids::Solid;
use parry3d::math::{Pose, Rot3, Vector};

/// The yaw of the upright patch around `points`: the one most of the
/// lines from each of them to its nearest neighbour among `near` (the
/// points with those of the voxels around) run along.
///
/// A perfect sensor samples a box's faces on a grid along its edges, so
/// a point's nearest neighbour is along one of the box's axes, and at that
/// yaw the box around a voxel's points lies inside the obstacle (the box
/// around points on a box's surface, in its frame): the known surface
/// stands no more than the cover proud of the true one. The neighbouring
/// voxels' points are there because a voxel's own few can be too few to
/// tell. Not the smallest footprint: on a top face, a footprint clipped by
/// the voxel can be smallest at another yaw, and stand out of the face.
/// For noisy points any yaw is as good as another: the box holds them.
pub fn yaw_of(points: &[Vector], near: &[Vector]) -> f32 {
    let vote = Vote::of(points, near);
    // Only a voted bin and its neighbours score above zero: the best of
    // them is the best of all bins.
    vote.best(vote.yaws.iter().flat_map(|&y| around(bin(y))))
}

/// Bins of the yaw's vote over a quarter turn.
const BINS: usize = 900;

/// The bin of `yaw` (in `[0, pi/2)`).
fn bin(yaw: f32) -> usize {
    ((yaw / std::f32::consts::FRAC_PI_2 * BINS as f32) as usize).min(BINS - 1)
}

/// A bin and its neighbours (the quarter turn wraps round), so that
/// rounding at a bin's edge does not split one direction's votes.
fn around(k: usize) -> [usize; 3] {
    [(k + BINS - 1) % BINS, k, (k + 1) % BINS]
}

/// The votes of [`yaw_of`]: per point, the yaw of the line to its nearest
/// neighbour, binned.
struct Vote {
    votes: [u16; BINS],
    yaws: Vec<f32>,
}

impl Vote {
    fn of(points: &[Vector], near: &[Vector]) -> Self {
        let mut vote = Self {
            votes: [0; BINS],
            yaws: Vec::new(),
        };
        let index = (near.len() > SCAN_UP_TO).then(|| Grid::of(near)).flatten();
        for a in points {
            let nearest = match &index {
                Some(grid) => grid.nearest(*a, near),
                None => nearest_by_scan(*a, near),
            };
            if let Some((dx, dy)) = nearest {
                let yaw = dy.atan2(dx).rem_euclid(std::f32::consts::FRAC_PI_2);
                vote.votes[bin(yaw)] = vote.votes[bin(yaw)].saturating_add(1);
                vote.yaws.push(yaw);
            }
        }
        vote
    }

    /// Bin `k`'s votes with its neighbours'.
    fn score(&self, k: usize) -> u32 {
        around(k).iter().map(|&j| u32::from(self.votes[j])).sum()
    }

    /// The first yaw voted into the best-scoring of `bins` (the lowest bin
    /// among equals) or its neighbours; 0 when none has a vote.
    fn best(&self, bins: impl Iterator<Item = usize>) -> f32 {
        bins.max_by_key(|&k| (self.score(k), std::cmp::Reverse(k)))
            .filter(|&k| self.score(k) > 0)
            .and_then(|k| {
                self.yaws
                    .iter()
                    .copied()
                    .find(|&y| around(k).contains(&bin(y)))
            })
            .unwrap_or(0.0)
    }
}

/// Up to this many neighbours a scan is quicker than the grid.
const SCAN_UP_TO: usize = 48;

/// Offsets within this (squared, m²: 1 mm) are points stacked, along a
/// vertical edge, which say nothing of the yaw.
const STACKED: f32 = 1e-6;

/// The offset, seen from above, from `a` to its nearest neighbour among
/// `near` that is not stacked on it; the first of `near` among equals.
fn nearest_by_scan(a: Vector, near: &[Vector]) -> Option<(f32, f32)> {
    near.iter()
        .map(|b| (b.x - a.x, b.y - a.y))
        .filter(|(dx, dy)| dx * dx + dy * dy >= STACKED)
        .min_by(|p, q| (p.0 * p.0 + p.1 * p.1).total_cmp(&(q.0 * q.0 + q.1 * q.1)))
}

/// Edge of a [`Grid`] cell, m: about the spacing of a perfect sensor's
/// samples, so that a ring or two of cells holds a point's neighbours.
const GRID_CELL: f32 = 0.005;

/// The points of `near` binned by where they stand seen from above, so
/// that a point's nearest neighbour is found among the cells around it.
/// Finds what [`nearest_by_scan`] finds, to the bit: the same offsets,
/// computed the same way, and the same one among equals.
struct Grid {
    /// The lowest cell's key, and how many cells the grid spans each way.
    lo: (i32, i32),
    size: (i32, i32),
    /// Cell `k`'s points are `order[start[k]..start[k + 1]]` (cells row by
    /// row along x), each cell's in the order of `near`.
    start: Vec<u32>,
    order: Vec<u32>,
}

/// Most cells a grid spans: points spread wider than this (metres of
/// noise) are scanned instead.
const MAX_GRID_CELLS: i64 = 1 << 14;

impl Grid {
    fn key(p: Vector) -> (i32, i32) {
        (
            (p.x / GRID_CELL).floor() as i32,
            (p.y / GRID_CELL).floor() as i32,
        )
    }

    /// The grid of `near`, or `None` where it would span too many cells.
    fn of(near: &[Vector]) -> Option<Self> {
        let keys: Vec<(i32, i32)> = near.iter().map(|&b| Self::key(b)).collect();
        let (mut lo, mut hi) = ((i32::MAX, i32::MAX), (i32::MIN, i32::MIN));
        for &k in &keys {
            lo = (lo.0.min(k.0), lo.1.min(k.1));
            hi = (hi.0.max(k.0), hi.1.max(k.1));
        }
        let size = (
            i64::from(hi.0) - i64::from(lo.0) + 1,
            i64::from(hi.1) - i64::from(lo.1) + 1,
        );
        if keys.is_empty() || size.0 * size.1 > MAX_GRID_CELLS {
            return None;
        }
        let size = (size.0 as i32, size.1 as i32);
        let slot = |k: (i32, i32)| ((k.1 - lo.1) * size.0 + (k.0 - lo.0)) as usize;
        let cells = (size.0 * size.1) as usize;
        let mut start = vec![0u32; cells + 1];
        for &k in &keys {
            start[slot(k) + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; keys.len()];
        for (i, &k) in keys.iter().enumerate() {
            let c = slot(k);
            order[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        Some(Self {
            lo,
            size,
            start,
            order,
        })
    }

    /// Cell `(i, j)`'s points, none outside the grid.
    fn cell(&self, i: i32, j: i32) -> &[u32] {
        let (x, y) = (i - self.lo.0, j - self.lo.1);
        if x < 0 || y < 0 || x >= self.size.0 || y >= self.size.1 {
            return &[];
        }
        let c = (y * self.size.0 + x) as usize;
        &self.order[self.start[c] as usize..self.start[c + 1] as usize]
    }

    fn nearest(&self, a: Vector, near: &[Vector]) -> Option<(f32, f32)> {
        let (ci, cj) = Self::key(a);
        // Rings of cells around `a`'s, out to the farthest cell held.
        let hi = (self.lo.0 + self.size.0 - 1, self.lo.1 + self.size.1 - 1);
        let last = [ci - self.lo.0, hi.0 - ci, cj - self.lo.1, hi.1 - cj]
            .into_iter()
            .max()
            .unwrap_or(0)
            .max(0);
        // The best so far: its squared distance, its index, its offset.
        let mut best: Option<(f32, u32, (f32, f32))> = None;
        for r in 0..=last {
            for di in -r..=r {
                // The ring's cells only: its edges, or the whole row at
                // its top and bottom.
                let step = if di.abs() == r { 1 } else { (2 * r).max(1) };
                let mut dj = -r;
                while dj <= r {
                    for &i in self.cell(ci + di, cj + dj) {
                        let b = near[i as usize];
                        let (dx, dy) = (b.x - a.x, b.y - a.y);
                        let d2 = dx * dx + dy * dy;
                        if d2 < STACKED {
                            continue;
                        }
                        let better = best.is_none_or(|(bd, bi, _)| {
                            d2.total_cmp(&bd).then(i.cmp(&bi)) == std::cmp::Ordering::Less
                        });
                        if better {
                            best = Some((d2, i, (dx, dy)));
                        }
                    }
                    dj += step;
                }
            }
            // Every point beyond ring `r` is at least `r` cells away; a
            // micrometre spares the bound the rounding of the offsets.
            if let Some((bd, _, _)) = best
                && bd.sqrt() < r as f32 * GRID_CELL - 1e-6
            {
                break;
            }
        }
        best.map(|(_, _, offset)| offset)
    }
}

/// How much smaller than the upright box at the voted yaw the box fitted
/// to a voxel's points ([`fitted_box`]) must be to be known instead: on a
/// box's face, edge or corner the upright box is the thinnest there is and
/// stays; on a tilted or curved surface the upright box holds a voxel's
/// slanting points with much air, and the fitted one hugs them.
const FITTED_GAIN: f32 = 0.5;

/// The patch the planner knows for a voxel's `points`: the upright box at
/// `yaw` ([`box_at`]), or the box around them along the principal axes of
/// the surface there ([`fitted_box`]: of `points`, or where they are too
/// few to tell, of the points of `near` within a voxel of them) where that
/// surface slants ([`SLANT`]) and the fitted box is less than
/// [`FITTED_GAIN`] of the upright one's volume; grown by `cover`.
pub fn patch_at(points: &[Vector], near: &[Vector], voxel: f32, yaw: f32, cover: f32) -> Solid {
    let upright = box_at(points, yaw, cover);
    let mean = points.iter().copied().sum::<Vector>() / points.len().max(1) as f32;
    let around: Vec<Vector> = near
        .iter()
        .copied()
        .filter(|p| p.distance(mean) <= voxel)
        .collect();
    let fitted = fitted_box(points, points, cover).or_else(|| fitted_box(points, &around, cover));
    match fitted {
        Some(fitted)
            if volume(&fitted) < FITTED_GAIN * volume(&upright)
                && fitted.half_extents().min_element() - cover <= FITTED_THICKNESS * voxel
                && slanting(&fitted)
                && on_plane(&fitted, &around, AROUND_THICKNESS * voxel) =>
        {
            fitted
        }
        _ => upright,
    }
}

/// How far, in voxels, the points around a voxel (within a voxel of its
/// points' mean) may stand off its fitted plane for the fitted box to be
/// known: the surface goes on as it runs through the voxel, curving, not
/// turning a box's edge (whose other face's points stand off it by up to
/// a voxel).
const AROUND_THICKNESS: f32 = 0.25;

/// Whether every point of `around` lies within `off` of the plane through
/// `fitted`'s centre across its thinnest axis.
fn on_plane(fitted: &Solid, around: &[Vector], off: f32) -> bool {
    let n = fitted.pose.rotation * thinnest_axis(fitted);
    let c = fitted.pose.translation;
    around.iter().all(|p| (*p - c).dot(n).abs() <= off)
}

/// The unit axis, in `s`'s frame, along which it is thinnest.
fn thinnest_axis(s: &Solid) -> Vector {
    let h = s.half_extents();
    if h.x <= h.y && h.x <= h.z {
        Vector::X
    } else if h.y <= h.z {
        Vector::Y
    } else {
        Vector::Z
    }
}

/// The band of `|n_z|` (the fitted plane's normal `n`) in which a fitted
/// box may be known: planes tilted 10 to 80 degrees. An upright box's
/// faces, still or moving (each reading's returns where the box then
/// was), are vertical or level, and there the upright box at the voted
/// yaw is as thin as the points, and stays an upright box.
const SLANT: (f32, f32) = (0.17, 0.985);

/// How thick, in voxels, a voxel's points may lie about their fitted plane
/// for the fitted box to be known: a piece of a surface, sampled once, is
/// as thick as it is curved; points that lie thicker were sensed over a box
/// that moved.
const FITTED_THICKNESS: f32 = 0.15;

/// Whether `fitted`'s thinnest axis, the normal of the surface its points
/// lie on, is neither level nor upright.
fn slanting(fitted: &Solid) -> bool {
    let nz = (fitted.pose.rotation * thinnest_axis(fitted)).z.abs();
    (SLANT.0..=SLANT.1).contains(&nz)
}

fn volume(s: &Solid) -> f32 {
    s.half_extents().element_product()
}

/// The box around `points` along the principal axes of `frame` (those of
/// their spread about their mean), grown by `cover`: for points on a small
/// piece of any surface, one axis is the surface's normal and the box is
/// as thin as the piece is curved. `None` for a `frame` of fewer than
/// three points or of points on one line, whose axes are not all defined.
pub fn fitted_box(points: &[Vector], frame: &[Vector], cover: f32) -> Option<Solid> {
    if frame.len() < 3 || points.is_empty() {
        return None;
    }
    let n = frame.len() as f64;
    let mean = frame
        .iter()
        .fold([0.0f64; 3], |m, p| {
            [
                m[0] + f64::from(p.x),
                m[1] + f64::from(p.y),
                m[2] + f64::from(p.z),
            ]
        })
        .map(|v| v / n);
    let mut cov = nalgebra::Matrix3::<f64>::zeros();
    for p in frame {
        let d = nalgebra::Vector3::new(
            f64::from(p.x) - mean[0],
            f64::from(p.y) - mean[1],
            f64::from(p.z) - mean[2],
        );
        cov += d * d.transpose();
    }
    let eigen = nalgebra::SymmetricEigen::new(cov / n);
    let mut axes = eigen.eigenvectors;
    let mut values: Vec<f64> = eigen.eigenvalues.iter().copied().collect();
    values.sort_by(f64::total_cmp);
    // Two spreads about nil: the points lie on a line (or on one point).
    if values[1] <= 1e-14 {
        return None;
    }
    if axes.determinant() < 0.0 {
        axes.set_column(2, &(-axes.column(2)));
    }
    let axis = |k: usize| {
        Vector::new(
            axes[(0, k)] as f32,
            axes[(1, k)] as f32,
            axes[(2, k)] as f32,
        )
    };
    let (ex, ey, ez) = (axis(0), axis(1), axis(2));
    let mut lo = Vector::splat(f32::INFINITY);
    let mut hi = Vector::splat(f32::NEG_INFINITY);
    for p in points {
        let local = Vector::new(p.dot(ex), p.dot(ey), p.dot(ez));
        lo = lo.min(local);
        hi = hi.max(local);
    }
    let mid = 0.5 * (lo + hi);
    let center = ex * mid.x + ey * mid.y + ez * mid.z;
    let rotation = Rot3::from_mat3(&parry3d::math::Matrix::from_cols(ex, ey, ez));
    Some(Solid::new(
        0.5 * (hi - lo) + Vector::splat(cover),
        Pose::from_parts(center, rotation),
    ))
}

/// The upright box at `yaw` around `points`, grown by `cover`.
pub fn box_at(points: &[Vector], yaw: f32, cover: f32) -> Solid {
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

/// Whether solid `outer`, a box, holds all of solid `inner` (of another
/// shape: all of the box about its frame that holds it).
pub fn covers(outer: &Solid, inner: &Solid) -> bool {
    let Some(o) = outer.cuboid().map(|c| c.half_extents) else {
        return false;
    };
    let h = inner.half_extents();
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
        local.x.abs() <= o.x + slack && local.y.abs() <= o.y + slack && local.z.abs() <= o.z + slack
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// A point of a `cells` x `cells` grid `spacing` apart turned by `yaw`,
    /// displaced by up to `noise` along x and y, at a height of 0-2 cm.
    fn grid_point(rng: &mut Rng, yaw: f32, cells: f64, spacing: f64, noise: f64) -> Vector {
        let (s, c) = yaw.sin_cos();
        let u = ((rng.next_f64() * cells).floor() * spacing) as f32;
        let v = ((rng.next_f64() * cells).floor() * spacing) as f32;
        Vector::new(
            c * u - s * v + (rng.uniform(-1.0, 1.0) * noise) as f32,
            s * u + c * v + (rng.uniform(-1.0, 1.0) * noise) as f32,
            rng.uniform(0.0, 0.02) as f32,
        )
    }

    /// The grid finds each point's nearest neighbour as the scan does, to
    /// the bit and among equals: grid points of turned boxes (many equal
    /// distances), noisy points, stacked points and lone ones.
    #[test]
    fn the_grid_finds_the_neighbour_the_scan_finds() {
        let mut rng = Rng::new(35);
        for case in 0..300 {
            let n = 1 + (rng.next_f64() * 300.0) as usize;
            let yaw = rng.uniform(-3.2, 3.2) as f32;
            let noise = [0.0, 0.0005, 0.004][case % 3];
            let near: Vec<Vector> = (0..n)
                .map(|_| grid_point(&mut rng, yaw, 8.0, 0.005, noise))
                .collect();
            let grid = Grid::of(&near).expect("points within 4 cm");
            for &a in &near {
                let bits = |o: Option<(f32, f32)>| o.map(|(x, y)| (x.to_bits(), y.to_bits()));
                assert_eq!(
                    bits(grid.nearest(a, &near)),
                    bits(nearest_by_scan(a, &near)),
                    "case {case}"
                );
            }
        }
    }

    /// Scoring only the voted bins picks the yaw scoring every bin does,
    /// ties and the wrap at a quarter turn included: grid points of turned
    /// boxes (many equal votes), noisy points, and too few points to vote.
    #[test]
    fn the_vote_over_voted_bins_is_the_vote_over_all() {
        let mut rng = Rng::new(26);
        for case in 0..400 {
            let n = (rng.next_f64() * 12.0) as usize;
            let yaw = rng.uniform(-3.2, 3.2) as f32;
            let noise = if case % 2 == 0 { 0.0 } else { 0.004 };
            let point = |rng: &mut Rng| grid_point(rng, yaw, 4.0, 0.01, noise);
            let points: Vec<Vector> = (0..n).map(|_| point(&mut rng)).collect();
            let mut near = points.clone();
            near.extend((0..n).map(|_| point(&mut rng)));
            assert_eq!(
                yaw_of(&points, &near).to_bits(),
                Vote::of(&points, &near).best(0..BINS).to_bits(),
                "case {case}"
            );
        }
    }
}
