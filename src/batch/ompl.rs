//! A sweep as an OMPL benchmark log (`sweep --ompl-log`, `merge
//! --ompl-log`): the text format that OMPL's `Benchmark` class and MoveIt's
//! benchmark tools write, and that `ompl_benchmark_statistics` turns into
//! the SQLite database Planner Arena and OMPL's plotting scripts read. The
//! grammar is in OMPL's `doc/markdown/benchmark.md`; where it and the
//! parser disagree, this follows the parser (`ompl/_benchmark_statistics.py`),
//! since the parser is what reads the file.
//!
//! The sweep is one experiment, each planner one planner entry and each
//! (layout, planner) run one line. The parser is strict about layout and
//! loose about content, so the rules it imposes are kept here:
//! single-word experiment and host names (it keeps only the last word),
//! property names without spaces (it joins their words), every value
//! followed by `"; "` (it splits on that), and `nan`, `inf` or nothing for
//! a value that does not exist (it stores those as NULL).

use super::result::SweepResult;
use super::round_trip::quantize;
use super::stats::RunRow;
use crate::planning::PlannerId;
use crate::report::RunOutcome;
use std::fmt::Write as _;

/// Where and when the experiment ran: what the log states about it that
/// the sweep's result does not carry.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// The machine (`Running on HOST`).
    pub host: String,
    /// When the experiment started (`Starting at DATE`), as text.
    pub started: String,
}

impl Provenance {
    /// This machine, now (UTC, to the second).
    pub fn here_and_now() -> Self {
        Self {
            host: host_name(),
            started: jiff::Timestamp::now()
                .round(jiff::Unit::Second)
                .map_or_else(|_| jiff::Timestamp::now().to_string(), |t| t.to_string()),
        }
    }
}

/// The machine's host name: the kernel's, else the shell's `HOSTNAME` or
/// Windows' `COMPUTERNAME`, else `unknown`. Read from `/proc` rather than
/// through a crate, since the log only labels the experiment with it.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .or_else(|| std::env::var("COMPUTERNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".to_string())
}

/// The outcomes in the order of the log's `outcome` enum: a run's
/// `outcome` value is its index here ([`enum_value`]).
pub const OUTCOMES: [RunOutcome; 6] = [
    RunOutcome::Placed,
    RunOutcome::Unreachable,
    RunOutcome::GaveUp,
    RunOutcome::Blocked,
    RunOutcome::GraspFailed,
    RunOutcome::Rejected,
];

/// A run's `outcome` value in the log. A match, not a search of
/// [`OUTCOMES`], so that a new outcome does not compile until it has a
/// value.
pub const fn enum_value(outcome: RunOutcome) -> usize {
    match outcome {
        RunOutcome::Placed => 0,
        RunOutcome::Unreachable => 1,
        RunOutcome::GaveUp => 2,
        RunOutcome::Blocked => 3,
        RunOutcome::GraspFailed => 4,
        RunOutcome::Rejected => 5,
    }
}

/// The per-run properties: name, OMPL type, and the value of a row
/// (`None`: the run has none). `time` and `solved` are the two that
/// Planner Arena and OMPL's views are built on; OMPL's `time` is planning
/// time, so it is the planner's wall time, and the run's own wall time is
/// `wall_time`.
type Property = (&'static str, &'static str, fn(&RunRow) -> Option<String>);

const PROPERTIES: [Property; 18] = [
    ("time", "REAL", |r| real(r.plan_time_s)),
    ("solved", "BOOLEAN", |r| {
        Some(u8::from(r.reached).to_string())
    }),
    ("outcome", "ENUM", |r| {
        Some(enum_value(r.outcome).to_string())
    }),
    ("steps", "INTEGER", |r| Some(r.steps.to_string())),
    ("replans", "INTEGER", |r| Some(r.replans.to_string())),
    ("expansions", "INTEGER", |r| Some(r.expansions.to_string())),
    ("replan_expansions", "INTEGER", |r| {
        Some(r.replan_expansions.to_string())
    }),
    ("expanded_states", "INTEGER", |r| {
        Some(r.expanded_states.to_string())
    }),
    ("max_plan_expansions", "INTEGER", |r| {
        Some(r.max_plan_expansions.to_string())
    }),
    ("collisions", "INTEGER", |r| Some(r.collisions.to_string())),
    ("discovered_obstacles", "INTEGER", |r| {
        Some(r.discovered_obstacles.to_string())
    }),
    ("obstacles", "INTEGER", |r| Some(r.obstacles.to_string())),
    ("path_length", "REAL", |r| real(r.path_length_m)),
    ("placement_error", "REAL", |r| {
        r.placement_error_m.and_then(real)
    }),
    ("sim_time", "REAL", |r| real(r.sim_time_s)),
    ("wall_time", "REAL", |r| real(r.wall_time_s)),
    ("layout", "INTEGER", |r| Some(r.layout.to_string())),
    ("layout_seed", "INTEGER", |r| {
        Some(r.layout_seed.to_string())
    }),
];

