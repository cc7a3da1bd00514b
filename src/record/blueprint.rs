//! The default layout that comes with every recording, so that a replay
//! opens on what matters instead of the viewer's guess: the panels, and
//! the 3D view's eye on the table with the arm and the obstacles in frame.
//!
//! Rerun's Rust blueprint builder (0.36) has no setter for a 3D view's
//! properties, but a view property is only an archetype logged under the
//! view's entity in the blueprint store (`view/<id>/EyeControls3D`, which
//! is what the Python SDK's `Spatial3DView(eye_controls=...)` logs and
//! what the builder itself does for the properties it does expose). So the
//! builder sends its layout into a memory stream, the eye is added to
//! those messages, and all of them go out through
//! `RecordingStream::send_blueprint`, activation last.

use super::paths;
use crate::kinematics::{Arm, Joints};
use crate::scene::{Obstacle, Scene};
use nalgebra::{Point3, Vector3};
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel,
    Spatial2DView, Spatial3DView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::components::{Position3D, Vector3D};
use rerun::external::re_sdk_types::blueprint::archetypes::EyeControls3D;
use rerun::log::{Chunk, LogMsg, RowId};
use rerun::{Archetype, RecordingStream, RecordingStreamBuilder, Timeline};

/// The field of view the framing fits everything into, narrower than the
/// viewer's own so that a margin is left: at 60 degrees the seed scene's
/// table touches the edge of the 3D view in the default window.
const FRAMING_FOV_DEG: f64 = 50.0;
/// The eye looks down at the table from this high (degrees above the table).
const EYE_ELEVATION_DEG: f64 = 35.0;
/// And from this far round from straight across the table from the base,
/// so that the arm's links do not line up one behind the other.
const EYE_AZIMUTH_DEG: f64 = 35.0;

/// Sends the default layout and makes it the active and the default one
/// (so that the viewer's reset comes back to it). Failing to send it only
/// leaves the viewer to its own layout.
pub fn send(rec: &RecordingStream, scene: &Scene, obstacles: &[Obstacle]) {
    let _ = try_send(rec, scene, obstacles);
}

