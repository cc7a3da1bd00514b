//! The plane-to-plane map from image pixels to table coordinates.
//!
//! Four or more markers whose positions are known both in the image and on the
//! table fix a homography; every other pixel on the table plane can then be
//! converted to metres without knowing anything else about the camera.

use nalgebra::{DMatrix, Matrix3, Point2, Vector3};

/// Two points closer than this, relative to the spread of their point set,
/// cannot be told apart in floating point and count as one point.
const REPEAT_TOL: f64 = 1e-9;
/// Three points whose normalised triangle is flatter than this are collinear.
const COLLINEAR_TOL: f64 = 1e-9;
/// A second-smallest singular value of the DLT matrix this far below the
/// largest means the solution is not unique (rank below 8).
const RANK_TOL: f64 = 1e-9;
/// Inverse condition number below which the fitted matrix counts as singular.
const SINGULAR_TOL: f64 = 1e-10;
/// A homogeneous weight this small, relative to the mapped vector, is a point
/// on the horizon line of the homography.
const HORIZON_TOL: f64 = 1e-9;
/// Bound on SVD sweeps; the decomposition of a finite matrix converges long
/// before, and the bound turns a pathological input into an error, not a hang.
const SVD_MAX_ITERATIONS: usize = 10_000;

/// A projective map from image pixels to table metres.
///
/// Stored normalised so that the bottom-right entry is 1 (or, when that entry
/// is zero, so that the matrix has unit Frobenius norm), which makes matrices
/// from different fits directly comparable and printable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Homography {
    m: Matrix3<f64>,
    inv: Matrix3<f64>,
}

/// Why a set of marker correspondences does not give a usable homography.
///
/// Index fields are 0-based positions in the input slices; the messages print
/// them 1-based, as the marker numbers a user sees.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum HomographyError {
    /// Fewer than the four pairs that fix the eight degrees of freedom.
    #[error("need at least 4 marker pairs, got {got}")]
    TooFewPoints {
        /// How many pairs were given.
        got: usize,
    },
    /// The image and table lists differ in length, so pairs cannot be formed.
    #[error("got {image} image positions but {table} table positions; every marker needs both")]
    LengthMismatch {
        /// Number of image positions.
        image: usize,
        /// Number of table positions.
        table: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("marker {} has a coordinate that is not a finite number", .index + 1)]
    NonFinite {
        /// The offending pair.
        index: usize,
    },
    /// Two markers share a position, so they add no information.
    #[error(
        "markers {} and {} have the same {} position {}",
        .first + 1,
        .second + 1,
        set(*.in_image),
        position(*.in_image, .at)
    )]
    Repeated {
        /// The earlier of the two pairs.
        first: usize,
        /// The later of the two pairs.
        second: usize,
        /// True if the clash is in the image, false if on the table.
        in_image: bool,
        /// The shared position (pixels or metres).
        at: Point2<f64>,
    },
    /// With exactly four pairs, three of them lie on one line.
    #[error(
        "markers {}, {} and {} lie on one line in the {}; no three of the 4 markers may be collinear",
        .a + 1,
        .b + 1,
        .c + 1,
        set(*.in_image)
    )]
    Collinear {
        /// First marker of the collinear triple.
        a: usize,
        /// Second marker of the collinear triple.
        b: usize,
        /// Third marker of the collinear triple.
        c: usize,
        /// True if collinear in the image, false if on the table.
        in_image: bool,
    },
    /// The pairs admit more than one homography (e.g. all but one on a line).
    #[error(
        "the marker positions do not determine a homography (are all but one of them on a line?); spread the markers over the table"
    )]
    RankDeficient,
    /// The fitted matrix is not invertible.
    #[error(
        "the fitted homography is singular (not invertible); the markers do not span the table plane"
    )]
    Singular,
    /// The fitted map sends a marker to infinity, which no camera view does.
    #[error(
        "the fitted homography sends marker {} to infinity, so the image and table positions cannot come from one camera view; check the marker order",
        .index + 1
    )]
    AtInfinity {
        /// The marker mapped to infinity.
        index: usize,
    },
    /// The fitted map puts markers on both sides of its horizon line, which
    /// happens when the image and table lists are in different orders.
    #[error(
        "the marker pairs cannot come from one camera view: marker {} would lie beyond the horizon; check that the markers are listed in the same order in the image and on the table",
        .index + 1
    )]
    Folded {
        /// A marker on the minority side of the horizon.
        index: usize,
    },
}

