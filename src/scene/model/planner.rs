//! The planner: which algorithm, and the margin and limits it plans within.

use serde::{Deserialize, Serialize};

/// The planning algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    /// Multipath Adaptive A*: forward A* that keeps what earlier searches
    /// learned (heuristic and paths), with lazy edge checks.
    Mpaa,
    /// D* Lite: reuses its search across discoveries.
    DstarLite,
    /// A* from scratch at every replan (the source's method).
    Astar,
    /// The source's "up and over" modification of A*, named `seed` in
    /// files and on the command line (the source method is the seed of
    /// the project; a scene's `seed.toml` and the sensor's `seed` are
    /// other things).
    #[serde(rename = "seed")]
    UpAndOver,
}

impl PlannerKind {
    /// Every planner, in the order `--help` lists them.
    pub const ALL: [PlannerKind; 4] = [
        PlannerKind::Mpaa,
        PlannerKind::DstarLite,
        PlannerKind::Astar,
        PlannerKind::UpAndOver,
    ];

    /// The old name of [`PlannerKind::UpAndOver`].
    #[deprecated(note = "renamed UpAndOver: `seed` is also a scene and the sensor's draw")]
    #[allow(non_upper_case_globals)]
    pub const Seed: PlannerKind = PlannerKind::UpAndOver;

    /// Its name in scene files, on the command line and in reports (serde
    /// spells the variants the same way, the command line
    /// takes it from here; a test in `cli::values` holds the three
    /// together).
    pub const fn name(self) -> &'static str {
        match self {
            PlannerKind::Mpaa => "mpaa",
            PlannerKind::DstarLite => "dstar-lite",
            PlannerKind::Astar => "astar",
            PlannerKind::UpAndOver => "seed",
        }
    }
}

impl std::fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The planner settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSettings {
    /// The algorithm.
    #[serde(default = "default_planner_kind")]
    pub algorithm: PlannerKind,
    /// A search gives up as unreachable after this many expansions.
    #[serde(default = "default_max_expansions")]
    pub max_expansions: u64,
    /// Distance the arm and body keep from everything known.
    #[serde(default = "default_margin")]
    pub margin: f64,
    /// Longest the arm holds still in one motion, simulated seconds,
    /// waiting for an obstacle that moves to clear the way, before the
    /// run's verdict (only where an obstacle moves, appears or vanishes:
    /// a still world does not change by waiting).
    #[serde(default = "default_max_hold_s")]
    pub max_hold_s: f64,
    /// Whether the planner's first search is guided by the free-space
    /// cost-to-go (exact with nothing but the table in the way) rather
    /// than the straight-line bound; unset: for `mpaa` and not for the
    /// others (`astar` is the baseline; `dstar-lite` searches from the
    /// goal, so a cost to the goal cannot guide it; `seed` climbs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_space_heuristic: Option<bool>,
}

impl PlannerSettings {
    /// Whether [`PlannerSettings::free_space_heuristic`] is on for `kind`.
    pub fn uses_free_space(&self, kind: PlannerKind) -> bool {
        let can = matches!(kind, PlannerKind::Mpaa | PlannerKind::Astar);
        can && self
            .free_space_heuristic
            .unwrap_or(kind == PlannerKind::Mpaa)
    }
}

fn default_max_hold_s() -> f64 {
    10.0
}

fn default_margin() -> f64 {
    0.01
}

fn default_planner_kind() -> PlannerKind {
    PlannerKind::Mpaa
}
fn default_max_expansions() -> u64 {
    2_000_000
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            algorithm: default_planner_kind(),
            max_expansions: default_max_expansions(),
            margin: default_margin(),
            max_hold_s: default_max_hold_s(),
            free_space_heuristic: None,
        }
    }
}
