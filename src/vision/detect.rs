//! Finding coloured markers in a camera image.
//!
//! Each marker is a disc of a known colour on a plain surround (the table).
//! A pixel's colour is treated as a blend of the two; the blend fraction
//! found by projecting onto the line between them in RGB space is the
//! fraction of the pixel the marker covers, and weighting pixel centres by it
//! gives a centroid accurate to a small fraction of a pixel.

use image::RgbImage;
use nalgebra::Point2;

/// How far, as a fraction of the colour's distance from the surround, a
/// pixel may lie off the surround-to-colour line and still count as a blend
/// of the two. Other colours in the palette sit at least 0.4 away for any
/// blend that would reach the membership threshold, while pixel noise of a
/// few levels moves a pixel by well under 0.1.
const LINE_TOLERANCE: f64 = 0.25;

/// Smallest RGB distance between a colour and its surround that still
/// leaves the blend fraction meaningful under pixel noise.
const MIN_CONTRAST: f64 = 40.0;

/// Components smaller than this are speckle from unrelated edges, not a
/// marker.
const MIN_BLOB_PIXELS: usize = 4;

/// Width of the ring around a blob whose partially covered pixels still
/// count towards its centroid; the antialiased edge is one pixel wide, so
/// two pixels leaves a margin.
const BORDER: usize = 2;

/// Blend fractions are clipped to this range before weighting. Noise is
/// symmetric about the true fraction, so keeping small negative values
/// makes it average out instead of biasing the centroid outwards, while the
/// clip still bounds the influence of a stray pixel.
const WEIGHT_RANGE: (f64, f64) = (-0.25, 1.25);

/// Why a colour could not be located.
///
/// `index` is the 0-based position in the requested colours; messages print
/// it 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum DetectError {
    /// No blob of the colour is in the image.
    #[error("colour {} ({}) was not found in the image", .index + 1, hex(*.color))]
    NotFound {
        /// Which requested colour.
        index: usize,
        /// The colour itself, for the message.
        color: [u8; 3],
    },
    /// The colour forms several separate blobs, so the marker is ambiguous.
    #[error(
        "colour {} ({}) appears as {count} separate blobs in the image; expected exactly one",
        .index + 1,
        hex(*.color)
    )]
    Ambiguous {
        /// Which requested colour.
        index: usize,
        /// The colour itself, for the message.
        color: [u8; 3],
        /// How many blobs were found.
        count: usize,
    },
    /// The colour is too close to the surround to be told apart from it.
    #[error(
        "colour {} ({}) is too close to the surrounding colour {} to be detected",
        .index + 1,
        hex(*.color),
        hex(*.surround)
    )]
    IndistinctColor {
        /// Which requested colour.
        index: usize,
        /// The colour itself, for the message.
        color: [u8; 3],
        /// The surround it is too close to.
        surround: [u8; 3],
    },
}

impl DetectError {
    /// The 0-based position, in the requested colours, of the colour that
    /// failed, so a caller can say which marker it was without matching on
    /// every variant.
    pub fn index(&self) -> usize {
        match *self {
            Self::NotFound { index, .. }
            | Self::Ambiguous { index, .. }
            | Self::IndistinctColor { index, .. } => index,
        }
    }
}

fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Sub-pixel centre of the single blob of each colour in `colors`, found on
/// a background of colour `surround`.
///
/// Positions use the crate's pixel convention (pixel `(i, j)` is centred at
/// `(i + 0.5, j + 0.5)`) and are the coverage-weighted centroids of the
/// blobs. For a disc seen in perspective this is the centroid of its image,
/// which differs from the image of its centre by a second-order amount
/// (hundredths of a pixel for the bench camera). A blob must be surrounded by
/// `surround`: edge pixels blended with some other colour are not counted.
pub fn detect(
    image: &RgbImage,
    colors: &[[u8; 3]],
    surround: [u8; 3],
) -> Result<Vec<Point2<f64>>, DetectError> {
    colors
        .iter()
        .enumerate()
        .map(|(index, &color)| locate(image, index, color, surround))
        .collect()
}

/// Membership of pixel colours in the blend between a surround and a colour.
struct Blend {
    surround: [f64; 3],
    direction: [f64; 3],
    length_sq: f64,
}

impl Blend {
    fn new(surround: [u8; 3], color: [u8; 3]) -> Option<Self> {
        let surround = surround.map(f64::from);
        let c = color.map(f64::from);
        let direction = [c[0] - surround[0], c[1] - surround[1], c[2] - surround[2]];
        let length_sq = direction.iter().map(|d| d * d).sum::<f64>();
        (length_sq.sqrt() >= MIN_CONTRAST).then_some(Self {
            surround,
            direction,
            length_sq,
        })
    }

