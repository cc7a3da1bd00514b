//! The scene's arm as a URDF robot description, for the tools robotics
//! engineers already use (ROS, MoveIt, Gazebo, Rerun's URDF loader).
//!
//! The tree, in the table frame (SI units, z up, angles in radians):
//!
//! ```text
//! table                    the table frame; the table box with `with_scene`
//! ├─ yaw (revolute, z)     at the column's foot, turned by the base yaw
//! │  └─ column             capsule from the foot to the shoulder axis
//! │     └─ shoulder (revolute, -y)
//! │        └─ upper_arm
//! │           └─ elbow (revolute, -y)
//! │              └─ forearm
//! │                 └─ tool_pitch (revolute, -y)
//! │                    └─ tool   its origin is the gripper point
//! └─ obstacle_<i>_mount (fixed, `with_scene`)
//!    └─ obstacle_<i>
//! ```
//!
//! The yaw joint hangs straight off the root rather than off a fixed,
//! shapeless `base` link: rapier3d-urdf 0.36.1 drops such a link together
//! with the placement of its fixed joint (it puts the arm at the table's
//! origin), and the twin's base has no shape of its own anyway.
//!
//! The joint values are [`kinematics`](crate::kinematics)' own: all zero
//! is the arm stretched out horizontally along the base yaw, a positive
//! shoulder or elbow angle raises the link's far end (hence the `-y`
//! axes). The twin's fourth joint, `tool_pitch`, is what keeps the suction
//! tool hanging straight down: it is driven to `-(shoulder + elbow)`
//! ([`tool_pitch`]). It is a joint of its own rather than part of the
//! forearm because URDF's `mimic` follows a single joint, not a sum.
//!
//! The shapes are the twin's: each link, and the tool, is the capsule
//! [`ArmGeometry`] gives it, written as a cylinder and two spheres because
//! capsules are not in the URDF specification that ROS and most loaders
//! implement (their union is exactly the capsule). Masses and inertias are
//! those of the capsules at the twin's link density.

use crate::kinematics::{Arm, Joints};
use crate::planning::ArmGeometry;
use crate::record::style;
use crate::scene::{Obstacle, Scene, Shape, Table};
use crate::twin::world::LINK_DENSITY;
use std::f64::consts::{FRAC_PI_2, PI};
use urdf_rs::{
    Axis, Collision, Color, Geometry, Inertia, Inertial, Joint, JointLimit, JointType, Link,
    LinkName, Mass, Material, Pose, Robot, Vec3, Vec4, Visual,
};

/// The root link: the scene's table frame.
pub const ROOT: &str = "table";
/// The arm's moving links from the base out; the last one's origin is the
/// gripper point, [`Arm::forward`].
pub const LINKS: [&str; 4] = ["column", "upper_arm", "forearm", "tool"];
/// The scene's three joints, in [`Joints`] order (`yaw`, `shoulder`,
/// `elbow`: the names of the scene's `*_limits_deg` fields).
pub const JOINTS: [&str; 3] = ["yaw", "shoulder", "elbow"];
/// The joint that keeps the tool vertical.
pub const TOOL_JOINT: &str = "tool_pitch";

/// What to put in the description besides the arm.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UrdfOptions {
    /// The table (on the root link) and the hidden obstacles (fixed links
    /// `obstacle_<i>`), so a viewer shows the arm in its scene.
    pub with_scene: bool,
}

/// The `tool_pitch` value that keeps the tool hanging straight down at
/// `q`, as the twin's motor holds it.
pub fn tool_pitch(q: Joints) -> f64 {
    -(q.shoulder + q.elbow)
}

