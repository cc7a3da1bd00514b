//! Obstacles that move, appear and vanish (`path`, `appear`, `vanish`):
//! the sensor sees them where they are at the simulated time, the physics
//! drives them as kinematic bodies whose touch is a real contact, a run
//! follows them, and bad motions are bad input.

use crate::util::armtwin;
use armtwin::kinematics::{Arm, Joints};
use armtwin::planning::{ArmGeometry, Discovery};
use armtwin::record::Recorder;
use armtwin::scene::{self, LoadedScene, Obstacle, SensorModel, Shape, Waypoint};
use armtwin::twin::Imperfection;
use armtwin::twin::Reading;
use armtwin::twin::{self, RunOptions, Sensor, TwinWorld};
use armtwin::vision;
use std::collections::HashSet;
use std::path::Path;

const SEED: &str = include_str!("../../scenes/seed.toml");

/// The family of moving layouts in docs/benchmarks.md ("Obstacles that move") (`gen` and `sweep` flags): one
/// static box in the way and one crossing the line from A to B.
const CROSSING: [&str; 10] = [
    "--obstacles",
    "1",
    "--near-path",
    "0.05",
    "--size",
    "0.04..0.08",
    "--clearance",
    "0.02",
    "--moving",
    "1",
];

/// The seed arm at home.
struct Bench {
    scene: scene::Scene,
    geometry: ArmGeometry,
    home: Joints,
    /// The gripper point at home.
    gripper: [f64; 3],
}

fn bench() -> Bench {
    let scene = scene::parse(SEED, "seed").unwrap();
    let arm = Arm::from_spec(&scene.arm);
    let home = Joints::from_degrees(scene.arm.home_deg);
    let g = arm.forward(home);
    Bench {
        geometry: ArmGeometry::new(&arm, scene.arm.tool_length),
        home,
        gripper: [g.x, g.y, g.z],
        scene,
    }
}

/// A box that moves along `points` (time, centre), without a turn.
fn mover(size: [f64; 3], points: &[(f64, [f64; 3])]) -> Obstacle {
    let path: Vec<Waypoint> = points
        .iter()
        .map(|&(t, center)| Waypoint {
            t,
            center,
            yaw_deg: 0.0,
        })
        .collect();
    Obstacle {
        center: path[0].center,
        shape: Shape::Box { size },
        path,
        ..Obstacle::default()
    }
}

fn sensor(b: &Bench, model: SensorModel, obstacles: &[Obstacle]) -> Sensor {
    Sensor::new(
        model,
        0.1,
        0.01,
        0.01,
        obstacles,
        &b.scene.table,
        Imperfection::none(),
        &scene::OccupancyMapSettings::default(),
    )
}

fn voxels(reading: &Reading) -> (HashSet<[i32; 3]>, HashSet<[i32; 3]>) {
    match &reading.discovery {
        Some(Discovery::Voxels { cells, freed, .. }) => (
            cells.iter().copied().collect(),
            freed.iter().copied().collect(),
        ),
        None => Default::default(),
        other => panic!("{other:?}"),
    }
}

/// A wall slides in beside the resting arm's tool (0.3 m away at 0 s,
/// 7 cm at 2 s) and vanishes at 3 s. The proximity sensor sees nothing
/// while it is out of range, then exactly what it sees of the same wall
/// standing there; once it has gone the sensor reports no new surface and
/// the map frees what it held of it.
#[test]
fn the_proximity_sensor_sees_a_moving_wall_where_it_is_now() {
    let b = bench();
    let g = b.gripper;
    let there = [g[0] + 0.07, g[1], g[2]];
    let size = [0.02, 0.08, 0.08];
    let mut wall = mover(
        size,
        &[(0.0, [there[0] + 0.3, there[1], there[2]]), (2.0, there)],
    );
    wall.vanish = Some(3.0);
    let mut s = sensor(&b, SensorModel::Proximity, std::slice::from_ref(&wall));
    for t in [0.0, 1.0] {
        s.set_time(t);
        let reading = s.sense(&b.geometry, b.home);
        assert!(reading.discovery.is_none(), "at {t} s: out of range");
    }
    assert_eq!(s.discovered_obstacles(), 0);

    s.set_time(2.0);
    let (arrived, _) = voxels(&s.sense(&b.geometry, b.home));
    let standing = Obstacle {
        center: there,
        shape: Shape::Box { size },
        ..Obstacle::default()
    };
    let (expected, _) =
        voxels(&sensor(&b, SensorModel::Proximity, &[standing]).sense(&b.geometry, b.home));
    assert!(expected.len() > 20, "the standing wall is in range");
    assert_eq!(arrived, expected, "seen where it is at 2 s");
    assert_eq!(s.discovered_obstacles(), 1);

    // Gone: nothing new, and the readings' misses free what was seen.
    let mut freed = HashSet::new();
    for k in 0..8 {
        s.set_time(3.0 + 0.1 * k as f64);
        let (cells, f) = voxels(&s.sense(&b.geometry, b.home));
        assert!(cells.is_empty(), "a vanished wall reports {cells:?}");
        freed.extend(f);
    }
    assert!(freed.is_subset(&arrived));
    assert!(
        freed.len() * 2 > arrived.len(),
        "only {} of {} voxels freed",
        freed.len(),
        arrived.len()
    );
}

