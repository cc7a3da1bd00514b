//! The simulated sensor: parry queries between the arm and the hidden
//! obstacles, reported to the planner as a [`Discovery`].
//!
//! This is the only code that reads the hidden obstacles on the planner's
//! behalf, and it hands over only what the chosen model would perceive, of
//! the obstacles where they are at the time the executor set
//! ([`Sensor::set_time`]; moving ones move, absent ones are not there):
//! - `proximity`: obstacle surface within `range` of the arm (and body), as
//!   voxels. Each obstacle's surface is sampled at half the voxel size;
//!   every sample within range (plus half a voxel, so that the voxels cover
//!   the surface within range) hits its voxel in the occupancy map
//!   (`occupancy.rs`), and the planner hears of the voxels that became
//!   occupied or were freed.
//! - `object`: a whole box, once any of it comes within range; one that
//!   moves is reported again where it is now (or gone) whenever it or
//!   what the planner knows of it is within range.
//! - `contact` (the source's): whether the next lattice move would bring
//!   the arm within the safety margin of an obstacle; the planner then
//!   removes that state.
//!
//! A proximity sensor may be imperfect ([`Imperfection`], drawn in
//! `sensor_noise.rs`): samples displaced or dropped, phantom returns. A
//! perfect one's draws are the identity, so that a scene without
//! imperfections gives exactly the numbers it always did.

use super::occupancy::OccupancyMap;
use super::sensor_noise::{DEAD_ZONE_PAD, Imperfection};
use super::surface::surface_samples;
use crate::convert::to_point;
use crate::kinematics::Joints;
use crate::planning::motion_check::MotionCheck;
use crate::planning::{ArmGeometry, Discovery, Part, Solid, SolidSet, SurfacePoint, TableRule};
use crate::scene::{self, Obstacle, SensorModel, Table};
use nalgebra::Point3;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::Vector;
use rustc_hash::FxHashSet as HashSet;

mod surfaces;

/// What one sensing step perceived.
#[derive(Debug, Clone, Default)]
pub struct Reading {
    /// What to tell the planner, if anything new was perceived.
    pub discovery: Option<Discovery>,
    /// Rays from the arm to what was perceived (for the recording).
    pub rays: Vec<(Point3<f64>, Point3<f64>)>,
    /// An imperfect sensor's reported surface samples that made new voxels,
    /// where it reported them (displaced by noise); empty when perfect.
    pub reported: Vec<Point3<f64>>,
    /// An imperfect sensor's phantom returns that made new voxels.
    pub phantoms: Vec<Point3<f64>>,
}

impl Reading {
    /// Readings delivered together, as one: what they changed in the map,
    /// netted in order, and their rays, samples and phantoms in order
    /// (voxels are only ever `Discovery::Voxels` here: only the proximity
    /// sensor is imperfect, and only it is delayed). A voxel occupied and
    /// freed again among them is no news; one freed and occupied again
    /// stays freed as well, so that the planner drops what it knew of it
    /// before taking its new points.
    pub fn merged(readings: Vec<Reading>) -> Reading {
        let mut out = Reading::default();
        let mut occupied: Vec<[i32; 3]> = Vec::new();
        let mut freed: Vec<[i32; 3]> = Vec::new();
        let mut points: Vec<SurfacePoint> = Vec::new();
        let mut spec = None;
        for r in readings {
            if let Some(Discovery::Voxels {
                voxel,
                cells,
                freed: f,
                points: p,
                cover,
            }) = r.discovery
            {
                spec = Some((voxel, cover));
                for c in f {
                    points.retain(|p| p.cell != c);
                    if let Some(k) = occupied.iter().position(|&o| o == c) {
                        occupied.remove(k);
                    } else {
                        freed.push(c);
                    }
                }
                occupied.extend(cells);
                points.extend(p);
            }
            out.rays.extend(r.rays);
            out.reported.extend(r.reported);
            out.phantoms.extend(r.phantoms);
        }
        if !occupied.is_empty() || !freed.is_empty() || !points.is_empty() {
            out.discovery = spec.map(|(voxel, cover)| Discovery::Voxels {
                voxel,
                cells: occupied,
                freed,
                points,
                cover,
            });
        }
        out
    }
}

/// What an imperfect sensor did over a run (the run report's `sensing`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SensingStats {
    /// Readings taken.
    pub readings: u64,
    /// Voxels a real surface sample (where noise put it) made occupied.
    pub reported_cells: u64,
    /// Voxels a phantom return made occupied.
    pub phantom_cells: u64,
    /// Phantom returns that hit a voxel (occupied or not by it).
    pub phantom_returns: u64,
    /// Samples within range, in a voxel nothing else hit in that reading,
    /// that were dropped.
    pub dropped_samples: u64,
    /// Displaced samples and phantoms discarded in the dead zone next to
    /// the arm.
    pub dead_zone_discards: u64,
    /// Displaced samples and phantoms discarded in a voxel not wholly
    /// within range.
    pub beyond_range_discards: u64,
}