/// Which point set a clash is in.
fn set(in_image: bool) -> &'static str {
    if in_image { "image" } else { "table" }
}

/// A shared position, in pixels or metres.
fn position(in_image: bool, at: &Point2<f64>) -> String {
    if in_image {
        format!("({:.1}, {:.1})", at.x, at.y)
    } else {
        format!("({:.4}, {:.4}) m", at.x, at.y)
    }
}

impl Homography {
    /// Fits the homography taking `image[i]` (pixels) to `table[i]` (metres)
    /// by the normalised DLT.
    ///
    /// Exactly four pairs give the exact solution; more give the algebraic
    /// least-squares fit, which averages out detection noise. Degenerate
    /// layouts are reported as errors instead of yielding a meaningless matrix.
    pub fn estimate(image: &[Point2<f64>], table: &[Point2<f64>]) -> Result<Self, HomographyError> {
        if image.len() != table.len() {
            return Err(HomographyError::LengthMismatch {
                image: image.len(),
                table: table.len(),
            });
        }
        let n = image.len();
        if n < 4 {
            return Err(HomographyError::TooFewPoints { got: n });
        }
        if let Some(index) = (0..n).find(|&i| !finite(image[i]) || !finite(table[i])) {
            return Err(HomographyError::NonFinite { index });
        }
        check_repeated(image, true)?;
        check_repeated(table, false)?;

        // Hartley normalisation makes all entries of A comparable in size; the
        // unnormalised DLT on pixel coordinates is badly conditioned.
        let t_image = normalising_transform(image).ok_or(HomographyError::RankDeficient)?;
        let t_table = normalising_transform(table).ok_or(HomographyError::RankDeficient)?;
        let xi: Vec<Point2<f64>> = image.iter().map(|p| transform(&t_image, *p)).collect();
        let xt: Vec<Point2<f64>> = table.iter().map(|p| transform(&t_table, *p)).collect();
        if n == 4 {
            check_collinear(&xi, true)?;
            check_collinear(&xt, false)?;
        }

        // Four pairs give only 8 rows; a zero row makes A square so that the
        // SVD returns the full 9x9 V and with it the null vector.
        let mut a = DMatrix::<f64>::zeros((2 * n).max(9), 9);
        for (k, (p, q)) in xi.iter().zip(&xt).enumerate() {
            let (u, v, x, y) = (p.x, p.y, q.x, q.y);
            let r1 = [0.0, 0.0, 0.0, -u, -v, -1.0, y * u, y * v, y];
            let r2 = [u, v, 1.0, 0.0, 0.0, 0.0, -x * u, -x * v, -x];
            for c in 0..9 {
                a[(2 * k, c)] = r1[c];
                a[(2 * k + 1, c)] = r2[c];
            }
        }
        let svd = a
            .try_svd(false, true, 5.0 * f64::EPSILON, SVD_MAX_ITERATIONS)
            .ok_or(HomographyError::RankDeficient)?;
        let s = &svd.singular_values;
        // Sorted descending; a null space of dimension 2 or more shows up as a
        // vanishing second-smallest singular value.
        if s.len() < 9 || !above(s[7], RANK_TOL * s[0]) {
            return Err(HomographyError::RankDeficient);
        }
        let v_t = svd.v_t.ok_or(HomographyError::RankDeficient)?;
        let h = v_t.row(8);
        let hn = Matrix3::new(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8]);

        // Judged in normalised coordinates, where pixels and metres no longer
        // inflate the condition number.
        let sv = hn.singular_values();
        if !above(sv[2], SINGULAR_TOL * sv[0]) {
            return Err(HomographyError::Singular);
        }
        check_horizon(&hn, &xi)?;

