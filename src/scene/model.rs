//! The sections of a scene file, as they are written in TOML.
//!
//! Lengths are metres in the table frame (origin at calibration marker 1,
//! x towards marker 2, z up; the table top is z = 0). Angles appear only in
//! fields whose names end in `_deg`. Unknown fields are rejected so that a
//! typo is an error, not a silently ignored setting.

use super::shape::{MeshRef, SHAPE_NAMES, Shape};
use serde::{Deserialize, Serialize};

/// A whole scene: the set-up of one pick-and-place task.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short name; used for recordings (`runs/<name>.rrd`). Defaults to the
    /// file's stem.
    #[serde(default)]
    pub name: String,
    /// One line for humans.
    #[serde(default)]
    pub description: String,
    /// The table the camera watches.
    pub table: Table,
    /// The arm's geometry, limits and lattice.
    pub arm: ArmSpec,
    /// Calibration markers and where their pixels come from.
    pub camera: Camera,
    /// The pick point A and the place point B.
    pub task: Task,
    /// The carried body.
    #[serde(default)]
    pub body: Body,
    /// Hidden obstacles (layout format; `--obstacles FILE` replaces them).
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// The proximity sensor.
    #[serde(default)]
    pub sensor: SensorSettings,
    /// The occupancy map behind the proximity sensor.
    #[serde(default)]
    pub map: OccupancyMapSettings,
    /// The planner.
    #[serde(default)]
    pub planner: PlannerSettings,
    /// How the physics world is integrated.
    #[serde(default)]
    pub physics: Physics,
    /// What a run of this scene must achieve (`armtwin check`).
    #[serde(default)]
    pub expect: Expect,
}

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

/// A hidden obstacle of any shape (the `[[obstacles]]` format of scene and
/// layout files), standing still or moving.
///
/// Its pose is `center` and a rotation: `yaw_deg` about z after
/// `tilt_deg` (roll about x, then pitch about y), as URDF's `rpy`; files
/// write the three as `rotation_deg = [roll, pitch, yaw]`, or `yaw_deg`
/// alone for an obstacle that is not tilted.
///
/// A moving one follows `path` (waypoints in time order, piecewise linear
/// in centre and yaw, standing at the first before it and at the last
/// after it; its tilt stays) and is there from `appear` until `vanish`.
/// With a path, `center` and `yaw_deg` are its first waypoint's and may be
/// left out of the file (given, validation holds them equal), so that
/// code that reads an obstacle's pose without a time sees where it starts.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(try_from = "ObstacleFields", into = "ObstacleOut")]
pub struct Obstacle {
    /// Where its shape's frame is, table frame (a box's, cylinder's,
    /// sphere's or capsule's centre; a mesh file's origin).
    pub center: [f64; 3],
    /// What it is.
    pub shape: Shape,
    /// Rotation about z, after the tilt.
    pub yaw_deg: f64,
    /// Roll (about x) and pitch (about y), before the yaw.
    pub tilt_deg: [f64; 2],
    /// Where it is when, in time order; empty for a box that stays put.
    pub path: Vec<Waypoint>,
    /// Simulated time it appears at, seconds (absent: there from the start).
    pub appear: Option<f64>,
    /// Simulated time it vanishes at, seconds (absent: there to the end).
    pub vanish: Option<f64>,
}

/// One waypoint of a moving obstacle's path.
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Simulated time, seconds from the start of the run.
    pub t: f64,
    /// The obstacle's centre then, table frame.
    pub center: [f64; 3],
    /// Its rotation about z then.
    #[serde(default)]
    pub yaw_deg: f64,
}

/// A mesh's `scale`: one factor for every axis, or one per axis.
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(untagged)]
enum Scale {
    Uniform(f64),
    Axes([f64; 3]),
}