/// The object sensor reports a moving box standing where it was seen,
/// and one that has not appeared yet not at all.
#[test]
fn the_object_sensor_reports_a_moving_box_where_it_was_seen() {
    let b = bench();
    let g = b.gripper;
    let there = [g[0] + 0.07, g[1], g[2]];
    let size = [0.02, 0.08, 0.08];
    let mut late = Obstacle {
        center: there,
        shape: Shape::Box { size },
        ..Obstacle::default()
    };
    late.appear = Some(5.0);
    let boxes = [
        mover(
            size,
            &[(0.0, [there[0] + 0.3, there[1], there[2]]), (2.0, there)],
        ),
        late,
    ];
    let mut s = sensor(&b, SensorModel::Object, &boxes);
    s.set_time(0.0);
    assert!(s.sense(&b.geometry, b.home).discovery.is_none());
    s.set_time(2.5);
    match s.sense(&b.geometry, b.home).discovery {
        Some(Discovery::Box(o)) => {
            assert_eq!(o.center, there);
            assert_eq!(o.shape, Shape::Box { size });
            assert!(!o.is_moving(), "reported standing: {o:?}");
        }
        other => panic!("{other:?}"),
    }
    // The late box stands in range too, but is not there before 5 s.
    assert!(s.sense(&b.geometry, b.home).discovery.is_none());
    s.set_time(5.0);
    assert!(matches!(
        s.sense(&b.geometry, b.home).discovery,
        Some(Discovery::Box(_))
    ));
    assert_eq!(s.discovered_obstacles(), 2);
}

/// What the resting arm went through: the collisions counted, and when
/// it was first pushed off home (a joint more than 1e-4 rad off) and by
/// how much at most (rad).
struct Held {
    collisions: Vec<twin::Collision>,
    first_push_s: Option<f64>,
    deviation: f64,
}

/// Steps the seed world with the arm held at home for `seconds`.
fn hold_home(b: &Bench, obstacles: &[Obstacle], seconds: f64) -> Held {
    let mut world = TwinWorld::new(&b.scene, &b.geometry, b.home, [0.08, 0.07], obstacles);
    let still = Joints::new(0.0, 0.0, 0.0);
    let mut held = Held {
        collisions: Vec::new(),
        first_push_s: None,
        deviation: 0.0,
    };
    while world.time() < seconds {
        world.set_targets(b.home, still);
        world.step();
        let q = world.joints();
        let off = [
            q.yaw - b.home.yaw,
            q.shoulder - b.home.shoulder,
            q.elbow - b.home.elbow,
        ]
        .map(f64::abs)
        .into_iter()
        .fold(0.0, f64::max);
        if off > 1e-4 && held.first_push_s.is_none() {
            held.first_push_s = Some(world.time());
        }
        held.deviation = held.deviation.max(off);
    }
    held.collisions = world.collisions().to_vec();
    held
}

