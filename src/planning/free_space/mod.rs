//! The free-space cost-to-go: the exact cost from a lattice state to a
//! goal with nothing but the table and the joint limits in the way.
//!
//! Obstacles only take edges away, so this cost is a lower bound on the
//! cost in any world the sensor may reveal: admissible, and consistent on
//! every edge that is free. In free space it is exact, and a search guided
//! by it expands little more than its path. It depends on the scene's arm,
//! lattice, table and margin and on the goal, not on the layout: one
//! [`CostToGo`] serves every run of a sweep that has them in common
//! ([`FreeSpaceTables`] holds them).
//!
//! It is computed lazily, by an A* from the goal states towards one
//! *focus* state (the motion's first start), resumed whenever a state not
//! yet decided is asked about (Reverse Resumable A*, Silver 2005). The
//! search closes states in order of `f = g + b` (`b`: the lattice's bound
//! to the focus), and is taken no further than `f <= F`, where `F` is
//! [`SPREAD`] times the focus's own cost `C`. So every state is answered by
//! a fixed rule: its exact cost where `f <= F` (the states around every
//! near-optimal way from the focus, where searches spend their time), and
//! `F - b` beyond, a lower bound there (the search reached `f > F` before
//! it, or could not have) that keeps the whole consistent. Asking never
//! changes an answer, only how much of the search has been done: a table
//! shared by runs on several threads gives each run the same answers.

mod disk;

use super::Goal;
use super::arm_shape::ArmGeometry;
use super::dense::{Costs, StateSet};
use super::known_world::KnownWorld;
use super::lattice::{Lattice, Probe, StateId};
use super::oracle::CollisionOracle;
use super::queue::Heap;
use crate::scene;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

/// How far beyond the focus's own cost the table is exact: `F = SPREAD *
/// C`. Past `F` a state is answered with a bound, which is what a search
/// from the focus needs of it (its `g + h` exceeds `C` there anyway).
/// Measured over 200 one-box layouts of the seed scene (`mpaa`'s
/// expansions, tables included, of `astar`'s): 1.1 gives 0.25x, 1.25
/// 0.20x, 1.5 0.19x; 2 saves nothing more and searches 36 % more states
/// for the tables.
pub const SPREAD: f64 = 1.5;

/// The free-space cost from any state to a goal (exact near the way from
/// the focus, a consistent bound beyond), computed as far as asked for.
#[derive(Debug)]
pub struct CostToGo {
    lattice: Lattice,
    /// The goal states (and their bound, [`Goal::heuristic`]).
    goal: Goal,
    focus: StateId,
    focus_probe: Probe,
    /// `F`: how far the search goes; NaN until the focus is closed.
    limit: f64,
    /// The table alone, for the arm the table was made for.
    oracle: CollisionOracle,
    /// Cost to the goal, exact where `closed`, an upper bound where queued.
    g: Costs,
    closed: StateSet,
    open: Heap,
    started: bool,
    neighbors: Vec<StateId>,
    stats: TableStats,
}

/// What building a table has cost so far.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TableStats {
    /// States expanded by the backward search (each once: its cost is
    /// then exact).
    pub expansions: u64,
    /// Wall time spent in the backward search, seconds.
    pub time_s: f64,
    /// An estimate of the memory it holds, bytes: what its arrays hold
    /// for the states it reached (they are mapped lazily, so the rest
    /// costs nothing) and its queue.
    pub bytes: u64,
}

impl CostToGo {
    /// The cost-to-go towards the states of `goal` for the arm `geometry`
    /// keeping `margin` from `table`, searched towards `focus`.
    #[must_use]
    pub fn new(
        lattice: &Lattice,
        geometry: ArmGeometry,
        table: &scene::Table,
        margin: f64,
        goal: &[StateId],
        focus: StateId,
    ) -> Self {
        let n = lattice.len();
        Self {
            lattice: lattice.clone(),
            goal: Goal::new(lattice, goal),
            focus,
            focus_probe: lattice.probe(focus),
            limit: f64::NAN,
            oracle: CollisionOracle::new(lattice.clone(), geometry, KnownWorld::new(table), margin),
            g: Costs::new(n),
            closed: StateSet::new(n),
            open: Heap::default(),
            started: false,
            neighbors: Vec::with_capacity(26),
            stats: TableStats::default(),
        }
    }