/// An obstacle as written: `center` and `yaw_deg` may be left out when a
/// path gives them, and which of the shape fields it takes depends on
/// `shape`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObstacleFields {
    #[serde(default)]
    center: Option<[f64; 3]>,
    #[serde(default)]
    shape: Option<String>,
    #[serde(default)]
    size: Option<[f64; 3]>,
    #[serde(default)]
    radius: Option<f64>,
    #[serde(default)]
    height: Option<f64>,
    #[serde(default)]
    mesh: Option<String>,
    #[serde(default)]
    scale: Option<Scale>,
    #[serde(default)]
    yaw_deg: Option<f64>,
    #[serde(default)]
    rotation_deg: Option<[f64; 3]>,
    #[serde(default)]
    path: Vec<Waypoint>,
    #[serde(default)]
    appear: Option<f64>,
    #[serde(default)]
    vanish: Option<f64>,
}

/// An obstacle as written out: the fields its shape takes, and the
/// rotation as `yaw_deg` unless it is tilted (so that an upright box is
/// written with `center`, `size` and `yaw_deg` only).
#[derive(Serialize)]
struct ObstacleOut {
    center: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    shape: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    size: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    radius: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    height: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mesh: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    scale: Option<Scale>,
    #[serde(skip_serializing_if = "Option::is_none")]
    yaw_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rotation_deg: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    path: Vec<Waypoint>,
    #[serde(skip_serializing_if = "Option::is_none")]
    appear: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    vanish: Option<f64>,
}

impl From<Obstacle> for ObstacleOut {
    fn from(o: Obstacle) -> Self {
        let mut out = ObstacleOut {
            center: o.center,
            shape: None,
            size: None,
            radius: None,
            height: None,
            mesh: None,
            scale: None,
            yaw_deg: None,
            rotation_deg: None,
            path: o.path,
            appear: o.appear,
            vanish: o.vanish,
        };
        if o.tilt_deg == [0.0; 2] {
            out.yaw_deg = Some(o.yaw_deg);
        } else {
            out.rotation_deg = Some([o.tilt_deg[0], o.tilt_deg[1], o.yaw_deg]);
        }
        if !matches!(o.shape, Shape::Box { .. }) {
            out.shape = Some(o.shape.name());
        }
        match o.shape {
            Shape::Box { size } => out.size = Some(size),
            Shape::Cylinder { radius, height } | Shape::Capsule { radius, height } => {
                out.radius = Some(radius);
                out.height = Some(height);
            }
            Shape::Sphere { radius } => out.radius = Some(radius),
            Shape::Mesh(m) => {
                out.mesh = Some(m.file);
                out.scale = match m.scale {
                    [1.0, 1.0, 1.0] => None,
                    [a, b, c] if a == b && b == c => Some(Scale::Uniform(a)),
                    axes => Some(Scale::Axes(axes)),
                };
            }
        }
        out
    }
}

impl TryFrom<ObstacleFields> for Obstacle {
    type Error = String;

    fn try_from(f: ObstacleFields) -> Result<Self, String> {
        let first = f.path.first();
        let center = f
            .center
            .or(first.map(|w| w.center))
            // serde's own words for a missing field, so that this one
            // reads as every other missing field does.
            .ok_or("missing field `center`")?;
        let shape = shape_of(&f)?;
        let (tilt_deg, yaw_deg) = match (f.rotation_deg, f.yaw_deg) {
            (Some(_), Some(_)) => {
                return Err(
                    "`rotation_deg` and `yaw_deg` both given: write the yaw as rotation_deg's third".into(),
                );
            }
            (Some([roll, pitch, yaw]), None) => ([roll, pitch], yaw),
            (None, yaw) => ([0.0; 2], yaw.or(first.map(|w| w.yaw_deg)).unwrap_or(0.0)),
        };
        Ok(Obstacle {
            center,
            shape,
            yaw_deg,
            tilt_deg,
            path: f.path,
            appear: f.appear,
            vanish: f.vanish,
        })
    }
}

