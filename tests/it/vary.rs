//! `sweep --vary`: drawn values reproducible and in range, the same with
//! any `--jobs` and across shards and merge, carried by rows (JSON and
//! CSV), changing the run, absent without the flag, and bad input.

use crate::util::{batch_command, run, without_timing};
use std::path::{Path, PathBuf};

/// A one-box sweep of the seed scene with `extra` flags, written to `out`.
fn sweep(extra: &[&str], out: &Path) -> (i32, String, String) {
    run(batch_command()
        .args([
            "sweep",
            "scenes/seed.toml",
            "--planner",
            "mpaa",
            "--obstacles",
            "1",
            "--near-path",
            "0.05",
            "--size",
            "0.06..0.16",
        ])
        .args(extra)
        .arg("--out")
        .arg(out))
}

const VARY: [&str; 4] = [
    "--vary",
    "sensor.dropout=0..0.6",
    "--vary",
    "sensor.latency_steps=0..2",
];

#[test]
fn drawn_values_are_reproducible_in_range_and_survive_jobs_shards_and_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let p = |n: &str| -> PathBuf { tmp.path().join(n) };
    let base = ["--layouts", "4", "--seed", "10"];
    let with = |more: &[&str]| -> Vec<String> {
        base.iter()
            .chain(VARY.iter())
            .chain(more.iter())
            .map(|s| s.to_string())
            .collect()
    };
    fn args(v: &[String]) -> Vec<&str> {
        v.iter().map(String::as_str).collect()
    }
    let csv = p("one.csv");
    let one = with(&["--jobs", "1", "--csv", csv.to_str().unwrap()]);
    let (code, out, err) = sweep(&args(&one), &p("one.json"));
    assert!(code <= 1, "{err}");
    assert!(
        out.contains("sensor.dropout") && out.contains("collided"),
        "{out}"
    );
    let (code, _, err) = sweep(&args(&with(&["--jobs", "2"])), &p("two.json"));
    assert!(code <= 1, "{err}");
    assert_eq!(
        without_timing(&p("one.json")),
        without_timing(&p("two.json"))
    );
    for k in ["1/2", "2/2"] {
        let (code, _, err) = sweep(
            &args(&with(&["--shard", k])),
            &p(&format!("s{}.json", &k[..1])),
        );
        assert!(code <= 1, "{err}");
    }
    let merged_csv = p("merged.csv");
    let (code, _, err) = run(batch_command()
        .arg("merge")
        .arg(p("s2.json"))
        .arg(p("s1.json"))
        .arg("--out")
        .arg(p("merged.json"))
        .arg("--csv")
        .arg(&merged_csv));
    assert!(code <= 1, "{err}");
    let full = without_timing(&p("one.json"));
    assert_eq!(full, without_timing(&p("merged.json")));

    // Every row carries its draws, within range, latency a whole number.
    let rows = full["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    let mut dropouts = Vec::new();
    for r in rows {
        let d = r["vary"]["sensor.dropout"].as_f64().unwrap();
        assert!((0.0..=0.6).contains(&d), "{r}");
        let l = r["vary"]["sensor.latency_steps"].as_u64().unwrap();
        assert!(l <= 2, "{r}");
        dropouts.push(d);
    }
    dropouts.dedup();
    assert!(
        dropouts.len() > 1,
        "each layout draws its own: {dropouts:?}"
    );
    assert_eq!(full["sweep"]["vary"][0]["field"], "sensor.dropout");

    // A row is reproducible alone: layout 2 of seed 10 is layout 0 of seed 12.
    let (_, _, err) = sweep(
        &args(
            &["--layouts", "1", "--seed", "12"]
                .iter()
                .chain(VARY.iter())
                .map(|s| s.to_string())
                .collect::<Vec<_>>(),
        ),
        &p("alone.json"),
    );
    let alone = without_timing(&p("alone.json"));
    let (a, b) = (&alone["rows"][0], &rows[2]);
    assert_eq!(a["vary"], b["vary"], "{err}");
    for k in [
        "outcome",
        "steps",
        "expansions",
        "collisions",
        "layout_seed",
    ] {
        assert_eq!(a[k], b[k], "{k}");
    }

    // The CSV has the draws as the last columns, and merge keeps them.
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with("layout,layout_seed,planner,"),
        "{header}"
    );
    assert!(
        header.ends_with(
            ",max_plan_motion,struck,holds,min_separation_m,under_margin_s,retreats,vary.sensor.dropout,vary.sensor.latency_steps"
        ),
        "{header}"
    );
    let first = text.lines().nth(1).unwrap();
    let d = rows[0]["vary"]["sensor.dropout"].as_f64().unwrap();
    let l = rows[0]["vary"]["sensor.latency_steps"].as_u64().unwrap();
    assert!(first.ends_with(&format!(",{d},{l}")), "{first}");
    let merged = std::fs::read_to_string(&merged_csv).unwrap();
    assert_eq!(merged.lines().next(), Some(header));
    assert_eq!(merged.lines().count(), text.lines().count());
}

