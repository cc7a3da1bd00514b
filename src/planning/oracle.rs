//! The collision oracle: is a lattice state, or the motion along an edge,
//! clear of everything the planner knows?
//!
//! A state's *clearance* is the distance from the arm's solid parts (and
//! the carried body) to the table and the known obstacles. A state is free
//! when its clearance is at least the safety margin; an edge is free when
//! [`Sweep`] proves the whole motion along it keeps the margin.
//!
//! Clearances are computed lazily and cached per state, for the empty arm
//! and the loaded arm separately.

use super::arm_shape::{ArmGeometry, Load, Part};
use super::known_world::{Discovery, KnownWorld};
use super::lattice::{Lattice, StateId};
use super::solids::{TableRule, aabb_gap};
use super::sweep::{MAX_SPLITS, Sweep};
use crate::kinematics::Joints;

/// Per-load cache of state clearances.
#[derive(Debug, Clone)]
struct Cache {
    geometry: ArmGeometry,
    /// Clearances are capped here: at or above it every edge of a state is
    /// free, so nothing farther needs to be known.
    cap: f32,
    /// Clearance per state; NaN where not yet computed.
    clearance: Vec<f32>,
    /// States removed by a contact sensor.
    blocked: Vec<bool>,
    /// States whose clearance has been computed, in order.
    touched: Vec<StateId>,
}

impl Cache {
    fn new(geometry: ArmGeometry, lattice: &Lattice, margin: f32) -> Self {
        let cap = max_edge_sweep(&geometry, lattice) as f32 + margin;
        let n = lattice.len();
        Self {
            geometry,
            cap,
            clearance: vec![f32::NAN; n],
            blocked: vec![false; n],
            touched: Vec::new(),
        }
    }
}

/// Counters of the oracle's work, for the statistics of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OracleStats {
    /// State clearances computed (cache misses).
    pub state_queries: u64,
    /// Clearances computed at mid-edge configurations.
    pub split_queries: u64,
}

/// The lattice, the known world and the cached answers about both.
#[derive(Debug, Clone)]
pub struct CollisionOracle {
    lattice: Lattice,
    world: KnownWorld,
    margin: f32,
    caches: Vec<Cache>,
    active: usize,
    parts: Vec<Part>,
    stats: OracleStats,
}

impl CollisionOracle {
    /// An oracle for `lattice` in `world`, keeping `margin` metres between
    /// the arm and everything it knows of.
    pub fn new(lattice: Lattice, geometry: ArmGeometry, world: KnownWorld, margin: f64) -> Self {
        let margin = margin as f32;
        let cache = Cache::new(geometry, &lattice, margin);
        Self {
            lattice,
            world,
            margin,
            caches: vec![cache],
            active: 0,
            parts: Vec::new(),
            stats: OracleStats::default(),
        }
    }

    /// The lattice.
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    /// What the planner knows.
    pub fn world(&self) -> &KnownWorld {
        &self.world
    }

    /// The arm geometry in use (with or without the load).
    pub fn geometry(&self) -> &ArmGeometry {
        &self.caches[self.active].geometry
    }

    /// The safety margin.
    pub fn margin(&self) -> f64 {
        self.margin as f64
    }

    /// The work done so far.
    pub fn stats(&self) -> OracleStats {
        self.stats
    }

    /// The sensor range that keeps the arm off unseen obstacles: a lattice
    /// move sweeps no point of the arm (carrying `load`) farther than the
    /// largest edge sweep, so seeing that far plus the margin before each
    /// move means nothing unseen can come within the margin during it.
    pub fn safe_sensor_range(&self, load: Option<Load>) -> f64 {
        let geometry = self.caches[0].geometry.with_load(load);
        max_edge_sweep(&geometry, &self.lattice) + self.margin as f64
    }

    /// Switches to the arm carrying `load` (or empty-handed with `None`).
    /// Each load keeps its own cache, so switching back costs nothing.
    pub fn set_load(&mut self, load: Option<Load>) {
        let geometry = self.caches[0].geometry.with_load(load);
        if let Some(i) = self.caches.iter().position(|c| c.geometry == geometry) {
            self.active = i;
        } else {
            let cache = Cache::new(geometry, &self.lattice, self.margin);
            self.caches.push(cache);
            self.active = self.caches.len() - 1;
        }
    }

    /// Clearance of configuration `q` (not cached), capped.
    pub fn clearance_at(&mut self, q: Joints) -> f32 {
        self.sweep(TableRule::Include).clearance(q)
    }

    /// Clearance of lattice state `s`, cached.
    pub fn clearance(&mut self, s: StateId) -> f32 {
        let c = self.caches[self.active].clearance[s as usize];
        if !c.is_nan() {
            return c;
        }
        self.stats.state_queries += 1;
        let c = self.clearance_at(self.lattice.joints(s));
        let cache = &mut self.caches[self.active];
        cache.clearance[s as usize] = c;
        cache.touched.push(s);
        c
    }