impl SensingStats {
    fn count(&mut self, discard: Discard) {
        match discard {
            Discard::DeadZone => self.dead_zone_discards += 1,
            Discard::BeyondRange => self.beyond_range_discards += 1,
        }
    }
}

/// Why a return the imperfections made is not reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Discard {
    DeadZone,
    BeyondRange,
}

/// The sensor, with its private truth about the hidden obstacles.
pub struct Sensor {
    model: SensorModel,
    range: f64,
    voxel: f64,
    margin: f64,
    obstacles: Vec<Obstacle>,
    /// The hidden obstacles as solids where they are at the sensor's time,
    /// the absent ones removed (the table is there for the type's sake;
    /// sensing ignores it: the planner knows the table).
    truth: SolidSet,
    /// The table, to build `truth` again when obstacles move.
    table: Table,
    /// The obstacles that move, appear or vanish.
    moving: Vec<Tracked>,
    /// Surface samples per obstacle, table frame, where it is now.
    samples: Vec<Vec<Vector>>,
    /// The voxel of each sample (where an undisplaced return lands).
    sample_cells: Vec<Vec<[i32; 3]>>,
    /// Per sample, whether an undisplaced return of it went to the map.
    held: Vec<Vec<bool>>,
    revealed: Vec<bool>,
    /// What the object model last reported of each box (`None`: not
    /// yet, or gone), so that a moving one is reported again where it is.
    told: Vec<Option<Obstacle>>,
    /// The evidence behind what the proximity sensor reports.
    map: OccupancyMap,
    /// The voxels hit in the reading being taken, with where the hit
    /// landed and whether it was a phantom (reused).
    hits: Vec<Hit>,
    hit_cells: HashSet<[i32; 3]>,
    /// The voxels of the samples this reading dropped (reused).
    unseen: Vec<[i32; 3]>,
    /// Where this reading's returns landed, with their voxels (reused).
    returns: Vec<SurfacePoint>,
    /// Every noisy return of this reading, discarded or not, for the
    /// map's fused surface (reused).
    fused: Vec<Vector>,
    parts: Vec<Part>,
    imperfection: Imperfection,
    stats: SensingStats,
    /// Which of `moving` the object sensor looks at first for a change to
    /// tell.
    turn: usize,
}

/// A hidden obstacle with a motion, and where `truth` has it.
#[derive(Debug, Clone, Copy)]
struct Tracked {
    index: usize,
    /// Its centre and yaw (degrees) in `truth`; `None` while it is absent.
    pose: Option<([f64; 3], f64)>,
}

/// Most rays drawn per step: enough to see where the sensor looked.
const MAX_RAYS: usize = 48;

/// One voxel hit in a reading: the first return that landed in it.
#[derive(Debug, Clone, Copy)]
struct Hit {
    cell: [i32; 3],
    at: Vector,
    phantom: bool,
}

