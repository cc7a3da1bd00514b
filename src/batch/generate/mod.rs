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

mod aimed;
mod family;

pub use family::{Aim, LayoutFamily, RangeError, ShapeKind, SizeRange, SpeedRange};

use crate::batch::{BatchError, Crowded};
use crate::kinematics::{Arm, Joints};
use crate::planning::Footprint;
use crate::rng::Rng;
use crate::scene::{self, Layout, LoadedScene, Obstacle, SceneError, Shape as ObstacleShape};
use crate::vision;
use std::path::PathBuf;

/// The site used when no `--scene` is given: the shipped seed scene,
/// compiled in so that `gen` works from any folder.
const DEFAULT_SCENE: &str = include_str!("../../../scenes/seed.toml");
/// Candidate boxes drawn per obstacle before `gen` gives up on it.
const TRIES_PER_OBSTACLE: usize = 10_000;
/// Candidate paths drawn per moving box before the layout is drawn again.
const TRIES_PER_MOVER: usize = 1_000;
/// Layouts drawn per seed before `gen` gives up on its moving boxes.
const LAYOUTS_PER_SEED: usize = 100;

/// The built-in site: the shipped seed scene as compiled in.
#[must_use]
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
    /// The gripper at the arm's home pose, seen from above.
    pub home: [f64; 2],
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
        let home = Arm::from_spec(&s.arm).forward(Joints::from_degrees(s.arm.home_deg));
        Ok(Self {
            table_x: s.table.x,
            table_y: s.table.y,
            base: [s.arm.base[0], s.arm.base[1]],
            column_radius: s.arm.link_radius,
            reach: s.arm.upper_arm + s.arm.forearm,
            task: [body(a), body(b)],
            home: [home.x, home.y],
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
pub fn generate(
    site: &Site,
    count: usize,
    shape: &LayoutFamily,
    seed: u64,
) -> Result<Layout, BatchError> {
    let mut rng = Rng::new(seed);
    // Where the static boxes leave a moving one no way across, the whole
    // layout is drawn again (from the same stream: still one per seed).
    let attempts = if shape.moving == 0 {
        1
    } else {
        LAYOUTS_PER_SEED
    };
    let mut placed: Vec<Footprint> = Vec::with_capacity(count);
    let mut obstacles = Vec::with_capacity(count + shape.moving);
    let mut short = 0;
    for _ in 0..attempts {
        placed.clear();
        obstacles.clear();
        for i in 0..count {
            let found = (0..TRIES_PER_OBSTACLE).find_map(|_| {
                let o = candidate(&mut rng, site, shape);
                let f = Footprint::of(&o);
                site.admits(&f, &placed, shape.clearance).then_some((o, f))
            });
            let Some((o, f)) = found else {
                return Err(BatchError::Crowded(Crowded {
                    placed: i,
                    wanted: count,
                    size: shape.size.to_string(),
                    clearance: shape.clearance,
                    seed,
                    moving: None,
                }));
            };
            placed.push(f);
            obstacles.push(o);
        }
        short = (0..shape.moving)
            .find(|_| {
                let found = (0..TRIES_PER_MOVER).find_map(|_| match shape.aim {
                    Aim::Line => mover(&mut rng, site, shape, &placed),
                    Aim::Arm => aimed::mover(&mut rng, site, shape, &placed),
                });
                found.map(|o| obstacles.push(o)).is_none()
            })
            .unwrap_or(shape.moving);
        if short == shape.moving {
            return Ok(Layout { obstacles });
        }
    }
    Err(BatchError::Crowded(Crowded {
        placed: short,
        wanted: shape.moving,
        size: shape.size.to_string(),
        clearance: shape.clearance,
        seed,
        moving: Some((count, attempts)),
    }))
}

/// How far, in metres, a moving box travels on each side of the line
/// from A to B: across the arm's way and out of it again.
const CROSSING_HALF_LENGTH: f64 = 0.12;
/// How close, in metres, a moving box may pass a static one: a box pushed
/// past another, not through it. Less than the clearance, which on a
/// short transfer would leave no room for a static box in the way and a
/// box crossing it.
const PASSING_GAP: f64 = 0.005;
/// The times at which a moving box crosses the line from A to B are drawn
/// from this range, seconds: the arm carries the body from about 2.5 s to
/// 6 s in the shipped scenes, so some boxes meet it and some do not.
const CROSSING_TIME: (f64, f64) = (1.0, 8.0);

/// One box that crosses the line from A to B: square to it give or take
/// 45 degrees, through a point drawn on its middle 70 %, at a drawn time
/// and speed, on a straight path of [`CROSSING_HALF_LENGTH`] each side. Kept only if all along its path
/// (checked every centimetre) it stays on the table, keeps the clearance
/// from the column and from A and B, and passes the static boxes at
/// [`PASSING_GAP`] or more.
fn mover(
    rng: &mut Rng,
    site: &Site,
    shape: &LayoutFamily,
    placed: &[Footprint],
) -> Option<Obstacle> {
    let size = extents(rng, shape.size);
    let (a, b) = (site.task[0].center, site.task[1].center);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let along = rng.uniform(0.15, 0.85);
    // Square to the line, give or take 45 degrees, from either side.
    let heading = dy.atan2(dx)
        + std::f64::consts::FRAC_PI_2
        + rng.uniform(-1.0, 1.0) * std::f64::consts::FRAC_PI_4
        + if rng.uniform(0.0, 1.0) < 0.5 {
            0.0
        } else {
            std::f64::consts::PI
        };
    let normal = [heading.cos(), heading.sin()];
    let speed = rng.uniform(shape.speed.min, shape.speed.max);
    let crossing = rng.uniform(CROSSING_TIME.0, CROSSING_TIME.1);
    let yaw_deg = rng.uniform(0.0, 90.0).round();
    let cross = [a[0] + along * dx, a[1] + along * dy];
    let at = |d: f64| [mm(cross[0] + d * normal[0]), mm(cross[1] + d * normal[1])];
    // Before the run starts it stands where its path is at 0 s.
    let before = CROSSING_HALF_LENGTH.min(speed * crossing);
    let (t0, t1) = (
        crossing - before / speed,
        crossing + CROSSING_HALF_LENGTH / speed,
    );
    let samples = ((before + CROSSING_HALF_LENGTH) / 0.01).ceil() as usize;
    let clear = (0..=samples).all(|k| {
        let d = -before + (before + CROSSING_HALF_LENGTH) * k as f64 / samples as f64;
        let f = Footprint::new(at(d), [0.5 * size[0], 0.5 * size[1]], yaw_deg.to_radians());
        site.admits(&f, &[], shape.clearance) && placed.iter().all(|o| f.distance(o) >= PASSING_GAP)
    });
    if !clear {
        return None;
    }
    let z = 0.5 * size[2];
    let (start, end) = (at(-before), at(CROSSING_HALF_LENGTH));
    let waypoint = |t: f64, c: [f64; 2]| scene::Waypoint {
        // `+ 0.0`: a time rounded to -0 is written as 0.
        t: mm(t) + 0.0,
        center: [c[0], c[1], z],
        yaw_deg,
    };
    let path = vec![waypoint(t0, start), waypoint(t1, end)];
    Some(Obstacle {
        center: path[0].center,
        shape: ObstacleShape::Box { size },
        yaw_deg,
        path,
        ..Obstacle::default()
    })
}

/// `v` rounded to a thousandth: 1 mm, or 1 ms for a time.
fn mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// A box's three extents, each drawn from `size` and rounded to 1 mm.
fn extents(rng: &mut Rng, size: SizeRange) -> [f64; 3] {
    let mut extent = || mm(rng.uniform(size.min, size.max)).clamp(size.min, size.max);
    [extent(), extent(), extent()]
}

/// One random obstacle standing on the table, rounded to 1 mm and 1
/// degree: anywhere on the table, or near the line from A to B. Boxes
/// only (the default) draw extents, place and yaw, and nothing more, so
/// that a seed gives the same boxes whatever shapes other families add.
fn candidate(rng: &mut Rng, site: &Site, shape: &LayoutFamily) -> Obstacle {
    let body = if shape.boxes_only() {
        ObstacleShape::Box {
            size: extents(rng, shape.size),
        }
    } else {
        let n = shape.shapes.len();
        let kind = if n == 1 {
            shape.shapes[0]
        } else {
            shape.shapes[((rng.next_f64() * n as f64) as usize).min(n - 1)]
        };
        draw_shape(rng, kind, shape)
    };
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
    if let (true, ObstacleShape::Box { size }) = (shape.boxes_only(), &body) {
        let z = 0.5 * size[2];
        return Obstacle {
            center: [mm(x), mm(y), z],
            shape: body,
            yaw_deg,
            ..Obstacle::default()
        };
    }
    let tilt_deg = if shape.tilt_deg > 0.0 {
        let mut tilt = || rng.uniform(-shape.tilt_deg, shape.tilt_deg).round() + 0.0;
        [tilt(), tilt()]
    } else {
        [0.0; 2]
    };
    let mut o = Obstacle {
        center: [mm(x), mm(y), 0.0],
        shape: body,
        yaw_deg,
        tilt_deg,
        ..Obstacle::default()
    };
    // Standing on the table: its lowest point at most 1 mm above it.
    let lowest = crate::planning::footprint::tilted_bounds(&o).0[2];
    o.center[2] = (-lowest * 1000.0).ceil() / 1000.0;
    o
}

/// One obstacle of `kind`, each extent drawn from `shape.size`: a box's
/// three sides; a cylinder's diameter and height; a sphere's diameter; a
/// capsule's diameter and its length end to end (the larger of two draws);
/// a mesh's largest extent, at a scale that gives it.
fn draw_shape(rng: &mut Rng, kind: ShapeKind, shape: &LayoutFamily) -> ObstacleShape {
    let size = shape.size;
    let extent = |rng: &mut Rng| mm(rng.uniform(size.min, size.max)).clamp(size.min, size.max);
    match kind {
        ShapeKind::Box => ObstacleShape::Box {
            size: [extent(rng), extent(rng), extent(rng)],
        },
        ShapeKind::Cylinder => ObstacleShape::Cylinder {
            radius: 0.5 * extent(rng),
            height: extent(rng),
        },
        ShapeKind::Sphere => ObstacleShape::Sphere {
            radius: 0.5 * extent(rng),
        },
        ShapeKind::Capsule => {
            let (a, b) = (extent(rng), extent(rng));
            let (diameter, length) = (a.min(b), a.max(b));
            ObstacleShape::Capsule {
                radius: 0.5 * diameter,
                height: mm((length - diameter).max(0.001)),
            }
        }
        ShapeKind::Mesh => {
            let n = shape.meshes.len().max(1);
            let pick = ((rng.next_f64() * n as f64) as usize).min(n - 1);
            let wanted = extent(rng);
            let Some(m) = shape.meshes.get(pick) else {
                // No --mesh given: validation of the flags refuses this.
                return ObstacleShape::Sphere {
                    radius: 0.5 * wanted,
                };
            };
            let (lo, hi) = m
                .data
                .as_ref()
                .map_or(([0.0; 3], [1.0; 3]), |d| (d.lower, d.upper));
            let largest = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max).max(1e-9);
            let k = wanted / largest;
            let mut scaled = m.clone();
            scaled.scale = m.scale.map(|s| s * k);
            scaled.data = m
                .data
                .as_ref()
                .and_then(|d| d.rescaled(scaled.scale).ok().map(std::sync::Arc::new));
            ObstacleShape::Mesh(scaled)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::str::FromStr;

    #[test]
    fn layouts_are_seeded_and_keep_clear() {
        let site = Site::of_scene(&default_scene()).unwrap();
        let shape = LayoutFamily::default();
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
        let shape = LayoutFamily {
            near_path: Some(0.03),
            ..LayoutFamily::default()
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
        let shape = LayoutFamily {
            size: SizeRange { min: 0.2, max: 0.2 },
            clearance: 0.05,
            near_path: None,
            ..LayoutFamily::default()
        };
        let e = generate(&site, 20, &shape, 1).unwrap_err();
        assert!(e.is_bad_input());
        assert!(e.to_string().starts_with("obstacles: "), "{e}");
    }

    /// The docs' family of small boxes, one static near the line from A
    /// to B, with `moving` boxes at `min..max` m/s going for `aim`.
    fn movers(moving: usize, min: f64, max: f64, aim: Aim) -> LayoutFamily {
        LayoutFamily {
            size: SizeRange {
                min: 0.04,
                max: 0.08,
            },
            clearance: 0.02,
            near_path: Some(0.05),
            moving,
            speed: SpeedRange { min, max },
            aim,
            ..LayoutFamily::default()
        }
    }

    #[test]
    fn moving_boxes_cross_the_line_from_a_to_b_at_the_speeds_asked() {
        let loaded = default_scene();
        let site = Site::of_scene(&loaded).unwrap();
        let shape = movers(1, 0.01, 0.05, Aim::Line);
        let (a, b) = (site.task[0].center, site.task[1].center);
        let side = |p: [f64; 3]| (p[0] - a[0]) * (b[1] - a[1]) - (p[1] - a[1]) * (b[0] - a[0]);
        for seed in 0..40 {
            let layout = generate(&site, 1, &shape, seed).unwrap();
            assert_eq!(layout, generate(&site, 1, &shape, seed).unwrap());
            assert_eq!(layout.obstacles.len(), 2);
            assert!(!layout.obstacles[0].is_moving());
            let m = &layout.obstacles[1];
            let [p, q] = [&m.path[0], &m.path[1]];
            assert_eq!(m.path.len(), 2);
            assert!(
                p.t >= 0.0 && q.t > p.t,
                "seed {seed}: times {} {}",
                p.t,
                q.t
            );
            let d = (q.center[0] - p.center[0]).hypot(q.center[1] - p.center[1]);
            let v = d / (q.t - p.t);
            assert!((0.0099..=0.0501).contains(&v), "seed {seed}: {v} m/s");
            // It crosses the line, between A and B.
            assert!(
                side(p.center) * side(q.center) < 0.0,
                "seed {seed}: does not cross"
            );
            scene::layout_for(&loaded.scene, &layout.obstacles).unwrap();
        }
        assert!(SpeedRange::from_str("-0.01..0.05").is_err());
        assert!(SpeedRange::from_str("0.05..0.01").is_err());
        assert!(SpeedRange::from_str("0").is_err());
        assert_eq!(SpeedRange::from_str("0.03").map(|s| s.max), Ok(0.03));
    }

    #[test]
    fn aimed_boxes_come_at_a_b_or_home_when_the_arm_is_there_and_go_back() {
        let loaded = default_scene();
        let site = Site::of_scene(&loaded).unwrap();
        let shape = movers(3, 0.03, 0.10, Aim::Arm);
        let targets = [site.task[0].center, site.task[1].center, site.home];
        let mut aimed_at = [0; 3];
        for seed in 0..40 {
            let layout = generate(&site, 1, &shape, seed).unwrap();
            assert_eq!(layout, generate(&site, 1, &shape, seed).unwrap());
            assert_eq!(layout.obstacles.len(), 4);
            let still = Footprint::of(&layout.obstacles[0]);
            for m in &layout.obstacles[1..] {
                // In, a stay, and back out the same way.
                let p = &m.path;
                assert_eq!(p.len(), 4, "seed {seed}");
                assert!(p.windows(2).all(|w| w[1].t > w[0].t), "seed {seed}");
                assert_eq!(p[1].center, p[2].center);
                let gone = (p[3].center[0] - p[0].center[0]).hypot(p[3].center[1] - p[0].center[1]);
                assert!(p[0].t > 0.0 || gone > 0.0, "seed {seed}");
                let stop = [p[1].center[0], p[1].center[1]];
                let off: Vec<f64> = targets
                    .iter()
                    .map(|t| (t[0] - stop[0]).hypot(t[1] - stop[1]))
                    .collect();
                // It stops beside a target, and arrives while the arm is
                // there (home may stand near A or B: any target it stops
                // beside will do).
                let windows = [(1.6, 2.6), (4.6, 5.8), (6.8, 8.0)];
                let fits: Vec<usize> = (0..3)
                    .filter(|&k| {
                        off[k] < 0.15
                            && (windows[k].0 - 1e-3..=windows[k].1 + 1e-3).contains(&p[1].t)
                    })
                    .collect();
                assert!(
                    !fits.is_empty(),
                    "seed {seed}: at {:?} {off:?} m off, at {} s",
                    stop,
                    p[1].t
                );
                aimed_at[fits[0]] += 1;
                let mut parked = m.clone();
                parked.center = p[1].center;
                parked.path.clear();
                let f = Footprint::of(&parked);
                assert!(
                    f.distance(&still) >= PASSING_GAP - 1e-9,
                    "seed {seed}: parks against the static box"
                );
                assert!(f.distance_to_point(site.base) >= site.column_radius);
            }
            scene::layout_for(&loaded.scene, &layout.obstacles).unwrap();
        }
        assert!(aimed_at.iter().all(|&n| n > 10), "{aimed_at:?}");
        assert_eq!(Aim::from_str("arm"), Ok(Aim::Arm));
        assert!(Aim::from_str("hand").is_err());
    }
}
