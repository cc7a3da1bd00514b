//! What a sweep prints when it ends: the summary line, the table per
//! planner, the runs not placed and the slow ones, then the rates table.

use crate::batch::bins;
use crate::batch::generate;
use crate::batch::result::{SweepResult, SweepSpec};
use crate::batch::stats::{self, PlannerStats, RunRow};
use crate::report::RunOutcome;
use std::fmt::{self, Write as _};

/// Most slow runs the summary names per planner.
const SLOW_LISTED: usize = 5;

/// The summary's lines on `stats`' slow runs among `rows`: how many, then
/// the slowest by their largest plan (nothing when none is slow).
fn slow_runs(stats: &PlannerStats, rows: &[RunRow]) -> String {
    let mut slow: Vec<&RunRow> = rows
        .iter()
        .filter(|r| r.planner == stats.planner && r.is_slow())
        .collect();
    if slow.is_empty() {
        return String::new();
    }
    slow.sort_by_key(|r| (std::cmp::Reverse(r.max_plan_expansions), r.layout));
    let mut out = format!(
        "{}: {} slow run(s), with a plan of {} expansions or more{}:\n",
        stats.planner,
        slow.len(),
        stats::SLOW_PLAN,
        if slow.len() > SLOW_LISTED {
            format!(" (the {SLOW_LISTED} slowest)")
        } else {
            String::new()
        }
    );
    for r in slow.iter().take(SLOW_LISTED) {
        let _ = writeln!(
            out,
            "  layout {} (seed {}): {}, {}",
            r.layout,
            r.layout_seed,
            r.outcome,
            slow_line(r)
        );
    }
    out
}

/// What made a run slow: `1545362 expansions, 815738 in one plan (to B)`.
pub(super) fn slow_line(r: &RunRow) -> String {
    format!(
        "{} expansions, {} in one plan ({})",
        r.expansions,
        r.max_plan_expansions,
        r.max_plan_motion.as_deref().unwrap_or("-")
    )
}

/// What the obstacles of `s` are, as the summary line names them:
/// `boxes`, or the shapes drawn (`box/cylinder obstacles`) and their tilt.
fn obstacles_of(s: &SweepSpec) -> String {
    if s.shapes == [generate::ShapeKind::Box] && s.tilt_deg == 0.0 {
        return "boxes".into();
    }
    let names: Vec<&str> = s.shapes.iter().map(|k| k.name()).collect();
    let tilt = if s.tilt_deg > 0.0 {
        format!(" tilted up to {} deg", s.tilt_deg)
    } else {
        String::new()
    };
    format!("{} obstacles{tilt}", names.join("/"))
}

impl fmt::Display for SweepResult {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.sweep;
        let part = self
            .shard
            .map_or(String::new(), |sh| format!(", shard {sh}"));
        writeln!(
            f,
            "sweep {}: {} layouts (seeds {}-{}{part}) of {} {} {} m, clearance {} m{}{}; {} sensor",
            s.scene,
            s.layouts,
            s.seed,
            s.seed.wrapping_add(s.layouts.saturating_sub(1) as u64),
            s.obstacles,
            obstacles_of(s),
            s.size,
            s.clearance,
            s.near_path
                .map_or(String::new(), |d| format!(", within {d} m of the line A-B")),
            s.speed.map_or(String::new(), |v| format!(
                ", and {} {} at {v} m/s",
                s.moving,
                match s.aim {
                    generate::Aim::Line => "crossing that line",
                    generate::Aim::Arm => "aimed at the arm",
                }
            )),
            s.sensor
        )?;
        let header = [
            "planner",
            "runs",
            "success",
            "unreachable",
            "collisions",
            "steps p50/p95/max",
            "replans p50/p95/max",
            "expansions p50/p95/max",
            "plan ms p50/p95/max",
        ];
        let triple = |d: &Option<stats::Distribution<u64>>| {
            d.as_ref().map_or("-".to_string(), |d| {
                format!("{}/{}/{}", d.p50, d.p95, d.max)
            })
        };
        let rows: Vec<[String; 9]> = self
            .stats
            .iter()
            .map(|p| {
                [
                    p.planner.to_string(),
                    p.runs.to_string(),
                    format!("{:.1}%", 100.0 * p.success_rate),
                    p.unreachable.to_string(),
                    p.collisions.to_string(),
                    triple(&p.steps),
                    triple(&p.replans),
                    triple(&p.expansions),
                    p.plan_time_s.as_ref().map_or("-".to_string(), |d| {
                        format!("{:.0}/{:.0}/{:.0}", d.p50 * 1e3, d.p95 * 1e3, d.max * 1e3)
                    }),
                ]
            })
            .collect();
        f.write_str(&crate::batch::text_table(&header, &rows, 1..header.len()))?;
        for p in &self.stats {
            let others: Vec<String> = p
                .outcomes
                .iter()
                .filter(|(o, _)| **o != RunOutcome::Placed)
                .map(|(o, n)| format!("{o} {n}"))
                .collect();
            if !others.is_empty() {
                writeln!(f, "{}: not placed: {}", p.planner, others.join(", "))?;
            }
            f.write_str(&slow_runs(p, &self.rows))?;
            if p.runs_with_retreats > 0 {
                writeln!(
                    f,
                    "{}: backed away from an obstacle within the margin in {} runs",
                    p.planner, p.runs_with_retreats
                )?;
            }
            if p.runs_with_holds > 0 || p.struck > 0 {
                writeln!(
                    f,
                    "{}: held still in {} runs, struck while holding {} time(s)",
                    p.planner, p.runs_with_holds, p.struck
                )?;
            }
            if let (Some(least), Some(under)) = (p.min_separation_m, &p.under_margin_s) {
                writeln!(
                    f,
                    "{}: closest a moving obstacle came: {:.1} mm; within the margin in {} runs (p50/p95/max {:.2}/{:.2}/{:.2} s)",
                    p.planner,
                    least * 1e3,
                    p.runs_under_margin,
                    under.p50,
                    under.p95,
                    under.max
                )?;
            }
        }
        f.write_str(&bins::rates_table(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::sweep::run::blank_row;
    use crate::twin::RunOptions;

    #[test]
    fn the_summary_names_the_slow_runs_slowest_first() {
        let row = |layout: usize, largest: u64| RunRow {
            expansions: largest + 1000,
            max_plan_expansions: largest,
            max_plan_motion: Some("to B".into()),
            outcome: RunOutcome::Blocked,
            ..blank_row(
                &RunOptions::from_scene(&generate::default_scene()),
                layout,
                100 + layout as u64,
            )
        };
        let mut rows: Vec<RunRow> = (0..9).map(|i| row(i, 300 * i as u64)).collect();
        rows.push(row(9, stats::SLOW_PLAN));
        rows.push(row(10, 815_738));
        let planner = rows[0].planner.clone();
        let stats = stats::planner_stats(&rows, std::slice::from_ref(&planner));
        assert_eq!(stats[0].slow_runs, 2);
        assert_eq!(
            slow_runs(&stats[0], &rows),
            format!(
                "{planner}: 2 slow run(s), with a plan of 50000 expansions or more:\n  \
                 layout 10 (seed 110): blocked, 816738 expansions, 815738 in one plan (to B)\n  \
                 layout 9 (seed 109): blocked, 51000 expansions, 50000 in one plan (to B)\n"
            )
        );
        rows.truncate(9);
        assert_eq!(slow_runs(&stats[0], &rows), "");
    }
}
