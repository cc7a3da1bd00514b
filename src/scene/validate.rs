//! Semantic checks of a parsed scene: every number finite, every size
//! positive, every range ordered, every point where it must be.

use super::error::FieldError;
use super::model::{ArmSpec, Camera, CameraModel, Expect, Obstacle, Scene, Table, TaskPoint};
use crate::vision::render::MARKER_PALETTE;

type Check = Result<(), FieldError>;

/// Checks `scene`; the first problem found is returned.
pub fn validate(scene: &Scene) -> Check {
    table(&scene.table)?;
    arm(&scene.arm)?;
    camera(&scene.camera)?;
    let direct = scene.camera.model.is_none() && scene.camera.image.is_none();
    task_point("task.a", &scene.task.a, &scene.table, &scene.camera, direct)?;
    task_point("task.b", &scene.task.b, &scene.table, &scene.camera, direct)?;
    positive3("body.size", scene.body.size)?;
    positive("body.mass", scene.body.mass)?;
    for (i, o) in scene.obstacles.iter().enumerate() {
        obstacle(&format!("obstacles[{i}]"), o)?;
    }
    positive("task.approach_height", scene.task.approach_height)?;
    positive("planner.margin", scene.planner.margin)?;
    positive("sensor.range", scene.sensor.range)?;
    positive("sensor.voxel", scene.sensor.voxel)?;
    if scene.planner.max_expansions == 0 {
        return Err(FieldError::new(
            "planner.max_expansions",
            "must be > 0, got 0",
        ));
    }
    expect(&scene.expect)
}

/// Checks one obstacle of a scene or layout file.
pub fn obstacle(path: &str, o: &Obstacle) -> Check {
    finite3(&format!("{path}.center"), o.center)?;
    positive3(&format!("{path}.size"), o.size)?;
    finite(&format!("{path}.yaw_deg"), o.yaw_deg)
}

fn table(t: &Table) -> Check {
    ordered("table.x", t.x)?;
    ordered("table.y", t.y)?;
    positive("table.thickness", t.thickness)
}

fn arm(a: &ArmSpec) -> Check {
    finite3("arm.base", a.base)?;
    finite("arm.base_yaw_deg", a.base_yaw_deg)?;
    positive("arm.column", a.column)?;
    positive("arm.upper_arm", a.upper_arm)?;
    positive("arm.forearm", a.forearm)?;
    positive("arm.link_radius", a.link_radius)?;
    positive("arm.tool_length", a.tool_length)?;
    positive("arm.max_speed_deg_s", a.max_speed_deg_s)?;
    positive("arm.max_accel_deg_s2", a.max_accel_deg_s2)?;
    let limits = [
        ("arm.yaw_limits_deg", a.yaw_limits_deg),
        ("arm.shoulder_limits_deg", a.shoulder_limits_deg),
        ("arm.elbow_limits_deg", a.elbow_limits_deg),
    ];
    for (i, (path, range)) in limits.into_iter().enumerate() {
        ordered(path, range)?;
        if range[0] < -720.0 || range[1] > 720.0 {
            return Err(FieldError::new(
                path,
                format!("must lie within [-720, 720] degrees, got {range:?}"),
            ));
        }
        let step = a.step_deg[i];
        let step_path = format!("arm.step_deg[{i}]");
        positive(&step_path, step)?;
        if step > range[1] - range[0] {
            return Err(FieldError::new(
                step_path,
                format!(
                    "step {step} deg is larger than the joint's range {:?} deg",
                    range
                ),
            ));
        }
        let home = a.home_deg[i];
        let home_path = format!("arm.home_deg[{i}]");
        finite(&home_path, home)?;
        if home < range[0] || home > range[1] {
            return Err(FieldError::new(
                home_path,
                format!("{home} deg is outside the joint limits {range:?}"),
            ));
        }
    }
    Ok(())
}

fn camera(c: &Camera) -> Check {
    if c.markers.len() < 4 {
        return Err(FieldError::new(
            "camera.markers",
            format!(
                "need at least 4 calibration markers, got {}",
                c.markers.len()
            ),
        ));
    }
    let with_pixels = c.markers.iter().filter(|m| m.pixel.is_some()).count();
    let from_image = c.model.is_some() || c.image.is_some();
    if c.model.is_some() && c.image.is_some() {
        return Err(FieldError::new(
            "camera.image",
            "give either camera.model (render an image) or camera.image (load one), not both",
        ));
    }
    for (i, m) in c.markers.iter().enumerate() {
        let path = format!("camera.markers[{i}]");
        finite2(&format!("{path}.table"), m.table)?;
        match (m.pixel, from_image) {
            (Some(_), true) => {
                return Err(FieldError::new(
                    format!("{path}.pixel"),
                    "pixels are detected in the camera image; remove the pixel or the camera.model/camera.image",
                ));
            }
            (None, false) => {
                let hint = if with_pixels > 0 {
                    "missing; give a pixel for every marker"
                } else {
                    "missing; give each marker's pixel, or a camera.model or camera.image to find them in"
                };
                return Err(FieldError::new(format!("{path}.pixel"), hint));
            }
            (Some(p), false) => finite2(&format!("{path}.pixel"), p)?,
            (None, true) => {}
        }
    }
    if from_image && c.markers.len() > MARKER_PALETTE.len() {
        return Err(FieldError::new(
            "camera.markers",
            format!(
                "at most {} markers can be told apart by colour in an image, got {}",
                MARKER_PALETTE.len(),
                c.markers.len()
            ),
        ));
    }
    if let Some(model) = &c.model {
        camera_model(model)?;
    }
    if let Some(image) = &c.image
        && image.trim().is_empty()
    {
        return Err(FieldError::new("camera.image", "must name a PNG file"));
    }
    Ok(())
}

