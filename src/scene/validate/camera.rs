//! The camera section and the task points: markers and where their pixels
//! come from, the camera model, and A and B on the table.

use super::Check;
use super::numbers::{finite2, pixel, position2, position3, within};
use crate::scene::error::FieldError;
use crate::scene::model::{Camera, CameraModel, Table, TaskPoint};
use crate::scene::palette::MARKER_PALETTE;

/// Camera focal length, pixels.
const FOCAL: (f64, f64) = (10.0, 100_000.0);
/// Camera image side, pixels: rendering and detection are linear in the
/// pixel count (4096 x 4096 takes seconds and a few hundred MB).
const RESOLUTION: (u32, u32) = (16, 4096);
/// Marker disc radius, metres.
const MARKER_RADIUS: (f64, f64) = (0.001, 0.1);
/// Pixel noise, intensity levels (of 255).
const NOISE: (f64, f64) = (0.0, 100.0);

pub(super) fn camera(c: &Camera) -> Check {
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
        position2(&format!("{path}.table"), m.table)?;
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
            (Some(p), false) => pixel(&format!("{path}.pixel"), p)?,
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
    position3("camera.model.position", m.position)?;
    position3("camera.model.look_at", m.look_at)?;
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
    within("camera.model.focal_px", m.focal_px, FOCAL, "px")?;
    let (lo, hi) = RESOLUTION;
    for (i, &r) in m.resolution.iter().enumerate() {
        if !(lo..=hi).contains(&r) {
            return Err(FieldError::new(
                format!("camera.model.resolution[{i}]"),
                format!("must be between {lo} and {hi} pixels, got {r}"),
            ));
        }
    }
    within(
        "camera.model.marker_radius",
        m.marker_radius,
        MARKER_RADIUS,
        "m",
    )?;
    within("camera.model.noise_std", m.noise_std, NOISE, "levels")
}

pub(super) fn task_point(path: &str, p: &TaskPoint, t: &Table, c: &Camera, direct: bool) -> Check {
    if let Some(px) = p.pixel {
        pixel(&format!("{path}.pixel"), px)?;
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
