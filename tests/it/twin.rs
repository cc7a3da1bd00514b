//! The twin end to end: every shipped scene meets its expectations through
//! the binary, random layouts are placed without a collision, runs are
//! deterministic, and the planner learns of obstacles only from the sensor.

use armtwin::record::Recorder;
use armtwin::report::{RunOutcome, RunReport};
use armtwin::rng::Rng;
use armtwin::scene::{self, LoadedScene, Obstacle, PlannerKind, SensorModel, Shape};
use armtwin::twin::{self, RunOptions};
use armtwin::vision;
use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn run_binary(scene: &str, extra: &[&str]) -> (Option<i32>, Value, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(["run", scene, "--no-record", "--json"])
        .args(extra)
        .output()
        .expect("the armtwin binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let json = serde_json::from_slice(&out.stdout).unwrap_or(Value::Null);
    (out.status.code(), json, stderr)
}

fn run_in_process(loaded: &LoadedScene, options: &RunOptions) -> RunReport {
    let calibration = vision::calibrate(loaded).expect("calibrates");
    twin::prepare(loaded, &calibration, options)
        .expect("valid task")
        .run(Recorder::disabled())
}

/// Every reachable shipped scene: placed, no collision, within 5 mm, and
/// within its own `[expect]` table (the binary exits 0 only then); the
/// physical gripper never more than 2 mm off its target, so the arm moves
/// where the planner checked (well inside its 1 cm margin).
#[test]
fn reachable_scenes_are_placed_without_collisions() {
    for name in ["seed", "seed-empty", "wall", "gap", "rendered"] {
        let path = format!("scenes/{name}.toml");
        let (code, report, stderr) = run_binary(&path, &[]);
        assert_eq!(code, Some(0), "{name}: {stderr}");
        assert_eq!(report["reached"], true, "{name}");
        assert_eq!(
            report["collisions"], 0,
            "{name}: {}",
            report["collision_log"]
        );
        let err = report["placement_error_m"].as_f64().unwrap();
        assert!(err <= 0.005, "{name}: placement error {err} m");
        let lag = report["max_tracking_error_m"].as_f64().unwrap();
        assert!(lag < 0.002, "{name}: tracking error {lag} m");
    }
}

#[test]
fn seed_empty_needs_no_replan() {
    let (_, report, _) = run_binary("scenes/seed-empty.toml", &[]);
    assert_eq!(report["replans"], 0);
    assert_eq!(report["discovered_obstacles"], 0);
    assert!(report["steps"].as_u64().unwrap() > 0);
}

/// `expanded_states` counts each state once per motion: a run without a
/// replan never expands a state twice (consistent heuristics), while
/// repeated A* re-expands what its earlier searches of the motion did.
#[test]
fn expanded_states_counts_distinct_states() {
    for planner in ["astar", "dstar-lite"] {
        let (_, r, _) = run_binary("scenes/seed-empty.toml", &["--planner", planner]);
        assert_eq!(r["replans"], 0, "{planner}");
        assert_eq!(r["expanded_states"], r["expansions"], "{planner}");
    }
    let (_, r, _) = run_binary(
        "scenes/seed.toml",
        &["--planner", "astar", "--sensor", "contact"],
    );
    let all = r["expansions"].as_u64().unwrap();
    let first_plans = all - r["replan_expansions"].as_u64().unwrap();
    let distinct = r["expanded_states"].as_u64().unwrap();
    assert!(r["replans"].as_u64().unwrap() > 0);
    assert!(
        first_plans <= distinct && distinct < all,
        "first plans {first_plans}, distinct {distinct}, all {all}"
    );
}

/// Each motion lists its plans: the first and every replan, whose numbers
/// add up to the motion's; an unreachable goal ends on a plan that says so.
#[test]
fn per_plan_statistics_add_up_to_the_motion() {
    let (_, r, _) = run_binary("scenes/wall.toml", &[]);
    for m in r["motions"].as_array().unwrap() {
        let plans = m["plans"].as_array().unwrap();
        assert_eq!(plans.len() as u64, m["replans"].as_u64().unwrap() + 1);
        let sum: u64 = plans
            .iter()
            .map(|p| p["expansions"].as_u64().unwrap())
            .sum();
        assert_eq!(sum, m["expansions"].as_u64().unwrap(), "{}", m["phase"]);
        for p in plans {
            assert_eq!(p["outcome"], "found", "{p}");
            // Zero moves: the arm already stands on a goal state.
            let (cost, moves) = (p["cost"].as_f64().unwrap(), p["moves"].as_u64().unwrap());
            assert_eq!(cost > 0.0, moves > 0, "{p}");
        }
    }
    let (_, r, _) = run_binary("scenes/enclosed.toml", &[]);
    let last = r["motions"].as_array().unwrap().last().unwrap();
    let last = last["plans"].as_array().unwrap().last().unwrap().clone();
    assert_eq!(last["outcome"], "unreachable", "{last}");
    assert!(last["cost"].is_null() && last["moves"] == 0, "{last}");
}

#[test]
fn an_enclosed_goal_ends_unreached_with_a_clean_report_and_exit_1() {
    let (code, report, stderr) = run_binary("scenes/enclosed.toml", &[]);
    assert_eq!(code, Some(1), "{stderr}");
    assert_eq!(report["reached"], false);
    assert_eq!(report["outcome"], "unreachable");
    assert_eq!(report["collisions"], 0);
    assert!(report["placement_error_m"].is_null());
    assert!(!stderr.contains("expectation failed"), "{stderr}");
}

#[test]
fn a_target_out_of_reach_is_rejected_before_any_simulation() {
    let (code, report, stderr) = run_binary("scenes/out-of-reach.toml", &[]);
    assert_eq!(code, Some(2));
    assert!(report.is_null(), "no report for bad input");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("scenes/out-of-reach.toml: task.b:"),
        "{stderr}"
    );
}

