//! The simulated sensor: parry queries between the arm and the hidden
//! obstacles, reported to the planner as a [`Discovery`].
//!
//! This is the only code that reads the hidden obstacles on the planner's
//! behalf, and it hands over only what the chosen model would perceive:
//! - `proximity`: obstacle surface within `range` of the arm (and body), as
//!   voxels. Each obstacle's surface is sampled at half the voxel size;
//!   every sample within range (plus half a voxel, so that the voxels cover
//!   the surface within range) marks its voxel as seen.
//! - `object`: a whole box, once any of it comes within range.
//! - `contact` (the source's): whether the next lattice move would bring
//!   the arm within the safety margin of an obstacle; the planner then
//!   removes that state.

use crate::convert::to_point;
use crate::kinematics::Joints;
use crate::planning::sweep::Sweep;
use crate::planning::{ArmGeometry, Discovery, Part, Solid, SolidSet, TableRule};
use crate::scene::{Obstacle, SensorModel, Table};
use nalgebra::Point3;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::Vector;
use std::collections::HashSet;

/// What one sensing step perceived.
#[derive(Debug, Clone, Default)]
pub struct Reading {
    /// What to tell the planner, if anything new was perceived.
    pub discovery: Option<Discovery>,
    /// Rays from the arm to what was perceived (for the recording).
    pub rays: Vec<(Point3<f64>, Point3<f64>)>,
}

/// The sensor, with its private truth about the hidden obstacles.
pub struct Sensor {
    model: SensorModel,
    range: f64,
    voxel: f64,
    margin: f64,
    obstacles: Vec<Obstacle>,
    /// The hidden obstacles as solids (the table is there for the type's
    /// sake; sensing ignores it: the planner knows the table).
    truth: SolidSet,
    /// Surface samples per obstacle, table frame.
    samples: Vec<Vec<Vector>>,
    revealed: Vec<bool>,
    seen: HashSet<[i32; 3]>,
    parts: Vec<Part>,
}

/// Most rays drawn per step: enough to see where the sensor looked.
const MAX_RAYS: usize = 48;

impl Sensor {
    /// A sensor of `model` over the hidden `obstacles`.
    pub fn new(
        model: SensorModel,
        range: f64,
        voxel: f64,
        margin: f64,
        obstacles: &[Obstacle],
        table: &Table,
    ) -> Self {
        let mut truth = SolidSet::new(table);
        for o in obstacles {
            truth.push(Solid::from_obstacle(o));
        }
        let samples = if model == SensorModel::Proximity {
            truth
                .solids()
                .iter()
                .map(|s| surface_samples(s, 0.5 * voxel))
                .collect()
        } else {
            Vec::new()
        };
        Self {
            model,
            range,
            voxel,
            margin,
            obstacles: obstacles.to_vec(),
            truth,
            samples,
            revealed: vec![false; obstacles.len()],
            seen: HashSet::new(),
            parts: Vec::new(),
        }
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
        if self.model == SensorModel::Contact || self.obstacles.is_empty() {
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
            _ => self.sense_surfaces(&arm_box),
        }
    }

    fn sense_objects(&mut self, arm_box: &Aabb) -> Reading {
        let mut reading = Reading::default();
        for (i, solid) in self.truth.solids().iter().enumerate() {
            if self.revealed[i] || !arm_box.intersects(&solid.aabb) {
                continue;
            }
            let d = self
                .truth
                .clearance_to(&self.parts, i..i + 1, self.range as f32 + 1.0);
            if d <= self.range as f32 {
                self.revealed[i] = true;
                reading.rays.push(ray(&self.parts, solid.pose.translation));
                // One box per step: the next step reports the next one.
                reading.discovery = Some(Discovery::Box(self.obstacles[i].clone()));
                return reading;
            }
        }
        reading
    }

    fn sense_surfaces(&mut self, arm_box: &Aabb) -> Reading {
        let mut reading = Reading::default();
        let mut cells = Vec::new();
        let reach = (self.range + 0.5 * self.voxel) as f32;
        // A sample outside a part's box grown by the reach is out of that
        // part's reach: most samples are decided without a distance query.
        let near_boxes: Vec<Aabb> = self
            .parts
            .iter()
            .map(|p| p.aabb().loosened(reach))
            .collect();
        for (i, solid) in self.truth.solids().iter().enumerate() {
            if !arm_box.intersects(&solid.aabb) {
                continue;
            }
            for &p in &self.samples[i] {
                if !arm_box.contains_local_point(p) {
                    continue;
                }
                let cell = [0, 1, 2].map(|k| (p[k] as f64 / self.voxel).floor() as i32);
                if self.seen.contains(&cell) {
                    continue;
                }
                let near = self.parts.iter().zip(&near_boxes).any(|(part, grown)| {
                    grown.contains_local_point(p)
                        && part.shape().distance_to_point(&part.pose, p, true) <= reach
                });
                if near {
                    self.seen.insert(cell);
                    self.revealed[i] = true;
                    cells.push(cell);
                    if reading.rays.len() < MAX_RAYS {
                        reading.rays.push(ray(&self.parts, p));
                    }
                }
            }
        }
        if !cells.is_empty() {
            reading.discovery = Some(Discovery::Voxels {
                voxel: self.voxel,
                cells,
            });
        }
        reading
    }

    /// The `contact` model: whether moving from `qa` to `qb` would bring
    /// the arm within the safety margin of a hidden obstacle.
    pub fn would_touch(&mut self, geometry: &ArmGeometry, qa: Joints, qb: Joints) -> bool {
        if self.obstacles.is_empty() {
            return false;
        }
        let piece = geometry.sweep_bound(qa, qb).max(1e-6);
        let mut sweep = Sweep {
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

/// Points on the surface of a box, at most `spacing` apart.
fn surface_samples(solid: &Solid, spacing: f64) -> Vec<Vector> {
    let h = solid.cuboid.half_extents;
    let n = |len: f32| ((2.0 * len as f64 / spacing).ceil() as usize).max(1);
    let steps = [n(h.x), n(h.y), n(h.z)];
    let coord = |axis: usize, k: usize| -h[axis] + 2.0 * h[axis] * k as f32 / steps[axis] as f32;
    let mut out = Vec::new();
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [-1.0f32, 1.0] {
            for i in 0..=steps[u] {
                for j in 0..=steps[v] {
                    let mut local = Vector::ZERO;
                    local[axis] = side * h[axis];
                    local[u] = coord(u, i);
                    local[v] = coord(v, j);
                    out.push(solid.pose.transform_point(local));
                }
            }
        }
    }
    out
}
