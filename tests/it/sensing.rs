//! The imperfect proximity sensor (`sensor.noise_std`, `dropout`,
//! `false_positive_rate`, `latency_steps`, `seed`): each field does what it
//! says, on the sensor itself and through whole runs of the binary; runs
//! are reproducible alone and independent of the thread count; the
//! defaults are the perfect sensor; bad values are bad input.

use crate::util::armtwin;
use armtwin::kinematics::{Arm, Joints};
use armtwin::planning::{ArmGeometry, Discovery, Part};
use armtwin::scene::{self, Obstacle, SensorModel, Shape};
use armtwin::twin::Sensor;
use armtwin::twin::{DEAD_ZONE_PAD, Imperfection};
use parry3d::math::Vector;
use serde_json::Value;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::Output;

const SEED: &str = include_str!("../../scenes/seed.toml");
const NOISY: &str = "tests/fixtures/noisy.toml";

/// `text` with `[sensor]` given `fields` (TOML lines) after its voxel.
fn with_sensor(text: &str, fields: &str) -> String {
    assert!(
        text.contains("voxel = 0.01\n"),
        "no voxel line to add after"
    );
    text.replacen("voxel = 0.01\n", &format!("voxel = 0.01\n{fields}\n"), 1)
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// `run --json` of `scene`, with its exit code.
fn run(scene: &Path, extra: &[&str]) -> (Option<i32>, Value) {
    let out = armtwin(
        &[
            &["run", scene.to_str().unwrap(), "--no-record", "--json"],
            extra,
        ]
        .concat(),
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    let json = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{}: {e}; stderr: {stderr}", scene.display()));
    (out.status.code(), json)
}

/// A report without its wall-clock fields, which differ between runs.
fn timeless(mut v: Value) -> Value {
    fn strip(v: &mut Value) {
        match v {
            Value::Object(map) => {
                for (k, x) in map.iter_mut() {
                    if k.contains("time") || k.ends_with("_s") || k.contains("wall") {
                        *x = Value::Null;
                    } else {
                        strip(x);
                    }
                }
            }
            Value::Array(items) => items.iter_mut().for_each(strip),
            _ => {}
        }
    }
    strip(&mut v);
    v
}

#[test]
fn a_noisy_run_is_the_same_run_twice_and_another_seed_is_another_run() {
    let noisy = Path::new(NOISY);
    let (code, a) = run(noisy, &[]);
    let (_, b) = run(noisy, &[]);
    assert_eq!(code, Some(0), "{a}");
    assert_eq!(timeless(a.clone()), timeless(b));
    let sensing = &a["sensing"];
    assert!(sensing["reported_cells"].as_u64().unwrap() > 0, "{sensing}");
    assert!(
        sensing["dropped_samples"].as_u64().unwrap() > 0,
        "{sensing}"
    );
    assert!(
        sensing["phantom_returns"].as_u64().unwrap() > 0,
        "{sensing}"
    );

    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(noisy).unwrap();
    let other = write(
        dir.path(),
        "other.toml",
        &text.replace("seed = 1\n", "seed = 2\n"),
    );
    let (_, c) = run(&other, &[]);
    assert_ne!(a["sensing"], c["sensing"], "seed 2 draws what seed 1 drew");
    // What the map made of the draws may coincide in size (seeds 1 and 2
    // both end with 342 known solids), not the whole run.
    assert_ne!(timeless(a), timeless(c));
}

#[test]
fn the_defaults_written_out_are_the_perfect_sensor_and_report_no_sensing() {
    let dir = tempfile::tempdir().unwrap();
    let zeros = with_sensor(
        SEED,
        "noise_std = 0.0\ndropout = 0.0\nfalse_positive_rate = 0.0\nlatency_steps = 0\nseed = 9",
    );
    let written = write(dir.path(), "seed.toml", &zeros);
    let (_, plain) = run(Path::new("scenes/seed.toml"), &[]);
    let (_, zeros) = run(&written, &[]);
    assert!(
        plain.get("sensing").is_none(),
        "a perfect sensor reports no sensing"
    );
    assert_eq!(timeless(plain), timeless(zeros));
}

#[test]
fn dropout_1_senses_nothing_and_the_touch_shows_in_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let blind = write(
        dir.path(),
        "blind.toml",
        &with_sensor(SEED, "dropout = 1.0"),
    );
    let empty = write(dir.path(), "empty.toml", "");
    let (code, r) = run(&blind, &[]);
    let (_, free) = run(
        Path::new("scenes/seed.toml"),
        &["--obstacles", empty.to_str().unwrap()],
    );
    // It plans as in free space: the same plans, move for move.
    for key in ["steps", "replans", "expansions"] {
        assert_eq!(r[key], free[key], "{key}");
    }
    assert_eq!(r["replans"], 0);
    assert_eq!(r["known_solids"], 0);
    assert_eq!(r["discovered_obstacles"], 0);
    assert_eq!(r["sensing"]["reported_cells"], 0);
    assert!(r["sensing"]["dropped_samples"].as_u64().unwrap() > 0);
    // ...and so it runs into the wall, and says so.
    assert!(r["collisions"].as_u64().unwrap() > 0, "{r}");
    assert_eq!(code, Some(1), "a collision fails the scene's expectation");
}

/// Phantoms become known where there is nothing, and the occupancy map
/// forgets them again once the sensor sees the space empty.
#[test]
fn phantoms_are_known_where_there_is_no_obstacle_and_forgotten() {
    let dir = tempfile::tempdir().unwrap();
    let text = include_str!("../../scenes/seed-empty.toml");
    let path = write(
        dir.path(),
        "ghosts.toml",
        &with_sensor(text, "false_positive_rate = 0.2\nseed = 3"),
    );
    let (_, r) = run(&path, &[]);
    let (_, plain) = run(Path::new("scenes/seed-empty.toml"), &[]);
    assert_eq!(plain["known_solids"], 0);
    let phantoms = r["sensing"]["phantom_cells"].as_u64().unwrap();
    assert!(phantoms > 0, "{r}");
    assert_eq!(r["sensing"]["reported_cells"], 0);
    assert_eq!(r["discovered_obstacles"], 0);
    let known = r["known_solids"].as_u64().unwrap();
    let freed = r["map"]["freed"].as_u64().unwrap();
    assert!(freed > 0, "no phantom was forgotten: {r}");
    assert!(
        known + freed <= phantoms,
        "{known} solids left and {freed} voxels freed of {phantoms} phantoms"
    );
}

#[test]
fn latency_delays_the_first_news_by_that_many_moves() {
    let dir = tempfile::tempdir().unwrap();
    let first = |latency: u32| {
        let path = write(
            dir.path(),
            &format!("late{latency}.toml"),
            &with_sensor(SEED, &format!("latency_steps = {latency}")),
        );
        let (_, r) = run(&path, &[]);
        r["sensing"]["first_news_step"].as_u64().unwrap()
    };
    // Until the planner hears of anything, the arm moves as the perfect
    // sensor's arm did before its first discovery.
    let one = first(1);
    assert!(one >= 1);
    assert_eq!(first(2), one + 1);
    assert_eq!(first(5), one + 4);
}

/// With many phantoms, some late, the planners stop on a blocked start or
/// goal (or a goal whose step off to the target is blocked), never panic,
/// and `--verify` confirms every "no path" verdict (it checks against what
/// the planner knows, phantoms included).
#[test]
fn phantoms_that_block_start_or_goal_give_confirmed_verdicts() {
    let dir = tempfile::tempdir().unwrap();
    let mut stopped = 0;
    for (i, fields) in [
        "false_positive_rate = 3.0\nlatency_steps = 2\nseed = 5",
        "false_positive_rate = 3.0\nseed = 6",
    ]
    .iter()
    .enumerate()
    {
        for scene in ["seed", "enclosed"] {
            let text = std::fs::read_to_string(format!("scenes/{scene}.toml")).unwrap();
            let path = write(
                dir.path(),
                &format!("{scene}{i}.toml"),
                &with_sensor(&text, fields),
            );
            for planner in ["mpaa", "astar", "dstar-lite", "seed"] {
                let (code, r) = run(&path, &["--verify", "--planner", planner]);
                assert!(matches!(code, Some(0 | 1)), "{scene} {planner}: {code:?}");
                for m in r["motions"].as_array().unwrap() {
                    for p in m["plans"].as_array().unwrap() {
                        if p["outcome"] != "found" {
                            stopped += 1;
                            assert_eq!(p["confirmed"], true, "{scene} {planner}: {p}");
                        }
                    }
                }
                if r["outcome"] == "unreachable" {
                    // A blocked start or goal state, or no state next to
                    // the target from which the step off to it is clear.
                    let reason = r["reason"].as_str().unwrap();
                    assert!(
                        reason.contains("blocked")
                            || reason.contains("can be reached from it in a straight move"),
                        "{r}"
                    );
                }
            }
        }
    }
    assert!(stopped > 0, "no verdict was checked");
}

/// The CSV rows of a sweep, without the wall-clock columns.
fn sweep_rows(csv: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text
        .lines()
        .map(|l| l.split(',').map(String::from).collect::<Vec<_>>());
    let header = lines.next().unwrap();
    let keep: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| !(h.contains("time") || h.ends_with("_s") || h.contains("wall")))
        .map(|(i, _)| i)
        .collect();
    std::iter::once(header)
        .chain(lines)
        .map(|row| keep.iter().map(|&i| row[i].clone()).collect())
        .collect()
}