fn try_send(
    rec: &RecordingStream,
    scene: &Scene,
    obstacles: &[Obstacle],
) -> Result<(), Box<dyn std::error::Error>> {
    // A disabled stream has no application id to lay out.
    let Some(info) = rec.store_info() else {
        return Ok(());
    };
    let world = ContainerLike::from(
        Spatial3DView::new("World")
            .with_origin(paths::ROOT)
            .with_contents(paths::WORLD_CONTENTS),
    );
    let ContainerLike::View(view) = &world else {
        unreachable!("a view converts to ContainerLike::View");
    };
    let eye_entity = paths::view_property(&view.blueprint_path(), EyeControls3D::name());

    let (staging, storage) = RecordingStreamBuilder::new(info.application_id().clone()).memory()?;
    let moving = obstacles.iter().any(Obstacle::is_moving);
    layout(world, scene.camera.model.is_some(), moving).send(
        &staging,
        BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    let mut messages = storage.take();
    let activation = messages.iter().find_map(|m| match m {
        LogMsg::BlueprintActivationCommand(c) => Some(c.clone()),
        _ => None,
    });
    let Some(activation) = activation else {
        return Err("the blueprint builder sent no activation".into());
    };
    // Only the layout's own store: the staging stream announces itself too.
    messages.retain(|m| {
        !matches!(m, LogMsg::BlueprintActivationCommand(_))
            && m.store_id() == &activation.blueprint_id
    });
    let (position, target) = eye(scene, obstacles);
    let eye = EyeControls3D::new()
        .with_position(position)
        .with_look_target(target)
        .with_eye_up(Vector3D::from([0.0, 0.0, 1.0]));
    let chunk = Chunk::builder(eye_entity)
        .with_archetype(
            RowId::new(),
            [(Timeline::new_sequence(paths::BLUEPRINT_TIME), 0)],
            &eye,
        )
        .build()?;
    messages.push(LogMsg::ArrowMsg(
        activation.blueprint_id.clone(),
        chunk.to_arrow_msg()?,
    ));
    rec.send_blueprint(messages, activation);
    Ok(())
}

/// The eye's position and the point it looks at (and orbits): the middle
/// of the table top, the obstacles and the arm in its home pose, seen from
/// the side of the table away from the arm's base, from far enough that a
/// ball around all of them fits the view.
fn eye(scene: &Scene, obstacles: &[Obstacle]) -> (Position3D, Position3D) {
    let t = &scene.table;
    let mut points = Vec::new();
    for x in t.x {
        for y in t.y {
            points.push(Point3::new(x, y, 0.0));
            points.push(Point3::new(x, y, -t.thickness));
        }
    }
    for o in obstacles {
        // The ball around its shape, whatever its rotation.
        let (lo, hi) = o.shape.local_bounds().unwrap_or(([0.0; 3], [0.0; 3]));
        let r = (0..3)
            .map(|k| lo[k].abs().max(hi[k].abs()).powi(2))
            .sum::<f64>()
            .sqrt();
        let c = Point3::from(o.center);
        points.push(c - Vector3::repeat(r));
        points.push(c + Vector3::repeat(r));
    }
    let arm = Arm::from_spec(&scene.arm);
    let home = Joints::from_degrees(scene.arm.home_deg);
    let gripper = arm.forward(home);
    let base = Point3::from(scene.arm.base);
    points.extend([
        base,
        arm.shoulder(),
        arm.elbow(home),
        gripper,
        gripper - Vector3::z() * scene.arm.tool_length,
    ]);
    let (mut lo, mut hi) = (points[0], points[0]);
    for p in &points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let target = nalgebra::center(&lo, &hi);
    // The arm's points are on the links' axes; the links are this thick.
    let radius = 0.5 * (hi - lo).norm() + scene.arm.link_radius;

    let away = Vector3::new(target.x - base.x, target.y - base.y, 0.0);
    let away = if away.norm() > 1e-6 {
        away.normalize()
    } else {
        -Vector3::y()
    };
    let (s, c) = EYE_AZIMUTH_DEG.to_radians().sin_cos();
    let across = Vector3::new(c * away.x - s * away.y, s * away.x + c * away.y, 0.0);
    let (up, level) = EYE_ELEVATION_DEG.to_radians().sin_cos();
    let direction = across * level + Vector3::z() * up;
    let distance = radius / (0.5 * FRAMING_FOV_DEG.to_radians()).sin();
    let position = target + direction * distance;
    let f = |p: Point3<f64>| Position3D::new(p.x as f32, p.y as f32, p.z as f32);
    (f(position), f(target))
}

/// The 3D world (`world`) large on the left; the camera, the joint plots,
/// tracking error and expansions (and, where something moves, the
/// separation from it), and the events on the right.
fn layout(world: ContainerLike, has_camera_model: bool, moving: bool) -> Blueprint {
    let camera = Spatial2DView::new("Camera").with_origin(if has_camera_model {
        paths::CAMERA
    } else {
        paths::IMAGE_2D
    });
    let joints = TimeSeriesView::new("Joints (deg): target vs actual").with_origin(paths::JOINTS);
    let tracking = TimeSeriesView::new("Tracking error (mm)").with_origin(paths::TRACKING_ERROR);
    let expansions = TimeSeriesView::new("Expansions per plan").with_origin(paths::EXPANSIONS);
    let events = TextLogView::new("Events").with_origin(paths::EVENTS);
    let mut plots = vec![ContainerLike::from(tracking), expansions.into()];
    if moving {
        plots.push(
            TimeSeriesView::new("Separation (mm)")
                .with_origin(paths::SEPARATION)
                .into(),
        );
    }
    let right = Vertical::new([
        ContainerLike::from(camera),
        joints.into(),
        Horizontal::new(plots).into(),
        events.into(),
    ])
    .with_row_shares([3.0, 2.0, 1.6, 1.6]);
    Blueprint::new(Horizontal::new([world, right.into()]).with_column_shares([3.0, 2.0]))
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
        .with_time_panel(
            TimePanel::new()
                .with_timeline(paths::SIM_TIME)
                .with_state(PanelState::Collapsed),
        )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::LoadedScene;
    use std::path::Path;

    fn shipped(name: &str) -> LoadedScene {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{name}.toml"));
        crate::scene::load(&file).expect("the shipped scene loads")
    }

    fn point(p: Position3D) -> Point3<f64> {
        Point3::from(p.0.0.map(f64::from))
    }

    #[test]
    fn the_eye_looks_at_the_table_from_the_side_away_from_the_base() {
        for name in ["seed", "rendered", "wall", "oblique"] {
            let loaded = shipped(name);
            let scene = &loaded.scene;
            let (position, target) = eye(scene, &scene.obstacles);
            let (position, target) = (point(position), point(target));
            let t = &scene.table;
            assert!(
                (t.x[0]..=t.x[1]).contains(&target.x) && (t.y[0]..=t.y[1]).contains(&target.y),
                "{name}: looks at {target} off the table"
            );
            assert!(
                position.z > target.z,
                "{name}: the eye is below what it looks at"
            );
            let base = Point3::from(scene.arm.base);
            let (to_eye, to_base) = (position - target, base - target);
            assert!(
                to_eye.xy().dot(&to_base.xy()) <= 0.0,
                "{name}: the eye at {position} is on the base's side"
            );
            // Every table corner and the arm's shoulder are in front of the
            // eye, within the framing cone.
            let half = (0.5 * FRAMING_FOV_DEG).to_radians();
            let mut seen = vec![Arm::from_spec(&scene.arm).shoulder()];
            for x in t.x {
                for y in t.y {
                    seen.push(Point3::new(x, y, 0.0));
                }
            }
            let axis = (target - position).normalize();
            for p in seen {
                let angle = axis.angle(&(p - position));
                assert!(angle < half, "{name}: {p} is out of frame ({angle} rad)");
            }
        }
    }

    #[test]
    fn the_layout_carries_the_eye_of_its_3d_view_before_the_activation() {
        let loaded = shipped("seed");
        let scene = &loaded.scene;
        let (rec, storage) = RecordingStreamBuilder::new("armtwin-test")
            .memory()
            .unwrap();
        send(&rec, scene, &scene.obstacles);
        let messages = storage.take();
        let activation = messages
            .iter()
            .rposition(|m| matches!(m, LogMsg::BlueprintActivationCommand(_)))
            .expect("the layout is activated");
        let LogMsg::BlueprintActivationCommand(command) = &messages[activation] else {
            unreachable!()
        };
        assert!(command.make_active && command.make_default);
        let mut eyes = Vec::new();
        let mut entities = Vec::new();
        for (i, m) in messages.iter().enumerate() {
            if let LogMsg::ArrowMsg(store, arrow) = m {
                if *store != command.blueprint_id {
                    continue;
                }
                let path = Chunk::from_arrow_msg(arrow).unwrap().entity_path().clone();
                if path
                    .last()
                    .is_some_and(|p| p.unescaped_str() == "EyeControls3D")
                {
                    eyes.push((i, path.parent().unwrap()));
                }
                entities.push(path);
            }
        }
        assert_eq!(eyes.len(), 1, "one eye: {entities:?}");
        let (at, view) = &eyes[0];
        assert!(*at < activation, "the eye comes before the activation");
        assert!(
            entities.contains(view),
            "the eye's parent {view} is a view of the layout: {entities:?}"
        );
    }
}
