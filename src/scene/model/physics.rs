//! How the twin's physics world is stepped.

use serde::{Deserialize, Serialize};

/// How Rapier integrates the twin's world at each step: fewer steps and
/// iterations are faster and follow the motors' targets less closely
/// (docs/scenes.md, "Sections and fields").
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// Solver iterations per step (Rapier's substeps: the multibody is
    /// brought up to date at each).
    #[serde(default = "default_solver_iterations")]
    pub solver_iterations: usize,
    /// Projected Gauss-Seidel passes within each solver iteration.
    #[serde(default = "default_pgs_iterations")]
    pub pgs_iterations: usize,
    /// Physics steps per simulated second. The executor moves the motors'
    /// targets, checks for contacts and measures the tracking once per
    /// step, so a lower rate is faster and lags the plan more.
    #[serde(default = "default_rate_hz")]
    pub rate_hz: u32,
}

fn default_rate_hz() -> u32 {
    240
}

fn default_solver_iterations() -> usize {
    2
}

fn default_pgs_iterations() -> usize {
    1
}

impl Default for Physics {
    fn default() -> Self {
        Self {
            solver_iterations: default_solver_iterations(),
            pgs_iterations: default_pgs_iterations(),
            rate_hz: default_rate_hz(),
        }
    }
}
