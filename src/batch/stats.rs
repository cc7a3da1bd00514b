//! Sweep statistics, always recomputed from per-run rows.
//!
//! Percentiles cannot be merged from shard summaries, so shards carry
//! their rows and every statistic here is a pure function of the set of
//! rows: sorted first, then counted, so that the same rows give the same
//! numbers bit for bit however they were split. Percentiles are
//! nearest-rank (always a value that occurred; no interpolation), and they
//! are taken over all runs of a planner, reached or not, so that every
//! planner is measured on exactly the same layouts.

use super::round_trip::quantize;
use crate::planning::PlannerId;
use crate::report::RunOutcome;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One run of a sweep: a layout with a planner.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct RunKey {
    /// The layout's index in the sweep.
    pub layout: usize,
    /// The planner.
    pub planner: PlannerId,
}

/// One run of a sweep: a layout against a planner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// Which layout (from 0).
    pub layout: usize,
    /// The layout's seed (the sweep's seed + `layout`): `armtwin gen
    /// --seed` with it gives the layout back.
    pub layout_seed: u64,
    /// The planner (a custom planner by its name).
    pub planner: PlannerId,
    /// Whether the body was placed at B.
    pub reached: bool,
    /// How it ended (`rejected` when the run could not start: see
    /// `error`).
    pub outcome: RunOutcome,
    /// Lattice moves executed.
    pub steps: u64,
    /// Replans.
    pub replans: u64,
    /// Planner expansions over the run.
    pub expansions: u64,
    /// The part of them spent replanning.
    pub replan_expansions: u64,
    /// Distinct states expanded per motion, summed (shards written before
    /// this field existed read as 0).
    #[serde(default)]
    pub expanded_states: u64,
    /// The most expansions one plan of the run took (rows written before
    /// this field existed read as 0): a run is *slow* when it is at least
    /// [`SLOW_PLAN`].
    #[serde(default)]
    pub max_plan_expansions: u64,
    /// The motion (`to A`, `to B`, ...) of that plan (absent for a run
    /// that made no plan).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_plan_motion: Option<String>,
    /// Physics contacts with obstacles (must be 0).
    pub collisions: u64,
    /// Contacts begun while the arm held still for a box that moves: the
    /// box ran into it (absent when 0, as in every still world).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub struck: u64,
    /// Times the arm held still for a box that moves (absent when 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub holds: u64,
    /// Times the arm backed away from an obstacle that came within the
    /// margin (absent when 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub retreats: u64,
    /// The least distance over the run between the arm (or the carried
    /// body) and an obstacle that moves (absent when nothing moves).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_separation_m: Option<f64>,
    /// Simulated time with an obstacle that moves within the margin
    /// (absent when nothing moves).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub under_margin_s: Option<f64>,
    /// Hidden boxes the sensor saw any of.
    pub discovered_obstacles: u64,
    /// Boxes in the layout.
    pub obstacles: u64,
    /// Length of the gripper's path.
    pub path_length_m: f64,
    /// The body's final distance from B, when placed.
    pub placement_error_m: Option<f64>,
    /// Largest distance between the planned and the physical gripper over
    /// the run (absent for a run that could not start).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_tracking_error_m: Option<f64>,
    /// Simulated time.
    pub sim_time_s: f64,
    /// Planning wall time (varies from run to run).
    pub plan_time_s: f64,
    /// Wall time of the run (varies from run to run).
    pub wall_time_s: f64,
    /// Why the run could not start, if it could not.
    pub error: Option<String>,
    /// The values `sweep --vary` drew for this layout, by field path
    /// (absent without `--vary`, so older rows and files read the same).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub vary: BTreeMap<String, super::vary::Drawn>,
}

/// Expansions of one plan from which a run is called slow: on the one-box
/// layouts a plan takes at most a few thousand, and one of this many takes
/// a tenth of a second or more.
pub const SLOW_PLAN: u64 = 50_000;

impl RunRow {
    /// Whether one of the run's plans took [`SLOW_PLAN`] expansions or more.
    #[must_use]
    pub fn is_slow(&self) -> bool {
        self.max_plan_expansions >= SLOW_PLAN
    }
}

/// Whether a count is 0: such counts are left out of rows and files, so
/// that those of a still world read as they did before anything moved.
pub(super) fn is_zero<T: Default + PartialEq>(n: &T) -> bool {
    *n == T::default()
}

/// p50 / p95 / max (and the mean) of one quantity over a planner's runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Distribution<T> {
    /// Median (nearest rank).
    pub p50: T,
    /// 95th percentile (nearest rank).
    pub p95: T,
    /// Largest value.
    pub max: T,
    /// Mean.
    pub mean: f64,
}