/// The scene's arm (and with [`UrdfOptions::with_scene`], its table and
/// obstacles) as a URDF robot named after the scene.
pub fn robot(scene: &Scene, options: UrdfOptions) -> Robot {
    let arm = Arm::from_spec(&scene.arm);
    // The same geometry the twin builds its Rapier bodies from.
    let geometry = ArmGeometry::new(&arm, scene.arm.tool_length);
    let link_color = rgba(style::ARM_LINK);
    let mut links = vec![link(ROOT, Vec::new(), None)];
    let mut joints = Vec::new();

    let (a, b, c) = (arm.column, arm.upper_arm, arm.forearm);
    let r = arm.link_radius;
    let t = geometry.tool_length;

    let column = Capsule::new([0.0, 0.0, 0.0], [0.0, 0.0, a], r);
    let upper = Capsule::new([0.0, 0.0, 0.0], [b, 0.0, 0.0], r);
    let fore = Capsule::new([0.0, 0.0, 0.0], [c, 0.0, 0.0], r);
    let tool = Capsule::new([0.0, 0.0, 0.0], [0.0, 0.0, -t], geometry.tool_radius);
    let tool_color = rgba(style::ARM_TOOL);
    for (name, capsule, look) in [
        ("column", &column, ("arm_link", link_color)),
        ("upper_arm", &upper, ("arm_link", link_color)),
        ("forearm", &fore, ("arm_link", link_color)),
        ("tool", &tool, ("arm_tool", tool_color)),
    ] {
        let (material, color) = look;
        let inertial = capsule.inertial();
        links.push(link(
            name,
            capsule.shapes(),
            Some((material, color, inertial)),
        ));
    }

    let lim = &arm.limits;
    let speed = scene.arm.max_speed_deg_s.to_radians();
    let pitch_axis = [0.0, -1.0, 0.0];
    let revolute = |name: &str, parent: &str, child: &str, at: [f64; 3], axis, range: [f64; 2]| {
        Joint {
            name: name.into(),
            joint_type: JointType::Revolute,
            origin: pose(at, [0.0; 3]),
            parent: LinkName {
                link: parent.into(),
            },
            child: LinkName { link: child.into() },
            axis: Axis { xyz: Vec3(axis) },
            limit: JointLimit {
                lower: range[0],
                upper: range[1],
                // The twin's motors are acceleration-driven: it states no
                // torque limit, and inventing one would mislead.
                effort: 0.0,
                // The scene limits the norm over the joints, so no single
                // joint goes faster.
                velocity: speed,
            },
            calibration: None,
            dynamics: None,
            mimic: None,
            safety_controller: None,
        }
    };
    let range = |i: usize| [lim.min[i], lim.max[i]];
    let mut yaw = revolute(
        JOINTS[0],
        ROOT,
        "column",
        arm.base.into(),
        [0.0, 0.0, 1.0],
        range(0),
    );
    // Yaw 0 points along the scene's base yaw.
    yaw.origin.rpy = Vec3([0.0, 0.0, arm.base_yaw]);
    joints.push(yaw);
    joints.push(revolute(
        JOINTS[1],
        "column",
        "upper_arm",
        [0.0, 0.0, a],
        pitch_axis,
        range(1),
    ));
    joints.push(revolute(
        JOINTS[2],
        "upper_arm",
        "forearm",
        [b, 0.0, 0.0],
        pitch_axis,
        range(2),
    ));
    // Exactly the values -(shoulder + elbow) takes within the limits.
    let tool_range = [-(lim.max[1] + lim.max[2]), -(lim.min[1] + lim.min[2])];
    let mut tool_joint = revolute(
        TOOL_JOINT,
        "forearm",
        "tool",
        [c, 0.0, 0.0],
        pitch_axis,
        tool_range,
    );
    // Its rate is that of shoulder + elbow: at most sqrt(2) times the
    // norm the scene limits.
    tool_joint.limit.velocity = speed * std::f64::consts::SQRT_2;
    joints.push(tool_joint);

    if options.with_scene {
        links[0] = table_link(&scene.table);
        for (i, o) in scene.obstacles.iter().enumerate() {
            let (l, j) = obstacle(i, o);
            links.push(l);
            joints.push(j);
        }
    }

    Robot {
        name: scene.name.clone(),
        links,
        joints,
        materials: Vec::new(),
    }
}

/// The robot as URDF XML text.
pub fn to_string(robot: &Robot) -> Result<String, urdf_rs::UrdfError> {
    let body = urdf_rs::write_to_string(robot)?;
    Ok(format!("<?xml version=\"1.0\"?>\n{body}\n"))
}

/// A capsule between two points of a link's frame.
struct Capsule {
    a: [f64; 3],
    b: [f64; 3],
    radius: f64,
}

impl Capsule {
    fn new(a: [f64; 3], b: [f64; 3], radius: f64) -> Self {
        Self { a, b, radius }
    }

    fn length(&self) -> f64 {
        let d: [f64; 3] = std::array::from_fn(|i| self.b[i] - self.a[i]);
        d.iter().map(|v| v * v).sum::<f64>().sqrt()
    }

