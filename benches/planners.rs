//! Planner work: first the default planner's targets (MPAA* against
//! repeated A* and D* Lite on 200 generated layouts, on layouts with no
//! path, and in free space), then D* Lite against repeated A* over whole
//! runs (every sensor model; the seed, wall and gap scenes and 20
//! generated layouts with boxes in the way), our A* against the
//! `pathfinding` crate's on the same lattice and oracle, and what the
//! planner's knowledge of a sensed surface costs: a proximity reading, and
//! a clearance query against the surface patches beside the same voxels
//! known whole, and against an obstacle of each shape.
//!
//!     cargo bench --bench planners
//!
//! Expansion counts are deterministic, so they are counted once and printed
//! as a table; criterion times what varies.

use armtwin::batch::generate::{LayoutFamily, Site, SizeRange, generate};
use armtwin::kinematics::{Arm, Joints};
use armtwin::planning::{
    ArmGeometry, Astar, CollisionOracle, Discovery, FreeSpaceTables, Goal, KnownWorld, Lattice,
    Part, Planner, StateId, TableRule, TablesStats,
};
use armtwin::record::Recorder;
use armtwin::report::{RunOutcome, RunReport};
use armtwin::scene::{self, LoadedScene, Obstacle, PlannerKind, SensorModel};
use armtwin::twin::Imperfection;
use armtwin::twin::Sensor;
use armtwin::twin::{self, RunOptions};
use armtwin::vision::{self, Calibration};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::Point3;
use std::path::Path;

const LAYOUTS: u64 = 20;

fn load(name: &str) -> (LoadedScene, Calibration) {
    let loaded = scene::load(Path::new(&format!("scenes/{name}.toml"))).expect("scene loads");
    let calibration = vision::calibrate(&loaded).expect("calibrates");
    (loaded, calibration)
}

/// Generated layouts of one box standing near the line from A to B: in
/// the way, so that there is something to discover and replan around.
fn layouts(loaded: &LoadedScene) -> Vec<Vec<Obstacle>> {
    let site = Site::of_scene(loaded).expect("the seed scene is a site");
    let shape = LayoutFamily {
        // Tall enough to stand in the way of the carried body.
        size: SizeRange {
            min: 0.06,
            max: 0.16,
        },
        clearance: 0.06,
        near_path: Some(0.04),
        ..LayoutFamily::default()
    };
    (0..LAYOUTS)
        .map(|seed| generate(&site, 1, &shape, seed).expect("layout").obstacles)
        .collect()
}

fn run(
    loaded: &LoadedScene,
    calibration: &Calibration,
    planner: PlannerKind,
    sensor: SensorModel,
    obstacles: &[Obstacle],
) -> Option<RunReport> {
    run_with(
        loaded,
        calibration,
        planner,
        sensor,
        obstacles,
        &FreeSpaceTables::new(),
    )
}

/// [`run`] drawing on `tables` for its free-space heuristic (a sweep
/// shares one set between its runs).
fn run_with(
    loaded: &LoadedScene,
    calibration: &Calibration,
    planner: PlannerKind,
    sensor: SensorModel,
    obstacles: &[Obstacle],
    tables: &FreeSpaceTables,
) -> Option<RunReport> {
    let mut options = RunOptions::from_scene(loaded);
    options.free_space = tables.clone();
    options.planner = planner.into();
    options.sensor = sensor;
    options.obstacles = obstacles.to_vec();
    // A generated layout may block the home pose: not a run to compare.
    let mission = twin::prepare(loaded, calibration, &options).ok()?;
    Some(mission.run(Recorder::disabled()))
}

/// A scene to compare the planners on: its name, the scene, its
/// calibration and the obstacle sets to run it with.
type Case = (String, LoadedScene, Calibration, Vec<Vec<Obstacle>>);