#[test]
fn every_planner_and_sensor_places_the_seed_body() {
    for planner in ["dstar-lite", "astar", "seed"] {
        for sensor in ["proximity", "contact", "object"] {
            let (code, report, stderr) = run_binary(
                "scenes/seed.toml",
                &["--planner", planner, "--sensor", sensor],
            );
            let what = format!("{planner}/{sensor}");
            assert_eq!(code, Some(0), "{what}: {stderr}");
            assert_eq!(report["planner"], planner);
            assert_eq!(report["sensor"], sensor);
            assert_eq!(
                report["collisions"], 0,
                "{what}: {}",
                report["collision_log"]
            );
            assert!(
                report["placement_error_m"].as_f64().unwrap() <= 0.005,
                "{what}"
            );
        }
    }
}

/// Random boxes between and around A and B, clear of them by 6 cm.
fn random_layout(rng: &mut Rng) -> Vec<Obstacle> {
    let (a, b) = ([0.08, 0.07], [0.31, 0.20]);
    let mut out = Vec::new();
    let n = 1 + (rng.next_u64() % 3) as usize;
    while out.len() < n {
        let size = [
            rng.uniform(0.02, 0.08),
            rng.uniform(0.02, 0.16),
            rng.uniform(0.04, 0.16),
        ];
        let center = [
            rng.uniform(0.0, 0.42),
            rng.uniform(-0.03, 0.32),
            0.5 * size[2],
        ];
        let clear = |p: [f64; 2]| {
            let dx = (center[0] - p[0]).abs() - 0.5 * size[0];
            let dy = (center[1] - p[1]).abs() - 0.5 * size[1];
            dx.max(dy) > 0.06
        };
        if clear(a) && clear(b) {
            out.push(Obstacle {
                center,
                shape: Shape::Box { size },
                yaw_deg: 0.0,
                ..Obstacle::default()
            });
        }
    }
    out
}

