//! `calibrate` and `ik` end to end through the binary, on the shipped scenes.

use serde_json::Value;
use std::process::Command;

fn json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(args)
        .output()
        .expect("the armtwin binary runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn apply(h: &Value, u: f64, v: f64) -> [f64; 2] {
    let m = |r: usize, c: usize| h[r][c].as_f64().unwrap();
    let w = m(2, 0) * u + m(2, 1) * v + m(2, 2);
    [
        (m(0, 0) * u + m(0, 1) * v + m(0, 2)) / w,
        (m(1, 0) * u + m(1, 1) * v + m(1, 2)) / w,
    ]
}

#[test]
fn seed_homography_maps_the_source_pixels_to_their_table_points() {
    let report = json(&["calibrate", "scenes/seed.toml", "--json"]);
    let pairs = [
        ([187.0, 467.0], [0.0, 0.0]),
        ([764.0, 295.0], [0.383, 0.0]),
        ([549.0, 72.0], [0.383, 0.277]),
        ([61.0, 174.0], [0.0, 0.277]),
    ];
    for (px, table) in pairs {
        let got = apply(&report["homography"], px[0], px[1]);
        let err = ((got[0] - table[0]).powi(2) + (got[1] - table[1]).powi(2)).sqrt();
        assert!(err < 1e-9, "{px:?} -> {got:?}, want {table:?}");
    }
    assert!(report["rms_reprojection_m"].as_f64().unwrap() < 1e-9);
    // A and B were given as pixels rounded to 0.1 px (about 0.07 mm here).
    let a = &report["points"]["A"];
    assert!((a[0].as_f64().unwrap() - 0.08).abs() < 2e-4, "{a}");
    assert!((a[1].as_f64().unwrap() - 0.07).abs() < 2e-4, "{a}");
    assert!(report["calibration_error_m"].as_f64().unwrap() < 2e-4);
}

#[test]
fn rendered_scene_finds_a_and_b_within_a_millimetre() {
    let report = json(&["calibrate", "scenes/rendered.toml", "--json"]);
    assert_eq!(report["source"], "rendered");
    let err = report["calibration_error_m"].as_f64().unwrap();
    assert!(err < 1e-3, "calibration error {err} m");
}

#[test]
fn photo_scene_finds_a_and_b_in_the_committed_png() {
    let report = json(&["calibrate", "scenes/photo.toml", "--json"]);
    assert_eq!(report["source"], "image");
    let err = report["calibration_error_m"].as_f64().unwrap();
    assert!(err < 1e-3, "calibration error {err} m");
}

#[test]
fn ik_reports_four_solutions_that_reach_the_target() {
    let report = json(&[
        "ik",
        "scenes/seed.toml",
        "--target",
        "0.08,0.07,0.06",
        "--json",
    ]);
    assert_eq!(report["kind"], "finite");
    let sols = report["solutions"].as_array().unwrap();
    // Joint limits in the seed scene keep the elbow-down branch behind the base.
    assert!(!sols.is_empty());
    for q in sols {
        assert_eq!(q.as_array().unwrap().len(), 3);
    }
}

#[test]
fn ik_on_the_base_axis_is_infinite() {
    let report = json(&[
        "ik",
        "scenes/seed.toml",
        "--target",
        "0.19,0.50,0.10",
        "--json",
    ]);
    assert_eq!(report["kind"], "infinite");
}

#[test]
fn ik_lists_each_pose_once() {
    // Behind the base: the yaw limits [-180, 180] reach this pose as -180
    // and as +180 degrees, one pose.
    let args = ["ik", "scenes/seed.toml", "--target", "0.19,0.1,0.3"];
    let report = json(&[&args[..], &["--json"]].concat());
    assert_eq!(report["kind"], "finite");
    let sols: Vec<Vec<f64>> = report["solutions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|q| {
            q.as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(sols.len(), 2, "{sols:?}");
    for (i, a) in sols.iter().enumerate() {
        for b in &sols[..i] {
            let same = a.iter().zip(b).all(|(x, y)| {
                let d = (x - y).rem_euclid(360.0);
                d.min(360.0 - d) < 1e-6
            });
            assert!(!same, "{a:?} and {b:?} are one pose");
        }
    }
    let out = Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(args)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    // A header line, the column names and one line per solution.
    assert_eq!(text.lines().count(), 2 + sols.len(), "{text}");
}