    /// Whether state `s` is clear of everything known.
    pub fn state_free(&mut self, s: StateId) -> bool {
        !self.caches[self.active].blocked[s as usize] && self.clearance(s) >= self.margin
    }

    /// Whether the motion between neighbouring states `a` and `b` is clear.
    pub fn edge_free(&mut self, a: StateId, b: StateId) -> bool {
        if !self.state_free(a) || !self.state_free(b) {
            return false;
        }
        let (ca, cb) = (self.clearance(a), self.clearance(b));
        let (qa, qb) = (self.lattice.joints(a), self.lattice.joints(b));
        self.segment_free(qa, qb, ca, cb, MAX_SPLITS)
    }

    /// The cost of moving from `a` to neighbour `b`: infinite if blocked.
    pub fn edge_cost(&mut self, a: StateId, b: StateId) -> f64 {
        if self.edge_free(a, b) {
            self.lattice.edge_cost(a, b)
        } else {
            f64::INFINITY
        }
    }

    /// Whether the linear joint motion from `qa` to `qb` (any length) is
    /// clear; used for the moves off the lattice (approach, descent, with
    /// the table ignored where the body is set down on it).
    pub fn motion_free(&mut self, qa: Joints, qb: Joints, table: TableRule) -> bool {
        let piece = max_edge_sweep(self.geometry(), &self.lattice);
        let mut sweep = self.sweep(table);
        let free = sweep.motion(qa, qb, piece);
        let splits = sweep.splits;
        self.stats.split_queries += splits;
        free
    }

    fn sweep(&mut self, table: TableRule) -> Sweep<'_> {
        let cache = &self.caches[self.active];
        Sweep {
            geometry: &cache.geometry,
            solids: self.world.solid_set(),
            table,
            margin: self.margin,
            cap: cache.cap,
            parts: &mut self.parts,
            splits: 0,
        }
    }

    fn segment_free(&mut self, qa: Joints, qb: Joints, ca: f32, cb: f32, splits: u32) -> bool {
        let mut sweep = self.sweep(TableRule::Include);
        let free = sweep.segment(qa, qb, ca, cb, splits);
        let splits = sweep.splits;
        self.stats.split_queries += splits;
        free
    }

    /// Adds what a sensor found to the known world. Returns the states,
    /// among those whose clearance the active cache has computed, whose
    /// status or whose edges' status may have changed: every state whose
    /// parts come within the cap of the new solids (an edge that became
    /// blocked passes within the margin of a new solid, so at least one of
    /// its ends is within the cap).
    pub fn discover(&mut self, discovery: &Discovery) -> Vec<StateId> {
        let new = self.world.add(discovery);
        if new.is_empty() {
            return Vec::new();
        }
        let Some(region) = self.world.solid_set().aabb_of(new.clone()) else {
            return Vec::new();
        };
        let mut changed = Vec::new();
        for ci in 0..self.caches.len() {
            let touched = std::mem::take(&mut self.caches[ci].touched);
            let cap = self.caches[ci].cap;
            for &s in &touched {
                let q = self.lattice.joints(s);
                self.caches[ci].geometry.parts(q, &mut self.parts);
                let near = self
                    .parts
                    .iter()
                    .any(|p| aabb_gap(&p.aabb(), &region) < cap);
                if !near {
                    continue;
                }
                let d = self
                    .world
                    .solid_set()
                    .clearance_to(&self.parts, new.clone(), cap);
                if d < cap {
                    let c = &mut self.caches[ci].clearance[s as usize];
                    *c = c.min(d);
                    if ci == self.active {
                        changed.push(s);
                    }
                }
            }
            self.caches[ci].touched = touched;
        }
        changed
    }

    /// Removes state `s` from the active load's free space (the contact
    /// sensor's report). Returns it if the search may have used it.
    pub fn block(&mut self, s: StateId) -> Vec<StateId> {
        let cache = &mut self.caches[self.active];
        if std::mem::replace(&mut cache.blocked[s as usize], true) {
            return Vec::new();
        }
        vec![s]
    }

    /// Number of states whose clearance the active cache holds.
    pub fn touched(&self) -> usize {
        self.caches[self.active].touched.len()
    }
}

/// The largest sweep bound of any lattice edge (the diagonal one; the bound
/// depends on an edge's joint deltas only, not on where it is).
fn max_edge_sweep(geometry: &ArmGeometry, lattice: &Lattice) -> f64 {
    let s = lattice.step();
    geometry.sweep_bound(Joints::new(0.0, 0.0, 0.0), Joints::new(s[0], s[1], s[2]))
}