    /// The free-space cost from `s` to the goal where the table is exact,
    /// a lower bound on it elsewhere; infinite where nothing connects `s`
    /// to the goal.
    pub fn cost(&mut self, s: StateId) -> f64 {
        if self.closed.contains(s) {
            return self.g.get(s as usize);
        }
        let t = Instant::now();
        let cost = self.decide(s);
        self.stats.time_s += t.elapsed().as_secs_f64();
        cost
    }

    /// What the table has cost so far.
    pub fn stats(&self) -> TableStats {
        let mut stats = self.stats;
        let queued = self.open.len() as u64;
        // Per state reached: its cost (8), and in the oracle its clearance
        // (4), blocked flag (1) and edge bits (8); 16 per queue entry.
        stats.bytes = (self.closed.len() as u64 + queued) * 21 + queued * 16;
        stats
    }

    /// Searches everything the table is exact for, so that no question
    /// needs a search any more (before it is written to disk).
    pub fn complete(&mut self) {
        let t = Instant::now();
        self.find_limit();
        let limit = self.limit;
        self.search(|t| t.open.peek_key() > limit);
        self.stats.time_s += t.elapsed().as_secs_f64();
    }

    /// The limit and every state closed with its cost, by state.
    fn exact_states(&self) -> (f64, Vec<(StateId, f64)>) {
        let mut states: Vec<(StateId, f64)> = self
            .closed
            .members()
            .iter()
            .map(|&s| (s, self.g.get(s as usize)))
            .collect();
        states.sort_unstable_by_key(|&(s, _)| s);
        (self.limit, states)
    }

    /// Takes the limit and closed states of a whole table written earlier
    /// into this new one; false (and nothing taken) if they cannot be one.
    fn restore(&mut self, limit: f64, states: &[(StateId, f64)]) -> bool {
        let n = self.lattice.len();
        let valid = |&(s, g): &(StateId, f64)| (s as usize) < n && g >= 0.0;
        if self.started || limit.is_nan() || !states.iter().all(valid) {
            return false;
        }
        for &(s, g) in states {
            self.g.set(s as usize, g);
            self.closed.insert(s);
        }
        self.started = true;
        self.limit = limit;
        true
    }

    /// Searches until the focus is closed, and sets the limit from its cost.
    fn find_limit(&mut self) {
        if !self.limit.is_nan() {
            return;
        }
        let focus = self.focus;
        self.search(|t| t.closed.contains(focus));
        self.limit = if self.closed.contains(focus) {
            SPREAD * self.g.get(focus as usize)
        } else {
            // The goal's whole component is closed, and the focus is not
            // in it: every cost not closed is infinite.
            f64::INFINITY
        };
    }

    fn decide(&mut self, s: StateId) -> f64 {
        if self.limit.is_nan() {
            self.find_limit();
            if self.closed.contains(s) {
                return self.g.get(s as usize);
            }
        }
        if self.limit.is_infinite() {
            return f64::INFINITY;
        }
        let b = self
            .lattice
            .bound(&self.lattice.probe(s), &self.focus_probe);
        let beyond = (self.limit - b).max(0.0);
        // Its `f` is at least this: past the limit without a search.
        if self.goal.heuristic(&self.lattice, s) + b > self.limit {
            return beyond;
        }
        let limit = self.limit;
        self.search(|t| t.closed.contains(s) || t.open.peek_key() > limit);
        if self.closed.contains(s) {
            self.g.get(s as usize)
        } else {
            beyond
        }
    }