#[test]
fn a_noisy_sweep_is_the_same_on_one_thread_and_two_and_each_row_alone() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = |jobs: &str| {
        let csv = dir.path().join(format!("jobs{jobs}.csv"));
        let out = armtwin(&[
            "sweep",
            NOISY,
            "--layouts",
            "6",
            "--seed",
            "20",
            "--obstacles",
            "1",
            "--near-path",
            "0.05",
            "--size",
            "0.06..0.16",
            "--planner",
            "mpaa,astar",
            "--jobs",
            jobs,
            "--csv",
            csv.to_str().unwrap(),
        ]);
        assert!(
            matches!(out.status.code(), Some(0 | 1)),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        sweep_rows(&csv)
    };
    let one = sweep("1");
    assert_eq!(one.len(), 1 + 6 * 2);
    assert_eq!(one, sweep("2"));

    // Layout 3 (seed 23) alone, through `gen` and `run --obstacles`.
    let layout = dir.path().join("layout.toml");
    let out = armtwin(&[
        "gen",
        "--scene",
        NOISY,
        "--seed",
        "23",
        "--obstacles",
        "1",
        "--near-path",
        "0.05",
        "--size",
        "0.06..0.16",
        "--out",
        layout.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (_, alone) = run(
        Path::new(NOISY),
        &["--planner", "mpaa", "--obstacles", layout.to_str().unwrap()],
    );
    let header = &one[0];
    let row = one
        .iter()
        .find(|r| r[0] == "3" && r.contains(&"mpaa".to_string()))
        .expect("layout 3's mpaa row");
    for key in ["steps", "replans", "expansions", "collisions", "outcome"] {
        let col = header.iter().position(|h| h == key).unwrap();
        let want = match &alone[key] {
            Value::String(s) => s.clone(),
            v => v.to_string(),
        };
        assert_eq!(row[col], want, "{key}");
    }
}

/// The seed arm at home, and a box beside its tool, within range.
struct Bench {
    geometry: ArmGeometry,
    home: Joints,
    table: scene::Table,
    wall: Obstacle,
}

fn bench() -> Bench {
    let s = scene::parse(SEED, "seed").unwrap();
    let arm = Arm::from_spec(&s.arm);
    let home = Joints::from_degrees(s.arm.home_deg);
    let g = arm.forward(home);
    Bench {
        geometry: ArmGeometry::new(&arm, s.arm.tool_length),
        home,
        table: s.table,
        wall: Obstacle {
            center: [g.x + 0.07, g.y, g.z],
            shape: Shape::Box {
                size: [0.02, 0.08, 0.08],
            },
            yaw_deg: 0.0,
            ..Obstacle::default()
        },
    }
}

fn sensor(b: &Bench, obstacles: &[Obstacle], imp: Imperfection) -> Sensor {
    Sensor::new(
        SensorModel::Proximity,
        0.1,
        0.01,
        0.01,
        obstacles,
        &b.table,
        imp,
        &scene::OccupancyMapSettings::default(),
    )
}

fn cells(reading: &armtwin::twin::Reading) -> HashSet<[i32; 3]> {
    match &reading.discovery {
        Some(Discovery::Voxels { cells, .. }) => cells.iter().copied().collect(),
        None => HashSet::new(),
        other => panic!("{other:?}"),
    }
}

fn imperfect(noise_std: f64, dropout: f64, false_positive_rate: f64, seed: u64) -> Imperfection {
    Imperfection {
        noise_std,
        dropout,
        false_positive_rate,
        latency_steps: 0,
        seed,
    }
}

#[test]
fn noise_moves_the_reported_voxels_off_the_surface_by_about_its_size() {
    let b = bench();
    let walls = [b.wall.clone()];
    let exact = cells(&sensor(&b, &walls, Imperfection::none()).sense(&b.geometry, b.home));
    assert!(exact.len() > 20, "the wall is in range: {}", exact.len());
    let mut noisy = sensor(&b, &walls, imperfect(0.005, 0.0, 0.0, 1));
    let reading = noisy.sense(&b.geometry, b.home);
    let moved = cells(&reading);
    assert_ne!(moved, exact);
    // Within a few standard deviations: every reported voxel within 3
    // voxels (25 mm = 5 sigma and the voxel) of one the exact sensor saw.
    for c in &moved {
        let near = exact
            .iter()
            .any(|e| (0..3).all(|k| (c[k] - e[k]).abs() <= 3));
        assert!(near, "{c:?} far from the surface");
    }
    // The samples themselves are off the wall's faces (x = centre +- 1 cm).
    let off: Vec<f64> = reading
        .reported
        .iter()
        .map(|p| {
            let dx = (p.x - b.wall.center[0]).abs() - 0.01;
            let dy = (p.y - b.wall.center[1]).abs() - 0.04;
            let dz = (p.z - b.wall.center[2]).abs() - 0.04;
            dx.max(dy).max(dz).abs()
        })
        .collect();
    let mean = off.iter().sum::<f64>() / off.len() as f64;
    assert!(
        (0.001..0.01).contains(&mean),
        "mean distance off the surface {mean}"
    );
    // The same seed draws the same reading; another seed another.
    let again =
        cells(&sensor(&b, &walls, imperfect(0.005, 0.0, 0.0, 1)).sense(&b.geometry, b.home));
    assert_eq!(again, moved);
    let other =
        cells(&sensor(&b, &walls, imperfect(0.005, 0.0, 0.0, 2)).sense(&b.geometry, b.home));
    assert_ne!(other, moved);
}

#[test]
fn dropout_reports_a_part_of_what_the_exact_sensor_sees_and_1_reports_nothing() {
    let b = bench();
    let walls = [b.wall.clone()];
    let exact = cells(&sensor(&b, &walls, Imperfection::none()).sense(&b.geometry, b.home));
    let some = cells(&sensor(&b, &walls, imperfect(0.0, 0.8, 0.0, 1)).sense(&b.geometry, b.home));
    assert!(
        !some.is_empty() && some.len() < exact.len(),
        "{} of {}",
        some.len(),
        exact.len()
    );
    assert!(some.is_subset(&exact));
    let mut blind = sensor(&b, &walls, imperfect(0.0, 1.0, 0.0, 1));
    for _ in 0..5 {
        assert!(blind.sense(&b.geometry, b.home).discovery.is_none());
    }
    assert_eq!(blind.discovered_obstacles(), 0);
}

#[test]
fn phantoms_are_within_range_above_the_table_and_out_of_the_dead_zone() {
    let b = bench();
    let rate = 5.0;
    let mut ghosts = sensor(&b, &[], imperfect(0.0, 0.0, rate, 4));
    let mut parts: Vec<Part> = Vec::new();
    b.geometry.parts(b.home, &mut parts);
    let distance = |p: &nalgebra::Point3<f64>| {
        let v = Vector::new(p.x as f32, p.y as f32, p.z as f32);
        parts
            .iter()
            .map(|part| part.shape().distance_to_point(&part.pose, v, true))
            .fold(f32::INFINITY, f32::min) as f64
    };
    let mut n = 0;
    let readings = 40;
    for _ in 0..readings {
        let r = ghosts.sense(&b.geometry, b.home);
        assert!(r.reported.is_empty());
        assert_eq!(cells(&r).len(), r.phantoms.len());
        for p in &r.phantoms {
            let d = distance(p);
            assert!(p.z >= 0.0, "below the table: {p}");
            assert!(d <= 0.1 + 1e-6, "out of range: {d}");
            assert!(d >= 0.01 + DEAD_ZONE_PAD, "in the dead zone: {d}");
            n += 1;
        }
    }
    let stats = ghosts.stats();
    assert_eq!(stats.readings, readings);
    assert_eq!(stats.phantom_cells, n);
    // Poisson with mean 5 a reading: 200 expected, fewer kept (the dead
    // zone, voxels that straddle the range's edge, two in one voxel). Few
    // make a voxel occupied: the space around the arm, seen empty reading
    // after reading, needs several hits.
    assert!(stats.phantom_returns > n);
    let drawn = stats.phantom_returns + stats.dead_zone_discards + stats.beyond_range_discards;
    assert!(
        (100..=260).contains(&drawn),
        "{drawn} phantoms in {readings} readings"
    );
    assert!(stats.dead_zone_discards > 0);
    assert!(stats.beyond_range_discards > 0);
}

/// Asserts the bad-input contract (exit 2, one line naming the file and
/// the field, nothing on stdout).
fn assert_bad(out: &Output, file: &Path, field: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{field}: {stderr}");
    assert!(out.stdout.is_empty(), "{field}: output on bad input");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr:?}");
    assert!(stderr.contains(&file.display().to_string()), "{stderr}");
    assert!(stderr.contains(field), "names {field}: {stderr}");
}

#[test]
fn bad_sensor_imperfections_are_bad_input_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    for (i, (line, field)) in [
        ("dropout = 1.5", "sensor.dropout"),
        ("dropout = -0.1", "sensor.dropout"),
        ("dropout = nan", "sensor.dropout"),
        ("noise_std = -0.001", "sensor.noise_std"),
        ("noise_std = inf", "sensor.noise_std"),
        ("noise_std = 0.5", "sensor.noise_std"),
        ("false_positive_rate = -1.0", "sensor.false_positive_rate"),
        ("false_positive_rate = 1e9", "sensor.false_positive_rate"),
        ("false_positive_rate = nan", "sensor.false_positive_rate"),
        ("latency_steps = -1", "sensor.latency_steps"),
        ("latency_steps = 1.5", "sensor.latency_steps"),
        ("latency_steps = 100000", "sensor.latency_steps"),
        ("seed = -3", "sensor.seed"),
    ]
    .iter()
    .enumerate()
    {
        let path = write(
            dir.path(),
            &format!("bad{i}.toml"),
            &with_sensor(SEED, line),
        );
        let out = armtwin(&["run", path.to_str().unwrap(), "--no-record", "--json"]);
        assert_bad(&out, &path, field);
    }
    // Only the proximity sensor has samples to make imperfect.
    let object =
        with_sensor(SEED, "dropout = 0.2").replace("model = \"proximity\"", "model = \"object\"");
    let path = write(dir.path(), "object.toml", &object);
    assert_bad(
        &armtwin(&["calibrate", path.to_str().unwrap()]),
        &path,
        "sensor.dropout",
    );
    // ...also when --sensor puts another model in the scene's place.
    for sensor in ["contact", "object"] {
        let out = armtwin(&["run", NOISY, "--no-record", "--sensor", sensor]);
        assert_bad(&out, Path::new(NOISY), "sensor.noise_std");
        let out = armtwin(&["sweep", NOISY, "--layouts", "2", "--sensor", sensor]);
        assert_bad(&out, Path::new(NOISY), "sensor.noise_std");
    }
    // A seed alone changes nothing, whatever the model.
    let seeded =
        with_sensor(SEED, "seed = 7").replace("model = \"proximity\"", "model = \"contact\"");
    let path = write(dir.path(), "seeded.toml", &seeded);
    assert!(
        armtwin(&["calibrate", path.to_str().unwrap()])
            .status
            .success()
    );
}