#[test]
fn a_drawn_value_changes_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let (code, _, err) = sweep(
        &["--layouts", "3", "--seed", "0"],
        &tmp.path().join("plain.json"),
    );
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = sweep(
        &[
            "--layouts",
            "3",
            "--seed",
            "0",
            "--vary",
            "sensor.dropout=1..1",
        ],
        &tmp.path().join("blind.json"),
    );
    assert!(code <= 1, "{err}");
    let seen = |name: &str| -> Vec<u64> {
        without_timing(&tmp.path().join(name))["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["discovered_obstacles"].as_u64().unwrap())
            .collect()
    };
    assert!(seen("plain.json").iter().any(|&n| n > 0));
    assert_eq!(seen("blind.json"), [0, 0, 0], "dropout 1 senses nothing");
}

#[test]
fn without_vary_nothing_mentions_it() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("plain.csv");
    let (code, out, err) = sweep(
        &["--layouts", "2", "--csv", csv.to_str().unwrap()],
        &tmp.path().join("plain.json"),
    );
    assert_eq!(code, 0, "{err}");
    let json = std::fs::read_to_string(tmp.path().join("plain.json")).unwrap();
    assert!(
        !json.contains("vary") && !out.contains("collided"),
        "{json}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        text.lines()
            .next()
            .unwrap()
            .ends_with(",error,expanded_states,max_plan_expansions,max_plan_motion,struck,holds,min_separation_m,under_margin_s,retreats")
    );
    // Such a file (as written before --vary existed) still merges.
    let (code, _, err) = run(batch_command()
        .arg("merge")
        .arg(tmp.path().join("plain.json")));
    assert_eq!(code, 0, "{err}");
}

#[test]
fn bad_vary_is_one_line_naming_the_flag_and_field() {
    let tmp = tempfile::tempdir().unwrap();
    for (spec, says) in [
        ("sensor.nope=0..1", "sensor.nope"),
        ("sensor.model=0..1", "sensor.model"),
        ("name=0..1", "name"),
        ("sensor.dropout=0.5..0.1", "sensor.dropout"),
        ("sensor.dropout=0..2", "sensor.dropout"),
        ("sensor.dropout", "sensor.dropout"),
        ("sensor.dropout=x..1", "sensor.dropout"),
        ("sensor.latency_steps=0..1.5", "sensor.latency_steps"),
        // Valid for the scene, but too short a range for the margin.
        ("sensor.range=0.01..0.2", "sensor.range"),
    ] {
        let out = tmp.path().join("never.json");
        let (code, stdout, err) = sweep(&["--layouts", "2", "--vary", spec], &out);
        assert_eq!(code, 2, "{spec}: {err}");
        assert!(stdout.is_empty(), "{spec}: {stdout}");
        assert_eq!(err.trim_end().lines().count(), 1, "{spec}: {err}");
        assert!(
            err.contains("--vary") && err.contains(says),
            "{spec}: {err}"
        );
        assert!(!out.exists(), "{spec}");
    }
}
