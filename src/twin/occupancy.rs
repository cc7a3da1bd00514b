//! The occupancy map behind the proximity sensor: evidence per voxel, so
//! that noise and phantom returns are forgotten.
//!
//! Each voxel holds the log-odds of being occupied (OctoMap's model). A
//! reading adds hit evidence to every voxel a reported sample (or phantom)
//! fell in, and miss evidence to every other voxel that lies wholly within
//! the sensor's range of the arm: the proximity sensor sees the whole range
//! around the arm, so a voxel there with nothing reported was seen empty
//! (unless a sample in it was dropped: no return is no evidence).
//! Evidence is clamped, so that the map can always change its mind. The
//! planner knows the voxels at or above the occupancy threshold; a voxel
//! that falls below it is *freed*.
//!
//! Only voxels that were ever hit are held. A voxel's misses from before
//! its first hit are counted when it is first hit, from the readings kept
//! in [`OccupancyMap::scans`] (at most as many as reach the lower clamp):
//! the same evidence an eager update of every voxel in range would give,
//! without visiting the thousands of empty voxels around the arm at every
//! reading.
//!
//! Each voxel also keeps where its returns landed (points, a few
//! millimetres apart at most; see [`MAX_POINTS`]): the planner knows
//! an occupied voxel as those points, the sensed surface, rather than as
//! the whole voxel, which can stand a voxel proud of the true surface.
//!
//! Under noise ([`OccupancyMap::with_fusion`]) the points are not the
//! returns themselves but the surface fused from all of them
//! (`fusion.rs`): an occupied voxel is told to the planner when the
//! fused surface runs through it, as the points of that surface, and told
//! again when the estimate has moved; the evidence above still decides
//! whether anything is there at all.
//!
//! A perfect sensor's hits are never contradicted: a voxel wholly within
//! range has all its surface samples within range, so each of them is
//! reported, and a voxel that holds a sample is hit whenever it could be
//! missed. Its map therefore knows exactly the voxels it was ever told of.

use super::fusion::{Crossing, Fusion, Surface};
use crate::planning::{Part, SurfacePoint};
use crate::scene;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::Vector;
use rustc_hash::FxHashMap as HashMap;

/// The map's parameters as log-odds.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LogOdds {
    hit: f32,
    miss: f32,
    min: f32,
    max: f32,
    occupied: f32,
}

fn log_odds(p: f64) -> f32 {
    (p / (1.0 - p)).ln() as f32
}

impl LogOdds {
    fn of(spec: &scene::OccupancyMapSettings) -> Self {
        Self {
            hit: log_odds(spec.prob_hit),
            miss: log_odds(spec.prob_miss),
            min: log_odds(spec.clamp_min),
            max: log_odds(spec.clamp_max),
            occupied: log_odds(spec.occupied),
        }
    }

    /// Misses that take a voxel from no evidence down to the lower clamp:
    /// more earlier misses change nothing.
    fn misses_to_clamp(&self) -> usize {
        (self.min / self.miss).ceil().max(1.0) as usize
    }
}

/// Most points a voxel keeps: more than the perfect sensor's samples of
/// a voxel at a box's corner (three faces of at most 3 x 3 samples each),
/// so that only noise ever reaches it; a return then adds nothing.
pub const MAX_POINTS: usize = 64;

/// A return this close (as a fraction of the voxel) to a point its voxel
/// keeps adds nothing: a quarter of the perfect sensor's sample spacing,
/// so that two of its samples are never taken for one.
const SAME_POINT: f64 = 0.125;

/// One held voxel.
#[derive(Debug, Clone)]
struct Voxel {
    cell: [i32; 3],
    log_odds: f32,
    occupied: bool,
    /// Where its returns landed, in the order they came.
    points: Vec<Vector>,
}

impl Voxel {
    /// Whether a return at `at` would add nothing to the points.
    fn absorbs(&self, at: Vector, same: f32) -> bool {
        self.points.len() >= MAX_POINTS || self.points.iter().any(|p| p.distance(at) <= same)
    }
}

