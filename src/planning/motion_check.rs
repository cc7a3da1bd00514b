//! Proving a joint motion clear of a set of solids.
//!
//! If no point of the arm moves farther than `delta` during a linear joint
//! motion (see [`ArmGeometry::sweep_bound`]), the clearance anywhere along
//! it is at least `(c_a + c_b - delta) / 2`, where `c_a` and `c_b` are the
//! clearances at its ends: `c_a + c_b >= delta + 2 m` proves the motion
//! keeps the margin `m`. Where it does not, the motion is split in half and
//! each half checked with half the bound, a few times over; what is still
//! unproven counts as blocked.

use super::arm_shape::{ArmGeometry, Part};
use super::solids::{SolidSet, TableRule};
use crate::kinematics::Joints;

/// How often a motion may be halved before it is declared blocked.
pub const MAX_SPLITS: u32 = 5;

/// One motion check's context: what the arm is, what it must clear, and by
/// how much.
pub struct MotionCheck<'a> {
    /// The arm's solid geometry.
    pub geometry: &'a ArmGeometry,
    /// The solids to clear.
    pub solids: &'a SolidSet,
    /// Whether the table counts.
    pub table: TableRule,
    /// The margin to keep.
    pub margin: f32,
    /// Clearances are capped here (nothing farther matters).
    pub cap: f32,
    /// A reusable buffer for the arm's parts.
    pub parts: &'a mut Vec<Part>,
    /// Clearances computed at mid-motion configurations, for statistics.
    pub splits: u64,
}

impl MotionCheck<'_> {
    /// Clearance at configuration `q`, capped.
    pub fn clearance(&mut self, q: Joints) -> f32 {
        self.geometry.parts(q, self.parts);
        self.solids.clearance(self.parts, self.cap, self.table)
    }

    /// Whether the linear motion `qa -> qb`, whose ends have clearances
    /// `ca` and `cb`, keeps the margin; `splits` halvings are allowed.
    pub fn segment(&mut self, qa: Joints, qb: Joints, ca: f32, cb: f32, splits: u32) -> bool {
        let delta = self.geometry.sweep_bound(qa, qb) as f32;
        if 0.5 * (ca + cb - delta) >= self.margin {
            return true;
        }
        if splits == 0 {
            return false;
        }
        let qm = qa.midpoint(qb);
        self.splits += 1;
        let cm = self.clearance(qm);
        cm >= self.margin
            && self.segment(qa, qm, ca, cm, splits - 1)
            && self.segment(qm, qb, cm, cb, splits - 1)
    }

    /// Whether a linear motion of any length keeps the margin: it is cut
    /// into pieces whose sweep bound is at most `piece_sweep` first.
    pub fn motion(&mut self, qa: Joints, qb: Joints, piece_sweep: f64) -> bool {
        let (ca, cb) = (self.clearance(qa), self.clearance(qb));
        if ca < self.margin || cb < self.margin {
            return false;
        }
        let sweep = self.geometry.sweep_bound(qa, qb);
        let pieces = (sweep / piece_sweep).ceil().max(1.0) as usize;
        let mut prev = (qa, ca);
        for k in 1..=pieces {
            let q = qa.lerp(qb, k as f64 / pieces as f64);
            let c = if k == pieces { cb } else { self.clearance(q) };
            if c < self.margin || !self.segment(prev.0, q, prev.1, c, MAX_SPLITS) {
                return false;
            }
            prev = (q, c);
        }
        true
    }
}
