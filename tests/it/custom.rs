//! Planners from outside the crate (issue 25, items 1-3): the conformance
//! check passes the built-in planners and rejects broken ones, a custom
//! planner runs through `run`, `sweep` and `check` with the same rows,
//! files and log as a built-in one, and `examples/custom_planner.rs` runs.

use armtwin::batch::check::{self, CheckOptions, Record};
use armtwin::batch::ompl::{self, Provenance};
use armtwin::batch::progress::Silent;
use armtwin::batch::shard::Shard;
use armtwin::batch::sweep::{self, SweepOptions, SweepResult};
use armtwin::batch::{csv, stats::RunRow};
use armtwin::planning::conformance::{Conformance, Rule};
use armtwin::planning::{
    Astar, CollisionOracle, CustomPlanner, EdgeChange, Goal, Lattice, Outcome, Plan, Planner,
    PlannerChoice, PlannerId, StateId,
};
use armtwin::record::Recorder;
use armtwin::report::RunOutcome;
use armtwin::scene::{self, PlannerKind};
use armtwin::twin::{self, RunOptions};
use armtwin::vision;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// Built-in A* under another name.
fn my_astar() -> CustomPlanner {
    CustomPlanner::new("my-astar", |lattice, goal, max| {
        Box::new(Astar::new(lattice, goal, max)) as Box<dyn Planner>
    })
    .unwrap()
    .optimal(true)
}

#[test]
fn the_built_in_planners_pass_the_conformance_check() {
    for kind in PlannerKind::ALL {
        let choice = PlannerChoice::from(kind);
        let report = Conformance::new()
            .check_choice(&choice)
            .unwrap_or_else(|e| panic!("{kind}: {e}"));
        eprintln!("{kind}: {report}");
        assert_eq!(report.cases, 24, "{kind}");
        assert!(report.found >= 30, "{kind}: {report}");
        assert!(
            report.unreachable >= 2,
            "{kind}: the walled-off goals: {report}"
        );
        if choice.claims_optimal() {
            assert!(report.worst_cost_ratio < 1.0 + 1e-6, "{kind}: {report}");
        }
    }
    // A custom planner is held to what it claims.
    Conformance::new().check_choice(&my_astar().into()).unwrap();
}

/// A* whose answers are wrapped by `mangle` (per planner made: its number).
struct Broken {
    astar: Astar,
    mangle: fn(&mut Plan, StateId, usize),
    number: usize,
}

impl Planner for Broken {
    fn name(&self) -> &str {
        "broken"
    }
    fn plan(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        let mut plan = self.astar.plan(oracle, start);
        (self.mangle)(&mut plan, start, self.number);
        plan
    }
    fn update(&mut self, oracle: &mut CollisionOracle, changes: &[EdgeChange]) {
        self.astar.update(oracle, changes);
    }
    fn expanded(&self) -> &[StateId] {
        self.astar.expanded()
    }
    fn retarget(&mut self, goal: Goal) {
        self.astar.retarget(goal);
    }
}

fn broken(
    mangle: fn(&mut Plan, StateId, usize),
) -> impl Fn(&Lattice, Goal, u64) -> Box<dyn Planner> {
    let made = Arc::new(AtomicUsize::new(0));
    move |lattice: &Lattice, goal: Goal, max: u64| {
        Box::new(Broken {
            astar: Astar::new(lattice, goal, max),
            mangle,
            number: made.fetch_add(1, Ordering::Relaxed),
        }) as Box<dyn Planner>
    }
}

/// A* that keeps its first path and hands it out again, however much the
/// discoveries since have blocked.
struct Stale {
    astar: Astar,
    last: Option<Plan>,
}

impl Planner for Stale {
    fn name(&self) -> &str {
        "stale"
    }
    fn plan(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        if let Some(last) = &self.last
            && let Some(k) = last.path.iter().position(|&s| s == start)
        {
            let mut again = last.clone();
            again.path.drain(..k);
            again.cost = armtwin::planning::path_cost(&mut oracle.clone(), &again.path);
            if again.cost.is_infinite() {
                // Claims the cost the path had.
                again.cost = last.cost;
            }
            return again;
        }
        let plan = self.astar.plan(oracle, start);
        self.last = Some(plan.clone());
        plan
    }
    fn update(&mut self, _oracle: &mut CollisionOracle, _changes: &[EdgeChange]) {}
    fn expanded(&self) -> &[StateId] {
        self.astar.expanded()
    }
    fn retarget(&mut self, goal: Goal) {
        self.last = None;
        self.astar.retarget(goal);
    }
}

