//! What a sweep produces: the spec that identifies it and its result (the
//! rows and the statistics over them). Its own module, so that `sweep`
//! (which makes results), `merge` (which combines them) and `plot` (which
//! draws them) all depend on it and not on each other.

use super::generate;
use super::shard::Shard;
use super::stats::{self, PlannerStats, RunKey, RunRow};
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
    /// What the moving boxes go for (absent for `line`, so shards written
    /// before `--aim` still merge).
    #[serde(default, skip_serializing_if = "is_line")]
    pub aim: generate::Aim,
    /// The armtwin version that ran it (runs of other versions may differ).
    pub armtwin_version: String,
    /// The fields `--vary` drew per layout, in the order given (absent
    /// without `--vary`, so shards written before it still merge).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vary: Vec<super::vary::Vary>,
    /// The shapes the static obstacles were drawn from (absent for boxes
    /// only, so shards written before shapes still merge).
    #[serde(default = "boxes_only", skip_serializing_if = "is_boxes_only")]
    pub shapes: Vec<generate::ShapeKind>,
    /// The meshes the `mesh` shape drew from, each with a hash of its
    /// triangles (absent when none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub meshes: Vec<MeshSpec>,
    /// The largest roll and pitch drawn, degrees (absent when 0).
    #[serde(default, skip_serializing_if = "is_upright")]
    pub tilt_deg: f64,
}

/// A mesh of a sweep's pool: its file and a hash of what was read from it,
/// so that shards drawn from an edited mesh are not merged by mistake.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct MeshSpec {
    /// The file as given.
    pub file: String,
    /// FNV-1a hash of its vertices and triangles as read.
    pub fingerprint: String,
}

fn is_line(aim: &generate::Aim) -> bool {
    *aim == generate::Aim::Line
}

fn boxes_only() -> Vec<generate::ShapeKind> {
    vec![generate::ShapeKind::Box]
}

fn is_boxes_only(shapes: &[generate::ShapeKind]) -> bool {
    shapes == [generate::ShapeKind::Box]
}

fn is_upright(tilt: &f64) -> bool {
    *tilt == 0.0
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
    /// The runs a partial merge went without because the rows file of an
    /// unfinished shard did not hold them (absent when none are missing).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub missing_runs: Vec<RunKey>,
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
            missing_runs: Vec::new(),
        }
    }
}

/// The first field in which two JSON values differ, as `name.key` with
/// both values (`absent` for a key only one side has), or `name` itself
/// when they are not both objects; `None` when they are equal. Keys are
/// walked in order over both sides, so a key only one side has is found.
pub(crate) fn json_difference(
    name: &str,
    a: &serde_json::Value,
    b: &serde_json::Value,
) -> Option<(String, String, String)> {
    if a == b {
        return None;
    }
    if let (Some(fa), Some(fb)) = (a.as_object(), b.as_object()) {
        let keys: std::collections::BTreeSet<&String> = fa.keys().chain(fb.keys()).collect();
        for k in keys {
            let (va, vb) = (fa.get(k), fb.get(k));
            if va != vb {
                let show =
                    |v: Option<&serde_json::Value>| v.map_or("absent".into(), |v| v.to_string());
                return Some((format!("{name}.{k}"), show(va), show(vb)));
            }
        }
    }
    Some((name.to_string(), a.to_string(), b.to_string()))
}