    /// Runs the backward search until `done` or nothing is left.
    fn search(&mut self, done: impl Fn(&Self) -> bool) {
        if !self.started {
            self.started = true;
            for k in 0..self.goal.states().len() {
                let gs = self.goal.states()[k];
                if self.oracle.state_free(gs) {
                    self.g.set(gs as usize, 0.0);
                    let h = self
                        .lattice
                        .bound(&self.lattice.probe(gs), &self.focus_probe);
                    self.open.push(gs, (h, h));
                }
            }
        }
        while !done(self) {
            let Some((u, _)) = self.open.pop() else {
                return;
            };
            // With a consistent bound a state's first entry out of the
            // queue is its cheapest: later ones are left behind.
            if !self.closed.insert(u) {
                continue;
            }
            self.stats.expansions += 1;
            self.expand(u);
        }
    }

    fn expand(&mut self, u: StateId) {
        let Self {
            lattice,
            focus_probe,
            oracle,
            g,
            closed,
            open,
            neighbors,
            ..
        } = self;
        let gu = g.get(u as usize);
        let origin = lattice.origin(u);
        lattice.neighbors(u, neighbors);
        for &v in neighbors.iter() {
            if closed.contains(v) {
                continue;
            }
            let (_, cost) = lattice.edge_from(&origin, v);
            let tentative = gu + cost;
            if tentative < g.get(v as usize) && oracle.edge_free(u, v) {
                g.set(v as usize, tentative);
                let h = lattice.bound(&lattice.probe(v), focus_probe);
                open.push(v, (tentative + h, h));
            }
        }
    }
}

/// What a table depends on besides its goal and focus: the arm, the
/// lattice, the table and the margin.
#[derive(Debug, Clone, PartialEq)]
struct Statics {
    geometry: ArmGeometry,
    dims: [usize; 3],
    step: [f64; 3],
    table: scene::Table,
    margin: f64,
}

#[derive(Debug)]
struct Entry {
    statics: Statics,
    goal: Vec<StateId>,
    focus: StateId,
    table: Arc<Mutex<CostToGo>>,
    /// When it was last handed out, in hand-outs, for eviction.
    used: u64,
    /// Whether the disk holds it whole (it was read from there, or saved).
    on_disk: bool,
}

/// The free-space tables of a run or a sweep: one per (arm, lattice,
/// table, margin, goal, focus), made on first use and shared by every run
/// that asks for the same. Cloning shares them.
#[derive(Debug, Clone, Default)]
pub struct FreeSpaceTables {
    inner: Arc<Mutex<Tables>>,
}

#[derive(Debug, Default)]
struct Tables {
    entries: Vec<Entry>,
    /// The folder tables are read from and saved to, with the build they
    /// are keyed by.
    disk: Option<(PathBuf, String)>,
    handed_out: u64,
    /// Costs of tables evicted, so that totals stay whole.
    evicted: TableStats,
    evictions: u64,
}

/// At most this many tables are kept (the least recently used goes): a
/// sweep that varies the arm or the margin per layout makes a table per
/// run, which no later run can use.
const MAX_TABLES: usize = 16;

/// Totals over a set of tables.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TablesStats {
    /// Tables made.
    pub tables: u64,
    /// Their costs, summed.
    pub cost: TableStats,
}

impl FreeSpaceTables {
    /// No tables yet.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// No tables yet; each is read from `dir` if this build saved it
    /// there, and [`FreeSpaceTables::save`] writes the others.
    #[must_use]
    pub fn with_disk_cache(dir: PathBuf) -> Self {
        let tables = Tables {
            disk: Some((dir, crate::build::stamp())),
            ..Tables::default()
        };
        Self {
            inner: Arc::new(Mutex::new(tables)),
        }
    }

    /// The folder a user's tools keep caches in (`$XDG_CACHE_HOME`, else
    /// `~/.cache`), for [`FreeSpaceTables::with_disk_cache`].
    #[must_use]
    pub fn default_cache_dir() -> Option<PathBuf> {
        disk::default_dir()
    }