/// What one reading saw: the arm's parts, the sensor's range, each part's
/// box grown by the range, and the box around them all (most voxels are
/// decided by the boxes alone).
#[derive(Debug, Clone)]
struct Scan {
    parts: Vec<(Part, Aabb)>,
    reach: Aabb,
    range: f32,
    /// The voxels of the samples this reading dropped, sorted.
    unseen: Vec<[i32; 3]>,
}

impl Scan {
    fn new(parts: &[Part], range: f32, unseen: &[[i32; 3]]) -> Self {
        let mut unseen = unseen.to_vec();
        unseen.sort_unstable();
        unseen.dedup();
        let parts: Vec<(Part, Aabb)> = parts
            .iter()
            .map(|p| (p.clone(), p.aabb().loosened(range)))
            .collect();
        let reach = parts
            .iter()
            .map(|(_, b)| *b)
            .reduce(|a, b| a.merged(&b))
            .unwrap_or_else(|| Aabb::new(Vector::splat(1e9), Vector::splat(1e9)));
        Self {
            parts,
            reach,
            range,
            unseen,
        }
    }

    /// Whether this reading saw voxel `cell` (centred at `centre`) empty
    /// or not: all of it within range, and no sample in it dropped.
    fn observes(&self, cell: [i32; 3], centre: Vector, half_diagonal: f32) -> bool {
        self.sees_whole(centre, half_diagonal) && self.unseen.binary_search(&cell).is_err()
    }

    /// Whether the whole of the voxel centred at `centre` (with half
    /// diagonal `half_diagonal`) is within range of the arm.
    fn sees_whole(&self, centre: Vector, half_diagonal: f32) -> bool {
        self.reach.contains_local_point(centre)
            && self.parts.iter().any(|(part, grown)| {
                grown.contains_local_point(centre)
                    && part.distance_to_point(centre) + half_diagonal <= self.range
            })
    }
}

/// How the planner's knowledge changed with one reading.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MapChange {
    /// Voxels that became occupied, in the order they were hit.
    pub occupied: Vec<[i32; 3]>,
    /// Voxels that fell below the threshold, in the map's order.
    pub freed: Vec<[i32; 3]>,
    /// Voxels whose points the planner must take again (fused surface
    /// only): what it knew of them is dropped, and `points` has them anew.
    pub moved: Vec<[i32; 3]>,
    /// Voxels the evidence made occupied this reading, in the order they
    /// were hit: `occupied` itself, except under fusion, where a voxel is
    /// told once the fused surface runs through it.
    pub believed: Vec<[i32; 3]>,
    /// The points occupied voxels gained: all the points of a voxel that
    /// became occupied (or moved), the new ones of a voxel that already was.
    pub points: Vec<SurfacePoint>,
}

impl MapChange {
    /// Whether nothing changed.
    pub fn is_empty(&self) -> bool {
        self.occupied.is_empty()
            && self.freed.is_empty()
            && self.moved.is_empty()
            && self.points.is_empty()
    }
}

/// The map's counts over a run (the run report's `map`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MapStats {
    /// Hit updates (one per voxel per reading).
    pub hits: u64,
    /// Miss updates to held voxels, including those a voxel carries from
    /// before its first hit.
    pub misses: u64,
    /// Times a voxel became occupied.
    pub occupied: u64,
    /// Times an occupied voxel was freed.
    pub freed: u64,
    /// Times a voxel's fused surface was told again because the estimate
    /// moved (0 without noise).
    pub moved: u64,
}

/// Log-odds per voxel of `voxel` edge length.
#[derive(Debug, Clone)]
pub struct OccupancyMap {
    voxel: f64,
    odds: LogOdds,
    /// Index into `voxels` per held cell.
    index: HashMap<[i32; 3], usize>,
    /// Held voxels in the order they were first hit: every pass over
    /// them is in this order, so a run is the same on any machine.
    voxels: Vec<Voxel>,
    scans: Vec<Scan>,
    stats: MapStats,
    /// Per held voxel, whether this reading hit it (reused).
    hit_now: Vec<bool>,
    /// The fused surface, when the returns are noisy.
    fused: Option<Fused>,
}

