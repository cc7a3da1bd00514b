//! Every class of bad input, through the real binary: exit code 2, one line
//! on stderr naming the file and the field, no panic, nothing on stdout.

use crate::util::armtwin;
use armtwin::scene;
use std::path::{Path, PathBuf};
use std::process::Output;

const SEED: &str = include_str!("../../scenes/seed.toml");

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

/// Runs `run` on `text` (saved as `bad.toml`, recording to a file in the
/// same folder) and checks the bad-input contract: nothing on stdout, no
/// recording. Returns the stderr line.
fn check_run(text: &str, field: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = scene_file(&dir, "bad.toml", text);
    let rrd = dir.path().join("bad.rrd");
    let out = armtwin(&[
        "run",
        path.to_str().unwrap(),
        "--save",
        rrd.to_str().unwrap(),
    ]);
    assert!(out.stdout.is_empty(), "no output on bad input");
    assert!(!rrd.exists(), "no recording on bad input");
    assert_bad_input(&out, &path, field)
}

#[test]
fn a_lattice_too_large_to_hold_names_its_size_and_the_limit() {
    let line = check_run(
        &seed_with(
            "step_deg = [2.0, 2.0, 3.4]",
            "step_deg = [0.001, 0.001, 0.001]",
        ),
        "arm.step_deg:",
    );
    // 360001 x 180001 x 320001 states, where 2^24 is the most.
    assert!(line.contains("20736237600860001"), "{line}");
    assert!(line.contains("16777216"), "{line}");
    assert!(line.contains(&scene::MAX_LATTICE_STATES.to_string()));
    // A step too fine to count in 64 bits is the same error.
    check_run(
        &seed_with(
            "step_deg = [2.0, 2.0, 3.4]",
            "step_deg = [1e-300, 2.0, 3.4]",
        ),
        "arm.step_deg:",
    );
}

#[test]
fn a_link_too_thin_for_the_physics_is_rejected() {
    let line = check_run(
        &seed_with("link_radius = 0.02", "link_radius = 0.0000001"),
        "arm.link_radius",
    );
    assert!(
        line.ends_with("arm.link_radius: must be between 0.005 and 0.2 m, got 0.0000001\n"),
        "{line}"
    );
}

#[test]
fn a_voxel_too_fine_for_the_range_is_rejected() {
    let line = check_run(
        &seed_with("voxel = 0.01", "voxel = 0.0000001"),
        "sensor.voxel",
    );
    assert!(line.contains("got 0.0000001"), "{line}");
    // The lower bound grows with the range: 0.5 m / 50.
    let text =
        seed_with("range = 0.10", "range = 0.5").replacen("voxel = 0.01", "voxel = 0.005", 1);
    let line = check_run(&text, "sensor.voxel");
    assert!(line.contains("between 0.01 and 0.5 m"), "{line}");
    assert!(line.contains("sensor.range / 50"), "{line}");
}

#[test]
fn obstacles_with_too_much_surface_for_the_voxel_are_rejected() {
    // A 4 m x 0.5 m x 2 m block far from the arm, sampled every 1 mm.
    let far = "center = [0.20, -3.0, 1.0]\nsize = [4.0, 0.5, 2.0]";
    let text = seed_with(
        "center = [0.20, 0.13, 0.06]\nsize = [0.04, 0.16, 0.12]",
        far,
    )
    .replacen("voxel = 0.01", "voxel = 0.002", 1);
    let line = check_run(&text, "sensor.voxel");
    assert!(line.contains("sensor samples"), "{line}");
    // The same block in a layout file: the layout's `obstacles` are named.
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_file(
        &dir,
        "fine.toml",
        &seed_with("voxel = 0.01", "voxel = 0.002"),
    );
    let layout = scene_file(&dir, "layout.toml", &format!("[[obstacles]]\n{far}\n"));
    let out = armtwin(&[
        "run",
        scene.to_str().unwrap(),
        "--obstacles",
        layout.to_str().unwrap(),
        "--no-record",
    ]);
    assert!(out.stdout.is_empty(), "no output on bad input");
    let line = assert_bad_input(&out, &layout, "obstacles:");
    assert!(line.contains("sensor.voxel"), "{line}");
}

