//! The collision oracle: is a lattice state, or the motion along an edge,
//! clear of everything the planner knows?
//!
//! A state's *clearance* is the distance from the arm's solid parts (and
//! the carried body) to the table and the known obstacles. A state is free
//! when its clearance is at least the safety margin; an edge is free when
//! [`MotionCheck`] proves the whole motion along it keeps the margin.
//!
//! Clearances are computed lazily and cached per state, for the empty arm
//! and the loaded arm separately.

use super::arm_shape::{ArmGeometry, Load, Part};
use super::dense::{Lazy32, Zeroed};
use super::known_world::{Discovery, KnownWorld, WorldChange};
use super::lattice::{Lattice, Origin, StateId};
use super::motion_check::{MAX_SPLITS, MotionCheck};
use super::solids::{SolidSet, TableRule, aabb_gap};
use crate::kinematics::Joints;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

/// Per-load cache of state clearances.
#[derive(Debug, Clone)]
struct Cache {
    geometry: ArmGeometry,
    /// Clearances are capped here: at or above it every edge of a state is
    /// free, so nothing farther needs to be known.
    cap: f32,
    /// Clearance per state; NaN where not yet computed.
    clearance: Lazy32,
    /// States removed by a contact sensor (0 or 1).
    blocked: Zeroed<u8>,
    /// States whose clearance has been computed, in order, with the
    /// bounding boxes of the arm's parts there (to find them near a
    /// discovery without recomputing the arm).
    touched: Vec<(StateId, PartBoxes)>,
    /// Per state, bit `d` set: the edge in direction `d` has been decided.
    edge_known: Zeroed<u32>,
    /// Per state, bit `d` set: that edge is free.
    edge_free: Zeroed<u32>,
}

impl Cache {
    fn new(geometry: ArmGeometry, lattice: &Lattice, margin: f32) -> Self {
        let cap = max_edge_sweep(&geometry, lattice) as f32 + margin;
        let n = lattice.len();
        Self {
            geometry,
            cap,
            clearance: Lazy32::new(n),
            blocked: Zeroed::new(n),
            touched: Vec::new(),
            edge_known: Zeroed::new(n),
            edge_free: Zeroed::new(n),
        }
    }
}

/// An edge whose cost a discovery changed: it was free and is now blocked
/// (`new_cost` infinite), or it was blocked and the occupancy map freed
/// what blocked it (`old_cost` infinite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeChange {
    /// One end.
    pub a: StateId,
    /// The other end.
    pub b: StateId,
    /// Its cost before.
    pub old_cost: f64,
    /// Its cost now.
    pub new_cost: f64,
}

impl EdgeChange {
    /// Whether the edge got cheaper (it was freed).
    pub fn is_decrease(&self) -> bool {
        self.new_cost < self.old_cost
    }
}

/// What keeps a lattice state out of the free space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Blocker {
    /// The contact sensor reported the state.
    Contact,
    /// The arm or the body there comes within the margin of a known
    /// obstacle (the sensor's voxels, which cover the surface they saw).
    Obstacle,
    /// The arm or the body there comes within the margin of the table.
    Table,
}

impl std::fmt::Display for Blocker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Blocker::Contact => "the contact sensor reported it",
            Blocker::Obstacle => "within the margin of a known obstacle",
            Blocker::Table => "within the margin of the table",
        })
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
    /// The state whose edges were asked for last.
    origin: Origin,
}