/// A `[map]` whose evidence could not cross the threshold both ways, or
/// that is no probability at all, is bad input naming the field; a map
/// that is written out with its defaults is the map a scene has without it.
#[test]
fn bad_map_parameters_are_bad_input_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    for (i, (table, field)) in [
        ("prob_hit = 1.0", "map.prob_hit"),
        ("prob_hit = 0.0", "map.prob_hit"),
        ("prob_hit = 0.4", "map.prob_hit"),
        ("prob_miss = 0.0", "map.prob_miss"),
        ("prob_miss = 0.6", "map.prob_miss"),
        ("prob_miss = nan", "map.prob_miss"),
        ("clamp_min = -0.1", "map.clamp_min"),
        ("clamp_min = 0.5", "map.clamp_min"),
        ("clamp_max = 1.5", "map.clamp_max"),
        ("occupied = 0.97", "map.occupied"),
        ("occupied = 0.1", "map.clamp_min"),
        ("occupied = \"high\"", "map.occupied"),
        ("threshold = 0.5", "threshold"),
    ]
    .iter()
    .enumerate()
    {
        let path = write(
            dir.path(),
            &format!("map{i}.toml"),
            &format!("{SEED}\n[map]\n{table}\n"),
        );
        let out = armtwin(&["run", path.to_str().unwrap(), "--no-record", "--json"]);
        assert_bad(&out, &path, field);
    }
    let defaults = write(
        dir.path(),
        "defaults.toml",
        &format!(
            "{SEED}\n[map]\nprob_hit = 0.7\nprob_miss = 0.4\nclamp_min = 0.12\nclamp_max = 0.97\noccupied = 0.5\n"
        ),
    );
    let (_, written) = run(&defaults, &[]);
    let (_, plain) = run(Path::new("scenes/seed.toml"), &[]);
    assert_eq!(timeless(written), timeless(plain));
}