#[test]
fn twenty_random_layouts_without_a_collision() {
    let loaded = scene::load(Path::new("scenes/seed.toml")).unwrap();
    let calibration = vision::calibrate(&loaded).unwrap();
    let mut rng = Rng::new(2026);
    let (mut ran, mut placed) = (0, 0);
    while ran < 20 {
        let mut options = RunOptions::from_scene(&loaded);
        options.obstacles = random_layout(&mut rng);
        // Layouts that overlap the arm at home are rejected as bad input;
        // draw another.
        let Ok(mission) = twin::prepare(&loaded, &calibration, &options) else {
            continue;
        };
        let report = mission.run(Recorder::disabled());
        ran += 1;
        assert_eq!(
            report.collisions, 0,
            "layout {ran}: {:?} {:?}",
            options.obstacles, report.collision_log
        );
        if report.reached {
            placed += 1;
            let err = report.placement_error_m.unwrap();
            assert!(err <= 0.005, "layout {ran}: placement error {err}");
        } else {
            assert_eq!(
                report.outcome,
                RunOutcome::Unreachable,
                "layout {ran}: {:?}",
                options.obstacles
            );
        }
    }
    assert!(placed >= 15, "only {placed} of 20 layouts placed");
}

/// A run report with every wall-clock field nulled.
fn without_times(mut v: Value) -> Value {
    for k in [
        "plan_time_s",
        "wall_time_s",
        "update_time_s",
        "discover_time_s",
    ] {
        v[k] = Value::Null;
    }
    for m in v["motions"].as_array_mut().unwrap() {
        m["plan_time_s"] = Value::Null;
        for p in m["plans"].as_array_mut().unwrap() {
            p["time_s"] = Value::Null;
        }
    }
    v
}

#[test]
fn the_same_scene_gives_the_same_run() {
    let loaded = scene::load(Path::new("scenes/seed.toml")).unwrap();
    let options = RunOptions::from_scene(&loaded);
    let strip = |r: RunReport| without_times(serde_json::to_value(r).unwrap());
    let first = strip(run_in_process(&loaded, &options));
    let second = strip(run_in_process(&loaded, &options));
    assert_eq!(first, second);
}

/// `run` keeps its free-space tables on disk (`ARMTWIN_CACHE`): the run
/// that writes them, the runs that read them and a run without them give
/// the same report, and a damaged table file is searched again and
/// written whole.
#[test]
fn free_space_tables_kept_on_disk_give_the_same_run() {
    let dir = tempfile::tempdir().unwrap();
    let run_with = |cache: &std::ffi::OsStr| {
        let out = Command::new(env!("CARGO_BIN_EXE_armtwin"))
            .args(["run", "scenes/seed.toml", "--no-record", "--json"])
            .env("ARMTWIN_CACHE", cache)
            .output()
            .expect("the armtwin binary runs");
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        without_times(serde_json::from_slice(&out.stdout).unwrap())
    };
    let tables = || -> Vec<(std::path::PathBuf, u64)> {
        let mut t: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .map(|p| (p.clone(), std::fs::metadata(&p).unwrap().len()))
            .collect();
        t.sort();
        t
    };
    let without = run_with("off".as_ref());
    let writing = run_with(dir.path().as_os_str());
    let written = tables();
    // One per motion on the lattice: to A, to B, home.
    assert_eq!(written.len(), 3, "{written:?}");
    assert!(
        written
            .iter()
            .all(|(p, _)| p.extension().is_some_and(|e| e == "table"))
    );
    let reading = run_with(dir.path().as_os_str());
    assert_eq!(writing, without);
    assert_eq!(reading, without);
    assert_eq!(tables(), written, "reading rewrites nothing");
    let (damaged, len) = &written[0];
    let bytes = std::fs::read(damaged).unwrap();
    std::fs::write(damaged, &bytes[..bytes.len() / 2]).unwrap();
    assert_eq!(run_with(dir.path().as_os_str()), without);
    assert_eq!(std::fs::metadata(damaged).unwrap().len(), *len);
}

