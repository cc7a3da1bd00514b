//! `calibrate`: camera image -> marker pixels -> homography -> A and B on
//! the table.

use super::camera::PinholeCamera;
use super::detect::{DetectError, detect};
use super::homography::Homography;
use super::render::{Disc, Noise, TableDrawing, render};
use crate::scene::palette::{
    BACKGROUND_COLOR, MARKER_PALETTE, POINT_A_COLOR, POINT_B_COLOR, TABLE_COLOR,
};
use crate::scene::{CameraModel, LoadedScene, SceneError, TaskPoint};
use image::RgbImage;
use nalgebra::{Point2, Point3};

/// Where the marker pixels came from.
#[derive(Debug, Clone, PartialEq)]
pub enum PixelSource {
    /// Written in the scene file.
    Given,
    /// Detected in an image rendered from `camera.model`.
    Rendered,
    /// Detected in the image file `camera.image`.
    Image(std::path::PathBuf),
}

/// A task point as the camera found it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocatedPoint {
    /// Its pixel.
    pub pixel: Point2<f64>,
    /// Its table position, through the homography.
    pub table: Point2<f64>,
    /// Its true table position, when the scene gives it.
    pub truth: Option<Point2<f64>>,
}

impl LocatedPoint {
    /// Distance between the estimate and the truth, when known.
    pub fn error_m(&self) -> Option<f64> {
        self.truth.map(|t| (self.table - t).norm())
    }
}

/// The result of calibrating a scene's camera.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// Where the marker pixels came from.
    pub source: PixelSource,
    /// The camera image, when there is one.
    pub image: Option<RgbImage>,
    /// The camera model, when the scene has one (for the recording).
    pub camera: Option<PinholeCamera>,
    /// Marker pixels, in the scene's marker order.
    pub marker_pixels: Vec<Point2<f64>>,
    /// Image pixels -> table metres.
    pub homography: Homography,
    /// RMS distance between the mapped marker pixels and the markers' table
    /// positions.
    pub rms_reprojection_m: f64,
    /// Pick point A.
    pub a: LocatedPoint,
    /// Place point B.
    pub b: LocatedPoint,
}

impl Calibration {
    /// The larger of A's and B's distance from their true positions, when
    /// both are known.
    pub fn error_m(&self) -> Option<f64> {
        Some(self.a.error_m()?.max(self.b.error_m()?))
    }
}

/// Finds the marker pixels, estimates the homography and locates A and B.
pub fn calibrate(loaded: &LoadedScene) -> Result<Calibration, SceneError> {
    let scene = &loaded.scene;
    let cam = &scene.camera;
    let markers_table: Vec<Point2<f64>> =
        cam.markers.iter().map(|m| Point2::from(m.table)).collect();

    let (source, image, camera, marker_pixels, a_px, b_px) = if let Some(model) = &cam.model {
        let camera = pinhole(loaded, model)?;
        let image = render_with(loaded, model, &camera);
        let (m, a, b) = detect_points(loaded, &image, "camera.model")?;
        (PixelSource::Rendered, Some(image), Some(camera), m, a, b)
    } else if let Some(file) = &cam.image {
        let path = loaded.resolve(file);
        let image = image::open(&path)
            .map_err(|e| {
                loaded.error(
                    "camera.image",
                    format!("cannot load {}: {e}", path.display()),
                )
            })?
            .to_rgb8();
        let (m, a, b) = detect_points(loaded, &image, "camera.image")?;
        (PixelSource::Image(path), Some(image), None, m, a, b)
    } else {
        let m = cam
            .markers
            .iter()
            .map(|m| Point2::from(m.pixel.expect("validated: every marker has a pixel")))
            .collect();
        let px = |p: &TaskPoint| p.pixel.map(Point2::from);
        (
            PixelSource::Given,
            None,
            None,
            m,
            px(&scene.task.a),
            px(&scene.task.b),
        )
    };

    let homography = Homography::estimate(&marker_pixels, &markers_table)
        .map_err(|e| loaded.error("camera.markers", e.to_string()))?;
    let rms_reprojection_m = homography.rms_error(&marker_pixels, &markers_table);
    let a = locate(loaded, "task.a", &homography, a_px, &scene.task.a)?;
    let b = locate(loaded, "task.b", &homography, b_px, &scene.task.b)?;
    Ok(Calibration {
        source,
        image,
        camera,
        marker_pixels,
        homography,
        rms_reprojection_m,
        a,
        b,
    })
}