/// The shape `f` describes, with the fields that shape takes and no other.
fn shape_of(f: &ObstacleFields) -> Result<Shape, String> {
    let name = f.shape.as_deref().unwrap_or("box");
    let given = [
        ("size", f.size.is_some()),
        ("radius", f.radius.is_some()),
        ("height", f.height.is_some()),
        ("mesh", f.mesh.is_some()),
        ("scale", f.scale.is_some()),
    ];
    let takes: &[&str] = match name {
        "box" => &["size"],
        "cylinder" | "capsule" => &["radius", "height"],
        "sphere" => &["radius"],
        "mesh" => &["mesh", "scale"],
        other => {
            return Err(format!(
                "shape: unknown shape {other:?}; one of {}",
                SHAPE_NAMES.join(", ")
            ));
        }
    };
    let a = if name == "box" {
        "a box"
    } else {
        &format!("a {name}")
    };
    let list = |names: &[&str]| {
        names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(" and ")
    };
    if let Some((field, _)) = given.iter().find(|(n, g)| *g && !takes.contains(n)) {
        return Err(format!(
            "{field}: {a} has no `{field}` (it takes {})",
            list(takes)
        ));
    }
    let needed: Vec<&str> = takes.iter().copied().filter(|&n| n != "scale").collect();
    if let Some(missing) = needed
        .iter()
        .find(|n| !given.iter().any(|(g, is)| g == *n && *is))
    {
        return Err(format!(
            "missing field `{missing}` ({a} takes {})",
            list(&needed)
        ));
    }
    Ok(match name {
        "box" => Shape::Box {
            size: f.size.expect("checked"),
        },
        "cylinder" => Shape::Cylinder {
            radius: f.radius.expect("checked"),
            height: f.height.expect("checked"),
        },
        "capsule" => Shape::Capsule {
            radius: f.radius.expect("checked"),
            height: f.height.expect("checked"),
        },
        "sphere" => Shape::Sphere {
            radius: f.radius.expect("checked"),
        },
        _ => Shape::Mesh(MeshRef {
            file: f.mesh.clone().expect("checked"),
            scale: match f.scale {
                None => [1.0; 3],
                Some(Scale::Uniform(k)) => [k; 3],
                Some(Scale::Axes(a)) => a,
            },
            data: None,
            resolved: None,
        }),
    })
}

impl Obstacle {
    /// Whether its pose or its presence depends on time (it has a path,
    /// an appear or a vanish time): the twin makes such an obstacle a
    /// kinematic body and the sensor follows it; every other one is a
    /// fixed body.
    pub fn is_moving(&self) -> bool {
        !self.path.is_empty() || self.appear.is_some() || self.vanish.is_some()
    }

    /// Whether it is there at simulated time `t`: from `appear` (included)
    /// until `vanish` (excluded).
    pub fn is_present(&self, t: f64) -> bool {
        self.appear.is_none_or(|a| t >= a) && self.vanish.is_none_or(|v| t < v)
    }

    /// Where its path puts it at simulated time `t`, centre and yaw in
    /// degrees, whether or not it is there then (the twin moves an absent
    /// box along too, so that it does not jump when it appears).
    pub fn placed_at(&self, t: f64) -> ([f64; 3], f64) {
        let (Some(first), Some(last)) = (self.path.first(), self.path.last()) else {
            return (self.center, self.yaw_deg);
        };
        if t <= first.t {
            return (first.center, first.yaw_deg);
        }
        if t >= last.t {
            return (last.center, last.yaw_deg);
        }
        // The segment [a, b] with a.t <= t < b.t; validation keeps the
        // times strictly increasing, so b.t > a.t.
        let k = self.path.partition_point(|w| w.t <= t);
        let (a, b) = (&self.path[k - 1], &self.path[k]);
        let s = (t - a.t) / (b.t - a.t);
        let lerp = |x: f64, y: f64| x + s * (y - x);
        (
            std::array::from_fn(|i| lerp(a.center[i], b.center[i])),
            lerp(a.yaw_deg, b.yaw_deg),
        )
    }