/// Whole-run totals per sensor model, D* Lite against repeated A*: on the
/// shipped seed, wall and gap scenes, and summed over the generated
/// layouts; then the proximity sensor again at longer ranges than the
/// scenes' 10 cm.
fn expansion_table() {
    let cases: Vec<Case> = ["seed", "wall", "gap"]
        .into_iter()
        .map(|name| {
            let (l, c) = load(name);
            let obstacles = vec![l.scene.obstacles.clone()];
            (name.to_string(), l, c, obstacles)
        })
        .chain(std::iter::once({
            let (l, c) = load("seed");
            let sets = layouts(&l);
            (format!("{LAYOUTS} layouts"), l, c, sets)
        }))
        .collect();
    println!("\nwhole runs, repeated A* against D* Lite (the runs both planners finished):");
    println!(
        "{:>10} {:>10} {:>4} | {:>8} {:>8} {:>6} | {:>9} {:>9} {:>6} | {:>7} {:>6} {:>6} | {:>7} {:>6} | {:>7} {:>7}",
        "sensor",
        "scene",
        "runs",
        "A* exp",
        "D* exp",
        "ratio",
        "A* repl",
        "D* repl",
        "ratio",
        "D* new",
        "ceil",
        "ceil r",
        "A* new",
        "ceil",
        "A* s",
        "D* s"
    );
    for sensor in [
        SensorModel::Contact,
        SensorModel::Proximity,
        SensorModel::Object,
    ] {
        for case in &cases {
            compare(&format!("{sensor:?}").to_lowercase(), sensor, case);
        }
    }
    for range in [0.15, 0.20] {
        for (name, loaded, calibration, sets) in &cases {
            let mut longer = loaded.clone();
            longer.scene.sensor.range = range;
            let case = (name.clone(), longer, calibration.clone(), sets.clone());
            let label = format!("prox {:.0}cm", range * 100.0);
            compare(&label, SensorModel::Proximity, &case);
        }
    }
    println!(
        "(ratio = A* / D* Lite: above 1 means D* Lite did less; repl = replans only;\n \
         D* new, A* new = distinct states each expanded per motion, summed; ceil = the \
         ratio to repeated A* of a planner that expanded each of those states once: \
         D* Lite over the whole run and over the replans, and a forward search that \
         kept A*'s work; prox N cm = the proximity sensor with its range set to N cm)\n"
    );
}

/// One row of the table: both planners on every obstacle set of `case`.
fn compare(label: &str, sensor: SensorModel, case: &Case) {
    let (name, loaded, calibration, sets) = case;
    let (mut n, mut a, mut d) = (0, Work::default(), Work::default());
    let (mut ta, mut td) = (0.0, 0.0);
    for obstacles in sets {
        let ra = run(loaded, calibration, PlannerKind::Astar, sensor, obstacles);
        let rd = run(
            loaded,
            calibration,
            PlannerKind::DstarLite,
            sensor,
            obstacles,
        );
        let (Some(ra), Some(rd)) = (ra, rd) else {
            continue;
        };
        n += 1;
        a.add(&ra);
        d.add(&rd);
        ta += ra.plan_time_s;
        td += rd.plan_time_s;
    }
    // Ratios with nothing below the line print as "-" (0 / 0) or "inf".
    let ratio = |x: u64, y: u64| match (x, y) {
        (0, 0) => "-".to_string(),
        (_, 0) => "inf".to_string(),
        _ => format!("{:.1}x", x as f64 / y as f64),
    };
    // The first plan of a motion expands each state once, so the states
    // first expanded in replans are the distinct ones less the first
    // plans' expansions.
    let first = d.all - d.replans;
    println!(
        "{:>10} {:>10} {:>4} | {:>8} {:>8} {:>6} | {:>9} {:>9} {:>6} | {:>7} {:>6} {:>6} | {:>7} {:>6} | {:>7.3} {:>7.3}",
        label,
        name,
        n,
        a.all,
        d.all,
        ratio(a.all, d.all),
        a.replans,
        d.replans,
        ratio(a.replans, d.replans),
        d.distinct,
        ratio(a.all, d.distinct),
        ratio(a.replans, d.distinct - first),
        a.distinct,
        ratio(a.all, a.distinct),
        ta,
        td
    );
}

