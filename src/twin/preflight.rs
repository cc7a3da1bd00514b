//! What is checked before a run starts, so that bad input fails before any
//! output (exit code 2, one line naming the file and the field): the task's
//! points within reach, a sensor that sees far enough for the lattice, an
//! obstacle surface the sensor can take, and obstacles clear of the arm at
//! home, of the body at A and of the place at B.

use super::RunError;
use crate::kinematics::{Arm, Joints};
use crate::planning::{
    ArmGeometry, CollisionOracle, Load, Part, PartKind, PartShape, Solid, SolidSet, TableRule,
};
use crate::scene::{FieldError, LoadedScene, SceneError, SensorModel};
use crate::vision::Calibration;
use nalgebra::{Point3, Vector3};

use super::options::RunOptions;

/// Gap left between the suction cup and the body's top when grasping, and
/// between the body and the table when releasing.
pub(super) const GAP: f64 = 0.002;

/// Gripper points of the task, computed once from the calibration.
pub(super) struct Waypoints {
    pub above_a: Point3<f64>,
    pub at_a: Point3<f64>,
    pub above_b: Point3<f64>,
    pub at_b: Point3<f64>,
}

/// The task's gripper points, each checked to be within the arm's reach.
pub(super) fn waypoints(
    loaded: &LoadedScene,
    arm: &Arm,
    geometry: &ArmGeometry,
    calibration: &Calibration,
) -> Result<Waypoints, RunError> {
    let scene = &loaded.scene;
    let body_h = scene.body.size[2];
    let grasp_z = body_h + geometry.tool_radius + GAP + geometry.tool_length;
    let up = Vector3::z() * (scene.task.approach_height + geometry.tool_radius);
    let (a, b) = (calibration.a.table, calibration.b.table);
    let at_a = Point3::new(a.x, a.y, grasp_z);
    let at_b = Point3::new(b.x, b.y, grasp_z + GAP);
    let way = Waypoints {
        above_a: at_a + up,
        at_a,
        above_b: at_b + up,
        at_b,
    };
    for (field, p, what) in [
        ("task.a", way.above_a, "above A"),
        ("task.a", way.at_a, "A"),
        ("task.b", way.above_b, "above B"),
        ("task.b", way.at_b, "B"),
    ] {
        if arm.inverse(p).solutions.is_empty() {
            return Err(loaded
                .error(
                    field,
                    format!(
                        "the arm cannot reach {what}: gripper point ({:.3}, {:.3}, {:.3}) m is outside its workspace or joint limits",
                        p.x, p.y, p.z
                    ),
                )
                .into());
        }
    }
    Ok(way)
}

/// The sensor must see at least one lattice move's sweep plus the margin,
/// with the body in hand, so that nothing unseen comes within the margin
/// during a move (the contact sensor checks each move instead).
pub(super) fn sensor_range(
    loaded: &LoadedScene,
    oracle: &CollisionOracle,
    geometry: &ArmGeometry,
    options: &RunOptions,
) -> Result<(), RunError> {
    let scene = &loaded.scene;
    // The scene's own model was checked with the scene; `--sensor` may
    // have put one in its place that has no samples to make imperfect.
    crate::scene::imperfections_fit(&scene.sensor, options.sensor)
        .map_err(|e| SceneError::new(&loaded.path, e))?;
    let needed = oracle.safe_sensor_range(Some(carried_body(loaded, geometry)));
    if options.sensor != SensorModel::Contact && scene.sensor.range < needed {
        return Err(loaded
            .error(
                "sensor.range",
                format!(
                    "{} m is too short for this arm and lattice: a lattice move sweeps the arm up to {:.3} m, so the sensor must see at least {:.3} m (sweep plus margin) to keep the arm off what it has not seen yet",
                    scene.sensor.range,
                    needed - scene.planner.margin,
                    needed
                ),
            )
            .into());
    }
    Ok(())
}

/// The body as the arm will hold it: below the cup's rounded end, with the
/// grasp gap.
fn carried_body(loaded: &LoadedScene, geometry: &ArmGeometry) -> Load {
    let mut body = Load::centred(loaded.scene.body.size.map(|v| 0.5 * v));
    body.offset[2] -= geometry.tool_radius + GAP;
    body
}

/// Where the body stands at the start: its true position when the scene
/// gives one, else where the camera found A.
pub(super) fn body_at(calibration: &Calibration) -> [f64; 2] {
    calibration
        .a
        .truth
        .unwrap_or(calibration.a.table)
        .coords
        .into()
}

/// However the obstacles came (the scene, a layout file, a generated
/// layout): a surface the sensor can take, and no box overlapping the arm
/// at home, the body at A or the place at B (an impossible start or goal).
pub(super) fn obstacles(
    loaded: &LoadedScene,
    geometry: &ArmGeometry,
    home: Joints,
    body_at: [f64; 2],
    way: &Waypoints,
    options: &RunOptions,
) -> Result<(), RunError> {
    let scene = &loaded.scene;
    let file = options.obstacles_file.as_deref().unwrap_or(&loaded.path);
    if let Err(e) = crate::scene::layout_for(scene, &options.obstacles) {
        return Err(SceneError::new(file, e).into());
    }
    let half = scene.body.size.map(|v| 0.5 * v as f32);
    let body = |x: f64, y: f64| {
        vec![Part {
            kind: PartKind::Body,
            shape: PartShape::Cuboid(parry3d::shape::Cuboid::new(parry3d::math::Vector::new(
                half[0], half[1], half[2],
            ))),
            pose: crate::convert::yaw_pose(&Point3::new(x, y, half[2] as f64), 0.0),
        }]
    };
    let mut home_parts = Vec::new();
    geometry.parts(home, &mut home_parts);
    let checks = [
        ("the arm at its home pose", home_parts),
        ("the body at A", body(body_at[0], body_at[1])),
        ("the body placed at B", body(way.at_b.x, way.at_b.y)),
    ];
    for (i, o) in options.obstacles.iter().enumerate() {
        let set = SolidSet::of(&[Solid::from_obstacle(o)]);
        for (what, parts) in &checks {
            if set.clearance(parts, 1.0, TableRule::Ignore) <= 0.0 {
                return Err(SceneError::new(
                    file,
                    FieldError::new(
                        format!("obstacles[{i}]"),
                        format!("overlaps {what}; move or shrink it"),
                    ),
                )
                .into());
            }
        }
    }
    Ok(())
}