    /// Its centre and yaw in degrees at simulated time `t`; `None` before
    /// it appears and once it has vanished.
    pub fn pose_at(&self, t: f64) -> Option<([f64; 3], f64)> {
        self.is_present(t).then(|| self.placed_at(t))
    }

    /// The obstacle standing still at `center` with `yaw_deg`: what a sensor
    /// reports of a moving obstacle, seen at one time.
    pub fn still_at(&self, center: [f64; 3], yaw_deg: f64) -> Obstacle {
        Obstacle {
            center,
            shape: self.shape.clone(),
            yaw_deg,
            tilt_deg: self.tilt_deg,
            ..Obstacle::default()
        }
    }
}

/// What the proximity sensor reports to the planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensorModel {
    /// The source's: whether the next state would touch an obstacle.
    Contact,
    /// Surfaces within range, as voxels.
    Proximity,
    /// A whole box once any of it is within range.
    Object,
}

impl SensorModel {
    /// Every sensor model.
    pub const ALL: [SensorModel; 3] = [
        SensorModel::Contact,
        SensorModel::Proximity,
        SensorModel::Object,
    ];

    /// Its name in scene files, on the command line and in reports (serde
    /// derives the same spelling from the variant names, the command line
    /// takes it from here; a test in `cli::values` holds the three
    /// together).
    pub const fn name(self) -> &'static str {
        match self {
            SensorModel::Contact => "contact",
            SensorModel::Proximity => "proximity",
            SensorModel::Object => "object",
        }
    }
}

impl std::fmt::Display for SensorModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The sensor settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSettings {
    /// The sensor model.
    #[serde(default = "default_sensor_model")]
    pub model: SensorModel,
    /// How far beyond the arm's surface the sensor sees.
    #[serde(default = "default_sensor_range")]
    pub range: f64,
    /// Edge of the voxels that seen surface is reported in.
    #[serde(default = "default_voxel")]
    pub voxel: f64,
    /// Standard deviation of the Gaussian displacement of each reported
    /// surface sample, per axis, metres (`proximity` only; 0: exact).
    #[serde(default)]
    pub noise_std: f64,
    /// Probability that a surface sample within range is not reported in
    /// a reading (`proximity` only).
    #[serde(default)]
    pub dropout: f64,
    /// Expected phantom returns per reading, somewhere within range of the
    /// arm (`proximity` only; Poisson distributed).
    #[serde(default)]
    pub false_positive_rate: f64,
    /// Lattice moves between a reading and the planner learning of it
    /// (`proximity` only).
    #[serde(default)]
    pub latency_steps: u32,
    /// Seed of every draw of the imperfections above.
    #[serde(default)]
    pub seed: u64,
}

impl SensorSettings {
    /// Whether any imperfection is set: otherwise the sensor reports
    /// exactly what is within range, at once.
    pub fn is_imperfect(&self) -> bool {
        self.imperfections().iter().any(|&(_, set)| set)
    }

    /// Each imperfection's field path, and whether it is set.
    pub fn imperfections(&self) -> [(&'static str, bool); 4] {
        [
            ("sensor.noise_std", self.noise_std != 0.0),
            ("sensor.dropout", self.dropout != 0.0),
            (
                "sensor.false_positive_rate",
                self.false_positive_rate != 0.0,
            ),
            ("sensor.latency_steps", self.latency_steps != 0),
        ]
    }
}

fn default_sensor_model() -> SensorModel {
    SensorModel::Proximity
}
fn default_sensor_range() -> f64 {
    0.1
}
fn default_voxel() -> f64 {
    0.01
}

impl Default for SensorSettings {
    fn default() -> Self {
        Self {
            model: default_sensor_model(),
            range: default_sensor_range(),
            voxel: default_voxel(),
            noise_std: 0.0,
            dropout: 0.0,
            false_positive_rate: 0.0,
            latency_steps: 0,
            seed: 0,
        }
    }
}

/// The occupancy map behind the proximity sensor: per voxel, the log-odds
/// of being occupied, raised by a hit (a reported sample in it) and
/// lowered by a miss (a reading that saw the whole voxel and reported
/// nothing in it). The defaults are OctoMap's.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OccupancyMapSettings {
    /// Probability of occupancy a hit is evidence for.
    #[serde(default = "default_prob_hit")]
    pub prob_hit: f64,
    /// Probability of occupancy a miss is evidence for.
    #[serde(default = "default_prob_miss")]
    pub prob_miss: f64,
    /// Evidence never falls below this probability, so that a voxel seen
    /// empty many times can still be found occupied.
    #[serde(default = "default_clamp_min")]
    pub clamp_min: f64,
    /// Evidence never rises above this probability, so that a voxel hit
    /// many times can still be freed.
    #[serde(default = "default_clamp_max")]
    pub clamp_max: f64,
    /// A voxel at or above this probability is an obstacle to the planner.
    #[serde(default = "default_occupied")]
    pub occupied: f64,
}