/// Expansions of runs, summed.
#[derive(Default)]
struct Work {
    all: u64,
    replans: u64,
    distinct: u64,
}

impl Work {
    fn add(&mut self, r: &RunReport) {
        self.all += r.expansions;
        self.replans += r.replan_expansions;
        self.distinct += r.expanded_states;
    }
}

/// The search problem of the seed scene's transfer: home to above B, with
/// the seed obstacle known.
struct Problem {
    oracle: CollisionOracle,
    start: StateId,
    goal: Goal,
}

fn problem(loaded: &LoadedScene, calibration: &Calibration) -> Problem {
    let s = &loaded.scene;
    let arm = Arm::from_spec(&s.arm);
    let lattice = Lattice::new(&arm, s.arm.step_deg.map(f64::to_radians));
    let geometry = ArmGeometry::new(&arm, s.arm.tool_length);
    let mut oracle = CollisionOracle::new(
        lattice.clone(),
        geometry,
        KnownWorld::new(&s.table),
        s.planner.margin,
    );
    for o in &s.obstacles {
        oracle.discover(&Discovery::Box(o.clone()));
    }
    let start = lattice
        .nearest(Joints::from_degrees(s.arm.home_deg))
        .expect("home is within the limits");
    let b = calibration.b.table;
    let above_b = Point3::new(b.x, b.y, 0.17);
    let goals: Vec<StateId> = arm
        .inverse(above_b)
        .solutions
        .into_iter()
        .filter_map(|q| lattice.nearest(q))
        .collect();
    Problem {
        oracle,
        start,
        goal: Goal::new(&lattice, &goals),
    }
}

/// `pathfinding::astar` on the same graph: integer nanometre costs, since
/// it needs an `Ord` cost; the same oracle answers which edges are free.
fn pathfinding_astar(p: &mut Problem) -> Option<u64> {
    let lattice = p.oracle.lattice().clone();
    let goal = p.goal.clone();
    let oracle = &mut p.oracle;
    let mut buf = Vec::new();
    pathfinding::prelude::astar(
        &p.start,
        |&s| {
            lattice.neighbors(s, &mut buf);
            buf.iter()
                .filter_map(|&n| {
                    let c = oracle.edge_cost(s, n);
                    c.is_finite().then_some((n, (c * 1e9) as u64))
                })
                .collect::<Vec<_>>()
        },
        |&s| (goal.heuristic(&lattice, s) * 1e9) as u64,
        |s| goal.contains(*s),
    )
    .map(|(_, c)| c)
}

/// Layouts of the issue's sweep (`gen --obstacles 1 --near-path 0.05
/// --size 0.06..0.16`) for the default planner's targets.
const TARGET_LAYOUTS: u64 = 200;
/// Two-box layouts (`gen --obstacles 2 --near-path 0.08 --size 0.04..0.12
/// --clearance 0.02 --seed S`) that leave no path: the two such seeds of
/// 10000-10599 since the planner knows surface patches (when it knew
/// whole voxels, 10056, 10065 and 10165 were blocked too).
const NO_PATH_SEEDS: [u64; 2] = [10145, 10572];

