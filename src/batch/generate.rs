//! `armtwin gen`: random obstacle layouts, seeded and reproducible.
//!
//! A layout is a list of boxes standing on the table (the `[[obstacles]]`
//! format of the README's "Scene files"). Each box is drawn from [`Rng`] (SplitMix64, so a seed gives
//! the same file on every machine and every version of our dependencies)
//! and kept only if, seen from above, it
//! - lies wholly on the table and wholly within the arm's horizontal reach
//!   (upper arm + forearm from the base axis), where it can matter;
//! - keeps the clearance from the base column, from the body's footprint at
//!   A and at B (so the pick and the place stay possible) and from every box
//!   placed before it.
//!
//! Distances are between footprints (rotated rectangles, the column a
//! disc), so a long thin wall can stand close to A without its bounding
//! circle getting in the way. Numbers are rounded (1 mm, 1 degree) before
//! they are checked, so what the file says is what was checked.

use crate::error::Error;
use crate::planning::Footprint;
use crate::rng::Rng;
use crate::scene::{self, Layout, LoadedScene, Obstacle, SceneError};
use crate::vision;
use std::fmt;
use std::path::PathBuf;

/// The site used when no `--scene` is given: the shipped seed scene,
/// compiled in so that `gen` works from any folder.
const DEFAULT_SCENE: &str = include_str!("../../scenes/seed.toml");
/// Candidate boxes drawn per obstacle before `gen` gives up on it.
const TRIES_PER_OBSTACLE: usize = 10_000;

/// Size and spacing of generated boxes (shared by `gen` and `sweep`).
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Each box's extents along x, y and z are drawn from this range.
    pub size: SizeRange,
    /// Gap in metres that every box keeps, seen from above, from the base
    /// column, from the body at A and at B, and from every other box.
    pub clearance: f64,
    /// Put each box's centre within this distance (seen from above) of the
    /// straight line from A to B, where it is in the way, instead of
    /// anywhere on the table.
    pub near_path: Option<f64>,
}

impl Default for Shape {
    fn default() -> Self {
        Self {
            size: SizeRange {
                min: 0.03,
                max: 0.12,
            },
            clearance: 0.03,
            near_path: None,
        }
    }
}

impl fmt::Display for Shape {
    /// The flags that reproduce these boxes.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "--size {} --clearance {}", self.size, self.clearance)?;
        if let Some(d) = self.near_path {
            write!(f, " --near-path {d}")?;
        }
        Ok(())
    }
}

/// A range of box extents, metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SizeRange {
    /// Smallest extent.
    pub min: f64,
    /// Largest extent.
    pub max: f64,
}

impl std::fmt::Display for SizeRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}..{}", self.min, self.max)
    }
}

/// Parses `MIN..MAX` (or one value) for `--size`.
pub fn parse_size(s: &str) -> Result<SizeRange, String> {
    let bad = || format!("expected MIN..MAX in metres, e.g. 0.03..0.12, got {s:?}");
    let (lo, hi) = match s.split_once("..") {
        Some((lo, hi)) => (lo, hi),
        None => (s, s),
    };
    let lo: f64 = lo.trim().parse().map_err(|_| bad())?;
    let hi: f64 = hi.trim().parse().map_err(|_| bad())?;
    if !lo.is_finite() || !hi.is_finite() {
        return Err(bad());
    }
    if lo <= 0.0 {
        return Err(format!("MIN must be > 0, got {lo}"));
    }
    if lo > hi {
        return Err(format!("MIN must be <= MAX, got {lo}..{hi}"));
    }
    Ok(SizeRange { min: lo, max: hi })
}

/// Parses `--clearance`: a finite distance >= 0.
pub fn parse_clearance(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("expected a distance >= 0 in metres, got {s:?}")),
    }
}

/// The built-in site: the shipped seed scene as compiled in.
pub fn default_scene() -> LoadedScene {
    let scene = scene::parse(DEFAULT_SCENE, "seed").expect("the shipped seed scene is valid");
    LoadedScene {
        path: PathBuf::from("scenes/seed.toml"),
        scene,
    }
}

/// The layout in the layout file format.
pub fn to_toml(layout: &Layout) -> String {
    // Plain numbers and arrays always serialise.
    toml::to_string(layout).expect("a layout serialises")
}

/// What a layout must keep clear of, and where it may go.
#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    /// Table extent along x, `[min, max]`.
    pub table_x: [f64; 2],
    /// Table extent along y.
    pub table_y: [f64; 2],
    /// The base axis, seen from above.
    pub base: [f64; 2],
    /// Radius of the base column.
    pub column_radius: f64,
    /// Horizontal reach from the base axis (upper arm + forearm).
    pub reach: f64,
    /// The body's footprint at A and at B.
    pub task: [Footprint; 2],
}

impl Site {
    /// The site of a scene. A and B are the scene's true positions when it
    /// gives them, else where the camera finds them.
    pub fn of_scene(loaded: &LoadedScene) -> Result<Self, SceneError> {
        let s = &loaded.scene;
        let (a, b) = match (s.task.a.table, s.task.b.table) {
            (Some(a), Some(b)) => (a, b),
            _ => {
                let c = vision::calibrate(loaded)?;
                let a = c.a.truth.unwrap_or(c.a.table);
                let b = c.b.truth.unwrap_or(c.b.table);
                ([a.x, a.y], [b.x, b.y])
            }
        };
        let body =
            |center| Footprint::new(center, [0.5 * s.body.size[0], 0.5 * s.body.size[1]], 0.0);
        Ok(Self {
            table_x: s.table.x,
            table_y: s.table.y,
            base: [s.arm.base[0], s.arm.base[1]],
            column_radius: s.arm.link_radius,
            reach: s.arm.upper_arm + s.arm.forearm,
            task: [body(a), body(b)],
        })
    }

