//! Hidden obstacles as files write them: which fields each shape takes,
//! the rotation, and a moving obstacle's path and where it puts it when.

use crate::scene::shape::{MeshRef, SHAPE_NAMES, Shape};
use serde::{Deserialize, Serialize};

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