/// The numbers the default planner is held to, against repeated A* and D*
/// Lite, each run side by side with the others layout by layout: the
/// proximity sensor's sweep, layouts with no path, and free space.
fn target_table() {
    let planners = [
        PlannerKind::Astar,
        PlannerKind::DstarLite,
        PlannerKind::Mpaa,
    ];
    let (loaded, calibration) = load("seed");
    let mut no_table = loaded.clone();
    no_table.scene.planner.free_space_heuristic = Some(false);
    let site = Site::of_scene(&loaded).expect("the seed scene is a site");
    let one = LayoutFamily {
        size: SizeRange {
            min: 0.06,
            max: 0.16,
        },
        near_path: Some(0.05),
        ..LayoutFamily::default()
    };
    /// One column of the comparison: a planner, how it gets its free-space
    /// tables, and what they cost.
    struct Variant {
        name: &'static str,
        planner: PlannerKind,
        /// The scene without the table (`free_space_heuristic = false`).
        bare: bool,
        /// One set of tables for the whole sweep, else one per run.
        shared: bool,
        tables: TablesStats,
    }
    let variant = |name, planner, bare, shared| Variant {
        name,
        planner,
        bare,
        shared,
        tables: TablesStats::default(),
    };
    let mut variants = [
        variant("astar", PlannerKind::Astar, false, true),
        variant("dstar-lite", PlannerKind::DstarLite, false, true),
        variant("mpaa", PlannerKind::Mpaa, false, true),
        variant("mpaa, run", PlannerKind::Mpaa, false, false),
        variant("mpaa, bound", PlannerKind::Mpaa, true, true),
    ];
    #[derive(Default, Clone)]
    struct Sum {
        runs: u64,
        placed: u64,
        false_unreachable: u64,
        collisions: u64,
        expansions: u64,
        plan_s: f64,
    }
    let mut sums = vec![Sum::default(); variants.len()];
    let shared: Vec<FreeSpaceTables> = variants.iter().map(|_| FreeSpaceTables::new()).collect();
    for seed in 0..TARGET_LAYOUTS {
        let obstacles = generate(&site, 1, &one, seed).expect("layout").obstacles;
        let reports: Vec<Option<RunReport>> = variants
            .iter_mut()
            .zip(&shared)
            .map(|(v, tables)| {
                let scene = if v.bare { &no_table } else { &loaded };
                let own = FreeSpaceTables::new();
                let tables = if v.shared { tables } else { &own };
                let r = run_with(
                    scene,
                    &calibration,
                    v.planner,
                    SensorModel::Proximity,
                    &obstacles,
                    tables,
                );
                if !v.shared {
                    v.tables = v.tables + own.stats();
                }
                r
            })
            .collect();
        let astar_placed = reports[0].as_ref().is_some_and(|r| r.reached);
        for (sum, r) in sums.iter_mut().zip(&reports) {
            let Some(r) = r else { continue };
            sum.runs += 1;
            sum.placed += u64::from(r.reached);
            sum.false_unreachable +=
                u64::from(astar_placed && r.outcome == RunOutcome::Unreachable);
            sum.collisions += r.collisions;
            sum.expansions += r.expansions;
            sum.plan_s += r.plan_time_s;
        }
    }
    for (v, tables) in variants.iter_mut().zip(&shared) {
        if v.shared {
            v.tables = tables.stats();
        }
    }
    println!(
        "\nproximity sensor (10 cm), {TARGET_LAYOUTS} layouts of one box near the path, whole runs summed:"
    );
    println!(
        "{:>12} {:>5} {:>6} {:>22} {:>10} {:>10} {:>7} {:>8} {:>7} | {:>6} {:>9} {:>8} {:>8}",
        "planner",
        "runs",
        "placed",
        "unreachable, A* placed",
        "collisions",
        "expansions",
        "of A*",
        "plan s",
        "of A*",
        "tables",
        "table exp",
        "table s",
        "table MB"
    );
    for (v, sum) in variants.iter().zip(&sums) {
        // A table's work is part of the plan time (it is searched inside
        // the plans that ask), and its expansions are counted with the
        // runs' here, so that the ratios to A* include it.
        let expansions = sum.expansions + v.tables.cost.expansions;
        println!(
            "{:>12} {:>5} {:>6} {:>22} {:>10} {:>10} {:>7.3} {:>8.3} {:>7.3} | {:>6} {:>9} {:>8.3} {:>8.1}",
            v.name,
            sum.runs,
            sum.placed,
            sum.false_unreachable,
            sum.collisions,
            expansions,
            expansions as f64 / sums[0].expansions as f64,
            sum.plan_s,
            sum.plan_s / sums[0].plan_s,
            v.tables.tables,
            v.tables.cost.expansions,
            v.tables.cost.time_s,
            v.tables.cost.bytes as f64 / 1e6
        );
    }
    println!(
        "(mpaa: the free-space tables made once for the sweep; mpaa, run: made by each run \
         for itself, as a single `run` does; mpaa, bound: without them, the straight-line \
         bound alone. Expansions and plan time include the tables'.)"
    );

    let two = LayoutFamily {
        size: SizeRange {
            min: 0.04,
            max: 0.12,
        },
        clearance: 0.02,
        near_path: Some(0.08),
        ..LayoutFamily::default()
    };
    println!(
        "\nlayouts with no path (two boxes, seeds {NO_PATH_SEEDS:?}), planning until the verdict:"
    );
    println!(
        "{:>10} {:>12} {:>10} {:>8} {:>7}",
        "planner", "unreachable", "expansions", "plan s", "of A*"
    );
    let mut astar_s = 0.0;
    for &p in &planners {
        let (mut unreachable, mut expansions, mut plan_s) = (0, 0, 0.0);
        for &seed in &NO_PATH_SEEDS {
            let obstacles = generate(&site, 2, &two, seed).expect("layout").obstacles;
            let r = run(&loaded, &calibration, p, SensorModel::Proximity, &obstacles)
                .expect("a valid layout");
            unreachable += u64::from(r.outcome == RunOutcome::Unreachable);
            expansions += r.expansions;
            plan_s += r.plan_time_s;
        }
        if p == PlannerKind::Astar {
            astar_s = plan_s;
        }
        println!(
            "{:>10} {:>12} {:>10} {:>8.3} {:>7.4}",
            p.name(),
            format!("{unreachable}/{}", NO_PATH_SEEDS.len()),
            expansions,
            plan_s,
            plan_s / astar_s
        );
    }

    println!("\nfree space (seed-empty): expansions per executed lattice move, per motion:");
    let (empty, empty_calibration) = load("seed-empty");
    for &p in &planners {
        let r = run(&empty, &empty_calibration, p, SensorModel::Proximity, &[])
            .expect("seed-empty runs");
        let per_move: Vec<String> = r
            .motions
            .iter()
            .map(|m| {
                format!(
                    "{} {}/{} = {:.1}",
                    m.phase,
                    m.expansions,
                    m.steps,
                    m.expansions as f64 / m.steps.max(1) as f64
                )
            })
            .collect();
        println!("{:>10}  {}", p.name(), per_move.join(", "));
    }
    println!();
}