/// The contact sensor reports states, never solids: if hidden obstacles
/// leaked into what the planner knows, it would hold solids. With the
/// object sensor it holds exactly the boxes the sensor reported, and an
/// obstacle out of the sensor's sight stays unknown.
#[test]
fn the_planner_knows_only_what_the_sensor_reported() {
    let loaded = scene::load(Path::new("scenes/seed.toml")).unwrap();
    let mut options = RunOptions::from_scene(&loaded);
    // Far behind the base, beyond the arm's reach from any pose it takes.
    options.obstacles.push(Obstacle {
        center: [0.42, 0.58, 0.02],
        shape: Shape::Box {
            size: [0.04, 0.02, 0.04],
        },
        yaw_deg: 0.0,
        ..Obstacle::default()
    });
    options.sensor = SensorModel::Contact;
    let contact = run_in_process(&loaded, &options);
    assert!(contact.discovered_obstacles >= 1);
    assert_eq!(contact.known_solids, 0);

    options.sensor = SensorModel::Object;
    options.planner = PlannerKind::Astar.into();
    let object = run_in_process(&loaded, &options);
    assert_eq!(object.discovered_obstacles, 1, "the far box is never seen");
    assert_eq!(object.known_solids, 1);
    assert!(object.reached);
}

/// The fast setting docs/benchmarks.md ("What the physics costs") offers,
/// half the physics rate with 4 solver iterations and 3x the motors of
/// the 4-iteration world (0.75 of today's default), keeps the fidelity
/// the twin promises on the seed and wall scenes: the same outcome and
/// lattice steps as the default, the gripper within 2 mm of its target,
/// the body within 0.5 mm of B, no collision, and as long a run in
/// simulated time.
#[test]
fn half_rate_with_stiffer_motors_keeps_the_fidelity() {
    for name in ["seed", "wall"] {
        let loaded = scene::load(Path::new(&format!("scenes/{name}.toml"))).unwrap();
        let default = run_in_process(&loaded, &RunOptions::from_scene(&loaded));
        let mut fast = loaded.clone();
        fast.scene.physics.rate_hz = 120;
        fast.scene.physics.solver_iterations = 4;
        fast.scene.arm.motor_stiffness_scale = 0.75;
        let report = run_in_process(&fast, &RunOptions::from_scene(&fast));
        assert_eq!(report.outcome, default.outcome, "{name}");
        assert_eq!(report.steps, default.steps, "{name}");
        assert_eq!(report.collisions, 0, "{name}");
        assert!(
            report.max_tracking_error_m < 0.002,
            "{name}: tracking error {} m",
            report.max_tracking_error_m
        );
        let placed = report.placement_error_m.expect("placed");
        assert!(placed <= 0.0005, "{name}: placement error {placed} m");
        // Simulated time is counted in steps: at half the rate, a step is
        // twice as long, and the run as long within a few steps.
        assert!(
            (report.sim_time_s - default.sim_time_s).abs() < 0.1,
            "{name}: {} s against {} s",
            report.sim_time_s,
            default.sim_time_s
        );
    }
}

