//! What a run must achieve, for `armtwin check`.

use serde::{Deserialize, Serialize};

/// What a run must achieve; every field is optional.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Expect {
    /// Whether the body must reach B (false: the goal must be found
    /// unreachable).
    pub reached: Option<bool>,
    /// Upper bound on lattice moves executed.
    pub max_steps: Option<u64>,
    /// Upper bound on replans.
    pub max_replans: Option<u64>,
    /// Upper bound on planner expansions over the run.
    pub max_expansions: Option<u64>,
    /// Upper bound on physics contacts with obstacles (default 0).
    pub max_collisions: Option<u64>,
    /// Upper bound on the body's final distance from B.
    pub max_placement_error_m: Option<f64>,
    /// Upper bound on the calibration error of A and B.
    pub max_calibration_error_m: Option<f64>,
    /// The field a run must reject as bad input (e.g. `"task.b"` for a
    /// place point out of reach), so that `armtwin check` can keep scenes
    /// that demonstrate an error; the other bounds are then not checked.
    #[serde(default)]
    pub error: Option<String>,
}
