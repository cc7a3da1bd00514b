//! The recorder against the real `rerun` CLI, and its own guarantees.

use super::*;
use crate::kinematics::Arm;
use crate::planning::ArmGeometry;
use crate::scene::Obstacle;
use crate::vision::calibrate;
use parry3d::math::Pose;
use parry3d::shape::{Cuboid, Shape};
use std::process::Command;

fn lerp(a: Joints, b: Joints, t: f64) -> Joints {
    Joints {
        yaw: a.yaw + t * (b.yaw - a.yaw),
        shoulder: a.shoulder + t * (b.shoulder - a.shoulder),
        elbow: a.elbow + t * (b.elbow - a.elbow),
    }
}

/// A short synthetic mission on the shipped `rendered` scene, calling
/// every method.
fn write_synthetic(path: &Path) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/rendered.toml");
    let mut loaded = crate::scene::load(&file).expect("the shipped scene loads");
    loaded.scene.obstacles.push(Obstacle {
        center: [0.30, 0.36, 0.05],
        size: [0.06, 0.06, 0.10],
        yaw_deg: 30.0,
        ..Obstacle::default()
    });
    let scene = &loaded.scene;
    let calibration = calibrate(&loaded).expect("the shipped scene calibrates");

    let rec = Recorder::to_file(path).expect("can record into the temp dir");
    assert!(rec.is_enabled());
    rec.scene(scene, &scene.obstacles);
    rec.calibration(&calibration);
    rec.event(Level::Info, "phase: to A");

    let arm = Arm::from_spec(&scene.arm);
    let geometry = ArmGeometry::new(&arm, 0.05);
    let home = Joints::from_degrees(scene.arm.home_deg);
    let a = scene.task.a.table.expect("A is given");
    let above_a = Point3::new(a[0], a[1], 0.04 + 0.05 + 0.04);
    let goal = arm
        .inverse(above_a)
        .solutions
        .into_iter()
        .find(|q| q.shoulder > 0.0)
        .expect("A is reachable");

    let n = 60;
    let plan: Vec<Point3<f64>> = (0..=n)
        .map(|i| arm.forward(lerp(home, goal, i as f64 / n as f64)))
        .collect();
    rec.plan(&plan);
    // Many expanded states (above the subsampling threshold).
    let expanded: Vec<Point3<f64>> = (0..60_000)
        .map(|i| {
            let t = i as f64 / 60_000.0;
            let q = lerp(home, goal, t);
            let mut p = arm.forward(q);
            p.z += 0.03 * (t * 200.0).sin();
            p
        })
        .collect();
    rec.expanded(&expanded);
    rec.event(Level::Info, "plan: cost 0.412 m, 60000 expansions");

    let obstacle = &scene.obstacles[0];
    let mut parts = Vec::new();
    let mut known_count = 0;
    for i in 0..=n {
        let t = i as f64 / n as f64;
        rec.set_time(i as u64, 0.05 * i as f64);
        let target = lerp(home, goal, t);
        let actual = lerp(home, goal, (t - 0.01).max(0.0));
        geometry.parts(actual, &mut parts);
        rec.arm(&parts);
        rec.joints(target, actual, 0.001 * (1.0 - t));
        let grip = arm.forward(actual);
        rec.trail(grip);
        rec.body(
            Point3::new(a[0], a[1], 0.02),
            0.2,
            scene.body.size.map(|s| 0.5 * s),
        );
        if i % 20 == 10 {
            // A few voxels of the hidden obstacle's face become known;
            // the last discovery is big enough to start a new piece.
            let voxel = 0.01f32;
            let count = if i + 20 > n { KNOWN_PIECE } else { 20 };
            let solids: Vec<KnownSolid> = (0..count)
                .map(|k| {
                    let c = Vector::new(
                        (obstacle.center[0] - 0.5 * obstacle.size[0]) as f32,
                        obstacle.center[1] as f32 - 0.05 + voxel * (k % 10) as f32,
                        0.01 + voxel * (k / 10 + known_count / 20) as f32,
                    );
                    let cuboid = Cuboid::new(Vector::splat(0.5 * voxel));
                    let pose = Pose::from_translation(c);
                    let aabb = cuboid.compute_aabb(&pose);
                    KnownSolid { cuboid, pose, aabb }
                })
                .collect();
            rec.known(known_count, &solids, &vec![0.7; solids.len()]);
            known_count += solids.len();
            let c = &obstacle.center;
            rec.sensor(&[(grip, Point3::new(c[0] - 0.03, c[1], c[2]))]);
            rec.event(Level::Warn, "obstacle found: 20 voxels; replanning");
        } else {
            rec.sensor(&[]);
        }
    }
    rec.event(Level::Info, "grasp");
    rec.event(Level::Error, "verdict: synthetic run (not a real mission)");
    rec.finish();
}