/// A box driven across the table at 25 cm/s through the forearm of the arm
/// resting at home: a kinematic body, so it pushes the arm when it gets
/// there and the touch is a contact counted like any other. The same box
/// gone before it gets there, or appearing only after it has passed,
/// touches nothing.
#[test]
fn a_kinematic_box_driven_through_the_resting_arm_is_a_contact() {
    let b = bench();
    let arm = Arm::from_spec(&b.scene.arm);
    let g = b.gripper;
    // The middle of the forearm, halfway from the elbow to the gripper:
    // the elbow is the upper arm's length out from the shoulder at its
    // 60 deg elevation, towards -y (the seed's base yaw).
    let s = arm.shoulder();
    let up = b.scene.arm.upper_arm;
    let e60 = 60f64.to_radians();
    let (ey, ez) = (s.y - up * e60.cos(), s.z + up * e60.sin());
    let mid = [g[0], 0.5 * (ey + g[1]), 0.5 * (ez + g[2])];
    let crossing = mover(
        [0.04, 0.04, 0.04],
        &[
            (0.5, [0.45, mid[1], mid[2]]),
            (2.5, [-0.05, mid[1], mid[2]]),
        ],
    );
    let held = hold_home(&b, std::slice::from_ref(&crossing), 3.0);
    // Its face reaches the forearm (x = 0.19, radius 2 cm; box half 2 cm)
    // at 0.5 + (0.45 - 0.23) / 0.25 = 1.38 s.
    let push = held.first_push_s.expect("the arm is pushed");
    assert!((1.37..1.40).contains(&push), "first pushed at {push} s");
    assert!(held.deviation > 0.01, "pushed only {} rad", held.deviation);
    let first = held.collisions.first().expect("a contact is counted");
    assert_eq!((first.ours, first.theirs), ("arm", "obstacle"));
    // Counted while the box passes the forearm (its 4 cm and the link's
    // 4 cm take 0.32 s); later than the first push, as for any contact:
    // Rapier's contact recycling leaves a pair's reported separation, which
    // the count reads, stale until the pair has moved a few centimetres.
    assert!(
        (push..1.70).contains(&first.time_s),
        "counted at {} s",
        first.time_s
    );

    let mut gone = crossing.clone();
    gone.vanish = Some(1.0);
    let held = hold_home(&b, &[gone], 3.0);
    assert!(held.collisions.is_empty(), "{:?}", held.collisions);
    assert_eq!(held.first_push_s, None);
    let mut late = crossing;
    late.appear = Some(2.0);
    let held = hold_home(&b, &[late], 3.0);
    assert!(held.collisions.is_empty(), "{:?}", held.collisions);
    assert_eq!(held.first_push_s, None);
}

fn run(loaded: &LoadedScene, obstacles: Vec<Obstacle>) -> armtwin::report::RunReport {
    let calibration = vision::calibrate(loaded).unwrap();
    let mut options = RunOptions::from_scene(loaded);
    options.obstacles = obstacles;
    twin::prepare(loaded, &calibration, &options)
        .expect("valid task")
        .run(Recorder::disabled())
}

/// A whole run follows the obstacles' times: the seed wall appearing after
/// the start is still found and gone around, and one that vanishes before
/// the arm comes near is never seen, which makes the run the empty
/// scene's.
#[test]
fn a_run_sees_the_seed_wall_only_while_it_is_there() {
    let loaded = scene::load(Path::new("scenes/seed.toml")).unwrap();
    let wall = loaded.scene.obstacles[0].clone();
    let mut late = wall.clone();
    late.appear = Some(0.5);
    let r = run(&loaded, vec![late]);
    assert!(r.reached, "{:?}", r.reason);
    assert_eq!(r.collisions, 0, "{:?}", r.collision_log);
    assert_eq!(r.discovered_obstacles, 1);

    let mut early = wall;
    early.vanish = Some(0.5);
    let r = run(&loaded, vec![early]);
    let empty = run(&loaded, Vec::new());
    assert!(r.reached);
    assert_eq!(r.discovered_obstacles, 0);
    assert_eq!((r.steps, r.replans), (empty.steps, empty.replans));
}

