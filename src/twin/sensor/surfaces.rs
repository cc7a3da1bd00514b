//! The proximity model's reading: samples within range into the occupancy
//! map, with an imperfect sensor's draws and discards.

use super::{Discard, Hit, MAX_RAYS, Reading, Sensor, cell_of, ray};
use crate::convert::to_point;
use crate::planning::{Discovery, SurfacePoint};
use crate::twin::sensor_noise::DEAD_ZONE_PAD;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::Vector;
use rustc_hash::FxHashSet as HashSet;

impl Sensor {
    /// The proximity model. A sample within range hits the voxel its
    /// displaced position falls in, unless the draw drops it; then the
    /// reading's phantoms, each a point uniform in the space above the
    /// table within range of the arm. The hits go into the occupancy map,
    /// and the reading reports what that changed. Every draw is keyed by
    /// this reading's index in the run and the sample's (or phantom's) own
    /// indices, so the order of the loops does not matter. A perfect
    /// sensor's draws are the identity (no displacement, no drop, no
    /// phantom), which leaves exactly the surface within range.
    pub(super) fn sense_surfaces(&mut self) -> Reading {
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
}
