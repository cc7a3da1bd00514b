//! One CSV row per run, for spreadsheets and pandas.

use super::stats::RunRow;
use std::fmt::Write as _;

/// The column names, in order.
/// New columns go last, so that readers by position keep working.
pub const COLUMNS: [&str; 19] = [
    "layout",
    "layout_seed",
    "planner",
    "reached",
    "outcome",
    "steps",
    "replans",
    "expansions",
    "replan_expansions",
    "collisions",
    "discovered_obstacles",
    "obstacles",
    "path_length_m",
    "placement_error_m",
    "sim_time_s",
    "plan_time_s",
    "wall_time_s",
    "error",
    "expanded_states",
];

/// The CSV text (RFC 4180: a header line, then one line per row; empty
/// cells for missing values).
pub fn rows(rows: &[RunRow]) -> String {
    let mut out = COLUMNS.join(",");
    out.push('\n');
    for r in rows {
        let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
        let cells = [
            r.layout.to_string(),
            r.layout_seed.to_string(),
            field(r.planner.name()),
            r.reached.to_string(),
            field(r.outcome.name()),
            r.steps.to_string(),
            r.replans.to_string(),
            r.expansions.to_string(),
            r.replan_expansions.to_string(),
            r.collisions.to_string(),
            r.discovered_obstacles.to_string(),
            r.obstacles.to_string(),
            r.path_length_m.to_string(),
            opt(r.placement_error_m),
            r.sim_time_s.to_string(),
            r.plan_time_s.to_string(),
            r.wall_time_s.to_string(),
            field(r.error.as_deref().unwrap_or("")),
            r.expanded_states.to_string(),
        ];
        let _ = writeln!(out, "{}", cells.join(","));
    }
    out
}

/// A text cell, quoted when it holds a comma, quote or line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quotes_only_what_needs_it() {
        assert_eq!(field("astar"), "astar");
        assert_eq!(field("a, \"b\""), "\"a, \"\"b\"\"\"");
    }
}