/// The distance from `p` to the box of half extents `h` at `pose` (0 inside).
fn box_distance(p: Vector, h: Vector, pose: &parry3d::math::Pose) -> f32 {
    let local = pose.inverse_transform_point(p);
    (local.abs() - h).max(Vector::ZERO).length()
}

/// The perfect sensor's known surface is as precise as docs/scenes.md
/// ("What the planner knows of a surface") says:
/// over boxes of every yaw beside the arm, no known solid stands more than
/// 1.1 mm proud of the true box, and wherever the surface was sensed
/// around it, a point the known solids leave `margin` of room is at least
/// `margin` from the true box (the margin means what it says).
#[test]
fn the_perfect_sensors_known_surface_is_within_a_millimetre_of_the_true_one() {
    let b = bench();
    let margin = 0.01f32;
    let mut rng = armtwin::rng::Rng::new(26);
    let mut parts = Vec::new();
    b.geometry.parts(b.home, &mut parts);
    let (mut proud, mut checked) = (0.0f32, 0);
    for case in 0..200 {
        let size = [0, 1, 2].map(|_| rng.uniform(0.02, 0.08));
        let wall = Obstacle {
            center: [
                b.wall.center[0] + rng.uniform(-0.01, 0.01),
                b.wall.center[1] + rng.uniform(-0.02, 0.02),
                b.wall.center[2] + rng.uniform(-0.02, 0.02),
            ],
            shape: Shape::Box { size },
            yaw_deg: rng.uniform(0.0, 90.0).round(),
            ..Obstacle::default()
        };
        let truth = armtwin::planning::Solid::from_obstacle(&wall);
        let mut s = sensor(&b, std::slice::from_ref(&wall), Imperfection::none());
        let mut known = armtwin::planning::KnownWorld::new(&b.table);
        if let Some(d) = s.sense(&b.geometry, b.home).discovery {
            known.add(&d);
        }
        let solids: Vec<_> = known.live_solids().cloned().collect();
        assert!(!solids.is_empty(), "case {case}: nothing sensed");
        let h_true = truth.half_extents();
        for k in &solids {
            let h = k.half_extents();
            for c in 0..8 {
                let corner = Vector::new(
                    if c & 1 == 0 { -h.x } else { h.x },
                    if c & 2 == 0 { -h.y } else { h.y },
                    if c & 4 == 0 { -h.z } else { h.z },
                );
                let p = k.pose.transform_point(corner);
                proud = proud.max(box_distance(p, h_true, &truth.pose));
            }
        }
        // Points around the box whose nearest surface was all sensed: at
        // least 2 cm inside the sensor's range of the arm.
        for _ in 0..400 {
            let local = Vector::new(
                rng.uniform(-1.0, 1.0) as f32 * (h_true.x + 0.02),
                rng.uniform(-1.0, 1.0) as f32 * (h_true.y + 0.02),
                rng.uniform(-1.0, 1.0) as f32 * (h_true.z + 0.02),
            );
            let p = truth.pose.transform_point(local);
            let t = box_distance(p, h_true, &truth.pose);
            let near_arm = parts
                .iter()
                .map(|part| part.shape().distance_to_point(&part.pose, p, true))
                .fold(f32::INFINITY, f32::min);
            if t <= 0.0 || near_arm + t > 0.1 - 0.02 {
                continue;
            }
            let k = solids
                .iter()
                .map(|s| box_distance(p, s.half_extents(), &s.pose))
                .fold(f32::INFINITY, f32::min);
            checked += 1;
            assert!(
                k < margin || t >= margin - 1e-5,
                "case {case}: {p:?} is {t} from the box but {k} from what is known"
            );
        }
    }
    assert!(checked > 5000, "{checked} points checked");
    assert!(proud <= 0.0011, "known solids stand {proud} m proud");
}