    /// Where the cylinder sits: at the midpoint, its z axis (URDF's
    /// cylinder axis) along the segment. Segments here run along +x, +z
    /// or -z of their link, which is all the arm needs.
    fn axis_pose(&self) -> Pose {
        let mid = std::array::from_fn(|i| 0.5 * (self.a[i] + self.b[i]));
        let d: [f64; 3] = std::array::from_fn(|i| self.b[i] - self.a[i]);
        let rpy = if d[0].abs() > d[2].abs() {
            // Pitch +90 deg turns z onto +x.
            [0.0, FRAC_PI_2 * d[0].signum(), 0.0]
        } else if d[2] < 0.0 {
            [PI, 0.0, 0.0]
        } else {
            [0.0; 3]
        };
        pose(mid, rpy)
    }

    /// The cylinder and the two end spheres.
    fn shapes(&self) -> Vec<(Pose, Geometry)> {
        let sphere = Geometry::Sphere {
            radius: self.radius,
        };
        vec![
            (
                self.axis_pose(),
                Geometry::Cylinder {
                    radius: self.radius,
                    length: self.length(),
                },
            ),
            (pose(self.a, [0.0; 3]), sphere.clone()),
            (pose(self.b, [0.0; 3]), sphere),
        ]
    }

    /// Mass and inertia of the solid capsule at the twin's link density,
    /// about its centre in [`Self::axis_pose`]'s frame (z along the axis).
    fn inertial(&self) -> Inertial {
        let (r, l) = (self.radius, self.length());
        let rho = f64::from(LINK_DENSITY);
        let cylinder = rho * PI * r * r * l;
        let spheres = rho * 4.0 / 3.0 * PI * r.powi(3);
        let axial = cylinder * r * r / 2.0 + spheres * 2.0 * r * r / 5.0;
        // The two hemispheres' own inertia moved out to the cylinder's ends.
        let across = cylinder * (l * l / 12.0 + r * r / 4.0)
            + spheres * (2.0 * r * r / 5.0 + l * l / 4.0 + 3.0 * l * r / 8.0);
        Inertial {
            origin: self.axis_pose(),
            mass: Mass {
                value: cylinder + spheres,
            },
            inertia: Inertia {
                ixx: across,
                ixy: 0.0,
                ixz: 0.0,
                iyy: across,
                iyz: 0.0,
                izz: axial,
            },
        }
    }
}

fn pose(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    Pose {
        xyz: Vec3(xyz),
        rpy: Vec3(rpy),
    }
}

fn rgba(c: rerun::Color) -> [f64; 4] {
    c.0.to_array().map(|v| f64::from(v) / 255.0)
}

/// A link with the same shapes for what is drawn and what collides, as in
/// the twin, where the drawn capsules are the colliders.
fn link(
    name: &str,
    shapes: Vec<(Pose, Geometry)>,
    look: Option<(&str, [f64; 4], Inertial)>,
) -> Link {
    let (material, inertial) = match look {
        Some((m, color, inertial)) => (
            Some(Material {
                name: m.into(),
                color: Some(Color { rgba: Vec4(color) }),
                texture: None,
            }),
            inertial,
        ),
        None => (None, Inertial::default()),
    };
    Link {
        name: name.into(),
        inertial,
        visual: shapes
            .iter()
            .map(|(origin, geometry)| Visual {
                name: None,
                origin: origin.clone(),
                geometry: geometry.clone(),
                material: material.clone(),
            })
            .collect(),
        collision: shapes
            .into_iter()
            .map(|(origin, geometry)| Collision {
                name: None,
                origin,
                geometry,
            })
            .collect(),
    }
}

fn fixed(name: &str, parent: &str, child: &str, origin: Pose) -> Joint {
    Joint {
        name: name.into(),
        joint_type: JointType::Fixed,
        origin,
        parent: LinkName {
            link: parent.into(),
        },
        child: LinkName { link: child.into() },
        axis: Axis::default(),
        limit: JointLimit::default(),
        calibration: None,
        dynamics: None,
        mimic: None,
        safety_controller: None,
    }
}

/// The root link carrying the table box, whose top face is z = 0.
fn table_link(table: &Table) -> Link {
    let size = [
        table.x[1] - table.x[0],
        table.y[1] - table.y[0],
        table.thickness,
    ];
    let center = [
        0.5 * (table.x[0] + table.x[1]),
        0.5 * (table.y[0] + table.y[1]),
        -0.5 * table.thickness,
    ];
    boxed(ROOT, center, size, "table", rgba(style::TABLE))
}