/// Bad motions in a layout file: one line naming the file and the field,
/// exit 2.
#[test]
fn bad_motions_are_bad_input_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "path = [{ t = 0.0, center = [0.1, 0.3, 0.04] }, { t = 2.0, center = [0.3, 0.3, 0.04] }, { t = 1.0, center = [0.3, 0.1, 0.04] }]",
            "obstacles[0].path[2].t",
        ),
        (
            "path = [{ t = -1.0, center = [0.1, 0.3, 0.04] }]",
            "obstacles[0].path[0].t",
        ),
        (
            "center = [0.1, 0.3, 0.04]\nappear = 3.0\nvanish = 2.0",
            "obstacles[0].vanish",
        ),
        (
            "path = [{ t = 0.0, center = [0.1, 0.3, 0.04] }, { t = 2.0, center = [0.9, 0.3, 0.04] }]",
            "obstacles[0].path[1].center",
        ),
        (
            "path = [{ t = 0.0, center = [0.1, nan, 0.04] }]",
            "obstacles[0].path[0].center[1]",
        ),
    ];
    for (k, (fields, field)) in cases.into_iter().enumerate() {
        let file = dir.path().join(format!("bad{k}.toml"));
        std::fs::write(
            &file,
            format!("[[obstacles]]\nsize = [0.04, 0.04, 0.08]\n{fields}\n"),
        )
        .unwrap();
        let out = armtwin(&[
            "run",
            "scenes/seed.toml",
            "--obstacles",
            file.to_str().unwrap(),
            "--no-record",
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{field}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        let want = format!("armtwin: {}: {field}: ", file.display());
        assert!(stderr.starts_with(&want), "{stderr}");
    }
}

/// `scenes/crossing.toml`: the box crosses the transfer path and comes
/// at the arm that waits for it; read on the sensor's clock (20 Hz where
/// something moves), the arm backs away, keeps the margin from the box
/// throughout and places the body. A still world never holds or backs
/// away: nothing there comes at the arm.
#[test]
fn the_arm_backs_away_from_a_crossing_box_and_places_the_body() {
    let loaded = scene::load(Path::new("scenes/crossing.toml")).unwrap();
    let margin = loaded.scene.planner.margin;
    let r = run(&loaded, loaded.scene.obstacles.clone());
    assert!(r.reached, "{:?}", r.reason);
    assert_eq!((r.collisions, r.struck), (0, 0), "{:?}", r.collision_log);
    assert!(r.retreats >= 1, "{r}");
    let d = r.min_separation_m.expect("the box moves");
    assert!(d >= margin, "{d} m");
    assert!(r.to_string().contains("backed away "), "{r}");

    let seed = scene::load(Path::new("scenes/seed.toml")).unwrap();
    let r = run(&seed, seed.scene.obstacles.clone());
    assert_eq!((r.holds, r.struck, r.retreats), (0, 0, 0));
    assert_eq!(r.hold_time_s.to_bits(), 0f64.to_bits());
    let json = serde_json::to_value(&r).unwrap();
    assert!(json.get("retreats").is_none(), "{json}");
}

/// The crossing box sent from A along the transfer path, at the arm
/// carrying the body: with the object sensor the arm backs away from it
/// and is never touched; with readings at the lattice states only
/// (`sensor.rate_hz = 0`) it backs away too, later.
fn from_a() -> Obstacle {
    let loaded = scene::load(Path::new("scenes/crossing.toml")).unwrap();
    let mut from_a = loaded.scene.obstacles[0].clone();
    from_a.path = vec![
        Waypoint {
            t: 1.0,
            center: [0.269, 0.005, 0.06],
            yaw_deg: 0.0,
        },
        Waypoint {
            t: 7.0,
            center: [0.121, 0.265, 0.06],
            yaw_deg: 0.0,
        },
    ];
    from_a.center = from_a.path[0].center;
    from_a
}

/// A box that comes at the arm is backed away from, with the sensor's
/// clock or without it, and never touches it.
#[test]
fn a_box_coming_at_the_arm_is_backed_away_from_not_struck() {
    let mut loaded = scene::load(Path::new("scenes/crossing.toml")).unwrap();
    for (rate, sensor) in [
        (None, SensorModel::Proximity),
        (None, SensorModel::Object),
        (Some(0.0), SensorModel::Proximity),
        (Some(0.0), SensorModel::Object),
    ] {
        loaded.scene.sensor.rate_hz = rate;
        let calibration = vision::calibrate(&loaded).unwrap();
        let mut options = RunOptions::from_scene(&loaded);
        options.obstacles = vec![from_a()];
        options.sensor = sensor;
        let r = twin::prepare(&loaded, &calibration, &options)
            .unwrap()
            .run(Recorder::disabled());
        let what = format!("{sensor} at {rate:?} Hz");
        assert!(r.reached, "{what}: {:?}", r.reason);
        assert_eq!(
            (r.collisions, r.struck),
            (0, 0),
            "{what}: {:?}",
            r.collision_log
        );
        assert!(r.retreats >= 1, "{what}: {r}");
        let d = r.min_separation_m.expect("a box moved");
        assert!(d > 0.005, "{what}: {d} m");
    }
}

/// A box that comes up beside A while the arm goes down to it, and stays
/// there a while: the arm stops on the way down, backs up to where the
/// descent began once the box is within the margin, and comes down again
/// when it has gone. Holding where it stopped kept the box within the
/// margin for 1.85 s; backing up, for 0.40 s.
#[test]
fn the_arm_backs_up_from_a_box_parked_beside_a_and_comes_down_again() {
    let loaded = scene::load(Path::new("scenes/crossing.toml")).unwrap();
    let mut beside_a = loaded.scene.obstacles[0].clone();
    let at = |t: f64, x: f64| Waypoint {
        t,
        center: [x, 0.07, 0.06],
        yaw_deg: 0.0,
    };
    beside_a.path = vec![at(0.5, 0.25), at(1.8, 0.13), at(3.5, 0.13), at(5.0, 0.25)];
    beside_a.center = beside_a.path[0].center;
    let r = run(&loaded, vec![beside_a]);
    assert!(r.reached, "{:?}", r.reason);
    assert_eq!((r.collisions, r.struck), (0, 0), "{:?}", r.collision_log);
    assert!(r.retreats >= 1, "{r}");
    let under = r.under_margin_s.expect("the box moves");
    assert!(under > 0.0 && under < 0.6, "{under} s within the margin");
}

/// A run reports how near the obstacles that move came to the arm (and
/// the carried body): the least distance over its physics steps and the
/// time within the margin. The box sent from A comes within the margin of
/// the arm the object sensor guides before it backs away; a static scene
/// reports neither field, as it always did.
#[test]
fn a_run_reports_how_near_a_moving_box_came() {
    let loaded = scene::load(Path::new("scenes/crossing.toml")).unwrap();
    let margin = loaded.scene.planner.margin;
    let calibration = vision::calibrate(&loaded).unwrap();
    let mut options = RunOptions::from_scene(&loaded);
    options.obstacles = vec![from_a()];
    options.sensor = SensorModel::Object;
    let r = twin::prepare(&loaded, &calibration, &options)
        .unwrap()
        .run(Recorder::disabled());
    assert_eq!((r.collisions, r.struck), (0, 0), "{:?}", r.collision_log);
    let d = r.min_separation_m.expect("the box moves");
    assert!(d > 0.0 && d < margin, "{d} m");
    let under = r.under_margin_s.expect("with the separation");
    assert!(under > 0.0 && under < r.sim_time_s, "{under} s");
    assert!(
        r.to_string().contains("closest a moving obstacle came: "),
        "{r}"
    );
    // Moved away for good before the run starts, it is never present.
    let mut gone = loaded.scene.obstacles[0].clone();
    gone.vanish = Some(0.0);
    gone.appear = None;
    let r = run(&loaded, vec![gone]);
    assert_eq!(r.min_separation_m, None);

    let seed = scene::load(Path::new("scenes/seed.toml")).unwrap();
    let r = run(&seed, seed.scene.obstacles.clone());
    assert_eq!((r.min_separation_m, r.under_margin_s), (None, None));
    let json = serde_json::to_value(&r).unwrap();
    assert!(json.get("min_separation_m").is_none(), "{json}");
    assert!(json.get("under_margin_s").is_none(), "{json}");
}

/// `gen --moving` with a speed that is not one (negative, reversed, zero):
/// one line naming `--speed`, exit 2, no file.
#[test]
fn a_bad_speed_is_bad_input_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("layout.toml");
    for speed in ["-0.01..0.05", "0.05..0.01", "0", "fast"] {
        let r = armtwin(&[
            "gen",
            "--obstacles",
            "1",
            "--moving",
            "1",
            "--speed",
            speed,
            "--out",
            out.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{speed}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains("--speed"), "{stderr}");
        assert!(!out.exists(), "{speed}: a file was written");
    }
    // A good one writes a layout whose moving box `run` accepts.
    let out_path = out.to_str().unwrap();
    let gen_args = [
        &["gen"][..],
        &CROSSING[..],
        &["--speed", "0.05", "--seed", "21234", "--out", out_path],
    ]
    .concat();
    let r = armtwin(&gen_args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let r = armtwin(&[
        "run",
        "scenes/seed.toml",
        "--obstacles",
        out.to_str().unwrap(),
        "--no-record",
        "--json",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let report: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(report["obstacles"], 2);
    assert_eq!(report["collisions"], 0);
}

/// A sweep of layouts with a crossing box is the same run for run with
/// one thread and two (simulated time decides when the box is where),
/// holds included.
#[test]
fn a_moving_sweep_is_the_same_on_one_thread_and_two() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = |jobs: &str| {
        let out_file = dir.path().join(format!("jobs{jobs}.json"));
        let head = [
            "sweep",
            "scenes/seed.toml",
            "--layouts",
            "6",
            "--seed",
            "21326",
        ];
        let tail = [
            "--speed",
            "0.01..0.05",
            "--planner",
            "mpaa,astar",
            "--jobs",
            jobs,
        ];
        let out_path = out_file.to_str().unwrap();
        let out = armtwin(&[&head[..], &CROSSING[..], &tail[..], &["--out", out_path]].concat());
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut result: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
        let rows = result["rows"].as_array_mut().unwrap();
        for r in rows.iter_mut() {
            let r = r.as_object_mut().unwrap();
            r.remove("plan_time_s");
            r.remove("wall_time_s");
        }
        rows.clone()
    };
    let one = sweep("1");
    assert_eq!(one.len(), 12);
    assert!(
        one.iter().any(
            |r| r["holds"].as_u64().unwrap_or(0) > 0 || r["retreats"].as_u64().unwrap_or(0) > 0
        ),
        "no run held or backed away"
    );
    assert!(
        one.iter()
            .all(|r| r["obstacles"] == 2 && r["collisions"] == 0)
    );
    assert_eq!(one, sweep("2"));
}

/// The object sensor tells the planner when a box it reported moves on
/// or vanishes, and the planner then knows it only where it is now.
#[test]
fn the_object_sensor_reports_a_box_moving_on_and_the_planner_forgets_where_it_was() {
    let b = bench();
    let g = b.gripper;
    let there = [g[0] + 0.07, g[1], g[2]];
    let on = [there[0] + 0.03, there[1], there[2]];
    let size = [0.02, 0.08, 0.08];
    let mut m = mover(
        size,
        &[
            (0.0, [there[0] + 0.3, there[1], there[2]]),
            (2.0, there),
            (3.0, on),
        ],
    );
    m.vanish = Some(4.0);
    let mut s = sensor(&b, SensorModel::Object, std::slice::from_ref(&m));
    let mut known = armtwin::planning::KnownWorld::new(&b.scene.table);
    let mut read = |s: &mut Sensor, t: f64| {
        s.set_time(t);
        let d = s.sense(&b.geometry, b.home).discovery;
        if let Some(d) = &d {
            known.add(d);
        }
        (
            d,
            known
                .live_solids()
                .map(|k| k.pose.translation)
                .collect::<Vec<_>>(),
        )
    };
    let (d, _) = read(&mut s, 2.0);
    assert!(matches!(d, Some(Discovery::Box(_))), "{d:?}");
    // Standing still: nothing new.
    assert!(read(&mut s, 2.0).0.is_none());
    let (d, live) = read(&mut s, 3.0);
    match d {
        Some(Discovery::Moved {
            was,
            now: Some(now),
        }) => {
            assert_eq!(was.center, there);
            assert_eq!(now.center, on);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(live.len(), 1);
    assert!((live[0].x as f64 - on[0]).abs() < 1e-6, "{live:?}");
    let (d, live) = read(&mut s, 4.5);
    assert!(
        matches!(d, Some(Discovery::Moved { now: None, .. })),
        "{d:?}"
    );
    assert!(live.is_empty(), "{live:?}");
}