#[test]
fn broken_planners_fail_the_conformance_check() {
    let rule_broken = |factory: &dyn Fn(&Lattice, Goal, u64) -> Box<dyn Planner>, optimal| {
        let e = Conformance::new()
            .optimal(optimal)
            .check(factory)
            .expect_err("a broken planner must fail");
        eprintln!("{e}");
        e.rule
    };
    // Never finds anything.
    let give_up = broken(|plan, _, _| *plan = Plan::failed(Outcome::Unreachable, plan.expansions));
    assert_eq!(rule_broken(&give_up, false), Rule::Verdict);
    // Says it gave up long before its limit.
    let lazy = broken(|plan, _, _| *plan = Plan::failed(Outcome::GaveUp, 3));
    assert_eq!(rule_broken(&lazy, false), Rule::Verdict);
    // Jumps: leaves out a state in the middle of the path.
    let jumps = broken(|plan, _, _| {
        if plan.path.len() > 4 {
            plan.path.remove(plan.path.len() / 2);
        }
    });
    assert_eq!(rule_broken(&jumps, false), Rule::ValidPath);
    // Starts somewhere else.
    let elsewhere = broken(|plan, start, _| {
        if plan.outcome == Outcome::Found {
            plan.path[0] = start + 1;
        }
    });
    assert_eq!(rule_broken(&elsewhere, false), Rule::ValidPath);
    // States a cost its path does not have.
    let cheap = broken(|plan, _, _| plan.cost *= 0.9);
    assert_eq!(rule_broken(&cheap, false), Rule::ValidPath);
    // Counts differently every other time it is made.
    let moody = broken(|plan, _, number| plan.expansions += (number % 2) as u64);
    assert_eq!(rule_broken(&moody, false), Rule::Determinism);
    // Ignores what it is told: walks into what was found since.
    let stale = |lattice: &Lattice, goal, max| {
        Box::new(Stale {
            astar: Astar::new(lattice, goal, max),
            last: None,
        }) as Box<dyn Planner>
    };
    assert_eq!(rule_broken(&stale, false), Rule::ValidPath);
    // Valid but dearer paths pass, unless the planner claims optimality.
    let detour = |lattice: &Lattice, goal, max| {
        Box::new(Detour {
            astar: Astar::new(lattice, goal, max),
            lattice: lattice.clone(),
        }) as Box<dyn Planner>
    };
    let report = Conformance::new().check(&detour).unwrap();
    assert!(report.worst_cost_ratio > 1.0 + 1e-6, "{report}");
    assert_eq!(rule_broken(&detour, true), Rule::Optimality);
}

/// A* with a detour on its first move: a valid path, not a cheapest one.
struct Detour {
    astar: Astar,
    lattice: Lattice,
}

impl Planner for Detour {
    fn name(&self) -> &str {
        "detour"
    }
    fn plan(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        let mut plan = self.astar.plan(oracle, start);
        if plan.path.len() < 2 {
            return plan;
        }
        let (a, b) = (plan.path[0], plan.path[1]);
        let direct = oracle.edge_cost(a, b);
        let (mut from_a, mut from_n) = (Vec::new(), Vec::new());
        self.lattice.neighbors(a, &mut from_a);
        for n in from_a {
            self.lattice.neighbors(n, &mut from_n);
            if plan.path.contains(&n) || !from_n.contains(&b) {
                continue;
            }
            let via = oracle.edge_cost(a, n) + oracle.edge_cost(n, b);
            if via.is_finite() && via > direct + 1e-3 {
                plan.path.insert(1, n);
                plan.cost += via - direct;
                break;
            }
        }
        plan
    }
    fn update(&mut self, oracle: &mut CollisionOracle, changes: &[EdgeChange]) {
        self.astar.update(oracle, changes);
    }
    fn expanded(&self) -> &[StateId] {
        self.astar.expanded()
    }
    fn retarget(&mut self, goal: Goal) {
        self.astar.retarget(goal);
    }
}

/// A row with what differs between two runs of a planner under two names
/// taken out: the name and the wall times.
fn comparable(row: &RunRow) -> RunRow {
    RunRow {
        planner: PlannerKind::Astar.into(),
        plan_time_s: 0.0,
        wall_time_s: 0.0,
        ..row.clone()
    }
}