fn default_prob_hit() -> f64 {
    0.7
}
fn default_prob_miss() -> f64 {
    0.4
}
fn default_clamp_min() -> f64 {
    0.12
}
fn default_clamp_max() -> f64 {
    0.97
}
fn default_occupied() -> f64 {
    0.5
}

impl Default for OccupancyMapSettings {
    fn default() -> Self {
        Self {
            prob_hit: default_prob_hit(),
            prob_miss: default_prob_miss(),
            clamp_min: default_clamp_min(),
            clamp_max: default_clamp_max(),
            occupied: default_occupied(),
        }
    }
}

/// The planning algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    /// Multipath Adaptive A*: forward A* that keeps what earlier searches
    /// learned (heuristic and paths), with lazy edge checks.
    Mpaa,
    /// D* Lite: reuses its search across discoveries.
    DstarLite,
    /// A* from scratch at every replan (the source's method).
    Astar,
    /// The source's "up and over" modification.
    Seed,
}

impl PlannerKind {
    /// Every planner, in the order `--help` lists them.
    pub const ALL: [PlannerKind; 4] = [
        PlannerKind::Mpaa,
        PlannerKind::DstarLite,
        PlannerKind::Astar,
        PlannerKind::Seed,
    ];

    /// Its name in scene files, on the command line and in reports (serde
    /// derives the same spelling from the variant names, the command line
    /// takes it from here; a test in `cli::values` holds the three
    /// together).
    pub const fn name(self) -> &'static str {
        match self {
            PlannerKind::Mpaa => "mpaa",
            PlannerKind::DstarLite => "dstar-lite",
            PlannerKind::Astar => "astar",
            PlannerKind::Seed => "seed",
        }
    }
}

impl std::fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How Rapier integrates the twin's world at each step: fewer steps and
/// iterations are faster and follow the motors' targets less closely
/// (docs/scenes.md, "Sections and fields").
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// Solver iterations per step (Rapier's substeps: the multibody is
    /// brought up to date at each).
    #[serde(default = "default_solver_iterations")]
    pub solver_iterations: usize,
    /// Projected Gauss-Seidel passes within each solver iteration.
    #[serde(default = "default_pgs_iterations")]
    pub pgs_iterations: usize,
    /// Physics steps per simulated second. The executor moves the motors'
    /// targets, checks for contacts and measures the tracking once per
    /// step, so a lower rate is faster and lags the plan more.
    #[serde(default = "default_rate_hz")]
    pub rate_hz: u32,
}

fn default_rate_hz() -> u32 {
    240
}

fn default_solver_iterations() -> usize {
    2
}

fn default_pgs_iterations() -> usize {
    1
}

impl Default for Physics {
    fn default() -> Self {
        Self {
            solver_iterations: default_solver_iterations(),
            pgs_iterations: default_pgs_iterations(),
            rate_hz: default_rate_hz(),
        }
    }
}

