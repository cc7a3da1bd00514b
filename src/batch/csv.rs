//! One CSV row per run, for spreadsheets and pandas, written by the `csv`
//! crate (RFC 4180 quoting) from [`CsvRow`], whose fields are the columns
//! in order.

use super::stats::RunRow;
use crate::report::RunOutcome;
use serde::{Serialize, Serializer};
use std::collections::BTreeSet;

/// The column names, in order.
/// New columns go last, so that readers by position keep working.
pub const COLUMNS: [&str; 26] = [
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
    "max_plan_expansions",
    "max_plan_motion",
    "struck",
    "holds",
    "min_separation_m",
    "under_margin_s",
    "retreats",
];

/// One run as a CSV line: [`RunRow`]'s fields in [`COLUMNS`]' order (a
/// test holds the two together). Its own type because the JSON rows keep
/// `expanded_states` and the largest plan next to the other expansion
/// counts, where the CSV, which gained them later, has them last.
#[derive(Debug, Serialize)]
pub struct CsvRow<'a> {
    layout: usize,
    layout_seed: u64,
    planner: &'a str,
    reached: bool,
    outcome: RunOutcome,
    steps: u64,
    replans: u64,
    expansions: u64,
    replan_expansions: u64,
    collisions: u64,
    discovered_obstacles: u64,
    obstacles: u64,
    path_length_m: Decimal,
    placement_error_m: Option<Decimal>,
    sim_time_s: Decimal,
    plan_time_s: Decimal,
    wall_time_s: Decimal,
    error: &'a str,
    expanded_states: u64,
    max_plan_expansions: u64,
    max_plan_motion: &'a str,
    struck: u64,
    holds: u64,
    min_separation_m: Option<Decimal>,
    under_margin_s: Option<Decimal>,
    retreats: u64,
}

impl<'a> From<&'a RunRow> for CsvRow<'a> {
    fn from(r: &'a RunRow) -> Self {
        Self {
            layout: r.layout,
            layout_seed: r.layout_seed,
            planner: r.planner.name(),
            reached: r.reached,
            outcome: r.outcome,
            steps: r.steps,
            replans: r.replans,
            expansions: r.expansions,
            replan_expansions: r.replan_expansions,
            collisions: r.collisions,
            discovered_obstacles: r.discovered_obstacles,
            obstacles: r.obstacles,
            path_length_m: Decimal(r.path_length_m),
            placement_error_m: r.placement_error_m.map(Decimal),
            sim_time_s: Decimal(r.sim_time_s),
            plan_time_s: Decimal(r.plan_time_s),
            wall_time_s: Decimal(r.wall_time_s),
            error: r.error.as_deref().unwrap_or(""),
            expanded_states: r.expanded_states,
            max_plan_expansions: r.max_plan_expansions,
            max_plan_motion: r.max_plan_motion.as_deref().unwrap_or(""),
            struck: r.struck,
            holds: r.holds,
            min_separation_m: r.min_separation_m.map(Decimal),
            under_margin_s: r.under_margin_s.map(Decimal),
            retreats: r.retreats,
        }
    }
}

/// A number written as Rust's `Display` writes it (`8`, `0.0000001`):
/// the csv crate's own float format (`8.0`, `1e-7`) would change the cells
/// that files written before it have.
#[derive(Debug, Clone, Copy)]
struct Decimal(f64);

impl Serialize for Decimal {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&self.0)
    }
}

/// The CSV text: a header line, then one line per row; empty cells for
/// missing values, text quoted only where it holds a comma, quote or line
/// break. Rows of a `sweep --vary` gain a column `vary.FIELD` per varied
/// field after [`COLUMNS`], in the order of the field paths.
pub fn rows(rows: &[RunRow]) -> String {
    let mut bytes = Vec::new();
    // Writing into memory cannot fail.
    write_rows(rows, &mut bytes).expect("CSV into memory");
    String::from_utf8(bytes).expect("CSV of UTF-8 text is UTF-8")
}