#[test]
fn synthetic_recording_loads_in_the_rerun_cli() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("synthetic.rrd");
    write_synthetic(&file);
    assert!(std::fs::metadata(&file).unwrap().len() > 0);
    if let Some(keep) = std::env::var_os("ARMTWIN_KEEP_RRD") {
        std::fs::copy(&file, keep).unwrap();
    }

    let Some(cli) = crate::cli::record::rerun_cli() else {
        let msg = format!(
            "the `rerun` CLI was not found (neither $RERUN_VENV/bin/rerun nor on PATH); \
             install it with `pip install rerun-sdk=={}`",
            rerun::build_info().version
        );
        if std::env::var_os("CI").is_some() {
            panic!("{msg}");
        }
        eprintln!("note: skipping the Rerun CLI check: {msg}");
        return;
    };
    let verify = Command::new(&cli)
        .args(["rrd", "verify"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        verify.status.success(),
        "rerun rrd verify failed:\n{}\n{}",
        String::from_utf8_lossy(&verify.stdout),
        String::from_utf8_lossy(&verify.stderr)
    );
    let print = Command::new(&cli)
        // `-vv`: chunk headers, which name the timelines (index columns).
        .args(["rrd", "print", "-vv"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(print.status.success(), "rerun rrd print failed");
    let out = String::from_utf8_lossy(&print.stdout);
    for needle in [
        "world/table",
        "world/task",
        "world/arm/column",
        "world/arm/upper_arm",
        "world/arm/forearm",
        "world/arm/tool",
        "world/body",
        "world/obstacles/hidden/0",
        "world/obstacles/hidden/1",
        "world/obstacles/known/0",
        // The big last discovery (see `write_synthetic`) starts a piece.
        "world/obstacles/known/40",
        "world/plan",
        "world/trail",
        "world/sensor",
        "world/camera",
        "world/camera/image",
        "planner/expanded",
        "plots/joints/yaw/target",
        "plots/joints/elbow/actual",
        "plots/tracking_error_mm",
        "plots/expansions",
        "events",
        "index_name: step",
        "index_name: sim_time",
    ] {
        assert!(
            out.contains(needle),
            "`rerun rrd print -vv` does not mention {needle}; it begins:\n{}",
            out.chars().take(4000).collect::<String>()
        );
    }
    // The second discovery extends the first piece: no entity of its own.
    assert!(
        !out.contains("world/obstacles/known/20 "),
        "the second discovery made an entity of its own"
    );
}

#[test]
fn disabled_recorder_accepts_everything() {
    let rec = Recorder::disabled();
    assert!(!rec.is_enabled());
    rec.set_time(3, 0.5);
    rec.event(Level::Info, "nothing");
    rec.trail(Point3::origin());
    rec.plan(&[Point3::origin(), Point3::new(1.0, 0.0, 0.0)]);
    rec.expanded(&[Point3::origin()]);
    rec.sensor(&[]);
    rec.known(0, &[], &[]);
    rec.freed(&[0]);
    rec.arm(&[]);
    rec.finish();
}

#[test]
fn unwritable_file_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    // A folder where the file should be.
    let err = Recorder::to_file(dir.path()).unwrap_err();
    assert!(matches!(err, RecordError::Save { .. }), "{err:?}");
    let text = err.to_string();
    assert!(text.contains(&dir.path().display().to_string()), "{text}");
}

#[test]
fn expanded_is_subsampled_deterministically() {
    let n = 120_001usize;
    let stride = n.div_ceil(MAX_EXPANDED_POINTS).max(1);
    let kept = (0..n).step_by(stride).count();
    assert!(kept <= MAX_EXPANDED_POINTS && kept > MAX_EXPANDED_POINTS / 2);
    assert_eq!(10usize.div_ceil(MAX_EXPANDED_POINTS).max(1), 1);
}