#[test]
fn too_many_obstacles_in_a_layout_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let boxes = "[[obstacles]]\ncenter = [0.4, 0.0, 0.01]\nsize = [0.01, 0.01, 0.01]\n"
        .repeat(scene::MAX_OBSTACLES + 1);
    let layout = scene_file(&dir, "many.toml", &boxes);
    let out = armtwin(&[
        "run",
        "scenes/seed.toml",
        "--obstacles",
        layout.to_str().unwrap(),
        "--no-record",
    ]);
    let line = assert_bad_input(&out, &layout, "obstacles:");
    assert!(line.contains("at most 1000"), "{line}");
}

#[test]
fn every_numeric_field_has_a_range() {
    for (from, to, field) in [
        ("column = 0.25", "column = 5.0", "arm.column"),
        (
            "base = [0.19, 0.50, 0.0]",
            "base = [0.19, 50.0, 0.0]",
            "arm.base[1]",
        ),
        (
            "base_yaw_deg = -90.0",
            "base_yaw_deg = -9000.0",
            "arm.base_yaw_deg",
        ),
        ("thickness = 0.04", "thickness = 400.0", "table.thickness"),
        ("x = [-0.05, 0.45]", "x = [-0.05, 45.0]", "table.x[1]"),
        ("range = 0.10", "range = 100.0", "sensor.range"),
        ("mass = 0.1", "mass = 1000.0", "body.mass"),
        (
            "size = [0.04, 0.04, 0.04]",
            "size = [0.04, 4.0, 0.04]",
            "body.size[1]",
        ),
        (
            "size = [0.04, 0.16, 0.12]",
            "size = [0.04, 0.16, 12.0]",
            "obstacles[0].size[2]",
        ),
        ("yaw_deg = 0.0", "yaw_deg = 1e7", "obstacles[0].yaw_deg"),
        (
            "pixel = [61.0, 174.0]",
            "pixel = [61.0, 1.74e7]",
            "camera.markers[3].pixel[1]",
        ),
        (
            "home_deg = [0.0, 60.0, -100.0]",
            "home_deg = [0.0, 60.0, -100.0]\nmax_speed_deg_s = 0.06",
            "arm.max_speed_deg_s",
        ),
        (
            "home_deg = [0.0, 60.0, -100.0]",
            "home_deg = [0.0, 60.0, -100.0]\ntool_length = 50.0",
            "arm.tool_length",
        ),
        (
            "[planner]\n",
            "[planner]\nmax_expansions = 2000000000\n",
            "planner.max_expansions",
        ),
        (
            "[planner]\n",
            "[planner]\nmargin = 10.0\n",
            "planner.margin",
        ),
        (
            "[expect]\n",
            "[expect]\nmax_placement_error_m = 5.0\n",
            "expect.max_placement_error_m",
        ),
        (
            "[planner]\n",
            "[physics]\nsolver_iterations = 0\n\n[planner]\n",
            "physics.solver_iterations",
        ),
        (
            "[planner]\n",
            "[physics]\npgs_iterations = 17\n\n[planner]\n",
            "physics.pgs_iterations",
        ),
        (
            "[planner]\n",
            "[physics]\nrate_hz = 30\n\n[planner]\n",
            "physics.rate_hz",
        ),
    ] {
        let line = check_run(&seed_with(from, to), &format!("{field}:"));
        assert!(line.contains("must be between"), "{line}");
    }
    let rendered = include_str!("../../scenes/rendered.toml");
    for (from, to, field) in [
        (
            "resolution = [1280, 960]",
            "resolution = [8192, 960]",
            "camera.model.resolution[0]",
        ),
        (
            "focal_px = 1100.0",
            "focal_px = 1.1e9",
            "camera.model.focal_px",
        ),
        (
            "marker_radius = 0.01",
            "marker_radius = 10.0",
            "camera.model.marker_radius",
        ),
        (
            "noise_std = 2.0",
            "noise_std = 2000.0",
            "camera.model.noise_std",
        ),
    ] {
        assert!(
            rendered.contains(from),
            "rendered.toml no longer contains {from:?}"
        );
        let line = check_run(&rendered.replacen(from, to, 1), &format!("{field}:"));
        assert!(line.contains("must be between"), "{line}");
    }
}

