//! An ideal pinhole camera looking at the table.
//!
//! Used to synthesise camera images of the simulated table and to know the
//! ground truth that the vision pipeline should recover from them.

use nalgebra::{Matrix3, Point2, Point3, Rotation3, Vector3};

/// Largest accepted image side, in pixels; larger values are almost surely a
/// unit mistake and would exhaust memory when rendered.
pub const MAX_IMAGE_SIDE: u32 = 16_384;
/// Largest accepted pixel count (64 Mpx, about 200 MB as RGB).
const MAX_PIXELS: u64 = 1 << 26;

/// Pinhole camera without distortion, principal point at the image centre and
/// no roll: the image's upward direction is world +z as seen by the camera.
///
/// Image coordinates follow the crate convention: `u` right, `v` down, origin
/// at the top-left corner of the top-left pixel, pixel `(i, j)` centred at
/// `(i + 0.5, j + 0.5)`. Fields are private so that every camera has passed
/// the checks in [`PinholeCamera::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinholeCamera {
    position: Point3<f64>,
    look_at: Point3<f64>,
    focal_px: f64,
    width: u32,
    height: u32,
    rotation: Rotation3<f64>,
}

/// Why camera parameters were rejected.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// A coordinate of the position or target is NaN or infinite.
    #[error("camera position and look-at point must be finite numbers")]
    NonFinite,
    /// The camera sits on the point it looks at, so it has no direction.
    #[error(
        "camera position and look-at point are the same, so the viewing direction is undefined"
    )]
    LooksAtItself,
    /// The focal length is not a positive finite number of pixels.
    #[error("camera focal length must be a positive number of pixels, got {focal_px}")]
    BadFocalLength {
        /// The rejected value.
        focal_px: f64,
    },
    /// The image is empty or unreasonably large.
    #[error(
        "camera image size {width}x{height} is not usable; each side must be 1 to {MAX_IMAGE_SIDE} pixels and the total at most {MAX_PIXELS} pixels"
    )]
    BadImageSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
    },
}

impl PinholeCamera {
    /// A camera at `position` looking at `look_at` (table frame, metres),
    /// with focal length `focal_px` in pixels and an image of `width` x
    /// `height` pixels.
    ///
    /// Looking straight down (or up) leaves world +z no use as "up"; the image
    /// then has world +y at the top, so the table appears as on a map.
    pub fn new(
        position: Point3<f64>,
        look_at: Point3<f64>,
        focal_px: f64,
        width: u32,
        height: u32,
    ) -> Result<Self, CameraError> {
        if position
            .iter()
            .chain(look_at.iter())
            .any(|x| !x.is_finite())
        {
            return Err(CameraError::NonFinite);
        }
        if !(focal_px > 0.0 && focal_px.is_finite()) {
            return Err(CameraError::BadFocalLength { focal_px });
        }
        if width == 0
            || height == 0
            || width > MAX_IMAGE_SIDE
            || height > MAX_IMAGE_SIDE
            || u64::from(width) * u64::from(height) > MAX_PIXELS
        {
            return Err(CameraError::BadImageSize { width, height });
        }
        let forward = look_at - position;
        let scale = 1.0 + position.coords.norm() + look_at.coords.norm();
        if forward.norm() <= 1e-12 * scale {
            return Err(CameraError::LooksAtItself);
        }
        Ok(Self {
            position,
            look_at,
            focal_px,
            width,
            height,
            rotation: look_rotation(forward),
        })
    }

    /// Optical centre, table frame (metres).
    pub fn position(&self) -> Point3<f64> {
        self.position
    }

    /// Point on the optical axis, table frame (metres); it appears at the
    /// principal point.
    pub fn look_at(&self) -> Point3<f64> {
        self.look_at
    }

    /// Focal length in pixels.
    pub fn focal_px(&self) -> f64 {
        self.focal_px
    }

    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Where the optical axis meets the image: its centre.
    pub fn principal_point(&self) -> Point2<f64> {
        Point2::new(f64::from(self.width) / 2.0, f64::from(self.height) / 2.0)
    }

