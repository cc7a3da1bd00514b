//! A sensed voxel's patch: the box the planner knows in place of the
//! voxel, around the points where the sensor's returns landed in it.

use super::solids::Solid;
use parry3d::math::{Pose, Rot3, Vector};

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
pub fn patch(points: &[Vector], near: &[Vector], cover: f32) -> Solid {
    box_at(points, yaw_of(points, near), cover)
}

/// The yaw of [`patch`]: the one most nearest-neighbour lines run along.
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
        for a in points {
            // Points stacked (along a vertical edge) say nothing of the yaw.
            let nearest = near
                .iter()
                .map(|b| (b.x - a.x, b.y - a.y))
                .filter(|(dx, dy)| dx * dx + dy * dy >= 1e-6)
                .min_by(|p, q| (p.0 * p.0 + p.1 * p.1).total_cmp(&(q.0 * q.0 + q.1 * q.1)));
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

/// Whether solid `outer` holds all of solid `inner` (both boxes).
pub fn covers(outer: &Solid, inner: &Solid) -> bool {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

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
            let (s, c) = yaw.sin_cos();
            let point = |rng: &mut Rng| {
                let (u, v) = (
                    (rng.next_f64() * 4.0).floor() * 0.01,
                    (rng.next_f64() * 4.0).floor() * 0.01,
                );
                let (u, v) = (u as f32, v as f32);
                Vector::new(
                    c * u - s * v + (rng.uniform(-1.0, 1.0) * noise) as f32,
                    s * u + c * v + (rng.uniform(-1.0, 1.0) * noise) as f32,
                    rng.uniform(0.0, 0.02) as f32,
                )
            };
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