fn camera_model(m: &CameraModel) -> Check {
    finite3("camera.model.position", m.position)?;
    finite3("camera.model.look_at", m.look_at)?;
    if m.position[2] <= 0.0 {
        return Err(FieldError::new(
            "camera.model.position",
            format!(
                "the camera must be above the table (z > 0), got z = {}",
                m.position[2]
            ),
        ));
    }
    let d: f64 = (0..3)
        .map(|i| (m.position[i] - m.look_at[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    if d < 1e-6 {
        return Err(FieldError::new(
            "camera.model.look_at",
            "must differ from camera.model.position",
        ));
    }
    positive("camera.model.focal_px", m.focal_px)?;
    for (i, &r) in m.resolution.iter().enumerate() {
        if !(16..=8192).contains(&r) {
            return Err(FieldError::new(
                format!("camera.model.resolution[{i}]"),
                format!("must be between 16 and 8192 pixels, got {r}"),
            ));
        }
    }
    positive("camera.model.marker_radius", m.marker_radius)?;
    non_negative("camera.model.noise_std", m.noise_std)
}

fn task_point(path: &str, p: &TaskPoint, t: &Table, c: &Camera, direct: bool) -> Check {
    if let Some(px) = p.pixel {
        finite2(&format!("{path}.pixel"), px)?;
        if !direct {
            return Err(FieldError::new(
                format!("{path}.pixel"),
                "pixels are detected in the camera image; remove the pixel or the camera.model/camera.image",
            ));
        }
    }
    match (p.table, p.pixel) {
        (None, None) if c.image.is_none() => {
            let need = if direct {
                "`table`, `pixel` or both"
            } else {
                "`table`"
            };
            return Err(FieldError::new(path, format!("missing: give {need}")));
        }
        (None, _) if c.model.is_some() => {
            return Err(FieldError::new(
                format!("{path}.table"),
                "missing: a rendered camera image needs the true table position to draw",
            ));
        }
        _ => {}
    }
    if let Some(xy) = p.table {
        let tp = format!("{path}.table");
        finite2(&tp, xy)?;
        if xy[0] < t.x[0] || xy[0] > t.x[1] || xy[1] < t.y[0] || xy[1] > t.y[1] {
            return Err(FieldError::new(
                tp,
                format!(
                    "{xy:?} is outside the table (x {} .. {}, y {} .. {})",
                    t.x[0], t.x[1], t.y[0], t.y[1]
                ),
            ));
        }
    }
    Ok(())
}

fn expect(e: &Expect) -> Check {
    if let Some(v) = e.max_placement_error_m {
        non_negative("expect.max_placement_error_m", v)?;
    }
    if let Some(v) = e.max_calibration_error_m {
        non_negative("expect.max_calibration_error_m", v)?;
    }
    Ok(())
}

fn finite(path: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        Err(FieldError::new(
            path,
            format!("must be a finite number, got {v}"),
        ))
    }
}

fn finite2(path: &str, v: [f64; 2]) -> Check {
    v.iter()
        .enumerate()
        .try_for_each(|(i, &x)| finite(&format!("{path}[{i}]"), x))
}

fn finite3(path: &str, v: [f64; 3]) -> Check {
    v.iter()
        .enumerate()
        .try_for_each(|(i, &x)| finite(&format!("{path}[{i}]"), x))
}

fn positive(path: &str, v: f64) -> Check {
    finite(path, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(FieldError::new(path, format!("must be > 0, got {v}")))
    }
}

fn non_negative(path: &str, v: f64) -> Check {
    finite(path, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(FieldError::new(path, format!("must be >= 0, got {v}")))
    }
}

fn positive3(path: &str, v: [f64; 3]) -> Check {
    v.iter()
        .enumerate()
        .try_for_each(|(i, &x)| positive(&format!("{path}[{i}]"), x))
}

fn ordered(path: &str, v: [f64; 2]) -> Check {
    finite2(path, v)?;
    if v[0] < v[1] {
        Ok(())
    } else {
        Err(FieldError::new(
            path,
            format!("lower bound must be below the upper, got {v:?}"),
        ))
    }
}
