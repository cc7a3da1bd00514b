//! The docs' recipes run as printed: the Slurm job script and its merge
//! line, copied out of `docs/batch.md` and run in a shell with the array
//! variables set, a task stopped by SIGTERM and requeued, give the
//! unsharded sweep's CSV and plot. (That every documented command line
//! parses is the binary's own test, `src/cli/documented.rs`.)

use crate::util::{run, without_batch_vars};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The layout count the recipe runs with here, for the 1000 of docs/batch.md.
const LAYOUTS: &str = "24";

/// The job script of docs/batch.md (from `#!/bin/bash` to its last line)
/// and the merge line its comment gives, as printed.
fn recipe() -> (Vec<String>, String) {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/batch.md"))
            .unwrap();
    let lines: Vec<&str> = readme.lines().collect();
    let start = lines
        .iter()
        .position(|l| l.trim() == "#!/bin/bash")
        .expect("docs/batch.md has a job script");
    let script: Vec<String> = lines[start..]
        .iter()
        .take_while(|l| l.starts_with("    "))
        .map(|l| l.trim_start().to_string())
        .collect();
    let merge = script
        .iter()
        .find_map(|l| {
            l.strip_prefix('#')
                .map(str::trim_start)
                .filter(|l| l.starts_with("armtwin merge "))
        })
        .expect("the script's comment gives the merge line")
        .to_string();
    (script, merge)
}

/// The array's task ids (`#SBATCH --array=MIN-MAX`).
fn array(script: &[String]) -> (usize, usize) {
    let spec = script
        .iter()
        .find_map(|l| l.strip_prefix("#SBATCH --array="))
        .expect("an #SBATCH --array line");
    let spec = spec.split_whitespace().next().unwrap();
    let (a, b) = spec.split_once('-').unwrap();
    (a.parse().unwrap(), b.parse().unwrap())
}

/// A folder to run the recipe in, with the repository's `scenes/`.
fn workdir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes"),
        dir.path().join("scenes"),
    )
    .unwrap();
    dir
}

/// `bash -c TEXT` in `dir`, with the built armtwin first on `PATH` and
/// no batch variables but those given.
fn shell(dir: &Path, text: &str, vars: &[(&str, String)]) -> Command {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_armtwin"));
    let path = std::env::join_paths(
        std::iter::once(bin.parent().unwrap().to_path_buf())
            .chain(std::env::split_paths(&std::env::var_os("PATH").unwrap())),
    )
    .unwrap();
    let mut cmd = Command::new("bash");
    without_batch_vars(&mut cmd)
        .arg("-c")
        .arg(text)
        .current_dir(dir)
        .env("PATH", path)
        .envs(vars.iter().map(|(k, v)| (*k, v.as_str())));
    cmd
}

fn rows_in(path: &Path) -> usize {
    std::fs::read(path)
        .map(|b| b.iter().filter(|&&c| c == b'\n').count().saturating_sub(1))
        .unwrap_or(0)
}

/// The CSV's rows without the wall-clock columns.
fn csv_without_timing(path: &Path) -> Vec<Vec<String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let headers = reader.headers().unwrap().clone();
    let keep: Vec<usize> = (0..headers.len())
        .filter(|&i| !["plan_time_s", "wall_time_s"].contains(&&headers[i]))
        .collect();
    let pick = |r: &csv::StringRecord| keep.iter().map(|&i| r[i].to_string()).collect();
    let mut rows = vec![pick(&headers)];
    rows.extend(reader.records().map(|r| pick(&r.unwrap())));
    rows
}

/// The plot's pixels, but for the planning-time panel (the lower right
/// quarter), which is drawn from wall-clock times.
fn plot_without_timing(path: &Path) -> (u32, u32, Vec<u8>) {
    let image = image::open(path).unwrap().to_rgb8();
    let (w, h) = image.dimensions();
    let pixels = image
        .enumerate_pixels()
        .filter(|(x, y, _)| !(*x >= w / 2 && *y >= h / 2))
        .flat_map(|(_, _, p)| p.0)
        .collect();
    (w, h, pixels)
}