/// The scene's synthetic camera image (`camera.model` required).
pub fn render_scene(loaded: &LoadedScene) -> Result<RgbImage, SceneError> {
    let model = loaded.scene.camera.model.as_ref().ok_or_else(|| {
        loaded.error(
            "camera.model",
            "missing: only a scene with a camera model has an image to render",
        )
    })?;
    Ok(render_with(loaded, model, &pinhole(loaded, model)?))
}

fn pinhole(loaded: &LoadedScene, model: &CameraModel) -> Result<PinholeCamera, SceneError> {
    PinholeCamera::new(
        Point3::from(model.position),
        Point3::from(model.look_at),
        model.focal_px,
        model.resolution[0],
        model.resolution[1],
    )
    .map_err(|e| loaded.error("camera.model", e.to_string()))
}

fn render_with(loaded: &LoadedScene, model: &CameraModel, camera: &PinholeCamera) -> RgbImage {
    let scene = &loaded.scene;
    let disc = |xy: [f64; 2], color| Disc {
        center: Point2::from(xy),
        radius: model.marker_radius,
        color,
    };
    let mut discs: Vec<Disc> = scene
        .camera
        .markers
        .iter()
        .zip(MARKER_PALETTE)
        .map(|(m, c)| disc(m.table, c))
        .collect();
    // Validation guarantees both truths when there is a model to draw them with.
    for (p, c) in [
        (&scene.task.a, POINT_A_COLOR),
        (&scene.task.b, POINT_B_COLOR),
    ] {
        if let Some(t) = p.table {
            discs.push(disc(t, c));
        }
    }
    let drawing = TableDrawing {
        table_min: Point2::new(scene.table.x[0], scene.table.y[0]),
        table_max: Point2::new(scene.table.x[1], scene.table.y[1]),
        table_color: TABLE_COLOR,
        background_color: BACKGROUND_COLOR,
        discs,
    };
    let noise = (model.noise_std > 0.0).then_some(Noise {
        std_dev: model.noise_std,
        seed: model.noise_seed,
    });
    render(camera, &drawing, noise)
}

type Detected = (Vec<Point2<f64>>, Option<Point2<f64>>, Option<Point2<f64>>);

fn detect_points(
    loaded: &LoadedScene,
    image: &RgbImage,
    field: &str,
) -> Result<Detected, SceneError> {
    let n = loaded.scene.camera.markers.len();
    let mut colors: Vec<[u8; 3]> = MARKER_PALETTE[..n].to_vec();
    colors.push(POINT_A_COLOR);
    colors.push(POINT_B_COLOR);
    let found = detect(image, &colors, TABLE_COLOR).map_err(|e| {
        let index = match e {
            DetectError::NotFound { index, .. }
            | DetectError::Ambiguous { index, .. }
            | DetectError::IndistinctColor { index, .. } => index,
        };
        let what = match index {
            i if i < n => format!("calibration marker {}", i + 1),
            i if i == n => "point A".to_string(),
            _ => "point B".to_string(),
        };
        loaded.error(field, format!("{what}: {e}"))
    })?;
    Ok((found[..n].to_vec(), Some(found[n]), Some(found[n + 1])))
}

fn locate(
    loaded: &LoadedScene,
    field: &str,
    h: &Homography,
    pixel: Option<Point2<f64>>,
    point: &TaskPoint,
) -> Result<LocatedPoint, SceneError> {
    let truth = point.table.map(Point2::from);
    let Some(pixel) = pixel else {
        // Validation ensures a table position where no pixel can be had.
        // The camera did not measure this point, so it has no error to
        // report: the truth is left out rather than compared with itself.
        let t = truth.expect("validated: a task point without a pixel has a table position");
        return Ok(LocatedPoint {
            pixel: h.inverse_map(t).unwrap_or(Point2::origin()),
            table: t,
            truth: None,
        });
    };
    let table = h.map(pixel).ok_or_else(|| {
        loaded.error(
            &format!("{field}.pixel"),
            format!(
                "pixel ({}, {}) maps to infinity (beyond the horizon)",
                pixel.x, pixel.y
            ),
        )
    })?;
    let t = &loaded.scene.table;
    if table.x < t.x[0] || table.x > t.x[1] || table.y < t.y[0] || table.y > t.y[1] {
        return Err(loaded.error(
            field,
            format!(
                "the camera puts it at ({:.4}, {:.4}) m, outside the table (x {} .. {}, y {} .. {})",
                table.x, table.y, t.x[0], t.x[1], t.y[0], t.y[1]
            ),
        ));
    }
    Ok(LocatedPoint {
        pixel,
        table,
        truth,
    })
}