    /// Whether `f` may join `placed`: on the table, within reach, and
    /// `clearance` away from the column, A, B and every placed box.
    pub fn admits(&self, f: &Footprint, placed: &[Footprint], clearance: f64) -> bool {
        let on_table_and_in_reach = f.corners().iter().all(|p| {
            (self.table_x[0]..=self.table_x[1]).contains(&p[0])
                && (self.table_y[0]..=self.table_y[1]).contains(&p[1])
                && (p[0] - self.base[0]).hypot(p[1] - self.base[1]) <= self.reach
        });
        on_table_and_in_reach
            && f.distance_to_point(self.base) >= self.column_radius + clearance
            && self.task.iter().all(|t| f.distance(t) >= clearance)
            && placed.iter().all(|o| f.distance(o) >= clearance)
    }
}

/// `count` boxes for `site`, the whole layout fixed by `seed`. Fails (bad
/// input naming `--obstacles`) when a box cannot be placed: the table is
/// too full for that many boxes of that size at that clearance.
pub fn generate(site: &Site, count: usize, shape: &Shape, seed: u64) -> Result<Layout, Error> {
    let mut rng = Rng::new(seed);
    let mut placed: Vec<Footprint> = Vec::with_capacity(count);
    let mut obstacles = Vec::with_capacity(count);
    for i in 0..count {
        let found = (0..TRIES_PER_OBSTACLE).find_map(|_| {
            let o = candidate(&mut rng, site, shape);
            let f = Footprint::of(&o);
            site.admits(&f, &placed, shape.clearance).then_some((o, f))
        });
        let Some((o, f)) = found else {
            return Err(Error::flag(
                "--obstacles",
                format!(
                    "could place only {i} of {count} boxes of {} m at clearance {} m on this table (seed {seed}); \
                     ask for fewer or smaller boxes or a smaller --clearance",
                    shape.size, shape.clearance
                ),
            ));
        };
        placed.push(f);
        obstacles.push(o);
    }
    Ok(Layout { obstacles })
}

/// One random box standing on the table, rounded to 1 mm and 1 degree:
/// anywhere on the table, or near the line from A to B.
fn candidate(rng: &mut Rng, site: &Site, shape: &Shape) -> Obstacle {
    let mm = |v: f64| (v * 1000.0).round() / 1000.0;
    let size = shape.size;
    let mut extent = || mm(rng.uniform(size.min, size.max)).clamp(size.min, size.max);
    let size = [extent(), extent(), extent()];
    let (x, y) = match shape.near_path {
        None => (
            rng.uniform(site.table_x[0], site.table_x[1]),
            rng.uniform(site.table_y[0], site.table_y[1]),
        ),
        Some(d) => {
            let (a, b) = (site.task[0].center, site.task[1].center);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = dx.hypot(dy).max(1e-9);
            let (t, off) = (rng.uniform(0.0, 1.0), rng.uniform(-d, d));
            (
                a[0] + t * dx - off * dy / len,
                a[1] + t * dy + off * dx / len,
            )
        }
    };
    // A box turned by 90 degrees is another box of the same distribution.
    let yaw_deg = rng.uniform(0.0, 90.0).round();
    Obstacle {
        center: [mm(x), mm(y), 0.5 * size[2]],
        size,
        yaw_deg,
        ..Obstacle::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn size_flags() {
        assert_eq!(
            parse_size("0.02..0.1"),
            Ok(SizeRange {
                min: 0.02,
                max: 0.1
            })
        );
        assert_eq!(parse_size("0.05").map(|s| s.max), Ok(0.05));
        assert!(parse_size("0.1..0.02").is_err());
        assert!(parse_size("0..0.1").is_err());
        assert!(parse_size("a..b").is_err());
        assert!(parse_clearance("-1").is_err());
    }

    #[test]
    fn layouts_are_seeded_and_keep_clear() {
        let site = Site::of_scene(&default_scene()).unwrap();
        let shape = Shape::default();
        let a = generate(&site, 4, &shape, 11).unwrap();
        assert_eq!(a, generate(&site, 4, &shape, 11).unwrap());
        assert_ne!(a, generate(&site, 4, &shape, 12).unwrap());
        let feet: Vec<Footprint> = a.obstacles.iter().map(Footprint::of).collect();
        for (i, f) in feet.iter().enumerate() {
            assert!(site.admits(f, &feet[..i], shape.clearance));
        }
    }

    #[test]
    fn near_path_boxes_stand_near_the_line_from_a_to_b() {
        let site = Site::of_scene(&default_scene()).unwrap();
        let shape = Shape {
            near_path: Some(0.03),
            ..Shape::default()
        };
        let (a, b) = (site.task[0].center, site.task[1].center);
        for seed in 0..10 {
            for o in generate(&site, 1, &shape, seed).unwrap().obstacles {
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let cross = (o.center[0] - a[0]) * dy - (o.center[1] - a[1]) * dx;
                let off = cross.abs() / dx.hypot(dy);
                assert!(off <= 0.031, "seed {seed}: {off} m off the line");
            }
        }
    }

    #[test]
    fn too_many_boxes_is_bad_input() {
        let site = Site::of_scene(&default_scene()).unwrap();
        let shape = Shape {
            size: SizeRange { min: 0.2, max: 0.2 },
            clearance: 0.05,
            near_path: None,
        };
        let e = generate(&site, 20, &shape, 1).unwrap_err();
        assert!(e.is_bad_input());
        assert!(e.to_string().starts_with("--obstacles: "), "{e}");
    }
}