    /// Blend fraction of a pixel (unclipped), or `None` if the pixel is too
    /// far off the blend line to be a mix of just these two colours.
    fn fraction(&self, px: &[u8]) -> Option<f64> {
        let mut diff = [0.0; 3];
        for (k, d) in diff.iter_mut().enumerate() {
            *d = f64::from(px[k]) - self.surround[k];
        }
        let along = diff
            .iter()
            .zip(&self.direction)
            .map(|(a, b)| a * b)
            .sum::<f64>();
        let w = along / self.length_sq;
        let off_sq = diff
            .iter()
            .zip(&self.direction)
            .map(|(a, b)| (a - w * b).powi(2))
            .sum::<f64>();
        (off_sq <= LINE_TOLERANCE * LINE_TOLERANCE * self.length_sq).then_some(w)
    }
}

/// One 8-connected blob: its pixel indices and bounding box.
struct Component {
    pixels: Vec<usize>,
    min: (usize, usize),
    max: (usize, usize),
}

fn locate(
    image: &RgbImage,
    index: usize,
    color: [u8; 3],
    surround: [u8; 3],
) -> Result<Point2<f64>, DetectError> {
    let blend = Blend::new(surround, color).ok_or(DetectError::IndistinctColor {
        index,
        color,
        surround,
    })?;
    let width = image.width() as usize;
    let height = image.height() as usize;
    let raw: &[u8] = image.as_raw();
    let fraction = |k: usize| blend.fraction(&raw[3 * k..3 * k + 3]);

    let mask: Vec<bool> = (0..width * height)
        .map(|k| fraction(k).is_some_and(|w| w > 0.5))
        .collect();
    let mut blobs: Vec<Component> = components(&mask, width, height)
        .into_iter()
        .filter(|c| c.pixels.len() >= MIN_BLOB_PIXELS)
        .collect();
    let blob = match blobs.len() {
        0 => return Err(DetectError::NotFound { index, color }),
        1 => blobs.swap_remove(0),
        count => {
            return Err(DetectError::Ambiguous {
                index,
                color,
                count,
            });
        }
    };

    // Local grid over the bounding box plus border, marking the blob, then
    // every pixel within BORDER (Chebyshev distance) of it.
    let x0 = blob.min.0.saturating_sub(BORDER);
    let y0 = blob.min.1.saturating_sub(BORDER);
    let x1 = (blob.max.0 + BORDER).min(width - 1);
    let y1 = (blob.max.1 + BORDER).min(height - 1);
    let (gw, gh) = (x1 - x0 + 1, y1 - y0 + 1);
    let mut in_blob = vec![false; gw * gh];
    for &k in &blob.pixels {
        in_blob[(k / width - y0) * gw + (k % width - x0)] = true;
    }
    let near_blob = |gx: usize, gy: usize| {
        let ys = gy.saturating_sub(BORDER)..=(gy + BORDER).min(gh - 1);
        ys.into_iter().any(|y| {
            let xs = gx.saturating_sub(BORDER)..=(gx + BORDER).min(gw - 1);
            xs.into_iter().any(|x| in_blob[y * gw + x])
        })
    };

    let (mut sw, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for gy in 0..gh {
        for gx in 0..gw {
            if !near_blob(gx, gy) {
                continue;
            }
            let (x, y) = (x0 + gx, y0 + gy);
            let Some(w) = fraction(y * width + x) else {
                continue;
            };
            let w = w.clamp(WEIGHT_RANGE.0, WEIGHT_RANGE.1);
            sw += w;
            sx += w * (x as f64 + 0.5);
            sy += w * (y as f64 + 0.5);
        }
    }
    if sw <= 0.0 {
        return Err(DetectError::NotFound { index, color });
    }
    Ok(Point2::new(sx / sw, sy / sw))
}

/// 8-connected components of `mask`, by an explicit stack so that a large
/// blob cannot overflow the call stack.
fn components(mask: &[bool], width: usize, height: usize) -> Vec<Component> {
    let mut seen = vec![false; mask.len()];
    let mut out = Vec::new();
    let mut stack = Vec::new();
    for start in 0..mask.len() {
        if !mask[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        stack.push(start);
        let mut c = Component {
            pixels: Vec::new(),
            min: (usize::MAX, usize::MAX),
            max: (0, 0),
        };
        while let Some(k) = stack.pop() {
            let (x, y) = (k % width, k / width);
            c.pixels.push(k);
            c.min = (c.min.0.min(x), c.min.1.min(y));
            c.max = (c.max.0.max(x), c.max.1.max(y));
            for ny in y.saturating_sub(1)..=(y + 1).min(height - 1) {
                for nx in x.saturating_sub(1)..=(x + 1).min(width - 1) {
                    let n = ny * width + nx;
                    if mask[n] && !seen[n] {
                        seen[n] = true;
                        stack.push(n);
                    }
                }
            }
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::palette::{
        BACKGROUND_COLOR, MARKER_PALETTE, POINT_A_COLOR, POINT_B_COLOR, TABLE_COLOR,
    };
    use crate::vision::camera::PinholeCamera;
    use crate::vision::homography::Homography;
    use crate::vision::render::{Disc, Noise, TableDrawing, render};
    use nalgebra::{Matrix3, Point3, Vector3};

    const RADIUS: f64 = 0.01;

    fn camera() -> PinholeCamera {
        crate::vision::camera::bench_camera()
    }

    /// The four source markers, then A and B, in table metres.
    fn centres() -> Vec<Point2<f64>> {
        [
            (0.0, 0.0),
            (0.383, 0.0),
            (0.383, 0.277),
            (0.0, 0.277),
            (0.12, 0.09),
            (0.29, 0.2),
        ]
        .into_iter()
        .map(|(x, y)| Point2::new(x, y))
        .collect()
    }

    fn colors() -> Vec<[u8; 3]> {
        let mut c = MARKER_PALETTE[..4].to_vec();
        c.push(POINT_A_COLOR);
        c.push(POINT_B_COLOR);
        c
    }

    fn drawing() -> TableDrawing {
        let mut d = TableDrawing::new(Point2::new(-0.04, -0.04), Point2::new(0.42, 0.32));
        d.discs = centres()
            .into_iter()
            .zip(colors())
            .map(|(center, color)| Disc {
                center,
                radius: RADIUS,
                color,
            })
            .collect();
        d
    }

    /// Exact centroid of the image of a table disc: the image-area-weighted
    /// mean position, integrated over the disc in polar coordinates with the
    /// Jacobian of the table-to-image homography (det G / w^3).
    fn image_centroid(cam: &PinholeCamera, c: Point2<f64>, r: f64) -> Point2<f64> {
        let rot = cam.rotation().inverse();
        let t = -(rot * cam.position().coords);
        let g =
            cam.intrinsics() * Matrix3::from_columns(&[rot * Vector3::x(), rot * Vector3::y(), t]);
        let det = g.determinant().abs();
        let (nr, na) = (200, 400);
        let (mut sw, mut su, mut sv) = (0.0, 0.0, 0.0);
        for i in 0..nr {
            let rho = r * (i as f64 + 0.5) / nr as f64;
            for k in 0..na {
                let phi = std::f64::consts::TAU * (k as f64 + 0.5) / na as f64;
                let h = g * Vector3::new(c.x + rho * phi.cos(), c.y + rho * phi.sin(), 1.0);
                let jac = det / h.z.powi(3) * rho;
                sw += jac;
                su += jac * h.x / h.z;
                sv += jac * h.y / h.z;
            }
        }
        Point2::new(su / sw, sv / sw)
    }

    struct Errors {
        to_projected_centre: f64,
        to_image_centroid: f64,
    }

    fn errors(noise: Option<Noise>) -> Errors {
        let cam = camera();
        let img = render(&cam, &drawing(), noise);
        let found = detect(&img, &colors(), TABLE_COLOR).unwrap();
        let mut e = Errors {
            to_projected_centre: 0.0,
            to_image_centroid: 0.0,
        };
        for (f, c) in found.iter().zip(centres()) {
            let projected = cam.project(Point3::new(c.x, c.y, 0.0)).unwrap();
            let exact = image_centroid(&cam, c, RADIUS);
            e.to_projected_centre = e.to_projected_centre.max((f - projected).norm());
            e.to_image_centroid = e.to_image_centroid.max((f - exact).norm());
        }
        e
    }

    #[test]
    fn palette_colours_are_not_mistaken_for_each_other() {
        let mut all = colors();
        all.extend_from_slice(&MARKER_PALETTE[4..]);
        let others = [
            BACKGROUND_COLOR,
            [128, 128, 128],
            [250, 250, 250],
            [0, 0, 0],
        ];
        for (i, &c) in all.iter().enumerate() {
            let blend = Blend::new(TABLE_COLOR, c).unwrap();
            assert_eq!(blend.fraction(&c), Some(1.0));
            assert!(
                c.iter().max().unwrap() - c.iter().min().unwrap() >= 100,
                "{c:?} is greyish"
            );
            for (j, &o) in all.iter().chain(&others).enumerate() {
                if i == j {
                    continue;
                }
                // Every blend of the other colour with the table, as at an
                // antialiased edge, must stay out of this colour's blobs.
                for step in 0..=16 {
                    let a = f64::from(step) / 16.0;
                    let mix: Vec<u8> = (0..3)
                        .map(|k| {
                            (f64::from(TABLE_COLOR[k]) * (1.0 - a) + f64::from(o[k]) * a).round()
                                as u8
                        })
                        .collect();
                    let w = blend.fraction(&mix);
                    assert!(
                        !w.is_some_and(|w| w > 0.5),
                        "{o:?} at {a} counts as {c:?} (w = {w:?})"
                    );
                }
            }
        }
    }

    #[test]
    fn centroids_without_noise() {
        let e = errors(None);
        eprintln!(
            "no noise: max error {:.4} px to projected centre, {:.4} px to image centroid",
            e.to_projected_centre, e.to_image_centroid
        );
        assert!(e.to_image_centroid < 0.02, "{}", e.to_image_centroid);
        // Looser than the 0.05 px asked for, because of geometry rather than
        // detection: a tilted 1 cm disc's image has its centroid up to
        // 0.07 px from the image of its centre (the exact integral in
        // `image_centroid` shows it; see `perspective_bias_is_what_limits`),
        // and the detector is within 0.02 px of that centroid.
        assert!(e.to_projected_centre < 0.08, "{}", e.to_projected_centre);
    }

    #[test]
    fn perspective_bias_is_what_limits() {
        let cam = camera();
        let bias = centres()
            .into_iter()
            .map(|c| {
                let projected = cam.project(Point3::new(c.x, c.y, 0.0)).unwrap();
                (image_centroid(&cam, c, RADIUS) - projected).norm()
            })
            .fold(0.0, f64::max);
        eprintln!("perspective bias of a {RADIUS} m disc: up to {bias:.4} px");
        assert!(bias > 0.04 && bias < 0.07, "{bias}");
        // The bias shrinks with the square of the radius, as a second-order
        // effect should; this also checks the integration itself.
        let c = centres()[1];
        let projected = cam.project(Point3::new(c.x, c.y, 0.0)).unwrap();
        let big = (image_centroid(&cam, c, 2.0 * RADIUS) - projected).norm();
        let small = (image_centroid(&cam, c, RADIUS) - projected).norm();
        assert!((big / small - 4.0).abs() < 0.1, "{big} / {small}");
    }

    #[test]
    fn centroids_with_noise() {
        for std_dev in [3.0, 4.0] {
            let mut worst = 0.0f64;
            for seed in 1..=4 {
                let e = errors(Some(Noise { std_dev, seed }));
                worst = worst.max(e.to_projected_centre);
            }
            eprintln!("noise std {std_dev}: max error {worst:.4} px to projected centre");
            assert!(worst < 0.3, "std {std_dev}: {worst}");
        }
    }

    #[test]
    fn missing_and_indistinct_colours_are_reported() {
        let img = render(&camera(), &drawing(), None);
        let err = detect(&img, &[MARKER_PALETTE[0], MARKER_PALETTE[6]], TABLE_COLOR).unwrap_err();
        assert_eq!(
            err,
            DetectError::NotFound {
                index: 1,
                color: MARKER_PALETTE[6]
            }
        );
        assert_eq!(
            err.to_string(),
            "colour 2 (#51ebb6) was not found in the image"
        );
        let err = detect(&img, &[[195, 185, 170]], TABLE_COLOR).unwrap_err();
        assert!(matches!(err, DetectError::IndistinctColor { index: 0, .. }));
        assert!(
            err.to_string()
                .contains("too close to the surrounding colour #beb9aa")
        );
    }

    #[test]
    fn two_blobs_of_one_colour_are_ambiguous() {
        let mut d = drawing();
        d.discs.push(Disc {
            center: Point2::new(0.2, 0.15),
            radius: RADIUS,
            color: MARKER_PALETTE[2],
        });
        let img = render(
            &camera(),
            &d,
            Some(Noise {
                std_dev: 3.0,
                seed: 2,
            }),
        );
        let err = detect(&img, &colors(), TABLE_COLOR).unwrap_err();
        assert_eq!(
            err,
            DetectError::Ambiguous {
                index: 2,
                color: MARKER_PALETTE[2],
                count: 2
            }
        );
        assert!(err.to_string().contains("appears as 2 separate blobs"));
    }

    #[test]
    fn render_detect_estimate_locates_a_and_b_within_a_millimetre() {
        let cam = camera();
        let truth = centres();
        let mut worst = 0.0f64;
        for seed in 1..=4 {
            let img = render(&cam, &drawing(), Some(Noise { std_dev: 3.0, seed }));
            let found = detect(&img, &colors(), TABLE_COLOR).unwrap();
            let h = Homography::estimate(&found[..4], &truth[..4]).unwrap();
            for k in 4..6 {
                let p = h.map(found[k]).unwrap();
                worst = worst.max((p - truth[k]).norm());
            }
        }
        eprintln!("end to end: A and B within {:.3} mm", worst * 1e3);
        assert!(worst < 1e-3, "{worst} m");
    }
}