/// A real number as the log spells it: Rust's shortest round-trip
/// decimal, so that the database holds exactly the sweep's double; `None`
/// for NaN and infinities, which the parser cannot store as numbers.
fn real(x: f64) -> Option<String> {
    x.is_finite().then(|| x.to_string())
}

/// One word: the parser keeps only the last whitespace-separated word of
/// the experiment's and the host's names.
fn word(s: &str) -> String {
    let w: String = s
        .trim()
        .chars()
        .map(|c| if c.is_whitespace() { '_' } else { c })
        .collect();
    if w.is_empty() { "unknown".into() } else { w }
}

/// The benchmark log of `result`, ran where and when `provenance` says.
pub fn benchmark_log(result: &SweepResult, provenance: &Provenance) -> String {
    let spec = &result.sweep;
    let mut log = String::new();
    // Writing into a String cannot fail.
    let mut line = |text: &str| {
        log.push_str(text);
        log.push('\n');
    };
    line(&format!("armtwin version {}", word(&spec.armtwin_version)));
    line(&format!("Experiment {}", word(&spec.scene)));

    let mut properties = vec![
        ("layouts", "INTEGER", spec.layouts.to_string()),
        ("obstacles", "INTEGER", spec.obstacles.to_string()),
        ("size_min", "REAL", spec.size.min.to_string()),
        ("size_max", "REAL", spec.size.max.to_string()),
        ("clearance", "REAL", spec.clearance.to_string()),
    ];
    if let Some(d) = spec.near_path {
        properties.push(("near_path", "REAL", d.to_string()));
    }
    line(&format!("{} experiment properties", properties.len()));
    for (name, ty, value) in &properties {
        line(&format!("{name} {ty} = {value}"));
    }
    line(&format!("Running on {}", word(&provenance.host)));
    line(&format!("Starting at {}", provenance.started.trim()));

    // The setup: what identifies the sweep, for a reader of the database.
    line("<<<|");
    let one_line = |s: &str| s.replace(['\n', '\r'], " ");
    line(&format!("scene: {}", one_line(&spec.scene)));
    line(&format!("scene file: {}", one_line(&result.scene_file)));
    line(&format!("scene fingerprint: {}", spec.scene_fingerprint));
    line(&format!("sensor: {}", spec.sensor));
    let planners: Vec<&str> = spec.planners.iter().map(|p| p.name()).collect();
    line(&format!("planners: {}", planners.join(", ")));
    line(&format!(
        "layouts: {} (seeds {} to {}), {} boxes of {} m, clearance {} m{}",
        spec.layouts,
        spec.seed,
        spec.seed
            .wrapping_add(spec.layouts.saturating_sub(1) as u64),
        spec.obstacles,
        spec.size,
        spec.clearance,
        spec.near_path
            .map_or(String::new(), |d| format!(", within {d} m of the line A-B"))
    ));
    if let Some(shard) = result.shard {
        line(&format!("shard: {shard}"));
    }
    line(&format!("armtwin {}", one_line(&spec.armtwin_version)));
    line("|>>>");

    line(&format!("{} is the random seed", spec.seed));
    // armtwin bounds a search by expansions (the scene's
    // planner.max_expansions), not by time or memory: 0 says "none".
    line("0 seconds per run");
    line("0 MB per run");
    let runs_of = |p: PlannerId| result.rows.iter().filter(move |r| r.planner == p);
    let per_planner = spec
        .planners
        .iter()
        .map(|p| runs_of(p.clone()).count())
        .max()
        .unwrap_or(0);
    line(&format!("{per_planner} runs per planner"));
    // Runs go in parallel and shards on other machines, so the elapsed
    // time is not known here: this is the runs' wall time summed.
    let total = quantize(result.rows.iter().map(|r| r.wall_time_s).sum());
    line(&format!(
        "{} seconds spent to collect the data",
        real(total).unwrap_or_else(|| "0".into())
    ));
    line("1 enum type");
    let names: Vec<&str> = OUTCOMES.iter().map(|o| o.name()).collect();
    line(&format!("outcome|{}", names.join("|")));

    line(&format!("{} planners", spec.planners.len()));
    for planner in &spec.planners {
        line(planner.name());
        line("0 common properties");
        line(&format!("{} properties for each run", PROPERTIES.len()));
        for (name, ty, _) in &PROPERTIES {
            line(&format!("{name} {ty}"));
        }
        line(&format!("{} runs", runs_of(planner.clone()).count()));
        for row in runs_of(planner.clone()) {
            let mut text = String::new();
            for (_, _, value) in &PROPERTIES {
                let _ = write!(text, "{}; ", value(row).unwrap_or_default());
            }
            line(&text);
        }
        line(".");
    }
    log
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enum_values_index_the_enum_line() {
        for (i, &o) in OUTCOMES.iter().enumerate() {
            assert_eq!(enum_value(o), i, "{o}");
        }
    }

    #[test]
    fn missing_values_are_empty_and_words_are_one() {
        assert_eq!(real(f64::NAN), None);
        assert_eq!(real(f64::INFINITY), None);
        assert_eq!(real(0.1), Some("0.1".into()));
        assert_eq!(word(" my host "), "my_host");
        assert_eq!(word(""), "unknown");
    }
}
