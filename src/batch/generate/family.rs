//! The families `gen` and `sweep` draw layouts from: the sizes, spacing,
//! shapes and motion of the obstacles, as their flags give them.

use crate::scene::{self, MeshRef};

/// A family of generated layouts: the sizes, spacing, shapes and motion
/// its obstacles are drawn with (`gen`'s and `sweep`'s `--size`,
/// `--clearance`, `--near-path`, ... flags), one layout per seed.
#[derive(Debug, Clone, PartialEq)]
pub struct LayoutFamily {
    /// Each box's extents along x, y and z are drawn from this range.
    pub size: SizeRange,
    /// Gap in metres that every box keeps, seen from above, from the base
    /// column, from the body at A and at B, and from every other box.
    pub clearance: f64,
    /// Put each box's centre within this distance (seen from above) of the
    /// straight line from A to B, where it is in the way, instead of
    /// anywhere on the table.
    pub near_path: Option<f64>,
    /// Boxes, beyond the static ones, that cross the line from A to B
    /// (each on a straight path across it, square to it give or take 45
    /// degrees, at a drawn time and a speed drawn from `speed`).
    pub moving: usize,
    /// The speeds of the moving boxes are drawn from this range, m/s.
    pub speed: SpeedRange,
    /// What the moving boxes go for (`--aim`).
    pub aim: Aim,
    /// The shapes the static obstacles are drawn from, uniformly
    /// (`--shapes`; default: upright boxes only).
    pub shapes: Vec<ShapeKind>,
    /// The meshes the `mesh` shape draws from, uniformly (`--mesh`), read.
    pub meshes: Vec<MeshRef>,
    /// Roll and pitch are each drawn up to this many degrees either way
    /// (`--tilt`; 0: upright).
    pub tilt_deg: f64,
}

/// A shape `gen` draws obstacles of (`--shapes`), as scene files name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeKind {
    /// A box.
    Box,
    /// A cylinder.
    Cylinder,
    /// A sphere.
    Sphere,
    /// A capsule.
    Capsule,
    /// One of the `--mesh` files.
    Mesh,
}

impl ShapeKind {
    /// Every kind, in the docs' order.
    pub const ALL: [ShapeKind; 5] = [
        ShapeKind::Box,
        ShapeKind::Cylinder,
        ShapeKind::Sphere,
        ShapeKind::Capsule,
        ShapeKind::Mesh,
    ];

    /// Its name in scene files and on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        scene::SHAPE_NAMES[self as usize]
    }
}

impl std::fmt::Display for ShapeKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for ShapeKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        ShapeKind::ALL
            .into_iter()
            .find(|k| k.name() == s.trim())
            .ok_or_else(|| {
                format!(
                    "unknown shape {s:?}; one of {}",
                    scene::SHAPE_NAMES.join(", ")
                )
            })
    }
}

impl LayoutFamily {
    /// Whether its obstacles are upright boxes only (extents, place and
    /// yaw drawn, nothing else).
    #[must_use]
    pub fn boxes_only(&self) -> bool {
        self.shapes == [ShapeKind::Box] && self.tilt_deg == 0.0
    }
}

impl Default for LayoutFamily {
    fn default() -> Self {
        Self {
            size: SizeRange {
                min: 0.03,
                max: 0.12,
            },
            clearance: 0.03,
            near_path: None,
            moving: 0,
            speed: SpeedRange {
                min: 0.01,
                max: 0.05,
            },
            aim: Aim::Line,
            shapes: vec![ShapeKind::Box],
            meshes: Vec::new(),
            tilt_deg: 0.0,
        }
    }
}

/// What the moving boxes `gen` draws go for (`--aim`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Aim {
    /// Across the line from A to B, at a drawn time (1-8 s).
    #[default]
    Line,
    /// At the arm: beside A, B or the gripper at home, arriving when the
    /// arm is there, staying a while and going back.
    Arm,
}

impl Aim {
    /// Every aim, in the docs' order.
    pub const ALL: [Aim; 2] = [Aim::Line, Aim::Arm];