    /// The intrinsic matrix K taking camera-frame directions to homogeneous
    /// pixels.
    pub fn intrinsics(&self) -> Matrix3<f64> {
        let c = self.principal_point();
        let f = self.focal_px;
        Matrix3::new(f, 0.0, c.x, 0.0, f, c.y, 0.0, 0.0, 1.0)
    }

    /// Camera-to-world rotation in the computer-vision convention: the camera
    /// looks along its +z, with +x to the image right and +y down the image.
    pub fn rotation(&self) -> Rotation3<f64> {
        self.rotation
    }

    /// Pixel at which the world point `p` appears; `None` if it is not in
    /// front of the camera. Points outside the image bounds still project.
    pub fn project(&self, p: Point3<f64>) -> Option<Point2<f64>> {
        let pc = self.rotation.inverse_transform_vector(&(p - self.position));
        if pc.z.is_nan() || pc.z <= 0.0 {
            return None;
        }
        let c = self.principal_point();
        let q = Point2::new(
            c.x + self.focal_px * pc.x / pc.z,
            c.y + self.focal_px * pc.y / pc.z,
        );
        (q.x.is_finite() && q.y.is_finite()).then_some(q)
    }

    /// The ray of world points seen at pixel `px`: the optical centre and a
    /// unit direction (NaN components if `px` is not finite).
    pub fn pixel_ray(&self, px: Point2<f64>) -> (Point3<f64>, Vector3<f64>) {
        let c = self.principal_point();
        let d = Vector3::new(
            (px.x - c.x) / self.focal_px,
            (px.y - c.y) / self.focal_px,
            1.0,
        );
        (self.position, self.rotation * d.normalize())
    }

    /// Where the ray through `px` meets the table plane z = 0; `None` if it
    /// never does in front of the camera (at or above the horizon).
    pub fn table_point(&self, px: Point2<f64>) -> Option<Point2<f64>> {
        let (o, d) = self.pixel_ray(px);
        let t = -o.z / d.z;
        if !(t > 0.0 && t.is_finite()) {
            return None;
        }
        let q = Point2::new(o.x + t * d.x, o.y + t * d.y);
        (q.x.is_finite() && q.y.is_finite()).then_some(q)
    }
}

fn look_rotation(forward: Vector3<f64>) -> Rotation3<f64> {
    let z = forward.normalize();
    // Image y points down, so it is world "down" with its along-axis part
    // removed; that is what keeps the horizon level.
    let perpendicular_down = |down: Vector3<f64>| down - z * down.dot(&z);
    let mut y = perpendicular_down(-Vector3::z());
    if y.norm() < 1e-9 {
        y = perpendicular_down(-Vector3::y());
    }
    let y = y.normalize();
    let x = y.cross(&z);
    Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]))
}