/// Configurations of the seed arm with its tool near the seed obstacle,
/// where a run's readings find it (drawn, the same every time).
fn sensing_path(loaded: &LoadedScene) -> Vec<Joints> {
    let arm = Arm::from_spec(&loaded.scene.arm);
    let geometry = ArmGeometry::new(&arm, loaded.scene.arm.tool_length);
    let c = loaded.scene.obstacles[0].center;
    let centre = Point3::new(c[0], c[1], c[2]);
    let mut rng = armtwin::rng::Rng::new(7);
    let mut out = Vec::new();
    while out.len() < 40 {
        let q = Joints::new(
            rng.uniform(-1.5, 1.5),
            rng.uniform(0.0, 1.6),
            rng.uniform(-2.6, 0.0),
        );
        let d = (geometry.tool_tip(q) - centre).norm();
        if (0.09..0.14).contains(&d) {
            out.push(q);
        }
    }
    out
}

/// A fresh proximity sensor over the seed obstacle.
fn seed_sensor(loaded: &LoadedScene) -> Sensor {
    let s = &loaded.scene;
    Sensor::new(
        SensorModel::Proximity,
        s.sensor.range,
        s.sensor.voxel,
        s.planner.margin,
        &s.obstacles,
        &s.table,
        Imperfection::none(),
        &s.map,
    )
}

