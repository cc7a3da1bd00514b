//! Colours and sizes (metres unless named otherwise), chosen to read well on
//! Rerun's dark background.

use crate::vision::MARKER_PALETTE;
use rerun::{Color, Rgba32};

const fn rgba(r: u8, g: u8, b: u8, a: u8) -> Color {
    Color(Rgba32::from_unmultiplied_rgba(r, g, b, a))
}

pub const TABLE: Color = rgba(205, 196, 178, 255);
pub const TABLE_MARKER_RADIUS: f32 = 0.008;
pub const ARM_BASE: Color = rgba(70, 78, 92, 255);
pub const ARM_LINK: Color = rgba(110, 160, 230, 255);
pub const ARM_TOOL: Color = rgba(60, 90, 150, 255);
pub const BODY: Color = rgba(240, 200, 60, 255);
pub const HIDDEN: Color = rgba(200, 200, 210, 45);
pub const KNOWN: Color = rgba(255, 120, 20, 230);
pub const PLAN: Color = rgba(60, 220, 110, 255);
pub const PLAN_RADIUS: f32 = 0.003;
pub const TRAIL: Color = rgba(230, 80, 220, 255);
pub const TRAIL_RADIUS: f32 = 0.004;
pub const SENSOR: Color = rgba(255, 60, 60, 255);
pub const SENSOR_RADIUS: f32 = 0.0015;
/// An imperfect sensor's reported samples: apart from the hidden surface
/// (grey wireframe) and the known voxels (orange) they were turned into.
pub const REPORTED: Color = rgba(90, 240, 200, 255);
/// Phantom returns: what the planner avoids although nothing is there.
pub const PHANTOM: Color = rgba(190, 90, 255, 255);
pub const REPORTED_RADIUS: f32 = 0.0025;
pub const EXPANDED: Color = rgba(140, 210, 255, 150);
pub const EXPANDED_RADIUS: f32 = 0.002;
pub const TASK_RADIUS: f32 = 0.012;
pub const ESTIMATE: Color = rgba(255, 255, 255, 255);
pub const ESTIMATE_RADIUS: f32 = 0.005;
pub const PIXEL: Color = rgba(255, 255, 255, 255);
/// 2D points are sized in UI points so they read at any image size.
pub const PIXEL_RADIUS_UI: f32 = 3.5;
pub const CAMERA: Color = rgba(160, 160, 170, 255);
pub const IMAGE_PLANE_M: f32 = 0.07;
/// Joint colours: yaw, shoulder, elbow. Targets are drawn thinner and paler.
pub const JOINTS: [[u8; 3]; 3] = [[90, 160, 255], [90, 220, 120], [255, 110, 90]];
/// Line widths of a joint's actual and target series (UI points).
pub const JOINT_ACTUAL_WIDTH: f32 = 2.0;
pub const JOINT_TARGET_WIDTH: f32 = 1.0;
pub const TRACKING: Color = rgba(255, 170, 60, 255);
pub const TRACKING_WIDTH: f32 = 1.5;
pub const EXPANSIONS: Color = rgba(140, 210, 255, 255);
pub const EXPANSIONS_MARKER_SIZE: f32 = 4.0;

/// A known voxel's colour by its occupancy probability `p`, in
/// [`KNOWN_STEPS`] steps (so that a recording redraws a box only when its
/// evidence moved a step): pale yellow just above the threshold, the full
/// orange of [`KNOWN`] at OctoMap's upper clamp (0.97) or above; a whole
/// box (the `object` sensor) has `p` = 1.
pub fn known(p: f64) -> Color {
    let t = ((p - 0.5) / (0.97 - 0.5)).clamp(0.0, 1.0);
    let t = (t * KNOWN_STEPS as f64).floor() / KNOWN_STEPS as f64;
    if t >= 1.0 {
        return KNOWN;
    }
    let lerp = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    rgba(
        lerp(255.0, 255.0),
        lerp(230.0, 120.0),
        lerp(140.0, 20.0),
        lerp(150.0, 230.0),
    )
}

/// How many colours a known voxel's probability is drawn in, below the
/// upper clamp's.
pub const KNOWN_STEPS: u32 = 4;

/// An opaque colour from the `[r, g, b]` triples the vision module uses.
pub fn rgb(c: [u8; 3]) -> Color {
    Color::from_rgb(c[0], c[1], c[2])
}

/// A joint's target colour: its actual colour, paler.
pub fn pale(c: [u8; 3]) -> Color {
    let pale = |c: u8| c / 2 + 64;
    Color::from_rgb(pale(c[0]), pale(c[1]), pale(c[2]))
}

/// Calibration marker `i`'s colour, the same as in the rendered camera image.
pub fn marker_color(i: usize) -> Color {
    rgb(MARKER_PALETTE[i % MARKER_PALETTE.len()])
}