    /// Writes every table not yet on disk, each searched whole first (as
    /// far as it is exact), to the folder of
    /// [`FreeSpaceTables::with_disk_cache`]; returns how many. Without a
    /// folder, writes nothing.
    pub fn save(&self) -> std::io::Result<usize> {
        let mut tables = lock(&self.inner);
        let Some((dir, build)) = tables.disk.clone() else {
            return Ok(0);
        };
        let mut saved = 0;
        for e in tables.entries.iter_mut().filter(|e| !e.on_disk) {
            let mut table = lock(&e.table);
            table.complete();
            disk::write(&dir, &build, &key(&e.statics, &e.goal, e.focus), &table)?;
            e.on_disk = true;
            saved += 1;
        }
        Ok(saved)
    }

    /// The table for `goal` and `focus` on `lattice` for the arm
    /// `geometry` keeping `margin` from `table`: the one made earlier for
    /// the same, else a new one.
    pub fn table(
        &self,
        lattice: &Lattice,
        geometry: &ArmGeometry,
        table: &scene::Table,
        margin: f64,
        goal: &[StateId],
        focus: StateId,
    ) -> Arc<Mutex<CostToGo>> {
        let statics = Statics {
            geometry: geometry.clone(),
            dims: lattice.dims(),
            step: lattice.step(),
            table: table.clone(),
            margin,
        };
        let mut goal = goal.to_vec();
        goal.sort_unstable();
        goal.dedup();
        let mut tables = lock(&self.inner);
        tables.handed_out += 1;
        let now = tables.handed_out;
        if let Some(e) = tables
            .entries
            .iter_mut()
            .find(|e| e.focus == focus && e.goal == goal && e.statics == statics)
        {
            e.used = now;
            return e.table.clone();
        }
        if tables.entries.len() >= MAX_TABLES
            && let Some(oldest) = (0..tables.entries.len()).min_by_key(|&i| tables.entries[i].used)
        {
            let gone = tables.entries.swap_remove(oldest);
            let stats = lock(&gone.table).stats();
            tables.evicted = tables.evicted + stats;
            tables.evictions += 1;
        }
        let mut made = CostToGo::new(lattice, geometry.clone(), table, margin, &goal, focus);
        let on_disk = tables.disk.as_ref().is_some_and(|(dir, build)| {
            disk::read(dir, build, &key(&statics, &goal, focus))
                .is_some_and(|(limit, states)| made.restore(limit, &states))
        });
        let made = Arc::new(Mutex::new(made));
        tables.entries.push(Entry {
            statics,
            goal,
            focus,
            table: made.clone(),
            used: now,
            on_disk,
        });
        made
    }

    /// Totals over every table made so far.
    pub fn stats(&self) -> TablesStats {
        let tables = lock(&self.inner);
        let cost = tables
            .entries
            .iter()
            .map(|e| lock(&e.table).stats())
            .fold(tables.evicted, |a, b| a + b);
        TablesStats {
            tables: tables.entries.len() as u64 + tables.evictions,
            cost,
        }
    }
}

impl std::ops::Add for TableStats {
    type Output = Self;
    fn add(self, b: Self) -> Self {
        Self {
            expansions: self.expansions + b.expansions,
            time_s: self.time_s + b.time_s,
            bytes: self.bytes + b.bytes,
        }
    }
}

impl std::ops::Add for TablesStats {
    type Output = Self;
    fn add(self, b: Self) -> Self {
        Self {
            tables: self.tables + b.tables,
            cost: self.cost + b.cost,
        }
    }
}

/// A table's key on disk: all it depends on.
fn key(statics: &Statics, goal: &[StateId], focus: StateId) -> String {
    format!("{statics:?} goal {goal:?} focus {focus} spread {SPREAD}")
}

/// Locks `m`; a panic elsewhere while it was held leaves a table that is
/// still exact where it is closed, so the poison is ignored.
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}