        let t_table_inv = t_table.try_inverse().ok_or(HomographyError::Singular)?;
        Self::from_matrix(t_table_inv * hn * t_image)
    }

    /// Wraps an existing matrix (image pixels to table metres), e.g. one read
    /// back from a calibration file written from [`Homography::rows`].
    pub fn from_matrix(m: Matrix3<f64>) -> Result<Self, HomographyError> {
        if m.iter().any(|x| !x.is_finite()) {
            return Err(HomographyError::Singular);
        }
        let m = normalise(m);
        let inv = m.try_inverse().ok_or(HomographyError::Singular)?;
        if inv.iter().any(|x| !x.is_finite()) {
            return Err(HomographyError::Singular);
        }
        Ok(Self {
            m,
            inv: normalise(inv),
        })
    }

    /// Table position (metres) seen at `image_px`; `None` for a point on the
    /// horizon line, which has no finite table position.
    pub fn map(&self, image_px: Point2<f64>) -> Option<Point2<f64>> {
        apply(&self.m, image_px)
    }

    /// Pixel at which the table position `table` (metres) appears; `None` if
    /// it would be at infinity in the image.
    pub fn inverse_map(&self, table: Point2<f64>) -> Option<Point2<f64>> {
        apply(&self.inv, table)
    }

    /// The normalised matrix acting on homogeneous pixel coordinates `(u, v, 1)`.
    pub fn matrix(&self) -> Matrix3<f64> {
        self.m
    }

    /// The matrix as nested rows, the form that serialises naturally.
    pub fn rows(&self) -> [[f64; 3]; 3] {
        let m = &self.m;
        [
            [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
            [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
            [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
        ]
    }

    /// Root-mean-square distance, in metres, between the mapped image points
    /// and their table positions: how well the fit explains the markers.
    ///
    /// NaN if the lists are empty or differ in length (no meaningful value);
    /// infinity if a point maps to infinity.
    pub fn rms_error(&self, image: &[Point2<f64>], table: &[Point2<f64>]) -> f64 {
        if image.is_empty() || image.len() != table.len() {
            return f64::NAN;
        }
        let mut sum = 0.0;
        for (p, q) in image.iter().zip(table) {
            match self.map(*p) {
                Some(m) => sum += (m - q).norm_squared(),
                None => return f64::INFINITY,
            }
        }
        (sum / image.len() as f64).sqrt()
    }
}

/// `x > bound`, spelled out so that the negation reads as "not clearly
/// above", which is what the callers want when a NaN sneaks in.
fn above(x: f64, bound: f64) -> bool {
    x > bound
}

fn finite(p: Point2<f64>) -> bool {
    p.x.is_finite() && p.y.is_finite()
}

fn apply(m: &Matrix3<f64>, p: Point2<f64>) -> Option<Point2<f64>> {
    let r = m * Vector3::new(p.x, p.y, 1.0);
    // Beyond 1/epsilon the quotient is all rounding: treat as infinity.
    if !above(r.z.abs(), f64::EPSILON * r.x.abs().max(r.y.abs())) {
        return None;
    }
    let q = Point2::new(r.x / r.z, r.y / r.z);
    finite(q).then_some(q)
}

fn normalise(m: Matrix3<f64>) -> Matrix3<f64> {
    let norm = m.norm();
    if m[(2, 2)].abs() > 1e-12 * norm {
        m / m[(2, 2)]
    } else {
        m / norm
    }
}

fn transform(t: &Matrix3<f64>, p: Point2<f64>) -> Point2<f64> {
    // Normalising transforms are affine, so the weight stays 1.
    let r = t * Vector3::new(p.x, p.y, 1.0);
    Point2::new(r.x, r.y)
}

fn centroid(points: &[Point2<f64>]) -> Point2<f64> {
    let sum = points
        .iter()
        .fold(Vector3::zeros(), |acc, p| acc + Vector3::new(p.x, p.y, 0.0));
    let c = sum / points.len() as f64;
    Point2::new(c.x, c.y)
}

/// Similarity taking the centroid to the origin and the mean distance from
/// it to sqrt(2); `None` if all points coincide.
fn normalising_transform(points: &[Point2<f64>]) -> Option<Matrix3<f64>> {
    let c = centroid(points);
    let mean = points.iter().map(|p| (p - c).norm()).sum::<f64>() / points.len() as f64;
    if !above(mean, 0.0) || !mean.is_finite() {
        return None;
    }
    let s = std::f64::consts::SQRT_2 / mean;
    Some(Matrix3::new(
        s,
        0.0,
        -s * c.x,
        0.0,
        s,
        -s * c.y,
        0.0,
        0.0,
        1.0,
    ))
}

fn check_repeated(points: &[Point2<f64>], in_image: bool) -> Result<(), HomographyError> {
    let c = centroid(points);
    let scale = points.iter().map(|p| (p - c).norm()).fold(0.0, f64::max);
    for (first, p) in points.iter().enumerate() {
        for (second, q) in points.iter().enumerate().skip(first + 1) {
            if (p - q).norm() <= REPEAT_TOL * scale {
                return Err(HomographyError::Repeated {
                    first,
                    second,
                    in_image,
                    at: *p,
                });
            }
        }
    }
    Ok(())
}

fn check_collinear(points: &[Point2<f64>], in_image: bool) -> Result<(), HomographyError> {
    let n = points.len();
    for a in 0..n {
        for b in a + 1..n {
            for c in b + 1..n {
                let (pa, pb, pc) = (points[a], points[b], points[c]);
                let (ab, ac, bc) = (pb - pa, pc - pa, pc - pb);
                let cross = ab.x * ac.y - ab.y * ac.x;
                let longest = ab
                    .norm_squared()
                    .max(ac.norm_squared())
                    .max(bc.norm_squared());
                // cross / longest is at most the sine of the flattest angle,
                // so the test does not depend on how large the triangle is.
                if cross.abs() <= COLLINEAR_TOL * longest {
                    return Err(HomographyError::Collinear { a, b, c, in_image });
                }
            }
        }
    }
    Ok(())
}

/// A camera sees the whole table in front of it, so every marker must map
/// with a finite weight of one common sign; anything else means the pairs
/// are inconsistent even if the algebra found an exact fit.
fn check_horizon(
    hn: &Matrix3<f64>,
    normalised_image: &[Point2<f64>],
) -> Result<(), HomographyError> {
    let mut weights = Vec::with_capacity(normalised_image.len());
    for (index, p) in normalised_image.iter().enumerate() {
        let r = hn * Vector3::new(p.x, p.y, 1.0);
        if !above(r.z.abs(), HORIZON_TOL * r.norm()) {
            return Err(HomographyError::AtInfinity { index });
        }
        weights.push(r.z);
    }
    let positive = weights.iter().filter(|w| **w > 0.0).count();
    let negative = weights.len() - positive;
    let majority_positive = match positive.cmp(&negative) {
        std::cmp::Ordering::Greater => true,
        std::cmp::Ordering::Less => false,
        std::cmp::Ordering::Equal => weights[0] > 0.0,
    };
    match weights.iter().position(|w| (*w > 0.0) != majority_positive) {
        Some(index) => Err(HomographyError::Folded { index }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::vision::camera::PinholeCamera;
    use nalgebra::Point3;

    fn p(x: f64, y: f64) -> Point2<f64> {
        Point2::new(x, y)
    }

    /// A perspective map from a tilted camera: non-zero bottom row.
    fn true_h() -> Matrix3<f64> {
        Matrix3::new(
            1.1e-3, 2.0e-4, -0.21, -1.5e-4, 1.3e-3, -0.35, 2.0e-4, 3.5e-4, 1.0,
        )
    }

    fn apply_true(u: f64, v: f64) -> Point2<f64> {
        let r = true_h() * Vector3::new(u, v, 1.0);
        p(r.x / r.z, r.y / r.z)
    }

    /// Compares maps, not raw entries: an error in a pixel column matters
    /// about a thousand times more because it is multiplied by u or v.
    fn max_weighted_difference(a: Matrix3<f64>, b: Matrix3<f64>) -> f64 {
        let (a, b) = (a / a[(2, 2)], b / b[(2, 2)]);
        let weight = [1000.0, 1000.0, 1.0];
        let mut worst = 0.0f64;
        for r in 0..3 {
            for c in 0..3 {
                worst = worst.max((a[(r, c)] - b[(r, c)]).abs() * weight[c]);
            }
        }
        worst
    }

    #[test]
    fn recovers_known_perspective_homography_from_exact_pairs() {
        for image in [
            vec![
                p(40.0, 30.0),
                p(980.0, 60.0),
                p(900.0, 700.0),
                p(70.0, 720.0),
            ],
            (0..12)
                .map(|k| p(60.0 + 80.0 * k as f64, 50.0 + 53.0 * ((k * 7) % 12) as f64))
                .collect(),
        ] {
            let table: Vec<_> = image.iter().map(|q| apply_true(q.x, q.y)).collect();
            let h = Homography::estimate(&image, &table).unwrap();
            let diff = max_weighted_difference(h.matrix(), true_h());
            assert!(diff < 1e-9, "{} pairs: difference {diff:e}", image.len());
            assert!((h.matrix()[(2, 2)] - 1.0).abs() < 1e-15);
            assert!(h.rms_error(&image, &table) < 1e-12);
        }
    }

    #[test]
    fn noisy_twenty_points_on_realistic_camera_within_a_millimetre() {
        // About 1.05 mm/px across and 1.4 mm/px along the table (tilted view).
        let camera = PinholeCamera::new(
            Point3::new(0.2, -0.5, 0.7),
            Point3::new(0.2, 0.14, 0.0),
            900.0,
            1024,
            768,
        )
        .unwrap();
        let mut worst = 0.0f64;
        for seed in 1..=5 {
            let mut rng = Rng::new(seed);
            let mut truth = Vec::new();
            let mut noisy = Vec::new();
            let mut table = Vec::new();
            for _ in 0..20 {
                let t = p(rng.uniform(0.0, 0.4), rng.uniform(0.0, 0.3));
                let px = camera.project(Point3::new(t.x, t.y, 0.0)).unwrap();
                truth.push(px);
                noisy.push(p(px.x + 0.5 * rng.normal(), px.y + 0.5 * rng.normal()));
                table.push(t);
            }
            let h = Homography::estimate(&noisy, &table).unwrap();
            // The fit is judged on where the true pixels land: the noise of
            // the individual measurements (0.5 px is 0.7 mm along the table)
            // is not the error of the map.
            for (px, t) in truth.iter().zip(&table) {
                worst = worst.max((h.map(*px).unwrap() - t).norm());
            }
        }
        eprintln!("20 noisy pairs: worst table error {:.3} mm", worst * 1e3);
        assert!(worst < 1e-3, "worst error {worst} m");
    }

    fn source_pairs() -> (Vec<Point2<f64>>, Vec<Point2<f64>>) {
        (
            vec![
                p(187.0, 467.0),
                p(764.0, 295.0),
                p(549.0, 72.0),
                p(61.0, 174.0),
            ],
            vec![p(0.0, 0.0), p(0.383, 0.0), p(0.383, 0.277), p(0.0, 0.277)],
        )
    }

    #[test]
    fn source_calibration_pairs_map_back_exactly() {
        let (image, table) = source_pairs();
        let h = Homography::estimate(&image, &table).unwrap();
        for (i, t) in image.iter().zip(&table) {
            let m = h.map(*i).unwrap();
            assert!((m - t).norm() < 1e-9, "{i} -> {m}, want {t}");
            let back = h.inverse_map(*t).unwrap();
            assert!((back - i).norm() < 1e-6, "{t} -> {back}, want {i}");
        }
        assert!(h.rms_error(&image, &table) < 1e-9);
        let again = Homography::from_matrix(Matrix3::from_fn(|r, c| h.rows()[r][c])).unwrap();
        assert_eq!(again.matrix(), h.matrix());
    }

    #[test]
    fn three_collinear_markers_are_named() {
        let (mut image, table) = source_pairs();
        image[1] = p(
            (image[0].x + image[2].x) / 2.0,
            (image[0].y + image[2].y) / 2.0,
        );
        let err = Homography::estimate(&image, &table).unwrap_err();
        assert_eq!(
            err.to_string(),
            "markers 1, 2 and 3 lie on one line in the image; \
             no three of the 4 markers may be collinear"
        );

        let (image, mut table) = source_pairs();
        table[3] = p(0.383, 0.5);
        let err = Homography::estimate(&image, &table).unwrap_err();
        assert_eq!(
            err,
            HomographyError::Collinear {
                a: 1,
                b: 2,
                c: 3,
                in_image: false
            }
        );
        assert!(
            err.to_string()
                .starts_with("markers 2, 3 and 4 lie on one line in the table")
        );
    }

    #[test]
    fn repeated_markers_are_named() {
        let (mut image, table) = source_pairs();
        image[1] = p(12.0, 40.0);
        image[3] = p(12.0, 40.0);
        let err = Homography::estimate(&image, &table).unwrap_err();
        assert_eq!(
            err.to_string(),
            "markers 2 and 4 have the same image position (12.0, 40.0)"
        );

        let (image, mut table) = source_pairs();
        table[2] = table[0];
        let err = Homography::estimate(&image, &table).unwrap_err();
        assert_eq!(
            err.to_string(),
            "markers 1 and 3 have the same table position (0.0000, 0.0000) m"
        );
    }

    #[test]
    fn five_of_six_on_a_line_is_rank_deficient() {
        let mut image: Vec<_> = (0..5)
            .map(|k| p(100.0 + 150.0 * k as f64, 200.0 + 60.0 * k as f64))
            .collect();
        image.push(p(400.0, 600.0));
        let table: Vec<_> = image.iter().map(|q| apply_true(q.x, q.y)).collect();
        let err = Homography::estimate(&image, &table).unwrap_err();
        assert_eq!(err, HomographyError::RankDeficient);
        assert!(err.to_string().contains("all but one of them on a line"));

        // A seventh point off the line determines the map again, so the
        // rejection above is about the layout, not about the test data.
        image.push(p(700.0, 100.0));
        let table: Vec<_> = image.iter().map(|q| apply_true(q.x, q.y)).collect();
        let h = Homography::estimate(&image, &table).unwrap();
        assert!(max_weighted_difference(h.matrix(), true_h()) < 1e-9);
    }

    #[test]
    fn bad_input_is_reported() {
        let (image, table) = source_pairs();
        let err = Homography::estimate(&image[..3], &table[..3]).unwrap_err();
        assert_eq!(err.to_string(), "need at least 4 marker pairs, got 3");
        assert_eq!(
            Homography::estimate(&image, &table[..3]).unwrap_err(),
            HomographyError::LengthMismatch { image: 4, table: 3 }
        );
        let mut nan = table.clone();
        nan[2].y = f64::NAN;
        let err = Homography::estimate(&image, &nan).unwrap_err();
        assert_eq!(err, HomographyError::NonFinite { index: 2 });
        assert!(err.to_string().starts_with("marker 3 "));
        assert!(Homography::from_matrix(Matrix3::zeros()).is_err());
    }

    #[test]
    fn swapped_markers_fold_over_the_horizon() {
        let (image, mut table) = source_pairs();
        table.swap(2, 3);
        let err = Homography::estimate(&image, &table).unwrap_err();
        assert!(matches!(err, HomographyError::Folded { .. }), "got {err:?}");
        assert!(err.to_string().contains("same order"));
    }

    #[test]
    fn map_returns_none_on_the_horizon() {
        let h = Homography::from_matrix(true_h()).unwrap();
        // Bottom row (2e-4, 3.5e-4, 1) vanishes at v = -(1 + 2e-4 u) / 3.5e-4.
        let u = 100.0;
        let v = -(1.0 + 2.0e-4 * u) / 3.5e-4;
        assert_eq!(h.map(p(u, v)), None);
        assert!(h.map(p(u, 0.0)).is_some());
    }
}
