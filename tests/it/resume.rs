//! Sweeps that lose nothing: every finished run on disk as it finishes,
//! killed sweeps resumed to the uninterrupted result, requeued shards
//! carried on and merged, and files that are not this sweep's never
//! overwritten.

use crate::util::{batch_command, run, without_timing};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The sweep every test here runs (or a shard of it).
const SWEEP: &[&str] = &[
    "sweep",
    "scenes/seed.toml",
    "--layouts",
    "8",
    "--obstacles",
    "1",
    "--near-path",
    "0.05",
    "--size",
    "0.06..0.16",
    "--planner",
    "astar,mpaa",
];

/// The uninterrupted sweep's result, run once for all the tests here.
fn uninterrupted() -> &'static serde_json::Value {
    static FULL: OnceLock<serde_json::Value> = OnceLock::new();
    FULL.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("full.json");
        let (code, _, err) = run(batch_command().args(SWEEP).arg("--out").arg(&out));
        assert_eq!(code, 0, "{err}");
        without_timing(&out)
    })
}

/// The sweep into `dir/r.json` (rows in `dir/r.rows.jsonl`), started and
/// left running, one run at a time so that a signal finds it busy.
fn start(dir: &Path, extra: &[&str]) -> Child {
    batch_command()
        .args(SWEEP)
        .args(["--jobs", "1"])
        .args(extra)
        .arg("--out")
        .arg(dir.join("r.json"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until the rows file holds at least `n` rows.
fn wait_for_rows(rows: &Path, n: usize) {
    let until = Instant::now() + Duration::from_secs(120);
    loop {
        let lines = std::fs::read(rows)
            .map(|b| b.iter().filter(|&&c| c == b'\n').count())
            .unwrap_or(0);
        if lines > n {
            return;
        }
        assert!(
            Instant::now() < until,
            "{} never held {n} rows",
            rows.display()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn signal(child: &Child, name: &str) {
    let ok = std::process::Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -{name}");
}

/// Waits for `child`: its exit code (`None` if a signal killed it) and
/// stderr.
fn finish(child: Child) -> (Option<i32>, String) {
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Resumes the sweep in `dir` and returns its result without timings.
fn resume(dir: &Path, extra: &[&str]) -> (String, serde_json::Value) {
    let (code, _, err) = run(batch_command()
        .args(SWEEP)
        .args(extra)
        .arg("--resume")
        .arg("--out")
        .arg(dir.join("r.json")));
    assert_eq!(code, 0, "{err}");
    (err, without_timing(&dir.join("r.json")))
}

fn rows_of(dir: &Path) -> PathBuf {
    dir.join("r.rows.jsonl")
}

#[test]
fn a_sweep_stopped_by_sigterm_at_any_point_resumes_to_the_uninterrupted_result() {
    for after in [1, 6, 12] {
        let dir = tempfile::tempdir().unwrap();
        let child = start(dir.path(), &[]);
        wait_for_rows(&rows_of(dir.path()), after);
        signal(&child, "TERM");
        let (code, err) = finish(child);
        assert_eq!(code, Some(143), "after {after} rows: {err}");
        let last = err.trim_end().lines().last().unwrap_or("");
        assert!(
            last.starts_with("sweep: interrupted: ")
                && last.contains("of 16 runs done")
                && last.contains("--resume"),
            "after {after} rows: {err}"
        );
        // Outputs are whole or not there.
        assert!(!dir.path().join("r.json").exists());
        let status: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join("r.status.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(status["state"], "interrupted");
        assert_eq!(status["total"], 16);
        assert!(status["done"].as_u64().unwrap() >= after as u64);
        let (err, resumed) = resume(dir.path(), &[]);
        assert!(err.contains("resuming from"), "{err}");
        assert_eq!(&resumed, uninterrupted(), "after {after} rows");
        // The progress lines count the earlier process's runs, as the
        // status file does: `sweep: [done/16, rate/s, time left]`.
        let before = status["done"].as_u64().unwrap();
        let mut counts: Vec<u64> = err
            .lines()
            .filter_map(|l| l.strip_prefix("sweep: ["))
            .map(|l| l.split('/').next().unwrap().parse().unwrap())
            .collect();
        // Two workers may write their lines in either order.
        counts.sort_unstable();
        let expected: Vec<u64> = (before + 1..=16).collect();
        assert_eq!(counts, expected, "after {after} rows: {err}");
    }
}

#[test]
fn a_sweep_killed_mid_write_drops_the_half_row_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let rows = rows_of(dir.path());
    let child = start(dir.path(), &[]);
    wait_for_rows(&rows, 3);
    signal(&child, "KILL");
    let (code, _) = finish(child);
    assert_eq!(code, None, "killed");
    // What a kill in the middle of a write leaves: half a row, no newline.
    let mut bytes = std::fs::read(&rows).unwrap();
    let whole = bytes.iter().filter(|&&c| c == b'\n').count();
    bytes.extend_from_slice(br#"{"layout":7,"layout_seed":7,"planner":"mp"#);
    std::fs::write(&rows, &bytes).unwrap();
    let (err, resumed) = resume(dir.path(), &["--jobs", "2"]);
    assert!(err.contains("half-written"), "{err}");
    assert!(
        err.contains(&format!("{} of 16 runs done", whole - 1)),
        "{err}"
    );
    assert_eq!(&resumed, uninterrupted());
    // Every line of the file is whole again: one header, then a row per run.
    let text = std::fs::read_to_string(&rows).unwrap();
    assert!(text.ends_with('\n'));
    assert_eq!(text.lines().count(), 17);
    for line in text.lines().skip(1) {
        let row: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(row["layout"].as_u64().unwrap() < 8, "{line}");
    }
}

#[test]
fn two_sigints_stop_at_once_and_the_rows_still_resume() {
    let dir = tempfile::tempdir().unwrap();
    let child = start(dir.path(), &[]);
    wait_for_rows(&rows_of(dir.path()), 2);
    signal(&child, "INT");
    signal(&child, "INT");
    let (code, err) = finish(child);
    assert_eq!(code, Some(130), "{err}");
    assert!(!dir.path().join("r.json").exists());
    let (_, resumed) = resume(dir.path(), &[]);
    assert_eq!(&resumed, uninterrupted());
}

#[test]
fn rows_of_an_unfinished_or_other_sweep_are_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let rows = rows_of(dir.path());
    let child = start(dir.path(), &[]);
    wait_for_rows(&rows, 2);
    signal(&child, "TERM");
    assert_eq!(finish(child).0, Some(143));
    let before = std::fs::read(&rows).unwrap();
    let out = dir.path().join("r.json");
    let attempt = |extra: &[&str]| {
        run(batch_command()
            .args(SWEEP)
            .args(extra)
            .arg("--out")
            .arg(&out))
    };
    for (extra, says) in [
        (vec![], "add --resume"),
        (vec!["--resume", "--seed", "1"], "sweep.seed"),
        (vec!["--resume", "--sensor", "contact"], "sweep.sensor"),
        (
            vec!["--resume", "--planner", "dstar-lite"],
            "sweep.planners",
        ),
        (vec!["--resume", "--shard", "1/2"], "shard"),
        (
            vec!["--resume", "--vary", "sensor.noise_std=0..0.001"],
            "sweep.vary",
        ),
    ] {
        let (code, stdout, err) = attempt(&extra);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(stdout.is_empty(), "{extra:?}: {stdout}");
        let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("armtwin:")).collect();
        assert_eq!(errors.len(), 1, "{extra:?}: {err}");
        assert!(
            errors[0].contains("r.rows.jsonl") && errors[0].contains(says),
            "{extra:?}: {err}"
        );
        assert_eq!(std::fs::read(&rows).unwrap(), before, "{extra:?}");
        assert!(!out.exists());
    }
    // A file that is not a rows file is never taken for one.
    let notes = dir.path().join("notes.txt");
    std::fs::write(&notes, "my notes\n").unwrap();
    let (code, _, err) = attempt(&["--rows", notes.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("notes.txt") && err.contains("not overwritten"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "my notes\n");
    // --resume with nowhere to keep rows says so.
    let (code, _, err) = run(batch_command().args(SWEEP).arg("--resume"));
    assert_eq!(code, 2);
    assert!(err.contains("--resume") && err.contains("--rows"), "{err}");
}

#[test]
fn a_requeued_shard_resumes_and_the_merge_equals_the_unsharded_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let shard = |k: usize| dir.path().join(format!("s{k}.json"));
    // What a Slurm array task runs: the same command for every attempt,
    // the shard from the environment.
    let task = |k: usize| {
        let mut cmd = batch_command();
        cmd.args(SWEEP)
            .args(["--jobs", "1", "--resume", "--out"])
            .arg(shard(k))
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .env("SLURM_ARRAY_TASK_MIN", "1")
            .env("SLURM_ARRAY_TASK_COUNT", "3");
        cmd
    };
    // Task 2 is preempted once (SIGTERM, then requeued) and task 3 is
    // killed outright before it is rerun.
    for (k, kill) in [(2, "TERM"), (3, "KILL")] {
        let child = task(k)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        wait_for_rows(&dir.path().join(format!("s{k}.rows.jsonl")), 1);
        signal(&child, kill);
        let (code, err) = finish(child);
        assert!(code == Some(143) || code.is_none(), "{err}");
        assert!(!shard(k).exists());
    }
    for k in 1..=3 {
        let (code, _, err) = run(&mut task(k));
        assert_eq!(code, 0, "task {k}: {err}");
    }
    let merge = |files: &[PathBuf], extra: &[&str]| {
        run(batch_command()
            .arg("merge")
            .args(files)
            .args(extra)
            .arg("--out")
            .arg(dir.path().join("merged.json")))
    };
    let (code, _, err) = merge(&[shard(3), shard(1), shard(2)], &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        &without_timing(&dir.path().join("merged.json")),
        uninterrupted()
    );

    // Overlapping shards name both files; a missing one is named, and
    // merged around only when asked.
    let copy = dir.path().join("copy.json");
    std::fs::copy(shard(1), &copy).unwrap();
    let (code, _, err) = merge(&[shard(1), shard(2), copy.clone()], &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("copy.json") && err.contains("s1.json") && err.contains("overlap"),
        "{err}"
    );
    let (code, _, err) = merge(&[shard(1), shard(3)], &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("missing shard 2/3") && err.contains("--allow-partial"),
        "{err}"
    );
    let (code, _, err) = merge(&[shard(1), shard(3)], &["--allow-partial"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("without shard 2/3"), "{err}");
    let partial = without_timing(&dir.path().join("merged.json"));
    assert_eq!(
        partial["missing_shards"],
        serde_json::json!([{"index": 2, "count": 3}])
    );
    let layouts: Vec<u64> = partial["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["layout"].as_u64().unwrap())
        .collect();
    assert_eq!(layouts, [0, 0, 2, 2, 3, 3, 5, 5, 6, 6]);
}