/// The proximity sensor's readings along [`sensing_path`], and what the
/// planner knows after them: as surface patches, and as the same occupied
/// voxels whole (a cube per voxel).
fn surface_cost(c: &mut Criterion, loaded: &LoadedScene) {
    let arm = Arm::from_spec(&loaded.scene.arm);
    let geometry = ArmGeometry::new(&arm, loaded.scene.arm.tool_length);
    let path = sensing_path(loaded);
    let voxel = loaded.scene.sensor.voxel;
    let mut patches = KnownWorld::new(&loaded.scene.table);
    let mut whole = KnownWorld::new(&loaded.scene.table);
    let mut sensor = seed_sensor(loaded);
    for &q in &path {
        if let Some(d) = sensor.sense(&geometry, q).discovery {
            patches.add(&d);
            if let Discovery::Voxels { cells, .. } = &d {
                whole.add(&Discovery::whole_voxels(voxel, cells.clone(), Vec::new()));
            }
        }
    }
    println!(
        "known surface after {} readings: {} patches, {} whole voxels",
        path.len(),
        patches.solid_set().live_count(),
        whole.solid_set().live_count()
    );
    // Configurations around the path, where the planner asks.
    let configs = configurations_along(&path, &geometry, 26);
    let mut group = c.benchmark_group("known surface");
    group.bench_function("proximity readings along the path (40)", |b| {
        b.iter_batched(
            || seed_sensor(loaded),
            |mut sensor| {
                for &q in &path {
                    sensor.sense(&geometry, q);
                }
            },
            BatchSize::SmallInput,
        )
    });
    for (name, world) in [("patches", &patches), ("whole voxels", &whole)] {
        time_clearance(&mut group, name, &configs, world);
    }
    group.finish();
}

/// Times `world`'s clearance of every configuration in `configs`, as
/// `400 clearance queries, NAME` in `group`.
fn time_clearance(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    configs: &[Vec<Part>],
    world: &KnownWorld,
) {
    group.bench_function(format!("400 clearance queries, {name}"), |b| {
        b.iter(|| {
            configs
                .iter()
                .map(|parts| world.solid_set().clearance(parts, 0.2, TableRule::Include))
                .sum::<f32>()
        })
    });
}

/// 400 configurations about `path` (each joint within 0.1 rad of a state
/// of it, drawn from `seed`), as the arm's parts: where the planner asks.
fn configurations_along(path: &[Joints], geometry: &ArmGeometry, seed: u64) -> Vec<Vec<Part>> {
    let mut rng = armtwin::rng::Rng::new(seed);
    (0..400)
        .map(|k| {
            let q = path[k % path.len()];
            let q = Joints::new(
                q.yaw + rng.uniform(-0.1, 0.1),
                q.shoulder + rng.uniform(-0.1, 0.1),
                q.elbow + rng.uniform(-0.1, 0.1),
            );
            let mut parts = Vec::new();
            geometry.parts(q, &mut parts);
            parts
        })
        .collect()
}

/// What a clearance query costs against an obstacle of each shape the
/// object sensor reports (the seed scene's wall made each shape, of about
/// its size), beside the same query against the upright box: 400
/// configurations along the path, with the table, side by side in one
/// group so that their ratios can be read off.
fn shape_clearance(c: &mut Criterion, loaded: &LoadedScene) {
    use armtwin::scene::{MeshRef, Shape};
    let arm = Arm::from_spec(&loaded.scene.arm);
    let geometry = ArmGeometry::new(&arm, loaded.scene.arm.tool_length);
    let path = sensing_path(loaded);
    let wall = loaded.scene.obstacles[0].clone();
    let stl = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/vblock.stl");
    let vblock = scene::mesh::load(&stl, [0.0016; 3]).expect("the shipped V-block reads");
    // The Stanford bunny, 69,451 triangles and open at its base, scaled to
    // about the wall's size: a scanned object's mesh.
    let stl = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/bunny.stl");
    let bunny = scene::mesh::load(&stl, [1.0; 3]).expect("the shipped bunny reads");
    let k = 0.16
        / (0..3)
            .map(|i| bunny.upper[i] - bunny.lower[i])
            .fold(0.0, f64::max);
    let bunny = bunny.rescaled([k; 3]).expect("the bunny scales");
    let shaped = |shape: Shape, tilt: [f64; 2], z: f64| Obstacle {
        center: [wall.center[0], wall.center[1], z],
        shape,
        tilt_deg: tilt,
        ..wall.clone()
    };
    let cases = [
        ("box", wall.clone()),
        (
            "tilted box",
            Obstacle {
                tilt_deg: [20.0, 10.0],
                ..wall.clone()
            },
        ),
        (
            "cylinder",
            shaped(
                Shape::Cylinder {
                    radius: 0.05,
                    height: 0.12,
                },
                [0.0; 2],
                0.06,
            ),
        ),
        (
            "sphere",
            shaped(Shape::Sphere { radius: 0.06 }, [0.0; 2], 0.06),
        ),
        (
            "capsule",
            shaped(
                Shape::Capsule {
                    radius: 0.04,
                    height: 0.06,
                },
                [0.0; 2],
                0.07,
            ),
        ),
        (
            "mesh (V-block, 24 triangles)",
            shaped(
                Shape::Mesh(MeshRef {
                    file: "vblock.stl".into(),
                    scale: [0.0016; 3],
                    data: Some(std::sync::Arc::new(vblock)),
                    resolved: None,
                }),
                [0.0; 2],
                0.0,
            ),
        ),
        (
            "mesh (bunny, 69,451 triangles)",
            shaped(
                Shape::Mesh(MeshRef {
                    file: "bunny.stl".into(),
                    scale: [k; 3],
                    data: Some(std::sync::Arc::new(bunny)),
                    resolved: None,
                }),
                [0.0; 2],
                0.0,
            ),
        ),
    ];
    let configs = configurations_along(&path, &geometry, 35);
    let mut group = c.benchmark_group("clearance by shape");
    for (name, o) in cases {
        let mut world = KnownWorld::new(&loaded.scene.table);
        world.add(&Discovery::Box(o));
        time_clearance(&mut group, name, &configs, &world);
    }
    group.finish();
}