/// The joints' hard stops hold against the motors: driven at shoulder
/// and elbow targets 0.3 rad beyond their limits, the joints stop short
/// of them (the stops are on only near a limit, so this is where they
/// act). Rapier's limits are soft against motors this stiff: the joints
/// yield about 0.12 rad past the limit, as they did with the stops on at
/// every step, and without stops they would reach the targets.
#[test]
fn the_joints_stop_near_their_limits() {
    use armtwin::kinematics::{Arm, Joints};
    use armtwin::planning::ArmGeometry;
    use armtwin::twin::TwinWorld;
    let loaded = scene::load(Path::new("scenes/seed-empty.toml")).expect("loads");
    let s = &loaded.scene;
    let arm = Arm::from_spec(&s.arm);
    let geometry = ArmGeometry::new(&arm, s.arm.tool_length);
    let home = Joints::from_degrees(s.arm.home_deg);
    let mut world = TwinWorld::new(s, &geometry, home, [0.08, 0.07], &[]);
    let (lo, hi) = (arm.limits.min, arm.limits.max);
    let beyond = Joints::new(home.yaw, hi[1] + 0.3, lo[2] - 0.3);
    let (mut shoulder, mut elbow) = (f64::NEG_INFINITY, f64::INFINITY);
    while world.time() < 3.0 {
        world.set_targets(beyond, Joints::new(0.0, 0.0, 0.0));
        world.step();
        let q = world.joints();
        shoulder = shoulder.max(q.shoulder);
        elbow = elbow.min(q.elbow);
    }
    assert!(
        shoulder < hi[1] + 0.15,
        "shoulder went to {shoulder} against its limit {} (target {})",
        hi[1],
        beyond.shoulder
    );
    assert!(
        elbow > lo[2] - 0.15,
        "elbow went to {elbow} against its limit {} (target {})",
        lo[2],
        beyond.elbow
    );
}

/// A box beside B that the sensor finds on the way rules out the step off
/// the lattice from the goal state at B: the motion stops with the object
/// sensor's verdict, instead of a search of 800,000 expansions round the
/// box to a goal the arm could not use (issue 36; the layout is `gen
/// --obstacles 1 --near-path 0.03 --size 0.12..0.22 --clearance 0.01
/// --seed 370070`).
#[test]
fn a_goal_ruled_out_on_the_way_is_given_up_not_searched_for() {
    let dir = tempfile::tempdir().unwrap();
    let layout = dir.path().join("beside-b.toml");
    std::fs::write(
        &layout,
        "[[obstacles]]\ncenter = [0.203, 0.116, 0.0685]\nsize = [0.172, 0.135, 0.137]\nyaw_deg = 87.0\n",
    )
    .unwrap();
    let layout = layout.to_str().unwrap();
    let (_, object, _) = run_binary(
        "scenes/seed.toml",
        &["--obstacles", layout, "--sensor", "object"],
    );
    for planner in ["mpaa", "astar", "dstar-lite"] {
        let (_, r, stderr) = run_binary(
            "scenes/seed.toml",
            &["--obstacles", layout, "--planner", planner],
        );
        assert_eq!(r["outcome"], object["outcome"], "{planner}: {stderr}");
        assert_eq!(r["failed_phase"], object["failed_phase"], "{planner}");
        let most = r["motions"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|m| m["plans"].as_array().unwrap())
            .map(|p| p["expansions"].as_u64().unwrap())
            .max()
            .unwrap();
        assert!(most < 20_000, "{planner}: a plan of {most} expansions");
        assert!(
            r["steps"].as_u64().unwrap() < 40,
            "{planner}: {} steps",
            r["steps"]
        );
    }
}

/// A tall box beside A that rules out the descent to A from every target
/// above it, seen from where the arm stands: the run stops before it
/// moves, with either sensor, where both once searched 800,000 states and
/// moved 200 steps first (issue 36; `gen --obstacles 1 --near-path 0.03
/// --size 0.12..0.22 --clearance 0.01 --seed 370374`).
#[test]
fn a_descent_ruled_out_from_the_start_stops_the_run_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let layout = dir.path().join("beside-a.toml");
    std::fs::write(&layout, LAYOUT_370374).unwrap();
    let layout = layout.to_str().unwrap();
    for sensor in ["proximity", "object"] {
        let (code, r, stderr) = run_binary(
            "scenes/seed.toml",
            &["--obstacles", layout, "--sensor", sensor],
        );
        assert_eq!(code, Some(1), "{sensor}: {stderr}");
        // The descent itself, or (the object sensor, which also knows the
        // other target's goal state blocked) the way to A.
        let phase = r["failed_phase"].as_str().unwrap();
        assert!(["to A", "down to A"].contains(&phase), "{sensor}: {r}");
        assert_eq!(r["steps"], 0, "{sensor}");
        assert!(
            r["expansions"].as_u64().unwrap() < 100,
            "{sensor}: {}",
            r["expansions"]
        );
    }
}

