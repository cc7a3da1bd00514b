//! What commands print: the JSON contracts of `DESIGN.md` and their
//! human-readable forms.

use crate::kinematics::{Arm, IkKind, IkSolutions};
use crate::vision::{Calibration, PixelSource};
use nalgebra::Point3;
use serde::Serialize;
use std::fmt;

/// A and B in table coordinates.
#[derive(Debug, Clone, Serialize)]
pub struct TaskPoints {
    /// Pick point A, `[x, y]` metres.
    #[serde(rename = "A")]
    pub a: [f64; 2],
    /// Place point B, `[x, y]` metres.
    #[serde(rename = "B")]
    pub b: [f64; 2],
}

/// `calibrate --json`.
#[derive(Debug, Clone, Serialize)]
pub struct CalibrationReport {
    /// The scene's name.
    pub scene: String,
    /// `given`, `rendered` or `image`.
    pub source: String,
    /// Rows of H: image pixels -> table metres.
    pub homography: [[f64; 3]; 3],
    /// RMS of the markers mapped through H against their table positions.
    pub rms_reprojection_m: f64,
    /// A and B on the table.
    pub points: TaskPoints,
    /// A's and B's pixels.
    pub pixels: TaskPoints,
    /// Marker pixels in the scene's order.
    pub marker_pixels: Vec<[f64; 2]>,
    /// The larger distance of A or B from its true position, when known.
    pub calibration_error_m: Option<f64>,
}

impl CalibrationReport {
    /// The report of `calibration` of scene `scene`.
    pub fn new(scene: &str, c: &Calibration) -> Self {
        let source = match c.source {
            PixelSource::Given => "given",
            PixelSource::Rendered => "rendered",
            PixelSource::Image(_) => "image",
        };
        Self {
            scene: scene.to_string(),
            source: source.to_string(),
            homography: c.homography.rows(),
            rms_reprojection_m: c.rms_reprojection_m,
            points: TaskPoints {
                a: c.a.table.into(),
                b: c.b.table.into(),
            },
            pixels: TaskPoints {
                a: c.a.pixel.into(),
                b: c.b.pixel.into(),
            },
            marker_pixels: c.marker_pixels.iter().map(|&p| p.into()).collect(),
            calibration_error_m: c.error_m(),
        }
    }
}

impl fmt::Display for CalibrationReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "scene {}: {} marker pixels ({})",
            self.scene,
            self.marker_pixels.len(),
            self.source
        )?;
        writeln!(f, "homography (image px -> table m):")?;
        for row in &self.homography {
            writeln!(
                f,
                "  [{:>14.6e} {:>14.6e} {:>14.6e}]",
                row[0], row[1], row[2]
            )?;
        }
        writeln!(
            f,
            "marker reprojection RMS: {:.3} mm",
            self.rms_reprojection_m * 1e3
        )?;
        for (name, px, xy) in [
            ("A", self.pixels.a, self.points.a),
            ("B", self.pixels.b, self.points.b),
        ] {
            writeln!(
                f,
                "{name}: pixel ({:.2}, {:.2}) -> table ({:.4}, {:.4}) m",
                px[0], px[1], xy[0], xy[1]
            )?;
        }
        match self.calibration_error_m {
            Some(e) => writeln!(f, "error against the true A and B: {:.3} mm", e * 1e3),
            None => writeln!(
                f,
                "error against the true A and B: unknown (no truth in the scene)"
            ),
        }
    }
}

/// `ik --json`.
#[derive(Debug, Clone, Serialize)]
pub struct IkReport {
    /// The gripper point asked for, table frame.
    pub target: [f64; 3],
    /// `[alpha_deg, beta_deg, gamma_deg]` per solution.
    pub solutions: Vec<[f64; 3]>,
    /// `none`, `finite` or `infinite`.
    pub kind: IkKind,
}

impl IkReport {
    /// The report of `solutions` for `target`.
    pub fn new(target: [f64; 3], solutions: &IkSolutions) -> Self {
        Self {
            target,
            solutions: solutions.solutions.iter().map(|q| q.to_degrees()).collect(),
            kind: solutions.kind,
        }
    }

    /// Why there is no solution, in the user's terms.
    pub fn unreachable_reason(&self, arm: &Arm) -> String {
        let d = (Point3::from(self.target) - arm.shoulder()).norm();
        let (lo, hi) = ((arm.upper_arm - arm.forearm).abs(), arm.reach());
        let t = self.target;
        if d > hi || d < lo {
            format!(
                "({}, {}, {}) is outside the arm's workspace: {d:.3} m from the shoulder, reachable {lo:.3} .. {hi:.3} m",
                t[0], t[1], t[2]
            )
        } else {
            format!(
                "({}, {}, {}) is within reach but every configuration reaching it violates a joint limit",
                t[0], t[1], t[2]
            )
        }
    }
}

impl fmt::Display for IkReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = self.target;
        let kind = match self.kind {
            IkKind::None => "no solution",
            IkKind::Finite => "finitely many solutions",
            IkKind::Infinite => "infinitely many solutions (on the base axis: yaw is free)",
        };
        writeln!(f, "target ({}, {}, {}) m: {kind}", t[0], t[1], t[2])?;
        if !self.solutions.is_empty() {
            writeln!(
                f,
                "  {:>10} {:>10} {:>10}  (deg)",
                "yaw", "shoulder", "elbow"
            )?;
        }
        for q in &self.solutions {
            writeln!(f, "  {:>10.4} {:>10.4} {:>10.4}", q[0], q[1], q[2])?;
        }
        Ok(())
    }
}