/// A noisy map's surface estimate and what the planner was told of it.
#[derive(Debug, Clone)]
struct Fused {
    fusion: Fusion,
    /// The surface told per voxel, as it was told.
    told: HashMap<[i32; 3], Surface>,
    /// How near the arm a voxel's told surface stays as it is (the
    /// sensor's dead zone): a change there could block the state the arm
    /// stands at.
    dead_zone: f32,
}

/// How far (metres) the fused surface of a voxel may move towards the arm
/// before the planner is told again: a tenth of the default margin.
const MOVED_OUT: f32 = 0.001;

/// How far it may move away from the arm: what the planner then keeps
/// out of for nothing, against a replan for every reading.
const MOVED_IN: f32 = 0.003;

/// How far the fused surface's normal may turn (cosine) before the
/// planner is told again.
const TURNED: f32 = 0.94;

impl OccupancyMap {
    /// An empty map of `voxel` edge length with the scene's parameters.
    #[must_use]
    pub fn new(voxel: f64, spec: &scene::OccupancyMapSettings) -> Self {
        Self {
            voxel,
            odds: LogOdds::of(spec),
            index: HashMap::default(),
            voxels: Vec::new(),
            scans: Vec::new(),
            stats: MapStats::default(),
            hit_now: Vec::new(),
            fused: None,
        }
    }

    /// The map of a sensor whose returns are displaced with `noise_std`
    /// (metres): what it tells the planner is the surface fused from all
    /// the returns ([`OccupancyMap::fuse`]), not the returns themselves.
    /// A voxel within `dead_zone` of the arm (past its half diagonal)
    /// keeps what it told.
    #[must_use]
    pub fn with_fusion(mut self, noise_std: f64, dead_zone: f64) -> Self {
        self.fused = Some(Fused {
            fusion: Fusion::new(self.voxel, noise_std),
            told: HashMap::default(),
            dead_zone: dead_zone as f32,
        });
        self
    }

    /// Takes one reading's noisy returns into the fused surface: every return of a sample within
    /// range the sensor did not drop, and every phantom, whatever the dead
    /// zone and the range discard (those rules keep a return from
    /// blocking the arm or from evidence no reading could weigh; as a
    /// measurement of where the surface is, leaving them out would bias
    /// the mean away from the arm). Nothing without fusion. Call before
    /// [`OccupancyMap::integrate`] with the same reading.
    pub fn fuse(&mut self, returns: &[Vector]) {
        if let Some(f) = &mut self.fused {
            f.fusion.add_reading(returns);
        }
    }

    /// Whether the map tells the planner a fused surface.
    pub fn is_fused(&self) -> bool {
        self.fused.is_some()
    }

    /// The counts so far.
    pub fn stats(&self) -> MapStats {
        self.stats
    }

    /// Voxels occupied now.
    pub fn occupied_count(&self) -> usize {
        self.voxels.iter().filter(|v| v.occupied).count()
    }

    /// The probability that `cell` is occupied; 0.5 for a voxel the map
    /// holds no evidence for.
    pub fn probability(&self, cell: [i32; 3]) -> f64 {
        self.index.get(&cell).map_or(0.5, |&i| {
            let l = self.voxels[i].log_odds as f64;
            1.0 - 1.0 / (1.0 + l.exp())
        })
    }

    /// The centre of voxel `cell`.
    pub fn centre(&self, cell: [i32; 3]) -> Vector {
        centre_of(cell, self.voxel)
    }

    /// Half a voxel's diagonal.
    pub fn half_diagonal(&self) -> f32 {
        (0.5 * 3f64.sqrt() * self.voxel) as f32
    }

