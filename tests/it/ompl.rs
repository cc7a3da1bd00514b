//! `sweep --ompl-log` and `merge --ompl-log` through OMPL's own parser:
//! `ompl_benchmark_statistics` (pip package `ompl`, the version pinned in
//! `.ci/ompl-requirements.txt`) turns the log into its SQLite database, and
//! the database's `runs` table holds one row per run with the sweep's own
//! values, bit for bit.

use crate::util::batch_command;
use armtwin::batch::ompl::{self, Provenance};
use armtwin::batch::sweep::SweepResult;
use armtwin::report::RunOutcome;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The binary from the repository's root, outside any batch job.
fn armtwin(args: &[&str]) -> Output {
    batch_command()
        .args(args)
        .output()
        .expect("the armtwin binary runs")
}

fn ok(out: &Output) {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The OMPL venv's `bin/`, or `None` (a skip) outside CI; in CI its
/// absence fails.
pub(crate) fn ompl_bin() -> Option<PathBuf> {
    let found = std::env::var_os("OMPL_VENV")
        .map(|v| Path::new(&v).join("bin"))
        .filter(|bin| bin.join("ompl_benchmark_statistics").is_file());
    crate::util::outside_tool(
        found,
        "OMPL_VENV is unset or has no ompl_benchmark_statistics: \
         `pip install -r .ci/ompl-requirements.txt` in a venv (.ci/run does)",
    )
}

/// Dumps the database's tables as JSON, rows in insertion order.
const DUMP: &str = r#"
import json, sqlite3, sys
db = sqlite3.connect(sys.argv[1])
db.row_factory = sqlite3.Row
tables = ["experiments", "plannerConfigs", "enums", "runs"]
print(json.dumps({t: [dict(r) for r in db.execute(f"SELECT * FROM {t} ORDER BY rowid")] for t in tables}))
"#;

/// The log at `log` through `ompl_benchmark_statistics`, then its tables.
pub(crate) fn database(bin: &Path, log: &Path) -> Value {
    let db = log.with_extension("db");
    let out = Command::new(bin.join("ompl_benchmark_statistics"))
        .arg(log)
        .arg("-d")
        .arg(&db)
        .output()
        .expect("ompl_benchmark_statistics runs");
    assert!(
        out.status.success(),
        "ompl_benchmark_statistics: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let out = Command::new(bin.join("python"))
        .args(["-c", DUMP])
        .arg(&db)
        .output()
        .expect("the venv's python runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The database holds `result`: one experiment, its planners, the outcome
/// enum and one run per row with the row's values.
fn assert_holds(db: &Value, result: &SweepResult, host: &str) {
    let spec = &result.sweep;
    let experiments = db["experiments"].as_array().unwrap();
    assert_eq!(experiments.len(), 1, "{db}");
    let e = &experiments[0];
    assert_eq!(e["name"], spec.scene.as_str());
    assert_eq!(
        e["seed"],
        spec.seed.to_string(),
        "the seed is text in OMPL's schema"
    );
    assert_eq!(e["hostname"], host);
    assert_eq!(e["version"], format!("armtwin {}", spec.armtwin_version));
    let per_planner = result.rows.len() / spec.planners.len();
    assert_eq!(e["runcount"], per_planner);
    assert_eq!(e["layouts"], spec.layouts);
    assert_eq!(e["obstacles"], spec.obstacles);
    assert_eq!(e["clearance"], spec.clearance);
    assert_eq!(e["size_min"], spec.size.min);
    assert_eq!(e["size_max"], spec.size.max);
    let setup = e["setup"].as_str().unwrap();
    assert!(setup.contains(&spec.scene_fingerprint), "{setup}");

    let planners: Vec<&str> = db["plannerConfigs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    let names: Vec<&str> = spec.planners.iter().map(|p| p.name()).collect();
    assert_eq!(planners, names);
    let outcome_name = |v: &Value| -> String {
        db["enums"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["name"] == "outcome" && e["value"] == *v)
            .unwrap_or_else(|| panic!("no outcome enum value {v}"))["description"]
            .as_str()
            .unwrap()
            .to_string()
    };

    let runs = db["runs"].as_array().unwrap();
    assert_eq!(runs.len(), result.rows.len(), "one run per row");
    // The log lists runs planner by planner, in the result's row order.
    let expected = spec
        .planners
        .iter()
        .flat_map(|p| result.rows.iter().filter(move |r| r.planner == *p));
    for (run, row) in runs.iter().zip(expected) {
        let what = format!("layout {} {}: {run}", row.layout, row.planner);
        let planner = run["plannerid"].as_u64().unwrap() as usize;
        assert_eq!(planners[planner - 1], row.planner.name(), "{what}");
        assert_eq!(run["layout"], row.layout, "{what}");
        assert_eq!(run["layout_seed"], row.layout_seed, "{what}");
        assert_eq!(run["solved"], u8::from(row.reached), "{what}");
        assert_eq!(outcome_name(&run["outcome"]), row.outcome.name(), "{what}");
        assert_eq!(run["steps"], row.steps, "{what}");
        assert_eq!(run["replans"], row.replans, "{what}");
        assert_eq!(run["expansions"], row.expansions, "{what}");
        assert_eq!(run["replan_expansions"], row.replan_expansions, "{what}");
        assert_eq!(run["expanded_states"], row.expanded_states, "{what}");
        assert_eq!(
            run["max_plan_expansions"], row.max_plan_expansions,
            "{what}"
        );
        assert_eq!(run["collisions"], row.collisions, "{what}");
        assert_eq!(
            run["discovered_obstacles"], row.discovered_obstacles,
            "{what}"
        );
        assert_eq!(run["obstacles"], row.obstacles, "{what}");
        // Reals compare exactly: the log spells the shortest decimal that
        // reads back as the same double.
        assert_eq!(run["time"], row.plan_time_s, "{what}");
        assert_eq!(run["path_length"], row.path_length_m, "{what}");
        assert_eq!(run["sim_time"], row.sim_time_s, "{what}");
        assert_eq!(run["wall_time"], row.wall_time_s, "{what}");
        match row.placement_error_m {
            Some(x) => assert_eq!(run["placement_error"], x, "{what}"),
            None => assert!(run["placement_error"].is_null(), "{what}"),
        }
    }
}

fn result_of(path: &Path) -> SweepResult {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

const SWEEP: [&str; 9] = [
    "sweep",
    "scenes/seed.toml",
    "--layouts",
    "4",
    "--seed",
    "21",
    "--planner",
    "astar,dstar-lite",
    "--jobs=2",
];

#[test]
fn a_sweeps_log_reads_into_ompls_database_with_the_sweeps_values() {
    let Some(bin) = ompl_bin() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (log, json) = (dir.path().join("sweep.log"), dir.path().join("sweep.json"));
    let mut args = SWEEP.to_vec();
    args.extend(["--ompl-log", log.to_str().unwrap()]);
    args.extend(["--out", json.to_str().unwrap()]);
    let out = armtwin(&args);
    ok(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("ompl log: {}", log.display())),
        "{err}"
    );
    let result = result_of(&json);
    assert_eq!(result.rows.len(), 8);
    assert_holds(&database(&bin, &log), &result, &ompl::host_name());
}

#[test]
fn a_merges_log_holds_every_shards_runs() {
    let Some(bin) = ompl_bin() else { return };
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    for k in ["1/2", "2/2"] {
        let out = p(&format!("shard-{}.json", &k[..1]));
        let mut args = SWEEP.to_vec();
        args.extend(["--shard", k, "--out", &out]);
        ok(&armtwin(&args));
    }
    let (log, json) = (p("merged.log"), p("merged.json"));
    ok(&armtwin(&[
        "merge",
        &p("shard-1.json"),
        &p("shard-2.json"),
        "--ompl-log",
        &log,
        "--out",
        &json,
    ]));
    let result = result_of(Path::new(&json));
    assert_eq!(result.rows.len(), 8);
    assert_holds(
        &database(&bin, Path::new(&log)),
        &result,
        &ompl::host_name(),
    );
}

/// Rows a sweep of the shipped scene does not produce (a run not placed,
/// one that could not start, a time that is not a number) reach the
/// database as NULLs and their outcomes, and a host or experiment name
/// with spaces as one word.
#[test]
fn missing_values_are_nulls_in_ompls_database() {
    let Some(bin) = ompl_bin() else { return };
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("sweep.json");
    let mut args = SWEEP.to_vec();
    args.extend(["--out", json.to_str().unwrap()]);
    ok(&armtwin(&args));
    let mut result = result_of(&json);
    result.rows[1].reached = false;
    result.rows[1].outcome = RunOutcome::Unreachable;
    result.rows[1].placement_error_m = None;
    result.rows[2].reached = false;
    result.rows[2].outcome = RunOutcome::Rejected;
    result.rows[2].placement_error_m = None;
    result.rows[2].plan_time_s = f64::NAN;
    let provenance = Provenance {
        host: "build host".into(),
        started: "2026-01-02T03:04:05Z".into(),
    };
    let log = dir.path().join("edited.log");
    std::fs::write(&log, ompl::benchmark_log(&result, &provenance)).unwrap();
    let db = database(&bin, &log);
    let e = &db["experiments"][0];
    assert_eq!(e["date"], "2026-01-02T03:04:05Z");
    let nan_row = result.rows[2].clone();
    result.rows[2].plan_time_s = 0.0; // compared apart: NaN is NULL
    let runs = db["runs"].as_array().unwrap();
    let index = runs
        .iter()
        .position(|r| r["layout"] == nan_row.layout && r["plannerid"] == 1)
        .unwrap();
    assert!(runs[index]["time"].is_null(), "{}", runs[index]);
    let mut db = db.clone();
    db["runs"][index]["time"] = 0.0.into();
    assert_holds(&db, &result, "build_host");
}

#[test]
fn an_unwritable_log_is_one_line_exit_2_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let log = blocker.join("sweep.log");
    let mut args = SWEEP.to_vec();
    args[3] = "1";
    args.extend(["--ompl-log", log.to_str().unwrap()]);
    let out = armtwin(&args);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("armtwin:")).collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].contains(log.to_str().unwrap()), "{err}");
    assert!(!log.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no stray temporary file"
    );
}