impl CollisionOracle {
    /// An oracle for `lattice` in `world`, keeping `margin` metres between
    /// the arm and everything it knows of.
    #[must_use]
    pub fn new(lattice: Lattice, geometry: ArmGeometry, world: KnownWorld, margin: f64) -> Self {
        let margin = margin as f32;
        let cache = Cache::new(geometry, &lattice, margin);
        let origin = lattice.origin(0);
        Self {
            lattice,
            world,
            margin,
            caches: vec![cache],
            active: 0,
            parts: Vec::new(),
            stats: OracleStats::default(),
            origin,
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

    /// The arm's geometry without a load.
    pub fn empty_geometry(&self) -> ArmGeometry {
        self.caches[0].geometry.with_load(None)
    }

    /// The safety margin.
    pub fn margin(&self) -> f64 {
        self.margin as f64
    }

    /// The work done so far.
    pub fn stats(&self) -> OracleStats {
        self.stats
    }

    /// Runs `check` on this oracle without counting its queries in
    /// [`CollisionOracle::stats`], which count the planner's work: for the
    /// questions the executor asks of it between plans.
    pub fn uncounted<T>(&mut self, check: impl FnOnce(&mut Self) -> T) -> T {
        let stats = self.stats;
        let out = check(self);
        self.stats = stats;
        out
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
        let c = self.caches[self.active].clearance.get(s as usize);
        if !c.is_nan() {
            return c;
        }
        self.stats.state_queries += 1;
        let c = self.clearance_at(self.lattice.joints(s));
        let boxes = part_boxes(&self.parts);
        let cache = &mut self.caches[self.active];
        cache.clearance.set(s as usize, c);
        cache.touched.push((s, boxes));
        c
    }

    /// What keeps state `s` out of the free space, if anything: the first
    /// of a contact report, a known obstacle, the table.
    pub fn blocker(&mut self, s: StateId) -> Option<Blocker> {
        if self.caches[self.active].blocked[s as usize] != 0 {
            return Some(Blocker::Contact);
        }
        if self.clearance(s) >= self.margin {
            return None;
        }
        let q = self.lattice.joints(s);
        let obstacles = self.sweep(TableRule::Ignore).clearance(q);
        Some(if obstacles < self.margin {
            Blocker::Obstacle
        } else {
            Blocker::Table
        })
    }

    /// Whether state `s` is clear of everything known.
    pub fn state_free(&mut self, s: StateId) -> bool {
        self.caches[self.active].blocked[s as usize] == 0 && self.clearance(s) >= self.margin
    }

    /// Whether state `s` is free, as [`CollisionOracle::state_free`], but
    /// an answer it has to work out is not kept: for questions asked
    /// outside a search, which leave the search's work as it would be.
    pub fn state_free_unkept(&mut self, s: StateId) -> bool {
        let cache = &self.caches[self.active];
        if cache.blocked[s as usize] != 0 {
            return false;
        }
        let c = cache.clearance.get(s as usize);
        let c = if c.is_nan() {
            self.clearance_at(self.lattice.joints(s))
        } else {
            c
        };
        c >= self.margin
    }

    /// Whether the edge from `a` in direction `dir` (see
    /// [`Lattice::direction`]) is already known to be blocked, without
    /// deciding it: a lazy search skips what is known closed at no cost.
    pub fn edge_known_blocked(&self, a: StateId, dir: usize) -> bool {
        let d = dir;
        let cache = &self.caches[self.active];
        let bit = 1 << d;
        cache.edge_known[a as usize] & bit != 0 && cache.edge_free[a as usize] & bit == 0
    }

    /// Whether the motion between neighbouring states `a` and `b` is clear.
    /// Decisions are cached per edge until a discovery comes near it.
    pub fn edge_free(&mut self, a: StateId, b: StateId) -> bool {
        let d = self.lattice.direction(a, b);
        self.edge_free_dir(a, b, d)
    }

    fn edge_free_dir(&mut self, a: StateId, b: StateId, d: usize) -> bool {
        let cache = &self.caches[self.active];
        if cache.edge_known[a as usize] & (1 << d) != 0 {
            return cache.edge_free[a as usize] & (1 << d) != 0;
        }
        let free = self.decide_edge(a, b);
        let cache = &mut self.caches[self.active];
        let back = 25 - d;
        cache.edge_known[a as usize] |= 1 << d;
        cache.edge_known[b as usize] |= 1 << back;
        if free {
            cache.edge_free[a as usize] |= 1 << d;
            cache.edge_free[b as usize] |= 1 << back;
        } else {
            cache.edge_free[a as usize] &= !(1 << d);
            cache.edge_free[b as usize] &= !(1 << back);
        }
        free
    }

    fn decide_edge(&mut self, a: StateId, b: StateId) -> bool {
        if !self.state_free(a) || !self.state_free(b) {
            return false;
        }
        let (ca, cb) = (self.clearance(a), self.clearance(b));
        let (qa, qb) = (self.lattice.joints(a), self.lattice.joints(b));
        self.segment_free(qa, qb, ca, cb, MAX_SPLITS)
    }

    /// The cost of moving from `a` to neighbour `b`: infinite if blocked.
    pub fn edge_cost(&mut self, a: StateId, b: StateId) -> f64 {
        if self.origin.id != a {
            self.origin = self.lattice.origin(a);
        }
        let (d, cost) = self.lattice.edge_from(&self.origin, b);
        if self.edge_free_dir(a, b, d) {
            cost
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

    /// Clearance of `q` from the known obstacles alone (the table
    /// ignored), capped, not cached.
    pub fn obstacle_clearance_at(&mut self, q: Joints) -> f32 {
        self.sweep(TableRule::Ignore).clearance(q)
    }

    /// Whether the linear joint motion `qa -> qb` keeps `margin` (not the
    /// planner's) from what is known: a move away from what came nearer.
    pub fn motion_keeps(&mut self, qa: Joints, qb: Joints, table: TableRule, margin: f32) -> bool {
        let piece = max_edge_sweep(self.geometry(), &self.lattice);
        let mut sweep = self.sweep(table);
        sweep.margin = margin;
        let free = sweep.motion(qa, qb, piece);
        let splits = sweep.splits;
        self.stats.split_queries += splits;
        free
    }

    fn sweep(&mut self, table: TableRule) -> MotionCheck<'_> {
        let cache = &self.caches[self.active];
        MotionCheck {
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

    /// Adds what a sensor found to the known world (and takes out what its
    /// map freed) and returns the edges, among those a search has asked
    /// about (for the active load), whose cost it changed: blocked ones
    /// first, then freed ones.
    ///
    /// An edge can only become blocked if some configuration along it comes
    /// within the margin of a new solid; that configuration is within half
    /// the edge's sweep of one end, so only states within
    /// `margin + max sweep / 2` of the new solids need their edges redone.
    /// The same holds of a blocked edge that a removed solid may have been
    /// blocking.
    pub fn discover(&mut self, discovery: &Discovery) -> Vec<EdgeChange> {
        self.take_in(discovery).1
    }

    /// As [`CollisionOracle::discover`], also saying which known solids
    /// the discovery added and removed.
    pub fn take_in(&mut self, discovery: &Discovery) -> (WorldChange, Vec<EdgeChange>) {
        let change = self.world.add(discovery);
        let mut changes = self.take_in_added(change.added.clone());
        if !change.removed.is_empty() {
            self.take_out_removed(&change.removed, &mut changes);
        }
        (change, changes)
    }

    fn take_in_added(&mut self, new: std::ops::Range<usize>) -> Vec<EdgeChange> {
        let regions = regions(self.world.solids()[new.clone()].iter().map(|s| s.aabb));
        if regions.is_empty() {
            return Vec::new();
        }
        let mut changes = Vec::new();
        // A free edge was proven clear of the old solids; that proof
        // stands (what was removed only made more room), so it only needs
        // checking against the new ones.
        let fresh = SolidSet::of(&self.world.solids()[new.clone()]);
        let active = self.active;
        for ci in 0..self.caches.len() {
            let mut memo = HashMap::default();
            let mut redone = HashSet::default();
            let reach = self.reach(ci);
            // Every cached clearance the new solids undercut must drop (a
            // stale one would overstate the room); only the nearer states'
            // edges need deciding again.
            let cache = &self.caches[ci];
            let near: Vec<StateId> = cache
                .touched
                .iter()
                .filter(|(s, boxes)| gap_to(boxes, &regions) < cache.clearance.get(*s as usize))
                .map(|&(s, _)| s)
                .collect();
            self.active = ci;
            for s in near {
                let old = self.caches[ci].clearance.get(s as usize);
                let q = self.lattice.joints(s);
                self.caches[ci].geometry.parts(q, &mut self.parts);
                let d = fresh.clearance(&self.parts, old, TableRule::Ignore);
                if d >= old {
                    continue;
                }
                self.caches[ci].clearance.set(s as usize, d);
                memo.insert(s, d);
                if d < reach {
                    let out = if ci == active {
                        Some(&mut changes)
                    } else {
                        None
                    };
                    self.redo_edges(s, Some(&fresh), &mut memo, &redone, out);
                    redone.insert(s);
                }
            }
        }
        self.active = active;
        changes
    }

    /// How near a solid must come to a state for the state's edges to be
    /// affected by it: the margin and half the largest edge sweep.
    fn reach(&self, ci: usize) -> f32 {
        self.margin + 0.5 * (self.caches[ci].cap - self.margin)
    }

    /// After the `removed` solids left the known world: raises the cached
    /// clearances they were holding down, and decides again the blocked
    /// edges near them, reporting (for the active load) those now free.
    fn take_out_removed(&mut self, removed: &[usize], changes: &mut Vec<EdgeChange>) {
        let solids = self.world.solids();
        let regions = regions(removed.iter().map(|&i| solids[i].aabb));
        let gone: Vec<_> = removed.iter().map(|&i| solids[i].clone()).collect();
        let gone = SolidSet::of(&gone);
        let active = self.active;
        for ci in 0..self.caches.len() {
            let reach = self.reach(ci);
            // A removed solid may have set a state's clearance only if it
            // came no farther than that clearance, and may have blocked its
            // edges only if it came within the reach.
            let cache = &self.caches[ci];
            let candidates: Vec<(StateId, f32)> = cache
                .touched
                .iter()
                .filter_map(|(s, boxes)| {
                    let limit = cache.clearance.get(*s as usize).max(reach);
                    (gap_to(boxes, &regions) <= limit + REMOVED_TIE).then_some((*s, limit))
                })
                .collect();
            self.active = ci;
            let mut near: Vec<StateId> = Vec::new();
            for (s, limit) in candidates {
                let q = self.lattice.joints(s);
                self.caches[ci].geometry.parts(q, &mut self.parts);
                let d = gone.clearance(&self.parts, limit + 2.0 * REMOVED_TIE, TableRule::Ignore);
                let old = self.caches[ci].clearance.get(s as usize);
                if d <= old + REMOVED_TIE {
                    // Every clearance first: an edge's decision reads both
                    // ends'.
                    let c = self.clearance_at(q);
                    self.caches[ci].clearance.set(s as usize, c);
                    self.stats.state_queries += 1;
                }
                if d < reach + REMOVED_TIE {
                    near.push(s);
                }
            }
            let mut done = HashSet::default();
            let mut memo = HashMap::default();
            for &s in &near {
                // A blocked state's edges all stay blocked.
                if !self.state_free(s) {
                    done.insert(s);
                    continue;
                }
                let cache = &self.caches[ci];
                let was_blocked = cache.edge_known[s as usize] & !cache.edge_free[s as usize];
                for d in 0..26 {
                    if was_blocked & (1 << d) == 0 {
                        continue;
                    }
                    let Some(n) = self.lattice.neighbor_in(s, d) else {
                        continue;
                    };
                    if done.contains(&n) {
                        continue;
                    }
                    // Clear of what was removed: what blocked it is still
                    // there (a cheap test against a few solids first).
                    if !self.state_free(n)
                        || self.edge_clear_of(s, n, &gone, &mut memo)
                        || !self.decide_edge(s, n)
                    {
                        continue;
                    }
                    let cache = &mut self.caches[ci];
                    cache.edge_free[s as usize] |= 1 << d;
                    cache.edge_free[n as usize] |= 1 << (25 - d);
                    if ci == active {
                        let cost = self.lattice.edge_cost(s, n);
                        changes.push(EdgeChange {
                            a: s,
                            b: n,
                            old_cost: f64::INFINITY,
                            new_cost: cost,
                        });
                    }
                }
                done.insert(s);
            }
        }
        self.active = active;
    }

    /// Re-decides the free edges of `s` (costs only rise: a blocked edge
    /// stays blocked), against `fresh` solids only when given, reporting
    /// those that are now blocked. Edges to the states in `done` were
    /// re-decided from their other end already.
    fn redo_edges(
        &mut self,
        s: StateId,
        fresh: Option<&SolidSet>,
        memo: &mut HashMap<StateId, f32>,
        done: &HashSet<StateId>,
        mut changes: Option<&mut Vec<EdgeChange>>,
    ) {
        let cache = &self.caches[self.active];
        let was_free = cache.edge_known[s as usize] & cache.edge_free[s as usize];
        if was_free == 0 {
            return;
        }
        for d in 0..26 {
            if was_free & (1 << d) == 0 {
                continue;
            }
            let Some(n) = self.lattice.neighbor_in(s, d) else {
                continue;
            };
            if done.contains(&n) {
                continue;
            }
            let free = match fresh {
                Some(set) => self.edge_clear_of(s, n, set, memo),
                None => self.decide_edge(s, n),
            };
            if free {
                continue;
            }
            let cache = &mut self.caches[self.active];
            cache.edge_free[s as usize] &= !(1 << d);
            cache.edge_free[n as usize] &= !(1 << (25 - d));
            if let Some(out) = changes.as_deref_mut() {
                out.push(EdgeChange {
                    a: s,
                    b: n,
                    old_cost: self.lattice.edge_cost(s, n),
                    new_cost: f64::INFINITY,
                });
            }
        }
    }

    /// Whether the edge `a -> b` keeps the margin from the solids of `set`;
    /// `memo` keeps the states' clearances to `set` for the other edges.
    fn edge_clear_of(
        &mut self,
        a: StateId,
        b: StateId,
        set: &SolidSet,
        memo: &mut HashMap<StateId, f32>,
    ) -> bool {
        let cache = &self.caches[self.active];
        if cache.blocked[a as usize] != 0 || cache.blocked[b as usize] != 0 {
            return false;
        }
        let mut sweep = MotionCheck {
            geometry: &cache.geometry,
            solids: set,
            table: TableRule::Ignore,
            margin: self.margin,
            cap: cache.cap,
            parts: &mut self.parts,
            splits: 0,
        };
        let (qa, qb) = (self.lattice.joints(a), self.lattice.joints(b));
        let ca = *memo.entry(a).or_insert_with(|| sweep.clearance(qa));
        let cb = *memo.entry(b).or_insert_with(|| sweep.clearance(qb));
        let free =
            ca >= self.margin && cb >= self.margin && sweep.segment(qa, qb, ca, cb, MAX_SPLITS);
        self.stats.split_queries += sweep.splits;
        free
    }

    /// Removes state `s` from the active load's free space (the contact
    /// sensor's report); returns the edges a search used that it blocked.
    pub fn block(&mut self, s: StateId) -> Vec<EdgeChange> {
        let cache = &mut self.caches[self.active];
        if std::mem::replace(&mut cache.blocked[s as usize], 1) != 0 {
            return Vec::new();
        }
        let mut changes = Vec::new();
        let none = HashSet::default();
        self.redo_edges(s, None, &mut HashMap::default(), &none, Some(&mut changes));
        changes
    }
}

/// Bounding boxes of an arm's parts (column, links, tool, body); unused
/// slots hold an empty box that is far from everything.
type PartBoxes = [Aabb; 5];

fn part_boxes(parts: &[Part]) -> PartBoxes {
    let mut out = [far_box(); 5];
    for (slot, part) in out.iter_mut().zip(parts) {
        *slot = part.aabb();
    }
    out
}

/// How near, in metres, a removed solid must come to a state's cached
/// clearance to have set it: the clearance was computed against the whole
/// set and the test is against the removed solids alone (or their boxes),
/// so the two roundings differ; far below any clearance that matters.
const REMOVED_TIE: f32 = 1e-4;

/// Edge of the cells that [`regions`] groups solids by, metres: about a
/// link's sweep, so that one discovery's scattered voxels make a few tight
/// boxes instead of one that spans them all.
const REGION_CELL: f32 = 0.1;

/// The boxes around `aabbs`, grouped by the cell of [`REGION_CELL`] their
/// centres fall in: a state far from every group is far from every box.
fn regions(aabbs: impl Iterator<Item = Aabb>) -> Vec<Aabb> {
    let mut groups: std::collections::BTreeMap<[i32; 3], Aabb> = Default::default();
    for b in aabbs {
        let c = b.center();
        let key = [c.x, c.y, c.z].map(|v| (v / REGION_CELL).floor() as i32);
        groups.entry(key).and_modify(|g| g.merge(&b)).or_insert(b);
    }
    groups.into_values().collect()
}

/// The smallest gap between any of `boxes` and any of `regions`.
fn gap_to(boxes: &PartBoxes, regions: &[Aabb]) -> f32 {
    let mut best = f32::INFINITY;
    for b in boxes {
        for r in regions {
            best = best.min(aabb_gap(b, r));
        }
    }
    best
}

/// A box no gap test will find near anything.
fn far_box() -> Aabb {
    let far = parry3d::math::Vector::splat(1e9);
    Aabb::new(far, far)
}

/// The largest sweep bound of any lattice edge (the diagonal one; the bound
/// depends on an edge's joint deltas only, not on where it is).
fn max_edge_sweep(geometry: &ArmGeometry, lattice: &Lattice) -> f64 {
    let s = lattice.step();
    geometry.sweep_bound(Joints::new(0.0, 0.0, 0.0), Joints::new(s[0], s[1], s[2]))
}