    /// Whether a return at `at` in `cell` would add nothing to what the
    /// map holds of that voxel's points (a sensor may then skip it, once
    /// the voxel has had its hit in the reading).
    pub fn absorbs(&self, cell: [i32; 3], at: Vector) -> bool {
        if self.fused.is_some() {
            // Every noisy return moves the estimate.
            return false;
        }
        let same = (SAME_POINT * self.voxel) as f32;
        self.index
            .get(&cell)
            .is_some_and(|&i| self.voxels[i].absorbs(at, same))
    }

    /// Takes in one reading: `returns` (where the reported samples and
    /// phantoms landed, with their voxels; a voxel may come more than once
    /// but gets one hit) seen from the arm's `parts` with `range`, where the
    /// voxels `unseen` (of samples the sensor dropped) got no return and so
    /// no evidence either way. Returns what the planner must be told.
    pub fn integrate(
        &mut self,
        returns: &[SurfacePoint],
        unseen: &[[i32; 3]],
        parts: &[Part],
        range: f64,
    ) -> MapChange {
        let scan = Scan::new(parts, range as f32, unseen);
        let mut change = MapChange::default();
        self.hit_now.clear();
        self.hit_now.resize(self.voxels.len(), false);
        let half = self.half_diagonal();
        let same = (SAME_POINT * self.voxel) as f32;
        // Points that voxels occupied before this reading gained.
        let mut gained: Vec<(usize, Vector)> = Vec::new();
        let mut became: Vec<usize> = Vec::new();
        for ret in returns {
            let cell = ret.cell;
            let i = match self.index.get(&cell) {
                Some(&i) => i,
                None => {
                    // Seen empty by earlier readings: misses before the hit.
                    let centre = self.centre(cell);
                    let cap = self.odds.misses_to_clamp();
                    let misses = self
                        .scans
                        .iter()
                        .rev()
                        .filter(|s| s.observes(cell, centre, half))
                        .take(cap)
                        .count();
                    self.stats.misses += misses as u64;
                    let prior = (misses as f32 * self.odds.miss).max(self.odds.min);
                    self.index.insert(cell, self.voxels.len());
                    self.voxels.push(Voxel {
                        cell,
                        log_odds: prior,
                        occupied: false,
                        points: Vec::new(),
                    });
                    self.hit_now.push(false);
                    self.voxels.len() - 1
                }
            };
            let v = &mut self.voxels[i];
            if !v.absorbs(ret.at, same) {
                v.points.push(ret.at);
                if v.occupied {
                    gained.push((i, ret.at));
                }
            }
            if std::mem::replace(&mut self.hit_now[i], true) {
                continue;
            }
            self.stats.hits += 1;
            v.log_odds = (v.log_odds + self.odds.hit).min(self.odds.max);
            if !v.occupied && v.log_odds >= self.odds.occupied {
                v.occupied = true;
                self.stats.occupied += 1;
                change.occupied.push(cell);
                became.push(i);
            }
        }
        for &i in &became {
            let v = &self.voxels[i];
            change
                .points
                .extend(v.points.iter().map(|&at| SurfacePoint { cell: v.cell, at }));
        }
        // Points a voxel gained before it became occupied in this reading
        // are among all of its points above.
        change
            .points
            .extend(
                gained
                    .into_iter()
                    .filter(|(i, _)| !became.contains(i))
                    .map(|(i, at)| SurfacePoint {
                        cell: self.voxels[i].cell,
                        at,
                    }),
            );
        // A voxel with no return this reading is neither hit nor missed.
        for c in unseen {
            if let Some(&i) = self.index.get(c) {
                self.hit_now[i] = true;
            }
        }
        for i in 0..self.voxels.len() {
            if self.hit_now[i] {
                continue;
            }
            let centre = self.centre(self.voxels[i].cell);
            if !scan.sees_whole(centre, half) {
                continue;
            }
            self.stats.misses += 1;
            let v = &mut self.voxels[i];
            v.log_odds = (v.log_odds + self.odds.miss).max(self.odds.min);
            if v.occupied && v.log_odds < self.odds.occupied {
                v.occupied = false;
                // What was there is gone: if the voxel fills again, it is
                // with what is there then.
                v.points.clear();
                self.stats.freed += 1;
                change.freed.push(v.cell);
            }
        }
        self.scans.push(scan);
        change.believed.clone_from(&change.occupied);
        if self.fused.is_some() {
            self.tell_fused(&became, parts, &mut change);
        }
        change
    }

