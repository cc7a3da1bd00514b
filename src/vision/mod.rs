//! Vision: from a camera image to table coordinates.

pub(crate) mod camera;
pub(crate) mod detect;
pub(crate) mod homography;
pub(crate) mod render;

pub use crate::scene::palette::{
    BACKGROUND_COLOR, MARKER_PALETTE, POINT_A_COLOR, POINT_B_COLOR, TABLE_COLOR,
};
pub use camera::{CameraError, MAX_IMAGE_SIDE, PinholeCamera};
pub use detect::{DetectError, detect};
pub use homography::{Homography, HomographyError};
pub use render::{Disc, Noise, TableDrawing, render};
pub(crate) mod calibrate;
pub use calibrate::{Calibration, LocatedPoint, PixelSource, calibrate, render_scene};