#[test]
fn a_custom_planner_sweeps_as_a_built_in_one_does() {
    let options = SweepOptions::new(repo("scenes/seed.toml"), 6)
        .with_seed(40)
        .with_planners(vec![
            PlannerKind::Astar.into(),
            my_astar().into(),
            // A second planner of a name given before is dropped.
            PlannerKind::Astar.into(),
        ])
        .with_jobs(Some(2));
    let result = sweep::sweep(&options, Shard::WHOLE, &Silent).unwrap();
    let names: Vec<&str> = result.sweep.planners.iter().map(PlannerId::name).collect();
    assert_eq!(names, ["astar", "my-astar"]);
    assert_eq!(result.rows.len(), 12);
    for pair in result.rows.chunks(2) {
        assert_eq!(pair[0].planner, PlannerKind::Astar);
        assert_eq!(pair[1].planner, PlannerId::Custom("my-astar".into()));
        assert_eq!(comparable(&pair[0]), comparable(&pair[1]));
    }
    let (a, m) = (&result.stats[0], &result.stats[1]);
    assert_eq!((a.runs, a.reached, &a.steps), (m.runs, m.reached, &m.steps));
    assert!(result.to_string().contains("my-astar"));

    // The JSON (what merge reads) names it and reads back the same.
    let json = serde_json::to_string(&result).unwrap();
    assert!(
        json.contains(r#""planners":["astar","my-astar"]"#),
        "{json}"
    );
    let back: SweepResult = serde_json::from_str(&json).unwrap();
    assert_eq!(back, result);
    // The CSV and the OMPL log too.
    let mut text = Vec::new();
    csv::write_rows(&result.rows, &mut text).unwrap();
    let text = String::from_utf8(text).unwrap();
    assert_eq!(text.lines().filter(|l| l.contains(",my-astar,")).count(), 6);
    let log = ompl::benchmark_log(&result, &Provenance::here_and_now());
    assert!(log.contains("\nmy-astar\n"), "{log}");
    assert!(log.contains("planners: astar, my-astar\n"), "{log}");

    // Any number of jobs: the same rows.
    let one = sweep::sweep(&options.with_jobs(Some(1)), Shard::WHOLE, &Silent).unwrap();
    let strip = |r: &SweepResult| r.rows.iter().map(comparable).collect::<Vec<_>>();
    assert_eq!(strip(&one), strip(&result));
}

#[test]
fn a_custom_planner_runs_and_checks_as_a_built_in_one_does() {
    let loaded = scene::load(&repo("scenes/seed.toml")).unwrap();
    let calibration = vision::calibrate(&loaded).unwrap();
    let run = |planner: PlannerChoice| {
        let options = RunOptions::from_scene(&loaded).with_planner(planner);
        twin::prepare(&loaded, &calibration, &options)
            .unwrap()
            .run(Recorder::disabled())
    };
    let builtin = run(PlannerKind::Astar.into());
    let custom = run(my_astar().into());
    assert_eq!(custom.planner.name(), "my-astar");
    assert!(
        custom
            .to_string()
            .starts_with("scene seed (my-astar planner,")
    );
    assert_eq!(
        (
            custom.reached,
            custom.steps,
            custom.expansions,
            custom.replans
        ),
        (
            builtin.reached,
            builtin.steps,
            builtin.expansions,
            builtin.replans
        )
    );
    let json = serde_json::to_value(&custom).unwrap();
    assert_eq!(json["planner"], "my-astar");

    // `check` with it: the same verdicts as with the planner it wraps.
    let files = [repo("scenes/seed.toml"), repo("scenes/wall.toml")];
    let with = |planner: PlannerChoice| {
        let options = CheckOptions::default()
            .with_jobs(Some(2))
            .with_record(Record::Off)
            .with_planner(Some(planner));
        check::check_with(&files, &options, &Silent).unwrap()
    };
    let (a, m) = (with(PlannerKind::Astar.into()), with(my_astar().into()));
    for (a, m) in a.scenes.iter().zip(&m.scenes) {
        assert_eq!(
            (a.verdict, &a.reasons),
            (m.verdict, &m.reasons),
            "{}",
            a.name
        );
        let (ra, rm) = (a.report.as_ref().unwrap(), m.report.as_ref().unwrap());
        assert_eq!(ra.planner, PlannerKind::Astar);
        assert_eq!(rm.planner.name(), "my-astar");
        assert_eq!(
            (ra.steps, ra.expansions),
            (rm.steps, rm.expansions),
            "{}",
            a.name
        );
    }
}

/// The twin times each plan call itself: a planner that reports no time,
/// or a thousand seconds a plan, shows the time its calls took.
#[test]
fn the_twin_times_a_custom_planners_calls() {
    let loaded = scene::load(&repo("scenes/seed.toml")).unwrap();
    let calibration = vision::calibrate(&loaded).unwrap();
    let untimed: fn(&mut Plan, StateId, usize) = |p, _, _| p.time_s = 0.0;
    let slow: fn(&mut Plan, StateId, usize) = |p, _, _| p.time_s = 1e3;
    for (name, mangle) in [("untimed", untimed), ("slow", slow)] {
        let planner = CustomPlanner::new(name, broken(mangle)).unwrap();
        let options = RunOptions::from_scene(&loaded).with_planner(planner.into());
        let report = twin::prepare(&loaded, &calibration, &options)
            .unwrap()
            .run(Recorder::disabled());
        assert!(report.reached, "{name}: {report}");
        let plans: Vec<f64> = report
            .motions
            .iter()
            .flat_map(|m| m.plans.iter().map(|p| p.time_s))
            .collect();
        assert!(plans.len() > 20, "{name}: {} plans", plans.len());
        // A* on the seed scene plans in microseconds to milliseconds.
        assert!(
            plans.iter().all(|&t| t > 0.0 && t < 10.0),
            "{name}: {plans:?}"
        );
        // The run's plan time is its plans' and its updates' (also timed
        // by the twin).
        let total: f64 = plans.iter().sum();
        assert!(
            report.plan_time_s >= total - 1e-9 && report.plan_time_s < report.wall_time_s,
            "{name}: {} of {} s",
            report.plan_time_s,
            report.wall_time_s
        );
    }
}

/// A planner whose every answer first paces to and fro between the start
/// and its next state (valid moves all, going nowhere) sends the arm back
/// and forth for ever: the motion ends `gave_up` after 500 lattice moves,
/// saying why, instead of running on.
#[test]
fn an_arm_paced_to_and_fro_gives_up_after_500_moves() {
    let loaded = scene::load(&repo("scenes/seed.toml")).unwrap();
    let calibration = vision::calibrate(&loaded).unwrap();
    let pacing: fn(&mut Plan, StateId, usize) = |p, start, _| {
        if p.path.len() >= 2 {
            let next = p.path[1];
            let mut paced = Vec::new();
            for _ in 0..400 {
                paced.extend([start, next]);
            }
            paced.extend_from_slice(&p.path);
            p.path = paced;
        }
    };
    let planner = CustomPlanner::new("pacing", broken(pacing)).unwrap();
    let options = RunOptions::from_scene(&loaded).with_planner(planner.into());
    let report = twin::prepare(&loaded, &calibration, &options)
        .unwrap()
        .run(Recorder::disabled());
    assert!(!report.reached, "{report}");
    assert_eq!(report.outcome, RunOutcome::GaveUp, "{report}");
    assert_eq!(report.collisions, 0, "{report}");
    assert!(
        report
            .to_string()
            .contains("500 lattice moves without reaching the goal"),
        "{report}"
    );
    assert_eq!(report.motions.last().map(|m| m.steps), Some(500));
}

/// `examples/custom_planner.rs`, as `cargo test` builds it.
fn example() -> PathBuf {
    let bin = Path::new(env!("CARGO_BIN_EXE_armtwin"));
    let exe = bin
        .parent()
        .unwrap()
        .join("examples")
        .join(format!("custom_planner{}", std::env::consts::EXE_SUFFIX));
    assert!(
        exe.is_file(),
        "{} is missing: `cargo test` builds the examples",
        exe.display()
    );
    exe
}

#[test]
fn the_custom_planner_example_sweeps_and_writes_a_log_ompl_reads() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("custom.log");
    let out = std::process::Command::new(example())
        .arg(&log)
        .args(["--layouts", "8"])
        .output()
        .expect("the example runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.starts_with("conformance: wastar-1.5 passed"),
        "{stdout}"
    );
    let table: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("mpaa ") || l.starts_with("wastar-1.5 "))
        .collect();
    assert_eq!(table.len(), 2, "{stdout}");
    for line in &table {
        let runs: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(runs[1], "8", "{line}");
        assert_eq!(runs[4], "0", "no collisions: {line}");
    }
    assert!(
        stdout.contains(&format!("ompl log: {}", log.display())),
        "{stdout}"
    );
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.contains("planners: mpaa, wastar-1.5\n"), "{text}");
    assert!(text.contains("\n2 planners\nmpaa\n"), "{text}");
    assert!(text.contains("\nwastar-1.5\n"), "{text}");
    if let Some(bin) = crate::ompl::ompl_bin() {
        let db = crate::ompl::database(&bin, &log);
        let names: Vec<&str> = db["plannerConfigs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["name"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["mpaa", "wastar-1.5"]);
        assert_eq!(db["runs"].as_array().unwrap().len(), 16);
    }
}