    /// Under fusion, turns what changed this reading into what the planner
    /// is told. The map's frees stand (the voxel's told surface goes with
    /// them). An occupied voxel whose window holds enough returns is told
    /// the fused surface once that runs through it, and again whenever the
    /// surface moves; a voxel the surface has moved out of is forgotten
    /// once the voxel it moved to tells it. A voxel near the arm keeps
    /// what it told, and a voxel whose window holds too few returns yet
    /// tells nothing: one reading's returns of a surface coming into range
    /// make a window trusted well before the arm can reach it.
    fn tell_fused(&mut self, became: &[usize], parts: &[Part], change: &mut MapChange) {
        let half = self.half_diagonal();
        let Some(fused) = &mut self.fused else { return };
        // The returns are not what is told.
        change.points.clear();
        for c in std::mem::take(&mut change.freed) {
            if fused.told.remove(&c).is_some() {
                change.freed.push(c);
            }
        }
        let became_cells = became.iter().map(|&i| self.voxels[i].cell);
        let candidates: Vec<[i32; 3]> = fused
            .fusion
            .touched()
            .iter()
            .copied()
            .chain(became_cells)
            .collect();
        let mut seen: rustc_hash::FxHashSet<[i32; 3]> = Default::default();
        let mut occupied = Vec::new();
        let mut leaving = Vec::new();
        for cell in candidates {
            if !seen.insert(cell) {
                continue;
            }
            if !self
                .index
                .get(&cell)
                .is_some_and(|&i| self.voxels[i].occupied)
            {
                continue;
            }
            let centre = centre_of(cell, self.voxel);
            let Some(part) = parts.iter().min_by(|a, b| {
                a.distance_to_point(centre)
                    .total_cmp(&b.distance_to_point(centre))
            }) else {
                continue;
            };
            if part.distance_to_point(centre) < fused.dead_zone + half {
                continue;
            }
            let arm = part.shape().project_point(&part.pose, centre, true).point;
            let was = fused.told.get(&cell).map(|w| w.normal);
            let s = match fused.fusion.crossing(cell, arm, was) {
                Crossing::Here(s) => s,
                Crossing::There(next) => {
                    if fused.told.contains_key(&cell) {
                        leaving.push((cell, next));
                    }
                    continue;
                }
                Crossing::Untrusted => continue,
            };
            match fused.told.get(&cell) {
                None => occupied.push(cell),
                Some(was) => {
                    let shift = (s.at - was.at).dot(s.normal);
                    if (-MOVED_OUT..=MOVED_IN).contains(&shift)
                        && s.normal.dot(was.normal) >= TURNED
                    {
                        continue;
                    }
                    change.moved.push(cell);
                    self.stats.moved += 1;
                }
            }
            change
                .points
                .extend(s.points.iter().map(|&at| SurfacePoint { cell, at }));
            fused.told.insert(cell, s);
        }
        for (cell, next) in leaving {
            if fused.told.contains_key(&next) && fused.told.remove(&cell).is_some() {
                change.freed.push(cell);
            }
        }
        change.occupied = occupied;
    }
}