/// An output file the user named that cannot be written is a bad flag,
/// found before any run (a mistyped path must not cost a long sweep): exit
/// code 2, one line naming the flag and the path, nothing on stdout, and
/// no file.
#[test]
fn unwritable_outputs_are_found_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    // A path under a regular file cannot be made, whoever runs the test.
    let file = scene_file(&dir, "a-file", "not a folder");
    let sweep = ["sweep", "scenes/seed.toml", "--layouts", "2"];
    let check = ["check", "scenes/seed.toml", "--no-record"];
    let cases: [(&[&str], &str, &str); 8] = [
        (&sweep, "--out", "r.json"),
        (&sweep, "--csv", "r.csv"),
        (&sweep, "--plot", "p.png"),
        (&sweep, "--ompl-log", "b.log"),
        (&check, "--junit", "j.xml"),
        (&check, "--save-baseline", "b.toml"),
        (&["gen", "--obstacles", "3"], "--out", "l.toml"),
        (&["render", "scenes/rendered.toml"], "--out", "r.png"),
    ];
    for (command, flag, name) in cases {
        let path = file.join(name);
        let mut args = command.to_vec();
        let value = path.to_str().unwrap();
        args.extend([flag, value]);
        let out = armtwin(&args);
        assert!(out.stdout.is_empty(), "{args:?}: nothing on stdout");
        assert_bad_input(&out, &path, flag);
        assert!(!path.exists());
    }
}

/// The batch's outputs are written whole or not at all: beside them, no
/// file is left half written or as a temporary.
#[test]
fn batch_outputs_leave_only_themselves() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let file = |name: &str| out.join(name).to_str().unwrap().to_string();
    let (json, csv, plot) = (file("r.json"), file("r.csv"), file("p.png"));
    let run = armtwin(&[
        "sweep",
        "scenes/seed.toml",
        "--layouts",
        "2",
        "--out",
        &json,
        "--csv",
        &csv,
        "--plot",
        &plot,
    ]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    // The outputs, and the rows file (and its status) that a killed sweep
    // would have resumed from: no hidden temporary file.
    assert_eq!(
        names,
        ["p.png", "r.csv", "r.json", "r.rows.jsonl", "r.status.json"]
    );
    let png = image::open(&plot).expect("the plot is a whole PNG");
    assert!(png.width() > 0);
}

/// `--connect` to an address where no viewer listens is a bad flag, said
/// at once: not a silent wait at the end and a recording that went
/// nowhere.
#[test]
fn connect_without_a_viewer_is_one_line_exit_2() {
    let port = {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        listener.local_addr().unwrap().port()
    };
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let out = armtwin(&["run", "scenes/seed.toml", "--connect", &url]);
    assert!(out.stdout.is_empty(), "no report: the run did not start");
    let stderr = assert_bad_input(&out, Path::new(&url), "--connect");
    assert!(stderr.contains("no Rerun viewer"), "{stderr}");
}

/// `--spawn` without a viewer to start says so in one line (Rerun's own
/// message is a page of install advice).
#[test]
fn spawn_without_a_viewer_is_one_line_exit_2() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(["run", "scenes/seed.toml", "--spawn"])
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert!(out.stdout.is_empty(), "no report: the run did not start");
    let stderr = assert_bad_input(&out, Path::new("rerun-sdk==0.36.3"), "--spawn");
    assert!(stderr.contains("cannot start the Rerun viewer"), "{stderr}");
}
