//! The fixed set-up of a task: the table, the arm, the camera and its
//! calibration markers, the pick and place points, and the carried body.

use serde::{Deserialize, Serialize};

/// The table: a box whose top face is the plane z = 0.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Table {
    /// Extent along x, `[min, max]`.
    pub x: [f64; 2],
    /// Extent along y, `[min, max]`.
    pub y: [f64; 2],
    /// Thickness below the top face.
    #[serde(default = "default_table_thickness")]
    pub thickness: f64,
}

fn default_table_thickness() -> f64 {
    0.04
}

/// The arm: link lengths, joint limits and the planning lattice.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// Foot of the base column, table frame.
    pub base: [f64; 3],
    /// Direction in which yaw 0 points, about z.
    #[serde(default)]
    pub base_yaw_deg: f64,
    /// `a`: base to shoulder axis.
    pub column: f64,
    /// `b`: shoulder axis to elbow axis.
    pub upper_arm: f64,
    /// `c`: elbow axis to the gripper point.
    pub forearm: f64,
    /// Radius of the links.
    #[serde(default = "default_link_radius")]
    pub link_radius: f64,
    /// Base yaw limits, `[min, max]`.
    #[serde(default = "default_yaw_limits")]
    pub yaw_limits_deg: [f64; 2],
    /// Shoulder pitch limits (elevation of the upper arm).
    #[serde(default = "default_shoulder_limits")]
    pub shoulder_limits_deg: [f64; 2],
    /// Elbow pitch limits (relative to the upper arm).
    #[serde(default = "default_elbow_limits")]
    pub elbow_limits_deg: [f64; 2],
    /// Lattice steps `[yaw, shoulder, elbow]`; the source used 2 / 2 / 3.4.
    #[serde(default = "default_steps")]
    pub step_deg: [f64; 3],
    /// Where the arm starts and ends.
    #[serde(default = "default_home")]
    pub home_deg: [f64; 3],
    /// Length of the suction tool hanging below the gripper point.
    #[serde(default = "default_tool_length")]
    pub tool_length: f64,
    /// Joint speed limit (Euclidean norm over the three joints).
    #[serde(default = "default_max_speed")]
    pub max_speed_deg_s: f64,
    /// Joint acceleration limit.
    #[serde(default = "default_max_accel")]
    pub max_accel_deg_s2: f64,
    /// Factor on the twin's joint motor stiffness (critical damping
    /// follows it): below 1 the arm lags its plan further, the physical
    /// variation that tests whether the margin covers a softer arm.
    #[serde(default = "default_motor_stiffness_scale")]
    pub motor_stiffness_scale: f64,
}

fn default_motor_stiffness_scale() -> f64 {
    1.0
}

fn default_tool_length() -> f64 {
    0.05
}
fn default_max_speed() -> f64 {
    60.0
}
fn default_max_accel() -> f64 {
    180.0
}

fn default_link_radius() -> f64 {
    0.025
}
fn default_yaw_limits() -> [f64; 2] {
    [-180.0, 180.0]
}
fn default_shoulder_limits() -> [f64; 2] {
    [-30.0, 150.0]
}
fn default_elbow_limits() -> [f64; 2] {
    [-160.0, 160.0]
}
fn default_steps() -> [f64; 3] {
    [2.0, 2.0, 3.4]
}
fn default_home() -> [f64; 3] {
    [0.0, 60.0, -100.0]
}

/// Calibration markers and the source of their pixels: given directly,
/// rendered from a camera model, or detected in an image file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// Markers with known table coordinates (at least 4, no three collinear).
    pub markers: Vec<Marker>,
    /// A pinhole camera to render a synthetic image from.
    #[serde(default)]
    pub model: Option<CameraModel>,
    /// A PNG to detect the markers in, relative to the scene file.
    #[serde(default)]
    pub image: Option<String>,
}

/// One calibration marker.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Marker {
    /// Position on the table, `[x, y]`.
    pub table: [f64; 2],
    /// Position in the image, `[u, v]` pixels, when given directly.
    #[serde(default)]
    pub pixel: Option<[f64; 2]>,
}

/// A pinhole camera that renders the table (principal point at the image
/// centre, no roll).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CameraModel {
    /// Optical centre, table frame.
    pub position: [f64; 3],
    /// A point on the optical axis.
    pub look_at: [f64; 3],
    /// Focal length in pixels.
    pub focal_px: f64,
    /// Image size, `[width, height]` pixels.
    pub resolution: [u32; 2],
    /// Radius of the drawn marker discs (and of A and B).
    #[serde(default = "default_marker_radius")]
    pub marker_radius: f64,
    /// Standard deviation of Gaussian pixel noise, intensity levels (0-255).
    #[serde(default)]
    pub noise_std: f64,
    /// Seed of the pixel noise.
    #[serde(default)]
    pub noise_seed: u64,
}

fn default_marker_radius() -> f64 {
    0.01
}

/// The pick-and-place task.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// Pick point A.
    pub a: TaskPoint,
    /// Place point B.
    pub b: TaskPoint,
    /// How high above the body's top the arm approaches before descending.
    #[serde(default = "default_approach_height")]
    pub approach_height: f64,
}

fn default_approach_height() -> f64 {
    0.06
}

/// A point of the task: its true table position, its pixel, or both.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TaskPoint {
    /// True table position `[x, y]`; the calibration error is measured
    /// against it.
    #[serde(default)]
    pub table: Option<[f64; 2]>,
    /// Pixel `[u, v]`, when the camera's pixels are given directly.
    #[serde(default)]
    pub pixel: Option<[f64; 2]>,
}

/// The carried body: a box resting on the table at A.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Full extents `[x, y, z]`.
    #[serde(default = "default_body_size")]
    pub size: [f64; 3],
    /// Mass in kilograms.
    #[serde(default = "default_body_mass")]
    pub mass: f64,
    /// Friction coefficient of the body's surface (the physics averages
    /// it with the table's 0.8 where the body rests).
    #[serde(default = "default_body_friction")]
    pub friction: f64,
}

fn default_body_size() -> [f64; 3] {
    [0.04, 0.04, 0.04]
}
fn default_body_mass() -> f64 {
    0.1
}
fn default_body_friction() -> f64 {
    0.8
}

impl Default for Body {
    fn default() -> Self {
        Self {
            size: default_body_size(),
            mass: default_body_mass(),
            friction: default_body_friction(),
        }
    }
}
