//! `check`'s summary table for a terminal: one row per scene, then a
//! count of the verdicts.

use super::CheckSummary;
use crate::batch::{human_duration, text_table};
use crate::report::RunReport;
use std::fmt::Write as _;

/// The summary table, one row per scene, then a count.
pub(crate) fn table(summary: &CheckSummary) -> String {
    let header = [
        "scene",
        "verdict",
        "steps",
        "replans",
        "expansions",
        "collisions",
        "placement mm",
        "calibration mm",
        "reason",
    ];
    let mm = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.2}", v * 1e3));
    let rows: Vec<[String; 9]> = summary
        .scenes
        .iter()
        .map(|s| {
            let r = s.report.as_ref();
            let num = |f: fn(&RunReport) -> u64| r.map_or("-".to_string(), |r| f(r).to_string());
            let reasons = s.all_reasons();
            let reason = if reasons.is_empty() {
                s.note.clone().unwrap_or_default()
            } else {
                reasons.join("; ")
            };
            [
                s.name.clone(),
                s.verdict.word().to_string(),
                num(|r| r.steps),
                num(|r| r.replans),
                num(|r| r.expansions),
                num(|r| r.collisions),
                mm(r.and_then(|r| r.placement_error_m)),
                mm(r.and_then(|r| r.calibration_error_m)),
                reason,
            ]
        })
        .collect();
    // Names and words left, numbers right, the reason last and left.
    let mut out = text_table(&header, &rows, 2..8);
    let _ = writeln!(
        out,
        "{} scenes: {} passed, {} failed, {} bad input ({} wall)",
        summary.scenes.len(),
        summary.passed,
        summary.failed,
        summary.bad_input,
        human_duration(summary.wall_time_s)
    );
    out
}

impl std::fmt::Display for CheckSummary {
    /// The summary table, one row per scene, then a count.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&table(self))
    }
}