/// The centre of voxel `cell` of edge `voxel`.
fn centre_of(cell: [i32; 3], voxel: f64) -> Vector {
    Vector::new(
        ((cell[0] as f64 + 0.5) * voxel) as f32,
        ((cell[1] as f64 + 0.5) * voxel) as f32,
        ((cell[2] as f64 + 0.5) * voxel) as f32,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Joints;
    use crate::planning::ArmGeometry;

    fn parts_at(q: Joints) -> Vec<Part> {
        let loaded = crate::batch::generate::default_scene();
        let arm = crate::kinematics::Arm::from_spec(&loaded.scene.arm);
        let geometry = ArmGeometry::new(&arm, loaded.scene.arm.tool_length);
        let mut parts = Vec::new();
        geometry.parts(q, &mut parts);
        parts
    }

    /// A voxel next to the arm's tool, wholly within 0.1 m of it.
    fn near_cell(parts: &[Part], voxel: f64) -> [i32; 3] {
        let tool = parts.last().unwrap().aabb().center();
        [0, 1, 2].map(|k| ((tool[k] as f64 + 0.03) / voxel).floor() as i32)
    }

    /// A return at the centre of `cell`.
    fn at(cell: [i32; 3], voxel: f64) -> SurfacePoint {
        SurfacePoint {
            cell,
            at: Vector::from_array(cell.map(|k| ((k as f64 + 0.5) * voxel) as f32)),
        }
    }

    #[test]
    fn octomap_defaults_need_three_misses_to_free_one_hit() {
        let voxel = 0.01;
        let mut map = OccupancyMap::new(voxel, &scene::OccupancyMapSettings::default());
        let parts = parts_at(Joints::new(0.2, 0.4, -0.6));
        let cell = near_cell(&parts, voxel);
        let first = map.integrate(&[at(cell, voxel)], &[], &parts, 0.1);
        // The voxel was never seen before: one hit is enough.
        assert_eq!(first.occupied, vec![cell]);
        assert!((map.probability(cell) - 0.7).abs() < 1e-6);
        // 0.847 - 0.405 * k: still occupied after two misses, freed at the third.
        for k in 1..=3 {
            let change = map.integrate(&[], &[], &parts, 0.1);
            assert_eq!(change.freed.is_empty(), k < 3, "after {k} misses");
        }
        let stats = map.stats();
        assert_eq!((stats.hits, stats.misses, stats.freed), (1, 3, 1));
    }

    #[test]
    fn a_voxel_seen_empty_needs_more_than_one_hit() {
        let voxel = 0.01;
        let mut map = OccupancyMap::new(voxel, &scene::OccupancyMapSettings::default());
        let parts = parts_at(Joints::new(0.2, 0.4, -0.6));
        let cell = near_cell(&parts, voxel);
        for _ in 0..10 {
            map.integrate(&[], &[], &parts, 0.1);
        }
        // Clamped at 0.12 (five misses), then 0.12 -> hits of 0.7 each.
        assert!(
            map.integrate(&[at(cell, voxel)], &[], &parts, 0.1)
                .occupied
                .is_empty()
        );
        assert!((map.probability(cell) - 0.2413).abs() < 1e-3);
        assert!(
            map.integrate(&[at(cell, voxel)], &[], &parts, 0.1)
                .occupied
                .is_empty()
        );
        assert_eq!(
            map.integrate(&[at(cell, voxel)], &[], &parts, 0.1).occupied,
            vec![cell]
        );
        assert_eq!(map.stats().misses, 5);
    }

    #[test]
    fn a_voxel_out_of_range_keeps_its_evidence() {
        let voxel = 0.01;
        let mut map = OccupancyMap::new(voxel, &scene::OccupancyMapSettings::default());
        let parts = parts_at(Joints::new(0.2, 0.4, -0.6));
        let cell = near_cell(&parts, voxel);
        map.integrate(&[at(cell, voxel)], &[], &parts, 0.1);
        let far = parts_at(Joints::new(-1.2, 0.4, -0.6));
        for _ in 0..10 {
            assert!(map.integrate(&[], &[], &far, 0.1).is_empty());
        }
        assert!((map.probability(cell) - 0.7).abs() < 1e-6);
    }
}