/// The planner settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSettings {
    /// The algorithm.
    #[serde(default = "default_planner_kind")]
    pub algorithm: PlannerKind,
    /// A search gives up as unreachable after this many expansions.
    #[serde(default = "default_max_expansions")]
    pub max_expansions: u64,
    /// Distance the arm and body keep from everything known.
    #[serde(default = "default_margin")]
    pub margin: f64,
    /// Longest the arm holds still in one motion, simulated seconds,
    /// waiting for an obstacle that moves to clear the way, before the
    /// run's verdict (only where an obstacle moves, appears or vanishes:
    /// a still world does not change by waiting).
    #[serde(default = "default_max_hold_s")]
    pub max_hold_s: f64,
    /// Whether the planner's first search is guided by the free-space
    /// cost-to-go (exact with nothing but the table in the way) rather
    /// than the straight-line bound; unset: for `mpaa` and not for the
    /// others (`astar` is the baseline; `dstar-lite` searches from the
    /// goal, so a cost to the goal cannot guide it; `seed` climbs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_space_heuristic: Option<bool>,
}

impl PlannerSettings {
    /// Whether [`PlannerSettings::free_space_heuristic`] is on for `kind`.
    pub fn uses_free_space(&self, kind: PlannerKind) -> bool {
        let can = matches!(kind, PlannerKind::Mpaa | PlannerKind::Astar);
        can && self
            .free_space_heuristic
            .unwrap_or(kind == PlannerKind::Mpaa)
    }
}

fn default_max_hold_s() -> f64 {
    10.0
}

fn default_margin() -> f64 {
    0.01
}

fn default_planner_kind() -> PlannerKind {
    PlannerKind::Mpaa
}
fn default_max_expansions() -> u64 {
    2_000_000
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            algorithm: default_planner_kind(),
            max_expansions: default_max_expansions(),
            margin: default_margin(),
            max_hold_s: default_max_hold_s(),
            free_space_heuristic: None,
        }
    }
}

/// What a run must achieve; every field is optional.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Expect {
    /// Whether the body must reach B (false: the goal must be found
    /// unreachable).
    pub reached: Option<bool>,
    /// Upper bound on lattice moves executed.
    pub max_steps: Option<u64>,
    /// Upper bound on replans.
    pub max_replans: Option<u64>,
    /// Upper bound on planner expansions over the run.
    pub max_expansions: Option<u64>,
    /// Upper bound on physics contacts with obstacles (default 0).
    pub max_collisions: Option<u64>,
    /// Upper bound on the body's final distance from B.
    pub max_placement_error_m: Option<f64>,
    /// Upper bound on the calibration error of A and B.
    pub max_calibration_error_m: Option<f64>,
    /// The field a run must reject as bad input (e.g. `"task.b"` for a
    /// place point out of reach), so that `armtwin check` can keep scenes
    /// that demonstrate an error; the other bounds are then not checked.
    #[serde(default)]
    pub error: Option<String>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Layout, parse_layout};

    const MOVING: &str = r#"
[[obstacles]]
size = [0.04, 0.04, 0.08]
path = [{ t = 1.0, center = [0.1, 0.2, 0.04], yaw_deg = 10.0 },
        { t = 3.0, center = [0.3, 0.2, 0.04], yaw_deg = 30.0 },
        { t = 4.0, center = [0.3, 0.0, 0.04] }]
