//! The recording of every shipped scene loads in the real Rerun CLI of the
//! crate's version and has the entity tree and timelines of DESIGN.md.

use std::path::Path;
use std::process::Command;

/// The CLI, or `None` (a skip) outside CI; in CI its absence fails.
fn cli() -> Option<std::path::PathBuf> {
    let found = armtwin::record::rerun_cli();
    if found.is_none() {
        let msg = "the `rerun` CLI is missing: `pip install rerun-sdk==0.36.3` (.ci/run does)";
        assert!(std::env::var_os("CI").is_none(), "{msg}");
        eprintln!("note: skipping: {msg}");
    }
    found
}

fn record(scene: &str, out: &Path) {
    let run = Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(["run", scene, "--save"])
        .arg(out)
        .output()
        .expect("the armtwin binary runs");
    // Exit 1 is a scene that expects failure (enclosed): still recorded.
    assert!(
        matches!(run.status.code(), Some(0 | 1)),
        "{scene}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(out.is_file(), "{scene}: no recording at {}", out.display());
}

#[test]
fn every_shipped_scene_records_a_verified_rrd() {
    let Some(cli) = cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let mut checked = 0;
    for entry in std::fs::read_dir("scenes").unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        // Rejected before any simulation: there is nothing to record.
        if name == "out-of-reach" || path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let out = dir.path().join(format!("{name}.rrd"));
        record(path.to_str().unwrap(), &out);
        let verify = Command::new(&cli)
            .args(["rrd", "verify"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            verify.status.success(),
            "{name}: rerun rrd verify: {}{}",
            String::from_utf8_lossy(&verify.stdout),
            String::from_utf8_lossy(&verify.stderr)
        );
        checked += 1;
    }
    assert!(checked >= 6, "checked {checked} scenes");
}

#[test]
fn the_seed_recording_has_the_entity_tree_and_both_timelines() {
    let Some(cli) = cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("seed.rrd");
    record("scenes/seed.toml", &out);
    let print = Command::new(&cli)
        .args(["rrd", "print", "-vv"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(print.status.success());
    let text = String::from_utf8_lossy(&print.stdout);
    for entity in [
        "/world/table",
        "/world/obstacles/hidden/0",
        "/world/obstacles/known/0",
        "/world/arm/upper_arm",
        "/world/arm/forearm",
        "/world/body",
        "/world/plan",
        "/world/trail",
        "/planner/expanded",
        "/plots/joints/yaw/target",
        "/plots/joints/yaw/actual",
        "/plots/tracking_error_mm",
        "/events",
    ] {
        assert!(text.contains(entity), "no {entity} in the seed recording");
    }
    for timeline in ["index_name: step", "index_name: sim_time"] {
        assert!(text.contains(timeline), "no {timeline}");
    }
}

#[test]
fn a_rendered_scene_records_its_camera() {
    let Some(cli) = cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rendered.rrd");
    record("scenes/rendered.toml", &out);
    let print = Command::new(&cli)
        .args(["rrd", "print", "-vv"])
        .arg(&out)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&print.stdout);
    for entity in ["/world/camera", "/world/camera/image"] {
        assert!(
            text.contains(entity),
            "no {entity} in the rendered recording"
        );
    }
}