/// Obstacle `i` as a fixed link whose frame is the obstacle's own (a
/// shape's centre, a mesh file's origin): a box, a cylinder or a sphere
/// as itself, a capsule as a cylinder and two spheres (URDF has no
/// capsule), a mesh as its file at its scale.
fn obstacle(i: usize, o: &Obstacle) -> (Link, Joint) {
    let name = format!("obstacle_{i}");
    let at = |g: Geometry| vec![(pose([0.0; 3], [0.0; 3]), g)];
    let shapes = match &o.shape {
        Shape::Box { size } => at(Geometry::Box { size: Vec3(*size) }),
        Shape::Cylinder { radius, height } => at(Geometry::Cylinder {
            radius: *radius,
            length: *height,
        }),
        Shape::Sphere { radius } => at(Geometry::Sphere { radius: *radius }),
        Shape::Capsule { radius, height } => {
            Capsule::new([0.0, 0.0, -0.5 * height], [0.0, 0.0, 0.5 * height], *radius).shapes()
        }
        Shape::Mesh(m) => {
            let file = m.resolved.clone().unwrap_or_else(|| m.file.clone().into());
            let file = std::path::absolute(&file).unwrap_or(file);
            at(Geometry::Mesh {
                filename: file.display().to_string(),
                scale: Some(Vec3(m.scale)),
            })
        }
    };
    let link = fixed_link(&name, shapes, "obstacle", rgba(style::HIDDEN));
    let joint = fixed(
        &format!("{name}_mount"),
        ROOT,
        &name,
        pose(
            o.center,
            [
                o.tilt_deg[0].to_radians(),
                o.tilt_deg[1].to_radians(),
                o.yaw_deg.to_radians(),
            ],
        ),
    );
    (link, joint)
}

/// A link that is one box, which does not move (no mass stated: a fixed
/// link's mass is never used).
fn boxed(name: &str, center: [f64; 3], size: [f64; 3], material: &str, color: [f64; 4]) -> Link {
    fixed_link(
        name,
        vec![(pose(center, [0.0; 3]), Geometry::Box { size: Vec3(size) })],
        material,
        color,
    )
}

/// A link of `shapes` that does not move, in one colour.
fn fixed_link(name: &str, shapes: Vec<(Pose, Geometry)>, material: &str, color: [f64; 4]) -> Link {
    let mut l = link(name, shapes, None);
    for v in &mut l.visual {
        v.material = Some(Material {
            name: material.into(),
            color: Some(Color { rgba: Vec4(color) }),
            texture: None,
        });
    }
    l
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capsule_mass_properties_are_parrys() {
        use parry3d::math::Vector;
        let (r, l) = (0.02f64, 0.35f64);
        let ours = Capsule::new([0.0; 3], [l, 0.0, 0.0], r).inertial();
        let parry = parry3d::shape::Capsule::new(
            Vector::new(0.0, 0.0, -(l as f32) / 2.0),
            Vector::new(0.0, 0.0, l as f32 / 2.0),
            r as f32,
        );
        let props = parry3d::shape::Shape::mass_properties(&parry, LINK_DENSITY);
        let rel = |a: f64, b: f32| (a - f64::from(b)).abs() / f64::from(b);
        assert!(rel(ours.mass.value, props.mass()) < 1e-5);
        let p = props.principal_inertia();
        let mut across = [p.x, p.y, p.z];
        across.sort_by(f32::total_cmp);
        // Two equal moments across the axis, the smaller one along it.
        assert!(rel(ours.inertia.izz, across[0]) < 1e-4, "{ours:?} {p:?}");
        assert!(rel(ours.inertia.ixx, across[2]) < 1e-4, "{ours:?} {p:?}");
    }

    #[test]
    fn cylinder_axes_follow_their_segments() {
        let z = |c: &Capsule| {
            let rpy = c.axis_pose().rpy;
            // z axis of R = Rz(y) Ry(p) Rx(r), third column.
            let (sr, cr) = rpy[0].sin_cos();
            let (sp, cp) = rpy[1].sin_cos();
            let (sy, cy) = rpy[2].sin_cos();
            [cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr]
        };
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|i| (a[i] - b[i]).abs() < 1e-12);
        let c = Capsule::new([0.0; 3], [0.3, 0.0, 0.0], 0.01);
        assert!(close(z(&c), [1.0, 0.0, 0.0]), "{:?}", z(&c));
        let c = Capsule::new([0.0; 3], [0.0, 0.0, -0.05], 0.01);
        assert!(close(z(&c), [0.0, 0.0, -1.0]), "{:?}", z(&c));
        let c = Capsule::new([0.0; 3], [0.0, 0.0, 0.25], 0.01);
        assert!(close(z(&c), [0.0, 0.0, 1.0]), "{:?}", z(&c));
    }
}