    /// Its name on the command line and in results.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Aim::Line => "line",
            Aim::Arm => "arm",
        }
    }
}

impl std::fmt::Display for Aim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Aim {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Aim::ALL
            .into_iter()
            .find(|a| a.name() == s.trim())
            .ok_or_else(|| format!("unknown aim {s:?}; one of line, arm"))
    }
}

/// A range of speeds, m/s.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpeedRange {
    /// Slowest.
    pub min: f64,
    /// Fastest.
    pub max: f64,
}

impl std::fmt::Display for SpeedRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.min == self.max {
            write!(f, "{}", self.min)
        } else {
            write!(f, "{}..{}", self.min, self.max)
        }
    }
}

impl std::str::FromStr for SpeedRange {
    type Err = RangeError;

    /// `MIN..MAX` or one value, m/s, each above 0 and at most 1 (a box
    /// faster than the arm is not a test of the planner).
    fn from_str(s: &str) -> Result<Self, RangeError> {
        let (lo, hi) = s.split_once("..").unwrap_or((s, s));
        let num = |v: &str| {
            v.trim()
                .parse::<f64>()
                .map_err(|_| RangeError::NotASpeed(s.to_string()))
        };
        let (min, max) = (num(lo)?, num(hi)?);
        if !(min > 0.0 && max <= 1.0 && min <= max) {
            return Err(RangeError::SpeedOutOfRange(s.to_string()));
        }
        Ok(SpeedRange { min, max })
    }
}

/// Why a range of sizes or speeds cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RangeError {
    /// Not `MIN..MAX` (or one value) in metres.
    #[error("expected MIN..MAX in metres, e.g. 0.03..0.12, got {0:?}")]
    NotASize(String),
    /// A size of 0 or less.
    #[error("MIN must be > 0, got {0}")]
    SizeNotPositive(f64),
    /// MIN above MAX.
    #[error("MIN must be <= MAX, got {0}..{1}")]
    SizeEmpty(f64, f64),
    /// Not `MIN..MAX` (or one value) in m/s.
    #[error("`{0}` is not a speed range MIN..MAX (m/s)")]
    NotASpeed(String),
    /// A speed of 0 or less, above 1 m/s, or MIN above MAX.
    #[error("`{0}`: speeds must be above 0 and at most 1 m/s, MIN <= MAX")]
    SpeedOutOfRange(String),
}

/// A range of box extents, metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SizeRange {
    /// Smallest extent.
    pub min: f64,
    /// Largest extent.
    pub max: f64,
}

impl std::fmt::Display for SizeRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}..{}", self.min, self.max)
    }
}

impl std::str::FromStr for SizeRange {
    type Err = RangeError;

    /// `MIN..MAX` (or one value), metres, `0 < MIN <= MAX`.
    fn from_str(s: &str) -> Result<Self, RangeError> {
        let bad = || RangeError::NotASize(s.to_string());
        let (lo, hi) = match s.split_once("..") {
            Some((lo, hi)) => (lo, hi),
            None => (s, s),
        };
        let lo: f64 = lo.trim().parse().map_err(|_| bad())?;
        let hi: f64 = hi.trim().parse().map_err(|_| bad())?;
        if !lo.is_finite() || !hi.is_finite() {
            return Err(bad());
        }
        if lo <= 0.0 {
            return Err(RangeError::SizeNotPositive(lo));
        }
        if lo > hi {
            return Err(RangeError::SizeEmpty(lo, hi));
        }
        Ok(SizeRange { min: lo, max: hi })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::str::FromStr;

    #[test]
    fn size_flags() {
        assert_eq!(
            SizeRange::from_str("0.02..0.1"),
            Ok(SizeRange {
                min: 0.02,
                max: 0.1
            })
        );
        assert_eq!(SizeRange::from_str("0.05").map(|s| s.max), Ok(0.05));
        assert!(SizeRange::from_str("0.1..0.02").is_err());
        assert!(SizeRange::from_str("0..0.1").is_err());
        assert!(SizeRange::from_str("a..b").is_err());
    }
}
