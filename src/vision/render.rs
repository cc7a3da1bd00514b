//! Synthetic camera images of the table.
//!
//! The image is what a perfect camera would see of a flat, uniformly lit
//! table with coloured discs on it: exact perspective, box-filter
//! antialiasing and optional sensor noise. It is the input the detector is
//! tested against, so it must be accurate to a small fraction of a pixel.

use image::RgbImage;
use nalgebra::Point2;

use crate::rng::Rng;
use crate::scene::palette::{BACKGROUND_COLOR, TABLE_COLOR};
use crate::vision::camera::PinholeCamera;

/// Samples per pixel side; 4x4 box-filter samples give 1/16 coverage steps,
/// fine enough for sub-pixel centroids of discs a few pixels across.
const SUPERSAMPLE: usize = 4;

/// A flat disc lying on the table plane z = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre, table frame (metres).
    pub center: Point2<f64>,
    /// Radius in metres; a radius that is not positive draws nothing.
    pub radius: f64,
    /// Fill colour.
    pub color: [u8; 3],
}

/// What lies on the table plane: an axis-aligned table top and discs on it.
#[derive(Debug, Clone, PartialEq)]
pub struct TableDrawing {
    /// Corner of the table top with the smallest x and y (metres).
    pub table_min: Point2<f64>,
    /// Corner of the table top with the largest x and y (metres).
    pub table_max: Point2<f64>,
    /// Colour of the table top.
    pub table_color: [u8; 3],
    /// Colour of everything that is not the table or a disc.
    pub background_color: [u8; 3],
    /// Discs, painted in order: a later disc covers an earlier one.
    pub discs: Vec<Disc>,
}

impl TableDrawing {
    /// An empty table in the default colours.
    #[must_use]
    pub fn new(table_min: Point2<f64>, table_max: Point2<f64>) -> Self {
        Self {
            table_min,
            table_max,
            table_color: TABLE_COLOR,
            background_color: BACKGROUND_COLOR,
            discs: Vec::new(),
        }
    }
}

/// Independent Gaussian noise added to every channel of every pixel, like
/// sensor read noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Standard deviation in intensity levels (0..255); a value that is not
    /// positive and finite adds no noise.
    pub std_dev: f64,
    /// Seed of the noise, so that a test sees the same image every run.
    pub seed: u64,
}

/// Renders what `camera` sees of `drawing`, optionally with noise.
///
/// Each pixel is the average of 4x4 samples, each coloured by whatever its ray
/// hits on the plane z = 0: the topmost disc containing it, else the table,
/// else the background (also for rays that never reach the plane). Pixels
/// whose whole footprint provably lies in one region skip the supersampling,
/// which gives the same colour at a fraction of the cost.
pub fn render(camera: &PinholeCamera, drawing: &TableDrawing, noise: Option<Noise>) -> RgbImage {
    let width = camera.width() as usize;
    let height = camera.height() as usize;
    let scene = Scene::new(camera, drawing);

    let mut sums = vec![0.0f64; width * height * 3];
    let mut top: Vec<Option<Point2<f64>>> = (0..=width).map(|i| scene.hit(i as f64, 0.0)).collect();
    let mut bottom = vec![None; width + 1];
    for j in 0..height {
        for (i, corner) in bottom.iter_mut().enumerate() {
            *corner = scene.hit(i as f64, (j + 1) as f64);
        }
        for i in 0..width {
            let corners = [top[i], top[i + 1], bottom[i], bottom[i + 1]];
            let color = match scene.uniform_color(i, j, corners) {
                Some(c) => c.map(f64::from),
                None => scene.supersampled_color(i, j),
            };
            let k = 3 * (j * width + i);
            sums[k..k + 3].copy_from_slice(&color);
        }
        std::mem::swap(&mut top, &mut bottom);
    }

    let mut rng = noise
        .filter(|n| n.std_dev > 0.0 && n.std_dev.is_finite())
        .map(|n| (Rng::new(n.seed), n.std_dev));
    let mut img = RgbImage::new(camera.width(), camera.height());
    let buffer: &mut [u8] = &mut img;
    for (out, value) in buffer.iter_mut().zip(&sums) {
        let noisy = match rng.as_mut() {
            Some((r, std_dev)) => value + *std_dev * r.normal(),
            None => *value,
        };
        *out = noisy.round().clamp(0.0, 255.0) as u8;
    }
    img
}

