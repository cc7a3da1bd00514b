//! Rectangles seen from above: the footprints of boxes turned about the
//! vertical only (every box of a scene, the carried body, the voxels).
//! Layout generation keeps boxes apart with them, and the clearance of the
//! carried body is a footprint distance combined with a height gap.

use crate::scene::{Obstacle, Shape};

/// A rectangle in the table plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Centre, table frame.
    pub center: [f64; 2],
    /// Half extents along the rectangle's own axes.
    pub half: [f64; 2],
    /// `(cos, sin)` of its rotation about z.
    turn: [f64; 2],
}

impl Footprint {
    /// A rectangle at `center` with half extents `half`, turned by `yaw`
    /// radians.
    #[must_use]
    pub fn new(center: [f64; 2], half: [f64; 2], yaw: f64) -> Self {
        let (s, c) = yaw.sin_cos();
        Self {
            center,
            half,
            turn: [c, s],
        }
    }

    /// A rectangle turned by the angle whose cosine and sine are given
    /// (normalised here), for callers that have them without the angle.
    pub fn turned(center: [f64; 2], half: [f64; 2], cos: f64, sin: f64) -> Self {
        let n = (cos * cos + sin * sin).sqrt();
        Self {
            center,
            half,
            turn: [cos / n, sin / n],
        }
    }

    /// The footprint of an obstacle where it stands: a box's own
    /// rectangle; for another shape (or a tilted box), the rectangle
    /// turned by its yaw that holds its bounding box as tilted, seen from
    /// above.
    #[must_use]
    pub fn of(o: &Obstacle) -> Self {
        let yaw = o.yaw_deg.to_radians();
        if let (Shape::Box { size }, [0.0, 0.0]) = (&o.shape, o.tilt_deg) {
            return Self::new(
                [o.center[0], o.center[1]],
                [0.5 * size[0], 0.5 * size[1]],
                yaw,
            );
        }
        let (lo, hi) = tilted_bounds(o);
        let mid = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let (s, c) = yaw.sin_cos();
        Self::new(
            [
                o.center[0] + c * mid[0] - s * mid[1],
                o.center[1] + s * mid[0] + c * mid[1],
            ],
            [0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1])],
            yaw,
        )
    }

    /// The four corners, counter-clockwise.
    pub fn corners(&self) -> [[f64; 2]; 4] {
        let [c, s] = self.turn;
        let [hx, hy] = self.half;
        [(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)].map(|(x, y)| {
            [
                self.center[0] + c * x - s * y,
                self.center[1] + s * x + c * y,
            ]
        })
    }

    /// Distance from a point to the rectangle (0 inside).
    pub fn distance_to_point(&self, p: [f64; 2]) -> f64 {
        let [c, s] = self.turn;
        let d = [p[0] - self.center[0], p[1] - self.center[1]];
        let local = [c * d[0] + s * d[1], -s * d[0] + c * d[1]];
        let qx = (local[0].abs() - self.half[0]).max(0.0);
        let qy = (local[1].abs() - self.half[1]).max(0.0);
        (qx * qx + qy * qy).sqrt()
    }

    /// Distance between two rectangles (0 when they overlap). For disjoint
    /// convex polygons the closest pair always includes a corner of one of
    /// them, so corners against rectangles suffice once overlap is ruled
    /// out by the separating axis test.
    pub fn distance(&self, other: &Footprint) -> f64 {
        // Corners once: the overlap test and the distances both use them,
        // and the carried body asks this for every solid near it.
        let (ca, cb) = (self.corners(), other.corners());
        if self.overlaps(other, &ca, &cb) {
            return 0.0;
        }
        let a = ca.map(|p| other.distance_to_point(p));
        let b = cb.map(|p| self.distance_to_point(p));
        a.into_iter().chain(b).fold(f64::INFINITY, f64::min)
    }

    /// The separating axis test, with both rectangles' corners given.
    fn overlaps(&self, other: &Footprint, ca: &[[f64; 2]; 4], cb: &[[f64; 2]; 4]) -> bool {
        let axes = [self.turn, other.turn]
            .into_iter()
            .flat_map(|[c, s]| [[c, s], [-s, c]]);
        for axis in axes {
            let project = |cs: &[[f64; 2]; 4]| {
                cs.iter()
                    .map(|p| p[0] * axis[0] + p[1] * axis[1])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    })
            };
            let (a, b) = (project(ca), project(cb));
            if a.1 < b.0 || b.1 < a.0 {
                return false;
            }
        }
        true
    }
}

/// The box about the obstacle's yawed frame (origin at its `center`) that
/// holds its shape's bounding box turned by its tilt, as (lowest,
/// highest) corners; a mesh not read yet is a point.
#[must_use]
pub fn tilted_bounds(o: &Obstacle) -> ([f64; 3], [f64; 3]) {
    let (lo, hi) = o.shape.local_bounds().unwrap_or(([0.0; 3], [0.0; 3]));
    let [roll, pitch] = o.tilt_deg.map(f64::to_radians);
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let mut out = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for k in 0..8 {
        let p = [
            if k & 1 == 0 { lo[0] } else { hi[0] },
            if k & 2 == 0 { lo[1] } else { hi[1] },
            if k & 4 == 0 { lo[2] } else { hi[2] },
        ];
        // Roll about x, then pitch about y.
        let (y, z) = (cr * p[1] - sr * p[2], sr * p[1] + cr * p[2]);
        let (x, z) = (cp * p[0] + sp * z, -sp * p[0] + cp * z);
        for (i, v) in [x, y, z].into_iter().enumerate() {
            out.0[i] = out.0[i].min(v);
            out.1[i] = out.1[i].max(v);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(center: [f64; 2], half: [f64; 2], yaw_deg: f64) -> Footprint {
        Footprint::new(center, half, yaw_deg.to_radians())
    }

    #[test]
    fn footprint_distances() {
        let a = rect([0.0, 0.0], [0.1, 0.1], 0.0);
        assert!((a.distance(&rect([0.5, 0.0], [0.1, 0.1], 0.0)) - 0.3).abs() < 1e-12);
        // A diamond whose corner points at the square's side.
        let d = rect([0.4, 0.0], [0.1, 0.1], 45.0);
        let want = 0.4 - 0.1 - 0.1 * 2f64.sqrt();
        assert!((a.distance(&d) - want).abs() < 1e-12);
        // Crossing bars overlap with no corner inside the other.
        let bar = rect([0.0, 0.0], [0.5, 0.01], 0.0);
        assert_eq!(bar.distance(&rect([0.0, 0.0], [0.5, 0.01], 90.0)), 0.0);
        assert_eq!(a.distance_to_point([0.05, 0.0]), 0.0);
        // The same turn, given as a scaled cosine and sine.
        let t = Footprint::turned([0.4, 0.0], [0.1, 0.1], 2.0, 2.0);
        assert!((a.distance(&t) - want).abs() < 1e-12);
    }
}