impl Sensor {
    /// A sensor of `model` over the hidden `obstacles`, with
    /// `imperfection` (which only the proximity model may have: scene
    /// validation and the run's preflight reject it elsewhere), whose
    /// proximity readings pass through an occupancy map of `map`.
    #[must_use]
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: SensorModel,
        range: f64,
        voxel: f64,
        margin: f64,
        obstacles: &[Obstacle],
        table: &Table,
        imperfection: Imperfection,
        map: &scene::OccupancyMapSettings,
    ) -> Self {
        let mut truth = SolidSet::new(table);
        for o in obstacles {
            truth.push(Solid::from_obstacle(o));
        }
        let samples = if model == SensorModel::Proximity {
            obstacles
                .iter()
                .map(|o| surface_samples(o, 0.5 * voxel))
                .collect()
        } else {
            Vec::new()
        };
        // `truth` holds every obstacle where it starts (`center`, the first
        // waypoint's for a path); `set_time(0)` takes out what is not
        // there yet.
        let moving = obstacles
            .iter()
            .enumerate()
            .filter(|(_, o)| o.is_moving())
            .map(|(index, o)| Tracked {
                index,
                pose: Some((o.center, o.yaw_deg)),
            })
            .collect();
        let mut sensor = Self {
            model,
            range,
            voxel,
            margin,
            obstacles: obstacles.to_vec(),
            truth,
            table: table.clone(),
            moving,
            held: samples.iter().map(|s| vec![false; s.len()]).collect(),
            sample_cells: samples.iter().map(|s| cells_of(s, voxel)).collect(),
            samples,
            revealed: vec![false; obstacles.len()],
            told: vec![None; obstacles.len()],
            map: if imperfection.noise_std > 0.0 {
                OccupancyMap::new(voxel, map)
                    .with_fusion(imperfection.noise_std, margin + DEAD_ZONE_PAD)
            } else {
                OccupancyMap::new(voxel, map)
            },
            hits: Vec::new(),
            hit_cells: HashSet::default(),
            unseen: Vec::new(),
            returns: Vec::new(),
            fused: Vec::new(),
            parts: Vec::new(),
            imperfection,
            stats: SensingStats::default(),
            turn: 0,
        };
        sensor.set_time(0.0);
        sensor
    }

    /// Moves the hidden obstacles to where they are at simulated time `t`:
    /// a moving one's solid and surface samples to its pose then, and one
    /// not there then (not appeared yet, or vanished) out of every query.
    /// Nothing is done when no obstacle moves, appears or vanishes, or
    /// none changed since the last time: a static scene pays nothing.
    pub fn set_time(&mut self, t: f64) {
        let mut moved = Vec::new();
        for m in &mut self.moving {
            let now = self.obstacles[m.index].pose_at(t);
            if now != m.pose {
                m.pose = now;
                moved.push(m.index);
            }
        }
        if moved.is_empty() {
            return;
        }
        // `SolidSet` keeps a solid where it was pushed: build it again
        // (a BVH over the obstacles, once per reading while one moves).
        let mut at = self.truth.solids().to_vec();
        for i in moved {
            let Some(o) = self.standing(i) else { continue };
            at[i] = Solid::from_obstacle(&o);
            if self.model == SensorModel::Proximity {
                self.samples[i] = surface_samples(&o, 0.5 * self.voxel);
                self.sample_cells[i] = cells_of(&self.samples[i], self.voxel);
                // A held sample's voxel is hit whenever it is seen; moved,
                // it may be in another voxel.
                self.held[i] = vec![false; self.samples[i].len()];
            }
        }
        let mut truth = SolidSet::new(&self.table);
        for solid in at {
            truth.push(solid);
        }
        for m in &self.moving {
            if m.pose.is_none() {
                truth.remove(m.index);
            }
        }
        self.truth = truth;
    }

    /// Hidden obstacle `i` as it stands at the sensor's time (a moving
    /// one as a box standing where it is now), or `None` while it is not
    /// there.
    fn standing(&self, i: usize) -> Option<Obstacle> {
        match self.moving.iter().find(|m| m.index == i) {
            Some(m) => m
                .pose
                .map(|(center, yaw_deg)| self.obstacles[i].still_at(center, yaw_deg)),
            None => Some(self.obstacles[i].clone()),
        }
    }

    /// The imperfections, when there are any.
    pub fn imperfection(&self) -> Option<Imperfection> {
        (!self.imperfection.is_perfect()).then_some(self.imperfection)
    }

    /// What an imperfect sensor did so far.
    pub fn stats(&self) -> SensingStats {
        self.stats
    }

    /// The occupancy map behind the proximity sensor.
    pub(crate) fn map(&self) -> &OccupancyMap {
        &self.map
    }

    /// The sensor model.
    pub fn model(&self) -> SensorModel {
        self.model
    }

    /// How many hidden obstacles the sensor has perceived any of.
    pub fn discovered_obstacles(&self) -> usize {
        self.revealed.iter().filter(|&&r| r).count()
    }

    /// Senses around the arm at configuration `q` (`proximity`, `object`;
    /// the `contact` model senses through [`Sensor::would_touch`]).
    pub fn sense(&mut self, geometry: &ArmGeometry, q: Joints) -> Reading {
        let perfect = self.imperfection.is_perfect();
        // An imperfect sensor has phantoms to report even in an empty world.
        if self.model == SensorModel::Contact || (perfect && self.obstacles.is_empty()) {
            return Reading::default();
        }
        geometry.parts(q, &mut self.parts);
        let range = self.range as f32;
        let arm_box = self
            .parts
            .iter()
            .map(Part::aabb)
            .reduce(|a, b| a.merged(&b))
            .map(|b| b.loosened(range + self.voxel as f32));
        let Some(arm_box) = arm_box else {
            return Reading::default();
        };
        match self.model {
            SensorModel::Object => self.sense_objects(&arm_box),
            _ => self.sense_surfaces(),
        }
    }

    fn sense_objects(&mut self, arm_box: &Aabb) -> Reading {
        let mut reading = Reading::default();
        // A box seen before that has moved is reported again, where it
        // is now, once either where it is or where the planner thinks it
        // is comes within range: the planner keeps no stale box where the
        // sensor can see there is none.
        let in_range = |parts: &[Part], o: &Obstacle| {
            SolidSet::of(&[Solid::from_obstacle(o)]).clearance_to(
                parts,
                0..1,
                self.range as f32 + 1.0,
            ) <= self.range as f32
        };
        for (i, solid) in self.truth.solids().iter().enumerate() {
            if self.revealed[i] || !self.truth.is_live(i) || !arm_box.intersects(&solid.aabb) {
                continue;
            }
            let d = self
                .truth
                .clearance_to(&self.parts, i..i + 1, self.range as f32 + 1.0);
            if d <= self.range as f32 {
                self.revealed[i] = true;
                reading.rays.push(ray(&self.parts, solid.pose.translation));
                // One box per step: the next step reports the next one. A
                // moving one is reported standing where it is now (a live
                // one is there). A box not seen before goes first: a box
                // that moves is told again at almost every reading, and
                // first it kept every other box from being reported while
                // it moved (the carried body struck a box never reported).
                let seen = self.standing(i);
                self.told[i] = seen.clone();
                reading.discovery = seen.map(Discovery::Box);
                return reading;
            }
        }
        // In turn from the one after the last told: the first in the list,
        // told first every time, kept the others from being told at all
        // while it moved.
        let n = self.moving.len();
        for k in 0..n {
            let turn = (self.turn + k) % n;
            let i = self.moving[turn].index;
            if !self.revealed[i] {
                continue;
            }
            let now = self.standing(i);
            let was = self.told[i].clone();
            if now == was {
                continue;
            }
            let seen = |o: &Option<Obstacle>| o.as_ref().is_some_and(|o| in_range(&self.parts, o));
            if !seen(&now) && !seen(&was) {
                continue;
            }
            if let Some(o) = &now {
                reading
                    .rays
                    .push(ray(&self.parts, Solid::from_obstacle(o).pose.translation));
            }
            self.told[i] = now.clone();
            self.turn = (turn + 1) % n;
            reading.discovery = Some(match was {
                Some(was) => Discovery::Moved { was, now },
                None => Discovery::Box(now.expect("a change from nothing is a box")),
            });
            return reading;
        }
        reading
    }

    /// How far the planner grows the box around each voxel's points.
    /// Samples lie on the surface at most `s` = half a voxel apart, so
    /// every point of a face is within `s / sqrt 2` of one, and an edge's
    /// points within `s / 2` of one on it. An arm point at `d` from a face
    /// is then within `sqrt(d^2 + s^2 / 2)` of a sample; keeping the margin
    /// `m` from boxes grown by `sqrt(m^2 + s^2 / 2) - m` around the samples
    /// therefore keeps `m` from the surface itself. The growth is what the
    /// known surface stands proud of the true one (along a face's normal):
    /// 0.61 mm for the default 1 cm margin and voxel.
    pub fn cover(&self) -> f64 {
        let s = 0.5 * self.voxel;
        (self.margin * self.margin + 0.5 * s * s).sqrt() - self.margin
    }

    /// The `contact` model: whether moving from `qa` to `qb` would bring
    /// the arm within the safety margin of a hidden obstacle.
    pub fn would_touch(&mut self, geometry: &ArmGeometry, qa: Joints, qb: Joints) -> bool {
        if self.obstacles.is_empty() {
            return false;
        }
        let piece = geometry.sweep_bound(qa, qb).max(1e-6);
        let mut sweep = MotionCheck {
            geometry,
            solids: &self.truth,
            table: TableRule::Ignore,
            margin: self.margin as f32,
            cap: (piece + 2.0 * self.margin) as f32,
            parts: &mut self.parts,
            splits: 0,
        };
        let touches = !sweep.motion(qa, qb, piece);
        if touches {
            // Which obstacle: the nearest one at the end state.
            geometry.parts(qb, &mut self.parts);
            let nearest = (0..self.obstacles.len()).min_by(|&a, &b| {
                let da = self.truth.clearance_to(&self.parts, a..a + 1, 1.0);
                let db = self.truth.clearance_to(&self.parts, b..b + 1, 1.0);
                da.total_cmp(&db)
            });
            if let Some(i) = nearest {
                self.revealed[i] = true;
            }
        }
        touches
    }
}

/// A ray from the nearest point of the arm to `p`.
fn ray(parts: &[Part], p: Vector) -> (Point3<f64>, Point3<f64>) {
    let from = parts
        .iter()
        .map(|part| part.shape().project_point(&part.pose, p, true).point)
        .min_by(|a, b| (*a - p).length().total_cmp(&(*b - p).length()))
        .unwrap_or(p);
    (to_point(from), to_point(p))
}

/// The voxel (of edge `voxel`) point `p` is in.
fn cell_of(p: Vector, voxel: f64) -> [i32; 3] {
    [0, 1, 2].map(|k| (p[k] as f64 / voxel).floor() as i32)
}

/// The voxels of `points`, in order.
fn cells_of(points: &[Vector], voxel: f64) -> Vec<[i32; 3]> {
    points.iter().map(|&p| cell_of(p, voxel)).collect()
}
