//! `armtwin sweep`: one scene against many generated layouts, per planner,
//! so that planners are compared on exactly the same layouts.
//!
//! Layout `i` is `armtwin gen --scene SCENE --seed S+i` with the sweep's
//! `--obstacles`, `--size` and `--clearance`: any run can be reproduced on
//! its own, and shards agree on every layout without talking to each
//! other. The exit code is 1 when any run touched an obstacle (collisions
//! must be 0), else 0: unreachable layouts are data, not failures.

use super::bins;
use super::generate::{self, LayoutFamily, Site};
use super::journal::{self, Header, Journal};
use super::progress::{Collided, Progress};
pub use super::result::{SweepResult, SweepSpec};
use super::round_trip::quantize;
use super::shard::Shard;
use super::stats::{self, PlannerStats, RunRow};
use super::vary::{self, Values, VaryRange};
use super::{human_duration, thread_pool};
use crate::error::{Error, Setting};
use crate::planning::{FreeSpaceTables, PlannerChoice, PlannerId};
use crate::record::Recorder;
use crate::report::{Event, RunOutcome};
use crate::scene::{self, LoadedScene, Obstacle, SensorModel};
use crate::twin::{self, RunOptions};
use crate::vision;
use rayon::prelude::*;
use std::collections::HashSet;
use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// What a sweep runs: the scene, the layouts and how to run them. Made by
/// [`SweepOptions::new`] and changed with the `with_` methods; new
/// settings may be added without breaking callers.
///
/// ```no_run
/// use armtwin::batch::sweep::SweepOptions;
/// use armtwin::scene::PlannerKind;
/// let options = SweepOptions::new("scenes/seed.toml", 100)
///     .with_seed(383000)
///     .with_obstacles(1)
///     .with_planners(vec![PlannerKind::Mpaa.into(), PlannerKind::Astar.into()])
///     .with_jobs(Some(2));
/// ```
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct SweepOptions {
    /// The scene (its obstacles are replaced by each generated layout).
    pub scene: PathBuf,
    /// How many layouts.
    pub layouts: usize,
    /// Layout i uses seed `seed + i`.
    pub seed: u64,
    /// Planners to compare, in this order (empty: the scene's): built-in
    /// ones (`PlannerKind::Mpaa.into()`) and the caller's own
    /// ([`CustomPlanner`](crate::planning::CustomPlanner)`.into()`), all on
    /// the same layouts. Each name counts once: a later planner of a name
    /// given before is dropped.
    pub planners: Vec<PlannerChoice>,
    /// The sensor model (`None`: the scene's).
    pub sensor: Option<SensorModel>,
    /// Boxes per layout.
    pub obstacles: usize,
    /// Sizes and clearance of the boxes.
    pub shape: LayoutFamily,
    /// Runs in parallel (`None`: one per core).
    pub jobs: Option<usize>,
    /// Record every run into this folder.
    pub record_dir: Option<PathBuf>,
    /// Record only the runs that did not place the body or collided, into
    /// this folder (each runs again with a recorder).
    pub record_failures: Option<PathBuf>,
    /// Scene fields drawn per layout, each from its range (parsed from
    /// `FIELD=MIN..MAX` by [`vary::parse`], checked against the scene by
    /// the sweep); empty: every layout runs the scene as it is.
    pub vary: Vec<VaryRange>,
    /// Give each run's event log to the sweep's [`Progress`], as it
    /// happens ([`Progress::event`]).
    pub trace: bool,
    /// Append each finished run to this rows file (see [`journal`]).
    pub rows: Option<PathBuf>,
    /// Carry on from the runs the rows file holds (it must be of this
    /// same sweep) instead of starting afresh.
    pub resume: bool,
    /// Set (by a signal handler, say) to stop taking new runs: the runs in
    /// flight finish and are kept, and the sweep ends with
    /// [`Error::Interrupted`].
    pub stop: Option<Arc<AtomicBool>>,
}