appear = 0.5
vanish = 5.0
"#;

    fn moving() -> Obstacle {
        parse_layout(MOVING).unwrap().obstacles.remove(0)
    }

    #[test]
    fn a_static_obstacle_reads_and_writes_as_before() {
        let text =
            "[[obstacles]]\ncenter = [0.1, 0.2, 0.03]\nsize = [0.02, 0.04, 0.06]\nyaw_deg = 15.0\n";
        let layout = parse_layout(text).unwrap();
        let o = &layout.obstacles[0];
        assert_eq!((o.center, o.yaw_deg), ([0.1, 0.2, 0.03], 15.0));
        assert!(o.path.is_empty() && o.appear.is_none() && o.vanish.is_none());
        assert!(!o.is_moving());
        assert_eq!(toml::to_string(&layout).unwrap(), text);
        // Without a path, `center` is as required as it always was.
        let e = parse_layout("[[obstacles]]\nsize = [0.1, 0.1, 0.1]\n").unwrap_err();
        assert_eq!(e.field, "obstacles[0]");
        assert!(e.message.starts_with("missing field `center`"), "{e}");
    }

    #[test]
    fn a_path_gives_the_pose_left_out_and_round_trips() {
        let o = moving();
        assert!(o.is_moving());
        assert_eq!((o.center, o.yaw_deg), ([0.1, 0.2, 0.04], 10.0));
        assert_eq!(o.path.len(), 3);
        assert_eq!(o.path[2].yaw_deg, 0.0, "a waypoint's yaw defaults to 0");
        assert_eq!((o.appear, o.vanish), (Some(0.5), Some(5.0)));
        let layout = Layout {
            obstacles: vec![o.clone()],
        };
        let written = toml::to_string(&layout).unwrap();
        assert_eq!(parse_layout(&written).unwrap(), layout, "{written}");
    }

    #[test]
    fn unknown_fields_of_a_waypoint_are_named() {
        let text = "[[obstacles]]\nsize = [0.1, 0.1, 0.1]\npath = [{ t = 0.0, center = [0.0, 0.0, 0.05], speed = 1.0 }]\n";
        let e = parse_layout(text).unwrap_err();
        assert_eq!(e.field, "obstacles[0].path[0].speed", "{e}");
    }

    #[test]
    fn pose_at_stands_at_the_ends_and_interpolates_between() {
        let o = moving();
        let close = |t: f64, c: [f64; 3], yaw: f64| {
            let (at, y) = o.placed_at(t);
            let d = (0..3).map(|i| (at[i] - c[i]).abs()).fold(0.0, f64::max);
            assert!(d < 1e-12 && (y - yaw).abs() < 1e-12, "t {t}: {at:?} {y}");
        };
        close(0.0, [0.1, 0.2, 0.04], 10.0);
        close(1.0, [0.1, 0.2, 0.04], 10.0);
        close(1.5, [0.15, 0.2, 0.04], 15.0);
        close(2.0, [0.2, 0.2, 0.04], 20.0);
        close(3.0, [0.3, 0.2, 0.04], 30.0);
        close(3.25, [0.3, 0.15, 0.04], 22.5);
        close(4.0, [0.3, 0.0, 0.04], 0.0);
        close(100.0, [0.3, 0.0, 0.04], 0.0);
        // There from `appear` (included) until `vanish` (excluded).
        assert_eq!(o.pose_at(0.49), None);
        assert_eq!(o.pose_at(0.5), Some(([0.1, 0.2, 0.04], 10.0)));
        assert_eq!(o.pose_at(4.99), Some(([0.3, 0.0, 0.04], 0.0)));
        assert_eq!(o.pose_at(5.0), None);
        assert_eq!(o.pose_at(9.0), None);
    }

    #[test]
    fn a_static_obstacle_is_always_where_it_stands() {
        let o = Obstacle {
            center: [0.1, 0.0, 0.05],
            shape: Shape::Box { size: [0.1; 3] },
            yaw_deg: 5.0,
            ..Obstacle::default()
        };
        for t in [0.0, 1.0, 1e4] {
            assert_eq!(o.pose_at(t), Some(([0.1, 0.0, 0.05], 5.0)));
        }
        // Appear and vanish alone make it time-dependent, though it stays put.
        let blink = Obstacle {
            appear: Some(2.0),
            ..o.clone()
        };
        assert!(blink.is_moving());
        assert_eq!(blink.pose_at(1.0), None);
        assert_eq!(blink.pose_at(2.0), Some(([0.1, 0.0, 0.05], 5.0)));
        assert_eq!(
            blink.still_at([0.2, 0.0, 0.05], 1.0),
            Obstacle {
                center: [0.2, 0.0, 0.05],
                yaw_deg: 1.0,
                ..o
            }
        );
    }
}