/// One planner's results over the sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannerStats {
    /// The planner.
    pub planner: PlannerId,
    /// Runs (one per layout).
    pub runs: usize,
    /// Runs that placed the body.
    pub reached: usize,
    /// `reached / runs`.
    pub success_rate: f64,
    /// Runs that found the goal unreachable (or gave up searching).
    pub unreachable: usize,
    /// Runs per outcome.
    pub outcomes: BTreeMap<RunOutcome, usize>,
    /// Physics contacts over all runs (must be 0).
    pub collisions: u64,
    /// Runs with any contact.
    pub runs_with_collisions: usize,
    /// Contacts begun while the arm held still, over all runs (absent
    /// when 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub struck: u64,
    /// Runs in which the arm held still at least once (absent when 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub runs_with_holds: usize,
    /// Runs in which the arm backed away at least once (absent when 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub runs_with_retreats: usize,
    /// The least `min_separation_m` of the runs in which something moves
    /// (absent when nothing moves in any).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_separation_m: Option<f64>,
    /// Runs in which an obstacle that moves came within the margin
    /// (absent when 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub runs_under_margin: usize,
    /// Time within the margin per run, over the runs in which something
    /// moves (absent when nothing moves in any).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub under_margin_s: Option<Distribution<f64>>,
    /// Lattice moves per run.
    pub steps: Option<Distribution<u64>>,
    /// Replans per run.
    pub replans: Option<Distribution<u64>>,
    /// Expansions per run.
    pub expansions: Option<Distribution<u64>>,
    /// The most expansions of one plan, per run (absent in results
    /// written before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_plan_expansions: Option<Distribution<u64>>,
    /// Runs with a plan of [`SLOW_PLAN`] expansions or more.
    #[serde(default)]
    pub slow_runs: usize,
    /// Planning wall time per run (the only statistic that varies between
    /// two executions of the same sweep).
    pub plan_time_s: Option<Distribution<f64>>,
}

/// Index of the nearest-rank `p`th percentile in `n` sorted values.
fn rank(p: usize, n: usize) -> usize {
    (p * n).div_ceil(100).max(1) - 1
}

fn distribution_u64(mut v: Vec<u64>) -> Option<Distribution<u64>> {
    let n = v.len();
    if n == 0 {
        return None;
    }
    v.sort_unstable();
    let sum: u128 = v.iter().map(|&x| u128::from(x)).sum();
    Some(Distribution {
        p50: v[rank(50, n)],
        p95: v[rank(95, n)],
        max: v[n - 1],
        // Rounded as every float of a result is, so that it reads back
        // from the JSON as it was written (serde_json's own parse is
        // exact only for short decimals).
        mean: quantize(sum as f64 / n as f64),
    })
}

fn distribution_f64(mut v: Vec<f64>) -> Option<Distribution<f64>> {
    let n = v.len();
    if n == 0 {
        return None;
    }
    v.sort_by(f64::total_cmp);
    // Summed in sorted order, so the mean does not depend on row order.
    let sum: f64 = v.iter().sum();
    Some(Distribution {
        p50: v[rank(50, n)],
        p95: v[rank(95, n)],
        max: v[n - 1],
        mean: quantize(sum / n as f64),
    })
}

impl RunRow {
    /// Which run of the sweep this row is.
    #[must_use]
    pub fn key(&self) -> RunKey {
        RunKey {
            layout: self.layout,
            planner: self.planner.clone(),
        }
    }
}

/// Statistics per planner, in the order of `planners`.
pub fn planner_stats(rows: &[RunRow], planners: &[PlannerId]) -> Vec<PlannerStats> {
    planners
        .iter()
        .map(|planner| {
            let mut runs: Vec<&RunRow> = rows.iter().filter(|r| r.planner == *planner).collect();
            runs.sort_by_key(|r| r.layout);
            let n = runs.len();
            let reached = runs.iter().filter(|r| r.reached).count();
            let mut outcomes = BTreeMap::new();
            for r in &runs {
                *outcomes.entry(r.outcome).or_insert(0) += 1;
            }
            let of = |f: fn(&RunRow) -> u64| distribution_u64(runs.iter().map(|r| f(r)).collect());
            PlannerStats {
                planner: planner.clone(),
                runs: n,
                reached,
                success_rate: if n == 0 {
                    0.0
                } else {
                    reached as f64 / n as f64
                },
                unreachable: runs
                    .iter()
                    .filter(|r| matches!(r.outcome, RunOutcome::Unreachable | RunOutcome::GaveUp))
                    .count(),
                outcomes,
                collisions: runs.iter().map(|r| r.collisions).sum(),
                runs_with_collisions: runs.iter().filter(|r| r.collisions > 0).count(),
                struck: runs.iter().map(|r| r.struck).sum(),
                runs_with_holds: runs.iter().filter(|r| r.holds > 0).count(),
                runs_with_retreats: runs.iter().filter(|r| r.retreats > 0).count(),
                min_separation_m: runs
                    .iter()
                    .filter_map(|r| r.min_separation_m)
                    .min_by(f64::total_cmp),
                runs_under_margin: runs
                    .iter()
                    .filter(|r| r.under_margin_s.is_some_and(|t| t > 0.0))
                    .count(),
                under_margin_s: distribution_f64(
                    runs.iter().filter_map(|r| r.under_margin_s).collect(),
                ),
                steps: of(|r| r.steps),
                replans: of(|r| r.replans),
                expansions: of(|r| r.expansions),
                max_plan_expansions: of(|r| r.max_plan_expansions),
                slow_runs: runs.iter().filter(|r| r.is_slow()).count(),
                plan_time_s: distribution_f64(runs.iter().map(|r| r.plan_time_s).collect()),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let d = distribution_u64((1..=20).collect()).unwrap();
        assert_eq!((d.p50, d.p95, d.max), (10, 19, 20));
        assert_eq!(d.mean, 10.5);
        let one = distribution_u64(vec![7]).unwrap();
        assert_eq!((one.p50, one.p95, one.max), (7, 7, 7));
        assert!(distribution_u64(vec![]).is_none());
        let d = distribution_u64(vec![4, 1, 3, 2]).unwrap();
        assert_eq!((d.p50, d.p95), (2, 4));
    }
}