/// How far `p` lies outside `wall` (negative inside), and whether it lies
/// off a face's middle: within `edge` of another face's plane.
fn outside(wall: &Obstacle, p: Vector, edge: f32) -> (f32, bool) {
    let Shape::Box { size } = wall.shape else {
        panic!("a box")
    };
    let q: Vec<f32> = (0..3)
        .map(|k| (p[k] - wall.center[k] as f32).abs() - 0.5 * size[k] as f32)
        .collect();
    let (k, out) = (0..3)
        .map(|k| (k, q[k]))
        .fold((0, f32::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
    let near_edge = (0..3).any(|j| j != k && q[j] > -edge);
    (out, near_edge)
}

#[test]
fn under_noise_the_known_surface_converges_on_the_true_one() {
    let b = bench();
    // A box thick enough that its faces lie more than the fusion's window
    // apart, as every box of the one-box family does.
    let wall = Obstacle {
        center: [b.wall.center[0] + 0.02, b.wall.center[1], b.wall.center[2]],
        shape: Shape::Box {
            size: [0.06, 0.08, 0.08],
        },
        ..b.wall.clone()
    };
    let sigma = 0.01;
    let mut s = sensor(
        &b,
        std::slice::from_ref(&wall),
        imperfect(sigma, 0.0, 0.0, 3),
    );
    let mut told: std::collections::HashMap<[i32; 3], Vec<Vector>> = Default::default();
    // After each reading, the worst told point's distance out of the box
    // over the faces' middles (2 cm from their edges), and over all.
    let (mut faces, mut all) = (Vec::new(), Vec::new());
    let mut raw = f32::NEG_INFINITY;
    for _ in 0..30 {
        let reading = s.sense(&b.geometry, b.home);
        for p in &reading.reported {
            let at = Vector::new(p.x as f32, p.y as f32, p.z as f32);
            raw = raw.max(outside(&wall, at, 0.0).0);
        }
        if let Some(Discovery::Voxels {
            freed,
            points,
            cells,
            ..
        }) = reading.discovery
        {
            for c in &freed {
                told.remove(c);
            }
            for c in cells {
                told.entry(c).or_default();
            }
            for p in points {
                told.entry(p.cell).or_default().push(p.at);
            }
        }
        let out: Vec<(f32, bool)> = told
            .values()
            .flatten()
            .map(|&p| outside(&wall, p, 0.02))
            .collect();
        let worst = |keep: &dyn Fn(bool) -> bool| {
            out.iter()
                .filter(|o| keep(o.1))
                .map(|o| o.0)
                .fold(f32::NEG_INFINITY, f32::max)
        };
        faces.push(worst(&|near| !near));
        all.push(worst(&|_| true));
    }
    assert!(told.len() > 20, "the box is known: {}", told.len());
    let sigma = sigma as f32;
    // The raw returns of new voxels stand about 2 sigma out.
    assert!(raw > 1.5 * sigma, "the raw returns stand {raw} out");
    // A face's middle starts within a sigma and ends within 3 mm, the
    // most a told surface may lie too far out before it is told again
    // (measured: 5.5 mm after one reading, 3.3 mm after 30).
    let (first, last) = (faces[0], faces[faces.len() - 1]);
    assert!(first < sigma, "faces after one reading: {first}");
    assert!(last < 0.0035, "faces after 30 readings: {last}");
    assert!(last < first, "converges: {first} then {last}");
    // At an edge the plane through two faces' returns is lifted by their
    // spread across it, and stands out by up to about two sigma
    // (measured: 1.75 cm after 30 readings).
    let edges = all[all.len() - 1];
    assert!(
        edges < 2.0 * sigma && edges < raw,
        "edges: {edges}, raw {raw}"
    );
}