/// The camera the vision tests share: 0.7 m above the table, looking at
/// it obliquely, 1024 x 768 pixels.
#[cfg(test)]
pub(crate) fn bench_camera() -> PinholeCamera {
    PinholeCamera::new(
        Point3::new(0.2, -0.5, 0.7),
        Point3::new(0.2, 0.14, 0.0),
        900.0,
        1024,
        768,
    )
    .expect("a valid camera")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_and_table_point_round_trip() {
        let cam = bench_camera();
        let mut worst = 0.0f64;
        for i in -2..=10 {
            for j in -2..=8 {
                let t = Point2::new(0.05 * f64::from(i), 0.05 * f64::from(j));
                let px = cam.project(Point3::new(t.x, t.y, 0.0)).unwrap();
                let back = cam.table_point(px).unwrap();
                worst = worst.max((back - t).norm());
            }
        }
        assert!(worst < 1e-12, "round trip error {worst}");
        let px = Point2::new(300.5, 200.25);
        let t = cam.table_point(px).unwrap();
        let again = cam.project(Point3::new(t.x, t.y, 0.0)).unwrap();
        assert!((again - px).norm() < 1e-9);
    }

    #[test]
    fn look_at_point_is_at_the_image_centre_and_image_is_not_rolled() {
        let cam = bench_camera();
        let c = cam.project(cam.look_at()).unwrap();
        assert!((c - Point2::new(512.0, 384.0)).norm() < 1e-9);
        // A vertical post above the look-at point stays on the centre column
        // and its top is higher up the image.
        let top = cam.project(Point3::new(0.2, 0.14, 0.1)).unwrap();
        assert!((top.x - 512.0).abs() < 1e-9 && top.y < c.y);
        // Table +x is to the right for this camera, which faces +y.
        let right = cam.project(Point3::new(0.3, 0.14, 0.0)).unwrap();
        assert!(right.x > c.x);
        let r = cam.rotation();
        assert!((r.matrix().determinant() - 1.0).abs() < 1e-12);
        assert!((r.matrix().transpose() * r.matrix() - Matrix3::identity()).norm() < 1e-12);
        assert!(
            r.matrix()[(2, 0)].abs() < 1e-15,
            "camera x must be horizontal"
        );
    }

    #[test]
    fn straight_down_camera_shows_a_map_view() {
        let cam = PinholeCamera::new(
            Point3::new(0.1, 0.2, 1.0),
            Point3::new(0.1, 0.2, 0.0),
            800.0,
            640,
            480,
        )
        .unwrap();
        let c = cam.project(Point3::new(0.1, 0.2, 0.0)).unwrap();
        let east = cam.project(Point3::new(0.2, 0.2, 0.0)).unwrap();
        let north = cam.project(Point3::new(0.1, 0.3, 0.0)).unwrap();
        assert!((east.x - c.x - 80.0).abs() < 1e-9 && (east.y - c.y).abs() < 1e-9);
        assert!((north.y - c.y + 80.0).abs() < 1e-9 && (north.x - c.x).abs() < 1e-9);
        let t = cam.table_point(Point2::new(10.5, 470.5)).unwrap();
        let px = cam.project(Point3::new(t.x, t.y, 0.0)).unwrap();
        assert!((px - Point2::new(10.5, 470.5)).norm() < 1e-9);
    }

    #[test]
    fn behind_camera_and_above_horizon_have_no_answer() {
        let cam = bench_camera();
        assert_eq!(cam.project(Point3::new(0.2, -1.0, 1.0)), None);
        // Pixels near the top of a camera tilted only slightly down can look
        // above the horizon.
        let shallow = PinholeCamera::new(
            Point3::new(0.0, -1.0, 0.2),
            Point3::new(0.0, 0.0, 0.0),
            900.0,
            1024,
            768,
        )
        .unwrap();
        assert_eq!(shallow.table_point(Point2::new(512.0, 0.5)), None);
        assert!(shallow.table_point(Point2::new(512.0, 767.5)).is_some());
    }

    #[test]
    fn bad_parameters_are_rejected() {
        let p = Point3::new(0.0, 0.0, 1.0);
        let q = Point3::origin();
        assert_eq!(
            PinholeCamera::new(p, p, 900.0, 10, 10),
            Err(CameraError::LooksAtItself)
        );
        assert_eq!(
            PinholeCamera::new(Point3::new(f64::NAN, 0.0, 1.0), q, 900.0, 10, 10),
            Err(CameraError::NonFinite)
        );
        assert!(matches!(
            PinholeCamera::new(p, q, 0.0, 10, 10),
            Err(CameraError::BadFocalLength { .. })
        ));
        let err = PinholeCamera::new(p, q, 900.0, 0, 10).unwrap_err();
        assert!(err.to_string().contains("0x10"));
        assert!(PinholeCamera::new(p, q, 900.0, 16_384, 16_384).is_err());
    }
}