/// [`rows`], written to `to` a row at a time (a long sweep's CSV is tens
/// of megabytes, not worth holding whole).
pub fn write_rows(rows: &[RunRow], to: &mut impl std::io::Write) -> std::io::Result<()> {
    let writer = || {
        csv::WriterBuilder::new()
            .has_headers(false)
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(Vec::new())
    };
    let varied: BTreeSet<&str> = rows
        .iter()
        .flat_map(|r| r.vary.keys().map(String::as_str))
        .collect();
    let mut out = writer();
    // Written explicitly: serde's header would be missing with no rows.
    // Writing into memory cannot fail, nor can these plain fields.
    let mut header: Vec<String> = COLUMNS.iter().map(|c| c.to_string()).collect();
    header.extend(varied.iter().map(|f| format!("vary.{f}")));
    out.write_record(&header).expect("CSV into memory");
    to.write_all(&out.into_inner().expect("CSV into memory"))?;
    for r in rows {
        // Each row on its own writer, so that the varied cells (plain
        // numbers, never quoted) can follow serde's fields on its line.
        let mut line = writer();
        line.serialize(CsvRow::from(r)).expect("CSV into memory");
        let mut line = line.into_inner().expect("CSV into memory");
        if !varied.is_empty() {
            line.pop();
            for f in &varied {
                line.push(b',');
                if let Some(v) = r.vary.get(*f) {
                    line.extend_from_slice(v.to_string().as_bytes());
                }
            }
            line.push(b'\n');
        }
        to.write_all(&line)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(error: Option<&str>) -> RunRow {
        RunRow {
            layout: 3,
            layout_seed: 7,
            planner: crate::scene::PlannerKind::DstarLite.into(),
            reached: false,
            outcome: RunOutcome::Rejected,
            steps: 0,
            replans: 0,
            expansions: 0,
            replan_expansions: 0,
            expanded_states: 0,
            max_plan_expansions: 0,
            max_plan_motion: None,
            collisions: 0,
            struck: 0,
            holds: 0,
            retreats: 0,
            min_separation_m: None,
            under_margin_s: None,
            discovered_obstacles: 0,
            obstacles: 2,
            path_length_m: 8.0,
            placement_error_m: None,
            max_tracking_error_m: None,
            sim_time_s: 1e-7,
            plan_time_s: 0.5,
            wall_time_s: 0.0,
            error: error.map(str::to_string),
            vary: Default::default(),
        }
    }

    #[test]
    fn header_is_the_columns_and_numbers_keep_their_spelling() {
        let text = rows(&[row(None), row(Some("a, \"b\""))]);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], COLUMNS.join(","));
        assert_eq!(
            lines[1],
            "3,7,dstar-lite,false,rejected,0,0,0,0,0,0,2,8,,0.0000001,0.5,0,,0,0,,0,0,,,0"
        );
        assert!(
            lines[2].ends_with(",\"a, \"\"b\"\"\",0,0,,0,0,,,0"),
            "{}",
            lines[2]
        );
        assert!(text.ends_with('\n') && !text.contains('\r'));
    }

    #[test]
    fn varied_fields_are_columns_after_the_others() {
        use crate::batch::vary::Drawn;
        let mut r = row(Some("x\ny"));
        r.vary.insert("sensor.latency_steps".into(), Drawn::Int(2));
        r.vary.insert("body.mass".into(), Drawn::Float(0.25));
        let text = rows(&[r]);
        let mut lines = text.lines();
        let header = lines.next().unwrap();
        assert_eq!(
            header,
            format!(
                "{},vary.body.mass,vary.sensor.latency_steps",
                COLUMNS.join(",")
            )
        );
        assert!(text.ends_with("\",0,0,,0,0,,,0,0.25,2\n"), "{text}");
    }

    #[test]
    fn the_row_type_has_the_columns_in_order() {
        let mut out = csv::Writer::from_writer(Vec::new());
        out.serialize(CsvRow::from(&row(None))).unwrap();
        let text = String::from_utf8(out.into_inner().unwrap()).unwrap();
        assert_eq!(text.lines().next(), Some(COLUMNS.join(",").as_str()));
    }
}