#[test]
fn the_readmes_job_array_and_merge_line_run_as_printed() {
    let (script, merge) = recipe();
    let (min, max) = array(&script);
    let count = max - min + 1;
    let text = script.join("\n");
    assert!(
        text.contains("--layouts 1000"),
        "the recipe's layout count moved:\n{text}"
    );
    let text = text.replace("--layouts 1000", &format!("--layouts {LAYOUTS}"));
    let dir = workdir();
    let vars = |k: usize| {
        vec![
            ("SLURM_ARRAY_TASK_ID", k.to_string()),
            ("SLURM_ARRAY_TASK_MIN", min.to_string()),
            ("SLURM_ARRAY_TASK_MAX", max.to_string()),
            ("SLURM_ARRAY_TASK_COUNT", count.to_string()),
        ]
    };

    // One task is preempted (SIGTERM to the batch shell, which `exec`
    // made armtwin) after its first row, and is not yet requeued.
    let stopped = min + 2;
    let rows = dir.path().join(format!("shard-{stopped}.rows.jsonl"));
    let mut child = shell(dir.path(), &text, &vars(stopped))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let until = Instant::now() + Duration::from_secs(120);
    while rows_in(&rows) < 1 {
        assert!(Instant::now() < until, "task {stopped} wrote no row");
        std::thread::sleep(Duration::from_millis(2));
    }
    let ok = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok);
    let status = child.wait().unwrap();
    assert_eq!(
        status.code(),
        Some(143),
        "task {stopped} was not stopped by SIGTERM"
    );
    let kept = rows_in(&rows);
    for k in (min..=max).filter(|&k| k != stopped) {
        let (code, _, err) = run(&mut shell(dir.path(), &text, &vars(k)));
        assert_eq!(code, 0, "task {k}: {err}");
    }

    // Before the requeue: the merge line names the missing shard (and
    // skips the status files its glob matches); the stopped task's rows
    // file finishes the study with --allow-partial, naming its missing runs.
    let (code, _, err) = run(&mut shell(dir.path(), &merge, &[]));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(&format!("missing shard {}/{count}", stopped - min + 1)),
        "{err}"
    );
    assert!(
        err.contains("skipped") && err.contains(".status.json"),
        "{err}"
    );
    let partial = format!("{merge} shard-{stopped}.rows.jsonl --json");
    let (code, _, err) = run(&mut shell(dir.path(), &partial, &[]));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--allow-partial") && err.contains("did not finish"),
        "{err}"
    );
    let (code, out, err) = run(&mut shell(
        dir.path(),
        &format!("{partial} --allow-partial"),
        &[],
    ));
    assert_eq!(code, 0, "{err}");
    let merged: serde_json::Value = serde_json::from_str(&out).unwrap();
    let missing = merged["missing_runs"].as_array().unwrap().len();
    let layouts: usize = LAYOUTS.parse().unwrap();
    assert_eq!(
        merged["rows"].as_array().unwrap().len() + missing,
        layouts * 2
    );
    assert!(
        missing > 0 && kept + missing == 2 * layouts / count,
        "{kept} kept, {missing} missing"
    );
    assert!(
        err.contains("runs of unfinished shards missing: layout"),
        "{err}"
    );

    // The requeued task carries on; then the merge line as printed.
    let (code, _, err) = run(&mut shell(dir.path(), &text, &vars(stopped)));
    assert_eq!(code, 0, "task {stopped} again: {err}");
    assert!(err.contains("resuming"), "{err}");
    let (code, _, err) = run(&mut shell(dir.path(), &merge, &[]));
    assert_eq!(code, 0, "{err}");

    // The same sweep unsharded: the script's command, its shard output
    // replaced by the CSV and plot.
    let lines: Vec<&str> = text.lines().collect();
    let first = lines
        .iter()
        .position(|l| l.starts_with("exec armtwin"))
        .unwrap();
    let mut command = String::new();
    for line in &lines[first..] {
        command.push_str(line.trim_end_matches('\\'));
        command.push(' ');
        if !line.ends_with('\\') {
            break;
        }
    }
    let shard_out = "--out shard-$SLURM_ARRAY_TASK_ID.json --resume";
    assert!(command.contains(shard_out), "{command}");
    let command = command.replace(shard_out, "--csv full.csv --plot full.png");
    let (code, _, err) = run(&mut shell(dir.path(), &command, &[]));
    assert_eq!(code, 0, "{err}");
    let at = |name: &str| dir.path().join(name);
    assert_eq!(
        csv_without_timing(&at("all.csv")),
        csv_without_timing(&at("full.csv"))
    );
    assert_eq!(
        plot_without_timing(&at("all.png")),
        plot_without_timing(&at("full.png"))
    );
}
