//! Every class of bad input, through the real binary: exit code 2, one line
//! on stderr naming the file and the field, no panic, nothing on stdout.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SEED: &str = include_str!("../scenes/seed.toml");

fn armtwin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the armtwin binary runs")
}

/// Writes `text` as `name` in a fresh temporary folder.
fn scene_file(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The seed scene with the first occurrence of `from` replaced by `to`.
fn seed_with(from: &str, to: &str) -> String {
    assert!(SEED.contains(from), "seed.toml no longer contains {from:?}");
    SEED.replacen(from, to, 1)
}

/// Asserts the bad-input contract and returns the stderr line.
fn assert_bad_input(out: &Output, file: &Path, field: &str) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "exit code; stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert!(!stderr.contains("backtrace"), "backtrace: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr:?}");
    let name = file.display().to_string();
    assert!(stderr.contains(&name), "names the file {name}: {stderr}");
    assert!(stderr.contains(field), "names the field {field}: {stderr}");
    stderr
}

fn check_calibrate(text: &str, field: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = scene_file(&dir, "bad.toml", text);
    let out = armtwin(&["calibrate", path.to_str().unwrap(), "--json"]);
    assert!(out.stdout.is_empty(), "no output on bad input");
    assert_bad_input(&out, &path, field)
}

#[test]
fn malformed_toml_names_the_line() {
    let line = check_calibrate(&seed_with("column = 0.25", "column = = 0.25"), "line 15");
    assert!(line.contains("column"), "{line}");
}

#[test]
fn wrong_type_names_the_field() {
    check_calibrate(
        &seed_with("upper_arm = 0.35", "upper_arm = \"long\""),
        "arm.upper_arm",
    );
}

#[test]
fn unknown_field_is_rejected() {
    let line = check_calibrate(
        &seed_with("forearm = 0.35", "forearm = 0.35\nforarm = 0.3"),
        "arm",
    );
    assert!(line.contains("forarm"), "{line}");
}

#[test]
fn missing_section_is_named() {
    let text = SEED.replace("[table]", "[tabel]");
    check_calibrate(&text, "tabel");
}

#[test]
fn non_positive_length_reads_as_documented() {
    let line = check_calibrate(
        &seed_with("upper_arm = 0.35", "upper_arm = -0.3"),
        "arm.upper_arm",
    );
    assert!(
        line.ends_with("arm.upper_arm: must be > 0, got -0.3\n"),
        "{line}"
    );
}

#[test]
fn non_finite_number_is_rejected() {
    let line = check_calibrate(&seed_with("forearm = 0.35", "forearm = nan"), "arm.forearm");
    assert!(line.contains("finite"), "{line}");
    check_calibrate(
        &seed_with("center = [0.20, 0.13, 0.06]", "center = [0.20, inf, 0.06]"),
        "obstacles[0].center[1]",
    );
}

#[test]
fn non_positive_sizes_are_rejected() {
    check_calibrate(
        &seed_with("size = [0.04, 0.16, 0.12]", "size = [0.04, 0.0, 0.12]"),
        "obstacles[0].size[1]",
    );
    check_calibrate(
        &seed_with("size = [0.04, 0.04, 0.04]", "size = [0.04, -0.04, 0.04]"),
        "body.size[1]",
    );
    check_calibrate(&seed_with("range = 0.10", "range = 0.0"), "sensor.range");
}

#[test]
fn inverted_limits_are_rejected() {
    check_calibrate(
        &seed_with(
            "elbow_limits_deg = [-160.0, 160.0]",
            "elbow_limits_deg = [160.0, -160.0]",
        ),
        "arm.elbow_limits_deg",
    );
}

#[test]
fn zero_step_is_rejected() {
    let line = check_calibrate(
        &seed_with("step_deg = [2.0, 2.0, 3.4]", "step_deg = [2.0, 0.0, 3.4]"),
        "arm.step_deg[1]",
    );
    assert!(line.contains("must be > 0, got 0"), "{line}");
}

#[test]
fn fewer_than_four_markers_are_rejected() {
    let fourth = "[[camera.markers]]\ntable = [0.0, 0.277]\npixel = [61.0, 174.0]\n";
    let line = check_calibrate(&seed_with(fourth, ""), "camera.markers");
    assert!(line.contains("at least 4"), "{line}");
}

#[test]
fn task_point_outside_the_table_is_rejected() {
    let line = check_calibrate(
        &seed_with("table = [0.31, 0.20]", "table = [0.90, 0.20]"),
        "task.b.table",
    );
    assert!(line.contains("outside the table"), "{line}");
}

#[test]
fn collinear_markers_are_rejected() {
    // Marker 3 moved onto the line through markers 1 and 2 in the image.
    let line = check_calibrate(
        &seed_with("pixel = [549.0, 72.0]", "pixel = [1341.0, 123.0]"),
        "camera.markers",
    );
    assert!(line.contains("markers 1, 2 and 3"), "{line}");
}

#[test]
fn repeated_markers_are_rejected() {
    let line = check_calibrate(
        &seed_with("pixel = [549.0, 72.0]", "pixel = [764.0, 295.0]"),
        "camera.markers",
    );
    assert!(line.contains("markers 2 and 3"), "{line}");
}

#[test]
fn missing_image_file_is_named() {
    let text = seed_with("pixel = [187.0, 467.0]", "")
        .replace("pixel = [764.0, 295.0]", "")
        .replace("pixel = [549.0, 72.0]", "")
        .replace("pixel = [61.0, 174.0]", "")
        .replace("pixel = [280.3, 343.6], ", "")
        .replace("pixel = [514.4, 145.1], ", "")
        .replace(
            "[[camera.markers]]\ntable = [0.0, 0.0]",
            "[camera]\nimage = \"nowhere.png\"\n\n[[camera.markers]]\ntable = [0.0, 0.0]",
        );
    let line = check_calibrate(&text, "camera.image");
    assert!(line.contains("nowhere.png"), "{line}");
}

#[test]
fn unreadable_scene_is_named() {
    let out = armtwin(&["calibrate", "no/such/scene.toml"]);
    assert_bad_input(&out, Path::new("no/such/scene.toml"), "cannot read");
}

#[test]
fn bad_flag_is_one_line_exit_2() {
    let out = armtwin(&["calibrate", "scenes/seed.toml", "--jsn"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr:?}");
    assert!(stderr.contains("--jsn"), "{stderr}");
}

#[test]
fn malformed_target_is_one_line_exit_2() {
    let out = armtwin(&["ik", "scenes/seed.toml", "--target", "0.1,zero,0.2"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr:?}");
    assert!(stderr.contains("--target"), "{stderr}");
}

#[test]
fn target_outside_the_workspace_is_exit_2_with_kind_none() {
    let scene = Path::new("scenes/seed.toml");
    let out = armtwin(&["ik", "scenes/seed.toml", "--target", "2,2,2", "--json"]);
    let line = assert_bad_input(&out, scene, "--target");
    assert!(line.contains("outside the arm's workspace"), "{line}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["kind"], "none");
    assert_eq!(json["solutions"].as_array().unwrap().len(), 0);
}