impl SweepOptions {
    /// `layouts` layouts of `scene` as `armtwin sweep SCENE --layouts N`
    /// runs them with no other flag: seeds from 0, the scene's planner and
    /// sensor, 3 boxes of the default shape, a job per core, nothing
    /// recorded, varied or kept in a rows file.
    #[must_use]
    pub fn new(scene: impl Into<PathBuf>, layouts: usize) -> Self {
        Self {
            scene: scene.into(),
            layouts,
            seed: 0,
            planners: Vec::new(),
            sensor: None,
            obstacles: 3,
            shape: LayoutFamily::default(),
            jobs: None,
            record_dir: None,
            record_failures: None,
            vary: Vec::new(),
            trace: false,
            rows: None,
            resume: false,
            stop: None,
        }
    }

    with_setters! {
        /// Layout i uses seed `seed + i`.
        with_seed => seed: u64;
        /// The planners to compare, in this order (see [`SweepOptions::planners`]).
        with_planners => planners: Vec<PlannerChoice>;
        /// The sensor model (`None`: the scene's).
        with_sensor => sensor: Option<SensorModel>;
        /// Static boxes per layout.
        with_obstacles => obstacles: usize;
        /// Sizes, spacing and shapes of the generated obstacles.
        with_shape => shape: LayoutFamily;
        /// Runs in parallel (`None`: one per core).
        with_jobs => jobs: Option<usize>;
        /// Record every run into this folder.
        with_record_dir => record_dir: Option<PathBuf>;
        /// Record only the runs that did not place the body or collided, into this folder.
        with_record_failures => record_failures: Option<PathBuf>;
        /// Scene fields drawn per layout, each from its range.
        with_vary => vary: Vec<VaryRange>;
        /// Whether each run's event log goes to the sweep's [`Progress`].
        with_trace => trace: bool;
        /// The rows file each finished run is appended to.
        with_rows => rows: Option<PathBuf>;
        /// Whether to carry on from the runs the rows file holds.
        with_resume => resume: bool;
        /// A flag that, once set, stops the sweep taking new runs.
        with_stop => stop: Option<Arc<AtomicBool>>;
    }
}

/// One layout's varied scene: the values drawn and the scene they make
/// (or why it cannot run: a row with outcome `rejected`).
struct Varied {
    values: Values,
    scene: Result<(LoadedScene, Option<vision::Calibration>), String>,
}

/// `base` with `values` applied; a new calibration only when the camera
/// or the task changed, since that is all calibration reads.
fn varied_scene(
    base: &LoadedScene,
    values: &Values,
) -> Result<(LoadedScene, Option<vision::Calibration>), Error> {
    let scene = vary::apply(&base.scene, values)
        .map_err(|e| Error::Input(scene::SceneError::new(&base.path, e)))?;
    let recalibrate = scene.camera != base.scene.camera || scene.task != base.scene.task;
    let loaded = LoadedScene {
        path: base.path.clone(),
        scene,
    };
    let calibration = if recalibrate {
        Some(vision::calibrate(&loaded)?)
    } else {
        None
    };
    Ok((loaded, calibration))
}