const LAYOUT_370374: &str =
    "[[obstacles]]\ncenter = [0.19, 0.142, 0.1035]\nsize = [0.136, 0.166, 0.207]\nyaw_deg = 62.0\n";

/// The contact sensor checks the straight moves as well as the lattice
/// moves: a tall box beside A that no lattice move comes near was met on
/// the way down to A (a collision with every planner; 7 runs in 300 of
/// this family, `gen --obstacles 3 --size 0.12..0.22 --seed 390000..`),
/// and now stops the descent, as the proximity sensor's knowledge does
/// (the layout is `gen --obstacles 3 --size 0.12..0.22 --seed 21`).
#[test]
fn the_contact_sensor_feels_the_way_down_too() {
    let dir = tempfile::tempdir().unwrap();
    let layout = dir.path().join("three.toml");
    std::fs::write(
        &layout,
        "[[obstacles]]\ncenter = [0.296, 0.445, 0.078]\nsize = [0.205, 0.128, 0.156]\nyaw_deg = 49.0\n\n\
         [[obstacles]]\ncenter = [0.107, 0.228, 0.104]\nsize = [0.162, 0.126, 0.208]\nyaw_deg = 49.0\n\n\
         [[obstacles]]\ncenter = [0.299, 0.042, 0.0885]\nsize = [0.134, 0.126, 0.177]\nyaw_deg = 64.0\n",
    )
    .unwrap();
    let layout = layout.to_str().unwrap();
    let (_, proximity, _) = run_binary("scenes/seed.toml", &["--obstacles", layout]);
    for planner in ["astar", "seed", "mpaa", "dstar-lite"] {
        let (code, r, stderr) = run_binary(
            "scenes/seed.toml",
            &[
                "--obstacles",
                layout,
                "--planner",
                planner,
                "--sensor",
                "contact",
            ],
        );
        assert_eq!(code, Some(1), "{planner}: {stderr}");
        assert_eq!(r["collisions"], 0, "{planner}: {r}");
        assert_eq!(r["outcome"], "blocked", "{planner}");
        assert_eq!(r["failed_phase"], proximity["failed_phase"], "{planner}");
    }
}

/// The event log reaches the caller as it happens, in simulated-time
/// order, and the command line prints it under `ARMTWIN_TRACE` (the
/// library itself prints nothing).
#[test]
fn a_runs_event_log_goes_to_its_caller_and_to_stderr_under_trace() {
    let loaded = scene::load(Path::new("scenes/seed.toml")).unwrap();
    let calibration = vision::calibrate(&loaded).unwrap();
    let options = RunOptions::from_scene(&loaded);
    let events = std::cell::RefCell::new(Vec::new());
    let report = twin::prepare(&loaded, &calibration, &options)
        .unwrap()
        .run_logged(Recorder::disabled(), &|e| {
            events.borrow_mut().push((e.time_s, e.to_string()));
        });
    assert!(report.reached, "{report}");
    let events = events.into_inner();
    assert!(events.windows(2).all(|w| w[0].0 <= w[1].0), "{events:?}");
    let texts: Vec<&str> = events.iter().map(|(_, t)| t.as_str()).collect();
    assert!(
        texts.iter().any(|t| t.ends_with("INFO release")),
        "{texts:?}"
    );
    assert!(
        texts.iter().any(|t| t.ends_with("INFO phase: home")),
        "{texts:?}"
    );

    let (code, _, quiet) = run_binary("scenes/seed.toml", &[]);
    assert_eq!(code, Some(0), "{quiet}");
    assert!(!quiet.contains("INFO release"), "{quiet}");
    let out = Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(["run", "scenes/seed.toml", "--no-record", "--json"])
        .env("ARMTWIN_TRACE", "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let traced: Vec<&str> = stderr.lines().filter(|l| l.starts_with('[')).collect();
    assert_eq!(traced, texts, "{stderr}");
}
