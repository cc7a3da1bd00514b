//! What several test modules need: the binary, and the outside tools that
//! CI installs (skipped here when absent, a failure in CI).

use std::process::{Command, Output};

/// Runs the release binary with `args` (a panic would print its backtrace,
/// which the bad-input tests look for).
pub fn armtwin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the armtwin binary runs")
}

/// `found`, or `None` after a note (a skip) when an outside tool is absent;
/// in CI (`CI` set) its absence fails the test, since `.ci/run` installs it.
/// `msg` says what is missing and how to install it.
pub fn outside_tool<T>(found: Option<T>, msg: &str) -> Option<T> {
    if found.is_none() {
        assert!(std::env::var_os("CI").is_none(), "{msg}");
        eprintln!("note: skipping: {msg}");
    }
    found
}

/// The release binary, run from the repository's root (so that
/// `scenes/...` paths resolve), with the batch-job variables removed: a
/// test run inside a batch job must not shard itself by accident.
pub fn batch_command() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_armtwin"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"));
    without_batch_vars(&mut cmd);
    cmd
}

/// `cmd` without the variables a batch job sets (see [`batch_command`]).
pub fn without_batch_vars(cmd: &mut Command) -> &mut Command {
    for var in [
        "JOB_COMPLETION_INDEX",
        "ARMTWIN_SHARDS",
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_MAX",
        "SLURM_ARRAY_TASK_COUNT",
    ] {
        cmd.env_remove(var);
    }
    cmd
}

/// Runs `cmd`: its exit code, stdout and stderr.
pub fn run(cmd: &mut Command) -> (i32, String, String) {
    let Output {
        status,
        stdout,
        stderr,
    } = cmd.output().expect("the binary starts");
    (
        status.code().expect("exited, not killed"),
        String::from_utf8_lossy(&stdout).into_owned(),
        String::from_utf8_lossy(&stderr).into_owned(),
    )
}

/// Parses a sweep result and drops the wall-clock fields, which differ
/// between any two executions.
pub fn without_timing(path: &std::path::Path) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.remove("plan_time_s");
                m.remove("wall_time_s");
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    strip(&mut v);
    v
}

/// The `rerun` program that checks recordings (`rerun rrd verify`):
/// `$RERUN_VENV/bin/rerun` when set (what `.ci/run` installs), else the
/// first `rerun` on `PATH`.
pub fn rerun_cli() -> Option<std::path::PathBuf> {
    if let Some(venv) = std::env::var_os("RERUN_VENV") {
        let p = std::path::Path::new(&venv).join("bin").join("rerun");
        if p.is_file() {
            return Some(p);
        }
    }
    on_path("rerun")
}

/// The first program called `name` on `PATH`.
pub fn on_path(name: &str) -> Option<std::path::PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}