/// Runs shard `shard` of the sweep `args` describes.
pub fn sweep(
    args: &SweepOptions,
    shard: Shard,
    progress: &dyn Progress,
) -> Result<SweepResult, Error> {
    if args.layouts == 0 {
        return Err(Error::setting(Setting::Layouts, "must be at least 1"));
    }
    let bytes = std::fs::read(&args.scene).unwrap_or_default();
    let loaded = scene::load(&args.scene)?;
    let calibration = vision::calibrate(&loaded)?;
    let planners = if args.planners.is_empty() {
        vec![PlannerChoice::from(loaded.scene.planner.algorithm)]
    } else {
        dedup(&args.planners)
    };
    let ids: Vec<PlannerId> = planners.iter().map(PlannerChoice::id).collect();
    let sensor = args.sensor.unwrap_or(loaded.scene.sensor.model);
    // Every layout has the scene's arm, table and goals: the free-space
    // tables are made once for all of them.
    let tables = FreeSpaceTables::new();
    // A run of the sweep: the scene's settings, this planner and sensor,
    // these boxes.
    let options_for = |planner: &PlannerChoice, obstacles: &[Obstacle]| RunOptions {
        planner: planner.clone(),
        sensor,
        obstacles: obstacles.to_vec(),
        free_space: tables.clone(),
        ..RunOptions::from_scene(&loaded)
    };
    // What does not depend on the layout is checked once, so that a scene
    // out of reach is one error (exit 2), not N rejected runs.
    for planner in &planners {
        twin::prepare(&loaded, &calibration, &options_for(planner, &[]))?;
    }
    let varies = vary::resolve(&args.vary, &loaded.scene)?;

    // A drawn value the scene accepts may still be one a run refuses (a
    // sensor range too short for the margin): checked at the range's ends
    // too, so that it is one error naming the flag, not N rejected runs.
    for v in &varies {
        for end in [v.min, v.max] {
            let values = Values::from([(v.field.clone(), end)]);
            let bad = |e: Error| Error::setting(Setting::Vary, format!("{v}: at {end}: {e}"));
            let (scene, own) = varied_scene(&loaded, &values).map_err(bad)?;
            let calibration = own.as_ref().unwrap_or(&calibration);
            for planner in &planners {
                twin::prepare(&scene, calibration, &options_for(planner, &[])).map_err(bad)?;
            }
        }
    }
    let site = Site::of_scene(&loaded)?;
    let layouts: Vec<(usize, u64)> = (0..args.layouts)
        .filter(|&i| shard.owns(i))
        .map(|i| (i, args.seed.wrapping_add(i as u64)))
        .collect();
    // Every layout is drawn once before any run, so that a table too full
    // for the boxes is one error before the sweep, not a failure halfway;
    // each run draws its own again (from its seed alone: the same boxes),
    // so that a long sweep holds no layouts, only its rows.
    let layout_of = |seed: u64| generate::generate(&site, args.obstacles, &args.shape, seed);
    for &(_, seed) in &layouts {
        layout_of(seed)?;
    }
    for (setting, dir) in [
        (Setting::RecordDir, &args.record_dir),
        (Setting::RecordFailures, &args.record_failures),
    ] {
        if let Some(dir) = dir {
            std::fs::create_dir_all(dir).map_err(|e| {
                Error::setting(
                    setting,
                    format!("{}: cannot create the folder: {e}", dir.display()),
                )
            })?;
        }
    }
    let recording_of = |dir: &Path, i: usize, planner: &PlannerId| {
        dir.join(format!("{}-{i}-{}.rrd", loaded.scene.name, planner.name()))
    };
    let spec = SweepSpec {
        scene: loaded.scene.name.clone(),
        scene_fingerprint: fingerprint(&bytes),
        seed: args.seed,
        layouts: args.layouts,
        planners: ids.clone(),
        sensor,
        obstacles: args.obstacles,
        size: args.shape.size,
        clearance: args.shape.clearance,
        near_path: args.shape.near_path,
        moving: args.shape.moving,
        speed: (args.shape.moving > 0).then_some(args.shape.speed),
        armtwin_version: env!("CARGO_PKG_VERSION").to_string(),
        vary: varies.clone(),
        shapes: args.shape.shapes.clone(),
        meshes: args
            .shape
            .meshes
            .iter()
            .map(|m| super::result::MeshSpec {
                file: m.file.clone(),
                fingerprint: m
                    .data
                    .as_ref()
                    .map_or_else(String::new, |d| d.fingerprint()),
            })
            .collect(),
        tilt_deg: args.shape.tilt_deg,
    };
    let runs = layouts.len() * planners.len();
    let journal = match &args.rows {
        None => None,
        Some(path) => {
            let header = Header {
                armtwin_rows: journal::FORMAT,
                sweep: spec.clone(),
                shard: (!shard.is_whole()).then_some(shard),
                runs,
                build: crate::build::identity(),
            };
            let owns = |layout: usize, planner: &PlannerId| {
                layout < args.layouts && shard.owns(layout) && ids.contains(planner)
            };
            let opened = Journal::open(path, &header, args.resume, owns)?;
            if !opened.done.is_empty() || opened.dropped_partial {
                progress.note(&format!(
                    "sweep: resuming from {}: {} of {runs} runs done{}, {} to go",
                    path.display(),
                    opened.done.len(),
                    if opened.dropped_partial {
                        " (a half-written last row dropped: its run is done again)"
                    } else {
                        ""
                    },
                    runs - opened.done.len()
                ));
            }
            Some(opened)
        }
    };
    let (journal, mut rows) = match journal {
        Some(opened) => (Some(opened.journal), opened.done),
        None => (None, Vec::new()),
    };
    let done: HashSet<(usize, &PlannerId)> = rows.iter().map(|r| (r.layout, &r.planner)).collect();
    // Drawn from the layout's seed alone, so any shard draws the same;
    // made when its run starts, so that a long sweep holds no more than
    // its rows.
    let varied_of = |seed: u64| {
        (!varies.is_empty()).then(|| {
            let values = vary::draw(&varies, seed);
            let scene = varied_scene(&loaded, &values).map_err(|e| e.to_string());
            Varied { values, scene }
        })
    };
    // The run of one layout with one planner: its boxes and varied scene
    // (or the scene as it is).
    // Each run's events, to the caller's progress when asked for.
    let log = |event: &Event<'_>| {
        if args.trace {
            progress.event(event);
        }
    };
    let log = &log;
    let run_layout = |planner: &PlannerChoice, i: usize, seed: u64, recording: Option<&Path>| {
        let obstacles = match layout_of(seed) {
            Ok(layout) => layout.obstacles,
            Err(e) => {
                let options = options_for(planner, &[]);
                return RunRow {
                    error: Some(e.to_string()),
                    ..blank_row(&options, i, seed)
                };
            }
        };
        let options = options_for(planner, &obstacles);
        let Some(v) = varied_of(seed) else {
            return run_one(&loaded, &calibration, &options, (i, seed), recording, log);
        };
        let mut row = match &v.scene {
            Ok((scene, own)) => {
                let calibration = own.as_ref().unwrap_or(&calibration);
                run_one(scene, calibration, &options, (i, seed), recording, log)
            }
            Err(e) => RunRow {
                error: Some(e.clone()),
                ..blank_row(&options, i, seed)
            },
        };
        row.vary = v.values;
        row
    };

    // Planners by their place in `planners` (a custom one is not `Copy`).
    let work: Vec<_> = layouts
        .iter()
        .flat_map(|&(i, seed)| (0..planners.len()).map(move |p| (i, seed, p)))
        .filter(|&(i, _, p)| !done.contains(&(i, &ids[p])))
        .collect();
    drop(done);
    let stopped = || {
        args.stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::Relaxed))
    };
    let failed_write: Mutex<Option<Error>> = Mutex::new(None);
    let pool = thread_pool(args.jobs)?;
    progress.start_from("sweep", (runs - work.len()) as u64, runs as u64);
    let started = Instant::now();
    let new_rows: Vec<RunRow> = pool.install(|| {
        work.into_par_iter()
            .filter_map(|(i, seed, planner)| {
                // Once stopped, no new run starts; those in flight finish.
                if stopped() || failed_write.lock().is_ok_and(|e| e.is_some()) {
                    return None;
                }
                let recording = args
                    .record_dir
                    .as_ref()
                    .map(|dir| recording_of(dir, i, &ids[planner]));
                let row = run_layout(&planners[planner], i, seed, recording.as_deref());
                if let Some(journal) = &journal
                    && let Err(e) = journal.append(&row)
                {
                    let mut first = failed_write.lock().unwrap_or_else(|e| e.into_inner());
                    first.get_or_insert(e);
                    return None;
                }
                let mut verdict = row.outcome.to_string();
                if row.is_slow() {
                    let _ = write!(verdict, ", slow: {}", slow_line(&row));
                }
                if row.collisions > 0 {
                    let _ = write!(verdict, ", {} COLLISIONS", row.collisions);
                    progress.collided(&Collided {
                        layout: i,
                        planner: &row.planner,
                        collisions: row.collisions,
                        scene: &args.scene,
                        seed,
                        obstacles: args.obstacles,
                        shape: &args.shape,
                        drawn: &row.vary,
                    });
                }
                progress.finished(&format!("layout {i} {}", row.planner), &verdict);
                Some(row)
            })
            .collect()
    });
    progress.finish();
    let ran = new_rows.len();
    rows.extend(new_rows);
    if let Some(e) = failed_write.into_inner().unwrap_or_else(|e| e.into_inner()) {
        if let Some(journal) = &journal {
            journal.close("interrupted");
        }
        return Err(e);
    }
    if rows.len() < runs {
        // Stopped: the rows are on disk, the outputs are not written.
        if let Some(journal) = &journal {
            journal.close("interrupted");
        }
        return Err(Error::Interrupted {
            done: rows.len(),
            total: runs,
            rows: journal.as_ref().map(|j| j.path().to_path_buf()),
        });
    }
    progress.note(&format!(
        "sweep: {ran} runs in {}{}",
        human_duration(started.elapsed().as_secs_f64()),
        if ran < rows.len() {
            format!(" ({} more from the rows file)", rows.len() - ran)
        } else {
            String::new()
        }
    ));
    if let Some(dir) = &args.record_failures {
        // Only the failures pay for a recording: each runs again with one.
        let failed: Vec<_> = rows
            .iter()
            .filter(|r| r.error.is_none() && (!r.reached || r.collisions > 0))
            .collect();
        pool.install(|| {
            failed.into_par_iter().for_each(|row| {
                if stopped() {
                    return;
                }
                let path = recording_of(dir, row.layout, &row.planner);
                let Some(planner) = planners.iter().find(|p| p.id() == row.planner) else {
                    return;
                };
                let again = run_layout(planner, row.layout, row.layout_seed, Some(&path));
                if let Some(e) = &again.error {
                    progress.note(&format!("sweep: layout {} ({}): {e}", row.layout, row.planner));
                } else if (&again.outcome, again.steps, again.expansions)
                    != (&row.outcome, row.steps, row.expansions)
                {
                    progress.note(&format!(
                        "sweep: layout {} ({}): the recorded run differs from the first ({} in {} steps, was {} in {}): a determinism bug, please report it",
                        row.layout, row.planner, again.outcome, again.steps, row.outcome, row.steps
                    ));
                } else {
                    progress.note(&format!(
                        "sweep: layout {} ({}) {}: recorded {}",
                        row.layout,
                        row.planner,
                        row.outcome,
                        path.display()
                    ));
                }
            })
        });
    }
    if let Some(journal) = &journal {
        journal.close("finished");
    }
    let shard = (!shard.is_whole()).then_some(shard);
    Ok(SweepResult::new(
        spec,
        shard,
        args.scene.display().to_string(),
        rows,
    ))
}