/// Precomputed ray geometry and scene contents for one render.
struct Scene<'a> {
    drawing: &'a TableDrawing,
    /// Squared radii, negative for discs that draw nothing.
    radii_sq: Vec<f64>,
    origin: [f64; 3],
    /// Camera-to-world rotation, row-major.
    r: [[f64; 3]; 3],
    center: Point2<f64>,
    focal: f64,
}

/// Where a pixel footprint lies relative to one region of the scene.
enum Cover {
    Inside,
    Outside,
    Partly,
}

impl<'a> Scene<'a> {
    fn new(camera: &PinholeCamera, drawing: &'a TableDrawing) -> Self {
        let m = camera.rotation().into_inner();
        let o = camera.position();
        Self {
            drawing,
            radii_sq: drawing
                .discs
                .iter()
                .map(|d| {
                    if d.radius > 0.0 && d.radius.is_finite() {
                        d.radius * d.radius
                    } else {
                        -1.0
                    }
                })
                .collect(),
            origin: [o.x, o.y, o.z],
            r: [
                [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
                [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
                [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
            ],
            center: camera.principal_point(),
            focal: camera.focal_px(),
        }
    }

    /// Table-plane point seen at image position (u, v), if the ray reaches it.
    /// The same arithmetic as `PinholeCamera::table_point` without
    /// normalising the direction, which the intersection does not need.
    fn hit(&self, u: f64, v: f64) -> Option<Point2<f64>> {
        let a = (u - self.center.x) / self.focal;
        let b = (v - self.center.y) / self.focal;
        let r = &self.r;
        let dz = r[2][0] * a + r[2][1] * b + r[2][2];
        let t = -self.origin[2] / dz;
        if !(t > 0.0 && t.is_finite()) {
            return None;
        }
        Some(Point2::new(
            self.origin[0] + t * (r[0][0] * a + r[0][1] * b + r[0][2]),
            self.origin[1] + t * (r[1][0] * a + r[1][1] * b + r[1][2]),
        ))
    }

    fn color_at(&self, p: Option<Point2<f64>>) -> [u8; 3] {
        let Some(p) = p else {
            return self.drawing.background_color;
        };
        for (disc, r2) in self.drawing.discs.iter().zip(&self.radii_sq).rev() {
            if (p - disc.center).norm_squared() <= *r2 {
                return disc.color;
            }
        }
        if self.on_table(p) {
            self.drawing.table_color
        } else {
            self.drawing.background_color
        }
    }

    fn on_table(&self, p: Point2<f64>) -> bool {
        let (lo, hi) = (self.drawing.table_min, self.drawing.table_max);
        p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y
    }

    fn supersampled_color(&self, i: usize, j: usize) -> [f64; 3] {
        let mut sum = [0u32; 3];
        let step = 1.0 / SUPERSAMPLE as f64;
        for sy in 0..SUPERSAMPLE {
            let v = j as f64 + (sy as f64 + 0.5) * step;
            for sx in 0..SUPERSAMPLE {
                let u = i as f64 + (sx as f64 + 0.5) * step;
                let c = self.color_at(self.hit(u, v));
                for (s, c) in sum.iter_mut().zip(c) {
                    *s += u32::from(c);
                }
            }
        }
        sum.map(|s| f64::from(s) / (SUPERSAMPLE * SUPERSAMPLE) as f64)
    }

    /// The colour of pixel (i, j) if every sample in it is sure to get the
    /// same colour, judged from the table points of its four corners.
    ///
    /// A pixel whose corners all reach the plane maps to the convex
    /// quadrilateral they span, so its samples lie within the largest
    /// corner distance of the centre's table point, and inside or outside
    /// the table rectangle whenever all corners are.
    fn uniform_color(
        &self,
        i: usize,
        j: usize,
        corners: [Option<Point2<f64>>; 4],
    ) -> Option<[u8; 3]> {
        if corners.iter().all(Option::is_none) {
            // Rays reach the plane on one side of a line in the image (the
            // horizon), so if no corner does, no sample does.
            return Some(self.drawing.background_color);
        }
        let mut pts = [Point2::origin(); 4];
        for (p, c) in pts.iter_mut().zip(corners) {
            *p = c?;
        }
        let centre = self.hit(i as f64 + 0.5, j as f64 + 0.5)?;
        let reach = pts.iter().map(|p| (p - centre).norm()).fold(0.0, f64::max);
        for (disc, r2) in self.drawing.discs.iter().zip(&self.radii_sq).rev() {
            if *r2 < 0.0 {
                continue;
            }
            let d = (centre - disc.center).norm();
            let r = r2.sqrt();
            match cover_disc(d, reach, r) {
                Cover::Inside => return Some(disc.color),
                Cover::Outside => {}
                Cover::Partly => return None,
            }
        }
        match self.cover_table(&pts) {
            Cover::Inside => Some(self.drawing.table_color),
            Cover::Outside => Some(self.drawing.background_color),
            Cover::Partly => None,
        }
    }

    fn cover_table(&self, pts: &[Point2<f64>; 4]) -> Cover {
        let (lo, hi) = (self.drawing.table_min, self.drawing.table_max);
        if pts.iter().all(|p| self.on_table(*p)) {
            Cover::Inside
        } else if pts.iter().all(|p| p.x < lo.x)
            || pts.iter().all(|p| p.x > hi.x)
            || pts.iter().all(|p| p.y < lo.y)
            || pts.iter().all(|p| p.y > hi.y)
        {
            Cover::Outside
        } else {
            Cover::Partly
        }
    }
}

fn cover_disc(distance: f64, reach: f64, radius: f64) -> Cover {
    // A margin keeps rounding in the bound from deciding a sample that sits
    // exactly on the edge differently than the per-sample test would.
    let margin = 1e-9 * (radius + reach);
    if distance + reach < radius - margin {
        Cover::Inside
    } else if distance - reach > radius + margin {
        Cover::Outside
    } else {
        Cover::Partly
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::palette::{MARKER_PALETTE, POINT_A_COLOR};
    use nalgebra::Point3;

    fn camera() -> PinholeCamera {
        crate::vision::camera::bench_camera()
    }

    fn drawing() -> TableDrawing {
        let mut d = TableDrawing::new(Point2::new(-0.04, -0.04), Point2::new(0.42, 0.32));
        for (k, c) in [(0.0, 0.0), (0.383, 0.0), (0.383, 0.277), (0.0, 0.277)]
            .into_iter()
            .enumerate()
        {
            d.discs.push(Disc {
                center: Point2::new(c.0, c.1),
                radius: 0.01,
                color: MARKER_PALETTE[k],
            });
        }
        d.discs.push(Disc {
            center: Point2::new(0.12, 0.09),
            radius: 0.01,
            color: POINT_A_COLOR,
        });
        d
    }

    fn pixel(img: &RgbImage, p: Point2<f64>) -> [u8; 3] {
        img.get_pixel(p.x as u32, p.y as u32).0
    }

    #[test]
    fn regions_get_their_colours() {
        let cam = camera();
        let d = drawing();
        let img = render(&cam, &d, None);
        assert_eq!((img.width(), img.height()), (1024, 768));
        let at = |x: f64, y: f64| cam.project(Point3::new(x, y, 0.0)).unwrap();
        assert_eq!(pixel(&img, at(0.383, 0.277)), MARKER_PALETTE[2]);
        assert_eq!(pixel(&img, at(0.12, 0.09)), POINT_A_COLOR);
        assert_eq!(pixel(&img, at(0.2, 0.15)), TABLE_COLOR);
        assert_eq!(pixel(&img, at(0.5, 0.15)), BACKGROUND_COLOR);
        // A pixel straddling the table edge is a blend of both colours.
        let edge = at(0.42, 0.15);
        let px = cam.table_point(edge).unwrap();
        assert!((px.x - 0.42).abs() < 1e-12);
        let blended = (-1..=1).any(|di| {
            let c = pixel(&img, Point2::new(edge.x + f64::from(di), edge.y));
            c[0] > BACKGROUND_COLOR[0] && c[0] < TABLE_COLOR[0]
        });
        assert!(blended, "no blended pixel across the table edge");
    }

    #[test]
    fn shortcut_matches_full_supersampling_everywhere() {
        let cam = PinholeCamera::new(
            Point3::new(0.2, -0.6, 0.25),
            Point3::new(0.2, 0.14, 0.0),
            300.0,
            320,
            240,
        )
        .unwrap();
        let d = drawing();
        let img = render(&cam, &d, None);
        let scene = Scene::new(&cam, &d);
        let mut supersampled = 0;
        for j in 0..240 {
            for i in 0..320 {
                let full = scene.supersampled_color(i, j).map(|c| c.round() as u8);
                assert_eq!(img.get_pixel(i as u32, j as u32).0, full, "pixel {i},{j}");
                let corners = [
                    scene.hit(i as f64, j as f64),
                    scene.hit(i as f64 + 1.0, j as f64),
                    scene.hit(i as f64, j as f64 + 1.0),
                    scene.hit(i as f64 + 1.0, j as f64 + 1.0),
                ];
                if scene.uniform_color(i, j, corners).is_none() {
                    supersampled += 1;
                }
            }
        }
        // This view has the horizon in it, so both paths are exercised.
        assert!(cam.table_point(Point2::new(160.0, 0.5)).is_none());
        assert!(
            supersampled > 100 && supersampled < 320 * 240 / 4,
            "{supersampled}"
        );
    }

    #[test]
    fn noise_is_seeded_and_has_the_requested_spread() {
        let cam = camera();
        let d = TableDrawing::new(Point2::new(-1.0, -1.0), Point2::new(2.0, 2.0));
        let noise = Noise {
            std_dev: 3.0,
            seed: 5,
        };
        let a = render(&cam, &d, Some(noise));
        let b = render(&cam, &d, Some(noise));
        assert_eq!(a, b);
        let c = render(&cam, &d, Some(Noise { seed: 6, ..noise }));
        assert_ne!(a, c);
        let values: Vec<f64> = a.pixels().map(|p| f64::from(p.0[1])).collect();
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len() as f64;
        assert!(
            (mean - f64::from(TABLE_COLOR[1])).abs() < 0.05,
            "mean {mean}"
        );
        // Rounding to integers adds 1/12 to the variance.
        assert!((var - 9.0 - 1.0 / 12.0).abs() < 0.2, "variance {var}");
        let clean = render(
            &cam,
            &d,
            Some(Noise {
                std_dev: -1.0,
                seed: 1,
            }),
        );
        assert!(clean.pixels().all(|p| p.0 == TABLE_COLOR));
    }

    #[test]
    fn render_time_at_full_resolution() {
        let cam = camera();
        let d = drawing();
        let start = std::time::Instant::now();
        let img = render(
            &cam,
            &d,
            Some(Noise {
                std_dev: 3.0,
                seed: 1,
            }),
        );
        let elapsed = start.elapsed();
        eprintln!(
            "render 1024x768 with noise: {:.1} ms",
            elapsed.as_secs_f64() * 1e3
        );
        let big = PinholeCamera::new(cam.position(), cam.look_at(), 1125.0, 1280, 960).unwrap();
        let start = std::time::Instant::now();
        render(
            &big,
            &d,
            Some(Noise {
                std_dev: 3.0,
                seed: 1,
            }),
        );
        eprintln!(
            "render 1280x960 with noise: {:.1} ms",
            start.elapsed().as_secs_f64() * 1e3
        );
        assert_eq!(img.width(), 1024);
    }
}