fn bench(c: &mut Criterion) {
    let (loaded, calibration) = load("seed");
    shape_clearance(c, &loaded);
    surface_cost(c, &loaded);
    target_table();
    expansion_table();

    let mut group = c.benchmark_group("seed run");
    group.sample_size(10);
    for sensor in [
        SensorModel::Contact,
        SensorModel::Proximity,
        SensorModel::Object,
    ] {
        for planner in [
            PlannerKind::Astar,
            PlannerKind::DstarLite,
            PlannerKind::Mpaa,
        ] {
            let name = format!("{planner:?}/{sensor:?}").to_lowercase();
            let obstacles = loaded.scene.obstacles.clone();
            group.bench_function(name, |b| {
                b.iter(|| run(&loaded, &calibration, planner, sensor, &obstacles))
            });
        }
    }
    group.finish();

    let mut group = c.benchmark_group("search, cold oracle");
    group.sample_size(10);
    group.bench_function("ours", |b| {
        b.iter_batched(
            || problem(&loaded, &calibration),
            |mut p| {
                let lattice = p.oracle.lattice().clone();
                Astar::new(&lattice, p.goal.clone(), u64::MAX).plan(&mut p.oracle, p.start)
            },
            BatchSize::LargeInput,
        )
    });
    group.bench_function("pathfinding", |b| {
        b.iter_batched(
            || problem(&loaded, &calibration),
            |mut p| pathfinding_astar(&mut p),
            BatchSize::LargeInput,
        )
    });
    group.finish();

    // Warm: the oracle has answered every query of this search before, so
    // what is left is the search itself. Our planner's arrays are made once
    // and reused by every replan, as in a run.
    let mut warm = problem(&loaded, &calibration);
    let lattice = warm.oracle.lattice().clone();
    let mut ours = Astar::new(&lattice, warm.goal.clone(), u64::MAX);
    let check = ours.plan(&mut warm.oracle, warm.start);
    let theirs = pathfinding_astar(&mut warm).expect("a path");
    assert!(
        (check.cost * 1e9 - theirs as f64).abs() < 1e3,
        "both find the same optimum: {} vs {theirs}",
        check.cost * 1e9
    );
    let mut group = c.benchmark_group("search, warm oracle");
    group.bench_function("ours", |b| {
        b.iter(|| ours.plan(&mut warm.oracle, warm.start))
    });
    group.bench_function("pathfinding", |b| b.iter(|| pathfinding_astar(&mut warm)));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