/// The row of a run that has not (or could not) run: outcome `rejected`.
fn blank_row(options: &RunOptions, layout: usize, layout_seed: u64) -> RunRow {
    RunRow {
        layout,
        layout_seed,
        planner: options.planner.id(),
        reached: false,
        outcome: RunOutcome::Rejected,
        steps: 0,
        replans: 0,
        expansions: 0,
        replan_expansions: 0,
        expanded_states: 0,
        max_plan_expansions: 0,
        max_plan_motion: None,
        collisions: 0,
        struck: 0,
        holds: 0,
        discovered_obstacles: 0,
        obstacles: options.obstacles.len() as u64,
        path_length_m: 0.0,
        placement_error_m: None,
        max_tracking_error_m: None,
        sim_time_s: 0.0,
        plan_time_s: 0.0,
        wall_time_s: 0.0,
        error: None,
        vary: Values::new(),
    }
}

/// One run; a run that cannot start is a row with outcome `rejected`.
fn run_one(
    loaded: &LoadedScene,
    calibration: &vision::Calibration,
    options: &RunOptions,
    (layout, layout_seed): (usize, u64),
    recording: Option<&Path>,
    log: &dyn Fn(&Event<'_>),
) -> RunRow {
    let mut row = blank_row(options, layout, layout_seed);
    let recorder = match recording {
        None => Ok(Recorder::disabled()),
        Some(path) => Recorder::to_file(path).map_err(|e| e.to_string()),
    };
    let report = recorder
        .map_err(|e| format!("recording: {e}"))
        .and_then(|recorder| {
            twin::prepare(loaded, calibration, options)
                .map(|mission| mission.run_logged(recorder, log))
                .map_err(|e| e.to_string())
        });
    match report {
        Err(e) => row.error = Some(e),
        Ok(r) => {
            row.reached = r.reached;
            row.outcome = r.outcome;
            row.steps = r.steps;
            row.replans = r.replans;
            row.expansions = r.expansions;
            row.replan_expansions = r.replan_expansions;
            row.expanded_states = r.expanded_states;
            // The first of the largest plans, in mission order.
            let largest = r
                .motions
                .iter()
                .flat_map(|m| m.plans.iter().map(move |p| (p.expansions, m.phase)))
                .fold(None, |best: Option<(u64, _)>, (n, phase)| match best {
                    Some((b, _)) if b >= n => best,
                    _ => Some((n, phase)),
                });
            if let Some((n, phase)) = largest {
                row.max_plan_expansions = n;
                row.max_plan_motion = Some(phase.to_string());
            }
            row.collisions = r.collisions;
            row.struck = r.struck;
            row.holds = r.holds;
            row.discovered_obstacles = r.discovered_obstacles;
            row.path_length_m = quantize(r.path_length_m);
            row.placement_error_m = r.placement_error_m.map(quantize);
            row.max_tracking_error_m = Some(quantize(r.max_tracking_error_m));
            row.sim_time_s = quantize(r.sim_time_s);
            row.plan_time_s = quantize(r.plan_time_s);
            row.wall_time_s = quantize(r.wall_time_s);
        }
    }
    row
}

/// Most slow runs the summary names per planner.
const SLOW_LISTED: usize = 5;

/// The summary's lines on `stats`' slow runs among `rows`: how many, then
/// the slowest by their largest plan (nothing when none is slow).
fn slow_runs(stats: &PlannerStats, rows: &[RunRow]) -> String {
    let mut slow: Vec<&RunRow> = rows
        .iter()
        .filter(|r| r.planner == stats.planner && r.is_slow())
        .collect();
    if slow.is_empty() {
        return String::new();
    }
    slow.sort_by_key(|r| (std::cmp::Reverse(r.max_plan_expansions), r.layout));
    let mut out = format!(
        "{}: {} slow run(s), with a plan of {} expansions or more{}:\n",
        stats.planner,
        slow.len(),
        stats::SLOW_PLAN,
        if slow.len() > SLOW_LISTED {
            format!(" (the {SLOW_LISTED} slowest)")
        } else {
            String::new()
        }
    );
    for r in slow.iter().take(SLOW_LISTED) {
        let _ = writeln!(
            out,
            "  layout {} (seed {}): {}, {}",
            r.layout,
            r.layout_seed,
            r.outcome,
            slow_line(r)
        );
    }
    out
}

/// What made a run slow: `1545362 expansions, 815738 in one plan (to B)`.
fn slow_line(r: &RunRow) -> String {
    format!(
        "{} expansions, {} in one plan ({})",
        r.expansions,
        r.max_plan_expansions,
        r.max_plan_motion.as_deref().unwrap_or("-")
    )
}

/// The planners in the order first given, each name once.
fn dedup(planners: &[PlannerChoice]) -> Vec<PlannerChoice> {
    let mut out: Vec<PlannerChoice> = Vec::new();
    for p in planners {
        if !out.iter().any(|q| q.id() == p.id()) {
            out.push(p.clone());
        }
    }
    out
}

/// FNV-1a, 64 bits, as hex: stable across versions and machines (unlike
/// std's hasher), and plenty to tell two scene files apart.
pub fn fingerprint(bytes: &[u8]) -> String {
    format!("{:016x}", crate::rng::fnv1a(bytes))
}

/// What the obstacles of `s` are, as the summary line names them:
/// `boxes`, or the shapes drawn (`box/cylinder obstacles`) and their tilt.
fn obstacles_of(s: &SweepSpec) -> String {
    if s.shapes == [generate::ShapeKind::Box] && s.tilt_deg == 0.0 {
        return "boxes".into();
    }
    let names: Vec<&str> = s.shapes.iter().map(|k| k.name()).collect();
    let tilt = if s.tilt_deg > 0.0 {
        format!(" tilted up to {} deg", s.tilt_deg)
    } else {
        String::new()
    };
    format!("{} obstacles{tilt}", names.join("/"))
}

impl fmt::Display for SweepResult {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.sweep;
        let part = self
            .shard
            .map_or(String::new(), |sh| format!(", shard {sh}"));
        writeln!(
            f,
            "sweep {}: {} layouts (seeds {}-{}{part}) of {} {} {} m, clearance {} m{}{}; {} sensor",
            s.scene,
            s.layouts,
            s.seed,
            s.seed.wrapping_add(s.layouts.saturating_sub(1) as u64),
            s.obstacles,
            obstacles_of(s),
            s.size,
            s.clearance,
            s.near_path
                .map_or(String::new(), |d| format!(", within {d} m of the line A-B")),
            s.speed.map_or(String::new(), |v| format!(
                ", and {} crossing that line at {v} m/s",
                s.moving
            )),
            s.sensor
        )?;
        let header = [
            "planner",
            "runs",
            "success",
            "unreachable",
            "collisions",
            "steps p50/p95/max",
            "replans p50/p95/max",
            "expansions p50/p95/max",
            "plan ms p50/p95/max",
        ];
        let triple = |d: &Option<stats::Distribution<u64>>| {
            d.as_ref().map_or("-".to_string(), |d| {
                format!("{}/{}/{}", d.p50, d.p95, d.max)
            })
        };
        let rows: Vec<[String; 9]> = self
            .stats
            .iter()
            .map(|p| {
                [
                    p.planner.to_string(),
                    p.runs.to_string(),
                    format!("{:.1}%", 100.0 * p.success_rate),
                    p.unreachable.to_string(),
                    p.collisions.to_string(),
                    triple(&p.steps),
                    triple(&p.replans),
                    triple(&p.expansions),
                    p.plan_time_s.as_ref().map_or("-".to_string(), |d| {
                        format!("{:.0}/{:.0}/{:.0}", d.p50 * 1e3, d.p95 * 1e3, d.max * 1e3)
                    }),
                ]
            })
            .collect();
        f.write_str(&super::text_table(&header, &rows, 1..header.len()))?;
        for p in &self.stats {
            let others: Vec<String> = p
                .outcomes
                .iter()
                .filter(|(o, _)| **o != RunOutcome::Placed)
                .map(|(o, n)| format!("{o} {n}"))
                .collect();
            if !others.is_empty() {
                writeln!(f, "{}: not placed: {}", p.planner, others.join(", "))?;
            }
            f.write_str(&slow_runs(p, &self.rows))?;
            if p.runs_with_holds > 0 || p.struck > 0 {
                writeln!(
                    f,
                    "{}: held still in {} runs, struck while holding {} time(s)",
                    p.planner, p.runs_with_holds, p.struck
                )?;
            }
        }
        f.write_str(&bins::rates_table(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_names_the_slow_runs_slowest_first() {
        let row = |layout: usize, largest: u64| RunRow {
            expansions: largest + 1000,
            max_plan_expansions: largest,
            max_plan_motion: Some("to B".into()),
            outcome: RunOutcome::Blocked,
            ..blank_row(
                &RunOptions::from_scene(&generate::default_scene()),
                layout,
                100 + layout as u64,
            )
        };
        let mut rows: Vec<RunRow> = (0..9).map(|i| row(i, 300 * i as u64)).collect();
        rows.push(row(9, stats::SLOW_PLAN));
        rows.push(row(10, 815_738));
        let planner = rows[0].planner.clone();
        let stats = stats::planner_stats(&rows, std::slice::from_ref(&planner));
        assert_eq!(stats[0].slow_runs, 2);
        assert_eq!(
            slow_runs(&stats[0], &rows),
            format!(
                "{planner}: 2 slow run(s), with a plan of 50000 expansions or more:\n  \
                 layout 10 (seed 110): blocked, 816738 expansions, 815738 in one plan (to B)\n  \
                 layout 9 (seed 109): blocked, 51000 expansions, 50000 in one plan (to B)\n"
            )
        );
        rows.truncate(9);
        assert_eq!(slow_runs(&stats[0], &rows), "");
    }

    #[test]
    fn fingerprint_is_fnv1a() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(fingerprint(b""), "cbf29ce484222325");
        assert_eq!(fingerprint(b"a"), "af63dc4c8601ec8c");
    }

    #[test]
    fn planners_keep_their_first_order() {
        use crate::scene::PlannerKind::*;
        let ids = |p: Vec<PlannerChoice>| p.iter().map(PlannerChoice::id).collect::<Vec<_>>();
        assert_eq!(
            ids(dedup(&[Astar.into(), DstarLite.into(), Astar.into()])),
            ids(vec![Astar.into(), DstarLite.into()])
        );
    }
}
