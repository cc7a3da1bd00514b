//! Obstacles of a scene or layout: their number, each one's shape, pose and
//! motion, paths over the table, and the surface the sensor samples of them.

use super::Check;
use super::numbers::{TURN, WORLD, position3, within};
use crate::scene::error::FieldError;
use crate::scene::model::{Obstacle, Scene, Table};
use crate::scene::shape::Shape;

/// Most obstacles in a scene or layout: each may cost a replan with the
/// `object` sensor.
pub const MAX_OBSTACLES: usize = 1000;
/// Most surface samples the proximity sensor may take of the obstacles (it
/// samples their surfaces at half a voxel and scans the samples near the
/// arm at every lattice state): about 50 MB, and a few milliseconds a step.
pub const MAX_SENSOR_SAMPLES: f64 = 4_194_304.0;
/// Each extent of an obstacle, metres: a box's sides, a cylinder's or
/// capsule's height, a mesh's bounding box.
const OBSTACLE_SIZE: (f64, f64) = (0.001, 5.0);
/// The radius of a cylinder, sphere or capsule, metres.
const OBSTACLE_RADIUS: (f64, f64) = (0.0005, 2.5);
/// A mesh's scale along each axis.
const MESH_SCALE: (f64, f64) = (1e-6, 1e3);
/// Times of a motion (waypoints, appear, vanish), simulated seconds: a
/// run lasts seconds to minutes, and a day is past any of them.
const TIME: (f64, f64) = (0.0, 86_400.0);
/// Waypoints per moving obstacle: each costs a few bytes and a step of the
/// binary search that finds the segment of a time.
const MAX_WAYPOINTS: usize = 10_000;

/// Checks the obstacles of a scene or layout file: their number and each
/// one.
pub fn obstacles(list: &[Obstacle]) -> Check {
    if list.len() > MAX_OBSTACLES {
        return Err(FieldError::new(
            "obstacles",
            format!("must be at most {MAX_OBSTACLES} boxes, got {}", list.len()),
        ));
    }
    for (i, o) in list.iter().enumerate() {
        obstacle(&format!("obstacles[{i}]"), o)?;
    }
    Ok(())
}

/// Checks one obstacle of a scene or layout file. With a path, the
/// waypoints come first: `center` and `yaw_deg` are then copies of the
/// first one's, and a bad number is named where the user wrote it.
pub fn obstacle(path: &str, o: &Obstacle) -> Check {
    if o.path.is_empty() {
        position3(&format!("{path}.center"), o.center)?;
    } else {
        waypoints(path, o)?;
    }
    shape(path, &o.shape)?;
    if o.tilt_deg == [0.0; 2] {
        within(&format!("{path}.yaw_deg"), o.yaw_deg, TURN, "deg")?;
    } else {
        for (i, &v) in [o.tilt_deg[0], o.tilt_deg[1], o.yaw_deg].iter().enumerate() {
            within(&format!("{path}.rotation_deg[{i}]"), v, TURN, "deg")?;
        }
    }
    let appear = o.appear.map(|t| (format!("{path}.appear"), t));
    let vanish = o.vanish.map(|t| (format!("{path}.vanish"), t));
    for (field, t) in appear.iter().chain(&vanish) {
        within(field, *t, TIME, "s")?;
    }
    if let (Some(a), Some((field, v))) = (o.appear, vanish)
        && v <= a
    {
        return Err(FieldError::new(
            field,
            format!("must be after {path}.appear ({a} s), got {v} s"),
        ));
    }
    Ok(())
}

