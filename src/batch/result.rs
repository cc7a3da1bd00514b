//! What a sweep produces: the spec that identifies it and its result (the
//! rows and the statistics over them). Its own module, so that `sweep`
//! (which makes results), `merge` (which combines them) and `plot` (which
//! draws them) all depend on it and not on each other.

use super::generate;
use super::shard::Shard;
use super::stats::{self, PlannerStats, RunRow};
use crate::planning::PlannerId;
use crate::scene::SensorModel;
use serde::{Deserialize, Serialize};

/// What identifies a sweep: shards with equal specs are parts of one
/// sweep and can be merged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// The scene's name.
    pub scene: String,
    /// FNV-1a hash of the scene file's bytes, so that shards run on an
    /// edited scene are not merged by mistake.
    pub scene_fingerprint: String,
    /// Seed of layout 0.
    pub seed: u64,
    /// Layouts in the whole sweep (not just this shard).
    pub layouts: usize,
    /// The planners, in the order given.
    pub planners: Vec<PlannerId>,
    /// The sensor model.
    pub sensor: SensorModel,
    /// Boxes per layout.
    pub obstacles: usize,
    /// Range of box extents.
    pub size: generate::SizeRange,
    /// Clearance of the boxes.
    pub clearance: f64,
    /// Boxes stand within this distance of the line from A to B, if set.
    #[serde(default)]
    pub near_path: Option<f64>,
    /// Moving boxes per layout, beyond `obstacles` (absent when none, so
    /// shards written before them still merge).
    #[serde(default, skip_serializing_if = "stats::is_zero")]
    pub moving: usize,
    /// The moving boxes' speeds, m/s (absent when none move).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<generate::SpeedRange>,
    /// The armtwin version that ran it (runs of other versions may differ).
    pub armtwin_version: String,
    /// The fields `--vary` drew per layout, in the order given (absent
    /// without `--vary`, so shards written before it still merge).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vary: Vec<super::vary::Vary>,
}

/// A sweep's result (`--json`, `--out`); also what `merge` reads and
/// writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepResult {
    /// The sweep this is (part of).
    pub sweep: SweepSpec,
    /// The shard this covers; `null` for a whole (or fully merged) sweep.
    pub shard: Option<Shard>,
    /// The scene file as given (informative only: shards may run from
    /// different folders).
    pub scene_file: String,
    /// Per planner, over the rows below.
    pub stats: Vec<PlannerStats>,
    /// One row per (layout, planner), by layout then planner.
    pub rows: Vec<RunRow>,
    /// The shards a partial merge (`merge --allow-partial`) went without:
    /// their runs are not in `rows` (absent when none are missing).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub missing_shards: Vec<Shard>,
}

impl SweepResult {
    /// A result over `rows`, sorted and with its statistics computed.
    #[must_use]
    pub fn new(
        sweep: SweepSpec,
        shard: Option<Shard>,
        scene_file: String,
        mut rows: Vec<RunRow>,
    ) -> Self {
        let order = |p: &PlannerId| sweep.planners.iter().position(|q| q == p);
        rows.sort_by_key(|r| (r.layout, order(&r.planner)));
        let stats = stats::planner_stats(&rows, &sweep.planners);
        Self {
            sweep,
            shard,
            scene_file,
            stats,
            rows,
            missing_shards: Vec::new(),
        }
    }
}
