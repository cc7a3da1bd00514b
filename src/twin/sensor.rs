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
        for m in &self.moving {
            let i = m.index;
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
            reading.discovery = Some(match was {
                Some(was) => Discovery::Moved { was, now },
                None => Discovery::Box(now.expect("a change from nothing is a box")),
            });
            return reading;
        }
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
                // one is there).
                let seen = self.standing(i);
                self.told[i] = seen.clone();
                reading.discovery = seen.map(Discovery::Box);
                return reading;
            }
        }
        reading
    }

    /// The proximity model. A sample within range hits the voxel its
    /// displaced position falls in, unless the draw drops it; then the
    /// reading's phantoms, each a point uniform in the space above the
    /// table within range of the arm. The hits go into the occupancy map,
    /// and the reading reports what that changed. Every draw is keyed by
    /// this reading's index in the run and the sample's (or phantom's) own
    /// indices, so the order of the loops does not matter. A perfect
    /// sensor's draws are the identity (no displacement, no drop, no
    /// phantom), which leaves exactly the surface within range.
    fn sense_surfaces(&mut self) -> Reading {
        let imp = self.imperfection;
        let perfect = imp.is_perfect();
        let r = self.stats.readings;
        self.stats.readings += 1;
        self.hits.clear();
        self.hit_cells.clear();
        self.unseen.clear();
        self.returns.clear();
        self.fused.clear();
        let fusing = self.map.is_fused();
        let reach = (self.range + 0.5 * self.voxel) as f32;
        // A sample outside a part's box grown by the reach is out of that
        // part's reach: most samples are decided without a distance query.
        let near_boxes: Vec<Aabb> = self
            .parts
            .iter()
            .map(|p| p.aabb().loosened(reach))
            .collect();
        let noisy = imp.noise_std > 0.0;
        for (i, solid) in self.truth.solids().iter().enumerate() {
            if !self.truth.is_live(i) {
                continue;
            }
            // The samples lie on the solid: none is near a part whose grown
            // box misses the solid's box.
            let grown_near: Vec<&Aabb> = near_boxes
                .iter()
                .filter(|g| g.intersects(&solid.aabb))
                .collect();
            if grown_near.is_empty() {
                continue;
            }
            for (j, &p) in self.samples[i].iter().enumerate() {
                // Outside every part's grown box a sample is out of reach
                // (`near` below): decided before any draw or lookup.
                if !grown_near.iter().any(|g| g.contains_local_point(p)) {
                    continue;
                }
                let (at, cell) = if noisy {
                    let d = imp.displacement(r, i, j);
                    let at = Vector::new(p.x + d[0] as f32, p.y + d[1] as f32, p.z + d[2] as f32);
                    (at, self.cell(at))
                } else {
                    (p, self.sample_cells[i][j])
                };
                let seen = self.hit_cells.contains(&cell);
                // The voxel has had its hit in this reading and the map
                // already holds this point: whatever the draws, no news.
                // An undisplaced sample once returned stays held: its
                // voxel is hit whenever it is seen whole, so never freed.
                if seen && ((!noisy && self.held[i][j]) || self.map.absorbs(cell, at)) {
                    continue;
                }
                let near = self.parts.iter().zip(&near_boxes).any(|(part, grown)| {
                    grown.contains_local_point(p) && part.distance_to_point(p) <= reach
                });
                if !near {
                    continue;
                }
                if imp.drops(r, i, j) {
                    // No return is no evidence: the voxel was not seen
                    // (unless another sample in it was).
                    if !seen {
                        self.stats.dropped_samples += 1;
                        self.unseen.push(cell);
                    }
                    continue;
                }
                if fusing {
                    self.fused.push(at);
                }
                self.returns.push(SurfacePoint { cell, at });
                if !noisy {
                    self.held[i][j] = true;
                }
                if seen {
                    continue;
                }
                // An exact sample is surface the perfect sensor would report
                // too; only what noise moved is discarded.
                if noisy && let Some(why) = self.discard(cell) {
                    self.stats.count(why);
                    self.returns.pop();
                    continue;
                }
                self.hit_cells.insert(cell);
                self.revealed[i] = true;
                self.hits.push(Hit {
                    cell,
                    at,
                    phantom: false,
                });
            }
        }
        self.phantoms(r);
        self.map.fuse(&self.fused);
        let change = self
            .map
            .integrate(&self.returns, &self.unseen, &self.parts, self.range);
        let mut reading = Reading::default();
        if change.is_empty() && change.believed.is_empty() {
            return reading;
        }
        // What made the new voxels, for the recording: rays to them, and
        // where an imperfect sensor put the returns behind them (under
        // noise, behind the voxels the evidence believes, which the fused
        // surface then runs through or passes by).
        let new: HashSet<[i32; 3]> = change.believed.iter().copied().collect();
        for hit in self.hits.iter().filter(|h| new.contains(&h.cell)) {
            if hit.phantom {
                self.stats.phantom_cells += 1;
                reading.phantoms.push(to_point(hit.at));
            } else if !perfect {
                self.stats.reported_cells += 1;
                reading.reported.push(to_point(hit.at));
            }
            if reading.rays.len() < MAX_RAYS {
                reading.rays.push(ray(&self.parts, hit.at));
            }
        }
        if change.is_empty() {
            return reading;
        }
        let mut cells = change.occupied;
        let mut freed = change.freed;
        cells.extend_from_slice(&change.moved);
        freed.extend(change.moved);
        reading.discovery = Some(Discovery::Voxels {
            voxel: self.voxel,
            cells,
            freed,
            points: change.points,
            cover: self.cover(),
        });
        reading
    }

    /// Reading `r`'s phantom returns, into the reading's hits.
    fn phantoms(&mut self, r: u64) {
        let imp = self.imperfection;
        let n = imp.phantom_count(r);
        if n == 0 {
            return;
        }
        let range = self.range as f32;
        let Some(region) = self
            .parts
            .iter()
            .map(|p| p.aabb().loosened(range))
            .reduce(|a, b| a.merged(&b))
        else {
            return;
        };
        let (lo, hi) = (region.mins, region.maxs);
        let lo = [lo.x as f64, lo.y as f64, lo.z.max(0.0) as f64];
        let hi = [hi.x as f64, hi.y as f64, hi.z as f64];
        if hi[2] <= lo[2] {
            return;
        }
        for k in 0..n {
            let parts = &self.parts;
            let within = |q: [f64; 3]| {
                let q = Vector::new(q[0] as f32, q[1] as f32, q[2] as f32);
                parts.iter().any(|part| part.distance_to_point(q) <= range)
            };
            let Some(q) = imp.phantom_place(r, k, lo, hi, within) else {
                continue;
            };
            let at = Vector::new(q[0] as f32, q[1] as f32, q[2] as f32);
            if self.map.is_fused() {
                self.fused.push(at);
            }
            let cell = self.cell(at);
            if self.hit_cells.contains(&cell) {
                // A return in a voxel this reading hit: a point of it.
                self.returns.push(SurfacePoint { cell, at });
                continue;
            }
            if let Some(why) = self.discard(cell) {
                self.stats.count(why);
                continue;
            }
            self.hit_cells.insert(cell);
            self.returns.push(SurfacePoint { cell, at });
            self.stats.phantom_returns += 1;
            self.hits.push(Hit {
                cell,
                at,
                phantom: true,
            });
        }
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

    /// The voxel `p` falls in.
    fn cell(&self, p: Vector) -> [i32; 3] {
        cell_of(p, self.voxel)
    }

    /// Whether a return the imperfections made (a displaced sample or a
    /// phantom) in voxel `cell` is discarded, and why (a bound: the voxel's
    /// centre against its half diagonal):
    /// - the voxel comes within the margin and [`DEAD_ZONE_PAD`] of the arm
    ///   as it stands: a return there cannot be told from the arm itself,
    ///   and reporting it would block the state the arm is at;
    /// - the voxel is not wholly within range: the sensor reports nothing
    ///   beyond its range, and the map could never see such a voxel empty
    ///   to weigh the return against.
    fn discard(&self, cell: [i32; 3]) -> Option<Discard> {
        let centre = self.map.centre(cell);
        let half_diagonal = self.map.half_diagonal();
        let d = self
            .parts
            .iter()
            .map(|part| part.distance_to_point(centre))
            .fold(f32::INFINITY, f32::min);
        if d < (self.margin + DEAD_ZONE_PAD) as f32 + half_diagonal {
            Some(Discard::DeadZone)
        } else if d + half_diagonal > self.range as f32 {
            Some(Discard::BeyondRange)
        } else {
            None
        }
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