/// An obstacle's shape: each size, radius and height within range, and a
/// mesh read (see [`crate::scene::load_meshes`]) and of a size that fits.
fn shape(path: &str, shape: &Shape) -> Check {
    match shape {
        Shape::Box { size } => {
            for (i, &v) in size.iter().enumerate() {
                within(&format!("{path}.size[{i}]"), v, OBSTACLE_SIZE, "m")?;
            }
        }
        Shape::Cylinder { radius, height } | Shape::Capsule { radius, height } => {
            within(&format!("{path}.radius"), *radius, OBSTACLE_RADIUS, "m")?;
            within(&format!("{path}.height"), *height, OBSTACLE_SIZE, "m")?;
        }
        Shape::Sphere { radius } => {
            within(&format!("{path}.radius"), *radius, OBSTACLE_RADIUS, "m")?;
        }
        Shape::Mesh(m) => {
            mesh_scale(&format!("{path}.scale"), m.scale)?;
            let Some(data) = &m.data else {
                return Err(FieldError::new(
                    format!("{path}.mesh"),
                    format!("{}: not read (scene::load_meshes reads mesh files)", m.file),
                ));
            };
            let extent = (0..3)
                .map(|k| data.upper[k] - data.lower[k])
                .fold(0.0, f64::max);
            if extent > OBSTACLE_SIZE.1 {
                return Err(FieldError::new(
                    format!("{path}.scale"),
                    format!(
                        "makes {} {extent:.3} m across, at most {} m (a file in millimetres wants scale = 0.001)",
                        m.file, OBSTACLE_SIZE.1
                    ),
                ));
            }
            let far = data
                .lower
                .iter()
                .chain(&data.upper)
                .fold(0.0f64, |a, &v| a.max(v.abs()));
            if far > WORLD {
                return Err(FieldError::new(
                    format!("{path}.mesh"),
                    format!(
                        "{} reaches {far:.3} m from its origin, which `center` places: at most {WORLD} m",
                        m.file
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// A mesh's `scale`: each factor within [`MESH_SCALE`].
pub(crate) fn mesh_scale(path: &str, scale: [f64; 3]) -> Check {
    for (i, &v) in scale.iter().enumerate() {
        within(&format!("{path}[{i}]"), v, MESH_SCALE, "")?;
    }
    Ok(())
}

/// A path's waypoints: each finite and in the world, times at or after 0
/// and strictly increasing (so that every segment has a duration to
/// interpolate over), and the obstacle's own pose the first waypoint's.
fn waypoints(path: &str, o: &Obstacle) -> Check {
    if o.path.len() > MAX_WAYPOINTS {
        return Err(FieldError::new(
            format!("{path}.path"),
            format!(
                "must have at most {MAX_WAYPOINTS} waypoints, got {}",
                o.path.len()
            ),
        ));
    }
    for (k, w) in o.path.iter().enumerate() {
        let at = format!("{path}.path[{k}]");
        within(&format!("{at}.t"), w.t, TIME, "s")?;
        if k > 0 && w.t <= o.path[k - 1].t {
            return Err(FieldError::new(
                format!("{at}.t"),
                format!(
                    "must be after {path}.path[{}].t ({} s): waypoints go in time order, got {} s",
                    k - 1,
                    o.path[k - 1].t,
                    w.t
                ),
            ));
        }
        position3(&format!("{at}.center"), w.center)?;
        within(&format!("{at}.yaw_deg"), w.yaw_deg, TURN, "deg")?;
    }
    let first = o.path[0];
    if o.center != first.center {
        return Err(FieldError::new(
            format!("{path}.center"),
            format!(
                "must be {path}.path[0].center ({:?}) or left out, got {:?}",
                first.center, o.center
            ),
        ));
    }
    if o.yaw_deg != first.yaw_deg {
        return Err(FieldError::new(
            format!("{path}.yaw_deg"),
            format!(
                "must be {path}.path[0].yaw_deg ({}) or left out, got {}",
                first.yaw_deg, o.yaw_deg
            ),
        ));
    }
    Ok(())
}

/// Moving obstacles stay over `table`: every waypoint's centre within its
/// x and y extents (the table is convex, so the segments between them are
/// too). Where a static box stands is not checked here.
pub(super) fn paths_on_table(list: &[Obstacle], t: &Table) -> Check {
    for (i, o) in list.iter().enumerate() {
        for (k, w) in o.path.iter().enumerate() {
            let [x, y, _] = w.center;
            if x < t.x[0] || x > t.x[1] || y < t.y[0] || y > t.y[1] {
                return Err(FieldError::new(
                    format!("obstacles[{i}].path[{k}].center"),
                    format!(
                        "{:?} is outside the table (x {} .. {}, y {} .. {}): a path stays over the table",
                        w.center, t.x[0], t.x[1], t.y[0], t.y[1]
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Checks a layout's obstacles against the scene they replace the
/// obstacles of: moving ones' paths over the scene's table, and the
/// proximity sensor's samples of their surfaces at the scene's voxel
/// bounded. The error names a field of the layout file (`obstacles`, or
/// a waypoint's centre).
pub fn layout_for(scene: &Scene, list: &[Obstacle]) -> Check {
    paths_on_table(list, &scene.table)?;
    match sensor_samples_error(scene.sensor.voxel, list) {
        Some(e) => Err(FieldError::new(
            "obstacles",
            format!("too much surface for the scene's sensor.voxel: {e}"),
        )),
        None => Ok(()),
    }
}

/// How many surface samples the proximity sensor takes of `obstacles` with
/// voxels of `voxel`: each shape's surface sampled at most half a voxel
/// apart, as `twin::surface` does (a box's faces on a grid, edges
/// included; see [`Shape::sample_count`]).
pub fn sensor_samples(voxel: f64, obstacles: &[Obstacle]) -> f64 {
    let spacing = 0.5 * voxel;
    obstacles
        .iter()
        .map(|o| o.shape.sample_count(spacing) as f64)
        .sum()
}

/// The reason `obstacles` are too much surface for `voxel`, if they are.
pub(super) fn sensor_samples_error(voxel: f64, obstacles: &[Obstacle]) -> Option<String> {
    let n = sensor_samples(voxel, obstacles);
    (n > MAX_SENSOR_SAMPLES).then(|| {
        format!(
            "at {voxel} m the obstacles' surfaces take {n:.0} sensor samples, at most {MAX_SENSOR_SAMPLES:.0}; use a coarser voxel or fewer, smaller obstacles"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Waypoint;
    use crate::scene::validate::validate;

    const SEED: &str = include_str!("../../../scenes/seed.toml");

    #[test]
    fn sensor_samples_count_each_face_with_its_edges() {
        let cube = Obstacle {
            center: [0.0; 3],
            shape: Shape::Box { size: [0.1; 3] },
            yaw_deg: 0.0,
            ..Obstacle::default()
        };
        // 0.1 m at 5 mm spacing: 20 intervals, 21 samples along each edge.
        assert_eq!(sensor_samples(0.01, &[cube]), 6.0 * 21.0 * 21.0);
    }

    /// A box crossing the seed table, over its first waypoint's pose.
    fn crossing() -> Obstacle {
        let path = vec![
            Waypoint {
                t: 0.0,
                center: [0.1, 0.3, 0.04],
                yaw_deg: 0.0,
            },
            Waypoint {
                t: 2.0,
                center: [0.3, 0.3, 0.04],
                yaw_deg: 45.0,
            },
            Waypoint {
                t: 4.0,
                center: [0.3, 0.1, 0.04],
                yaw_deg: 45.0,
            },
        ];
        Obstacle {
            center: path[0].center,
            shape: Shape::Box {
                size: [0.04, 0.04, 0.08],
            },
            yaw_deg: 0.0,
            tilt_deg: [0.0; 2],
            path,
            appear: Some(1.0),
            vanish: Some(9.0),
        }
    }

    /// The field `o` is rejected at, as obstacle 0 of a layout.
    fn rejected(o: Obstacle) -> FieldError {
        obstacles(&[o]).expect_err("rejected")
    }

    #[test]
    fn a_valid_motion_passes() {
        assert_eq!(obstacles(&[crossing()]), Ok(()));
        let mut scene = crate::scene::parse(SEED, "seed").unwrap();
        scene.obstacles.push(crossing());
        assert_eq!(validate(&scene), Ok(()));
        assert_eq!(layout_for(&scene, &[crossing()]), Ok(()));
    }

    #[test]
    fn waypoints_out_of_time_order_name_the_later_time() {
        let mut o = crossing();
        o.path[2].t = 1.5;
        let e = rejected(o.clone());
        assert_eq!(e.field, "obstacles[0].path[2].t", "{e}");
        assert!(e.message.contains("time order"), "{e}");
        // Two waypoints at one time are out of order too: a jump.
        o.path[2].t = 2.0;
        assert_eq!(rejected(o).field, "obstacles[0].path[2].t");
    }

    #[test]
    fn negative_and_non_finite_times_are_named() {
        let mut o = crossing();
        o.path[0].t = -1.0;
        let e = rejected(o);
        assert_eq!(e.field, "obstacles[0].path[0].t");
        assert_eq!(e.message, "must be >= 0, got -1");
        let mut o = crossing();
        o.path[1].t = f64::INFINITY;
        assert_eq!(rejected(o).field, "obstacles[0].path[1].t");
        let mut o = crossing();
        o.appear = Some(-0.5);
        assert_eq!(rejected(o).field, "obstacles[0].appear");
        let mut o = crossing();
        o.appear = None;
        o.vanish = Some(f64::NAN);
        let e = rejected(o);
        assert_eq!(e.field, "obstacles[0].vanish");
        assert!(e.message.contains("finite"), "{e}");
    }

    #[test]
    fn a_vanish_not_after_the_appear_is_named() {
        for vanish in [1.0, 0.5] {
            let mut o = crossing();
            o.vanish = Some(vanish);
            let e = rejected(o);
            assert_eq!(e.field, "obstacles[0].vanish", "{e}");
            assert!(e.message.contains("after obstacles[0].appear"), "{e}");
        }
        // Either alone is fine.
        let mut o = crossing();
        o.appear = None;
        o.vanish = Some(0.5);
        assert_eq!(obstacles(&[o]), Ok(()));
    }

    #[test]
    fn non_finite_waypoints_are_named_where_written() {
        let mut o = crossing();
        o.path[0].center[1] = f64::NAN;
        o.center = o.path[0].center;
        assert_eq!(rejected(o).field, "obstacles[0].path[0].center[1]");
        let mut o = crossing();
        o.path[1].yaw_deg = f64::NEG_INFINITY;
        assert_eq!(rejected(o).field, "obstacles[0].path[1].yaw_deg");
        let mut o = crossing();
        o.path[2].center[0] = 11.0;
        assert_eq!(rejected(o).field, "obstacles[0].path[2].center[0]");
    }

    #[test]
    fn a_pose_that_is_not_the_first_waypoints_is_named() {
        let mut o = crossing();
        o.center[0] += 0.01;
        let e = rejected(o);
        assert_eq!(e.field, "obstacles[0].center");
        assert!(e.message.contains("left out"), "{e}");
        let mut o = crossing();
        o.yaw_deg = 3.0;
        assert_eq!(rejected(o).field, "obstacles[0].yaw_deg");
    }

    #[test]
    fn a_path_off_the_table_is_named_in_the_scene_and_for_a_layout() {
        let mut scene = crate::scene::parse(SEED, "seed").unwrap();
        let mut o = crossing();
        // The seed table's x runs to 0.45.
        o.path[1].center[0] = 0.46;
        scene.obstacles.push(o.clone());
        let e = validate(&scene).unwrap_err();
        let i = scene.obstacles.len() - 1;
        assert_eq!(e.field, format!("obstacles[{i}].path[1].center"), "{e}");
        assert!(e.message.contains("outside the table"), "{e}");
        // A layout has no table of its own: the scene's holds it.
        assert_eq!(obstacles(&[o.clone()]), Ok(()));
        let e = layout_for(&scene, &[crossing(), o]).unwrap_err();
        assert_eq!(e.field, "obstacles[1].path[1].center", "{e}");
    }

    #[test]
    fn too_many_waypoints_are_named() {
        let mut o = crossing();
        o.path = (0..=MAX_WAYPOINTS)
            .map(|k| Waypoint {
                t: k as f64,
                ..o.path[0]
            })
            .collect();
        assert_eq!(rejected(o).field, "obstacles[0].path");
    }
}
