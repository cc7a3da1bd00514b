//! `armtwin sweep`: one scene against many generated layouts, per planner,
//! so that planners are compared on exactly the same layouts.
//!
//! Layout `i` is `armtwin gen --scene SCENE --seed S+i` with the sweep's
//! `--obstacles`, `--size` and `--clearance`: any run can be reproduced on
//! its own, and shards agree on every layout without talking to each
//! other. The exit code is 1 when any run touched an obstacle (collisions
//! must be 0), else 0: unreachable layouts are data, not failures.
//!
//! [`sweep`] is its steps in order, a module each: the scene, planners,
//! `--vary` ranges and layouts checked before any run (`setup`, `varied`),
//! the rows file opened or resumed (`resume`), the runs on a pool of
//! workers (`pool`, `run`), an early stop (`stop`), the recordings
//! (`record`) and, once it has run, the summary it prints (`summary`).

mod pool;
mod record;
mod resume;
mod run;
mod setup;
mod stop;
mod summary;
mod varied;

use super::generate::LayoutFamily;
use super::human_duration;
use super::progress::Progress;
pub use super::result::{MeshSpec, SweepResult, SweepSpec};
use super::shard::Shard;
pub use super::stats::RunKey;
use super::thread_pool;
use super::vary::VaryRange;
use crate::batch::BatchError;
use crate::planning::PlannerChoice;
use crate::scene::SensorModel;
use setup::Setup;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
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
    /// `FIELD=MIN..MAX` by [`vary::parse`](super::vary::parse), checked
    /// against the scene by the sweep); empty: every layout runs the scene
    /// as it is.
    pub vary: Vec<VaryRange>,
    /// Give each run's event log to the sweep's [`Progress`], as it
    /// happens ([`Progress::event`]).
    pub trace: bool,
    /// Append each finished run to this rows file (see [`journal`](super::journal)).
    pub rows: Option<PathBuf>,
    /// Carry on from the runs the rows file holds (it must be of this
    /// same sweep) instead of starting afresh.
    pub resume: bool,
    /// Set (by a signal handler, say) to stop taking new runs: the runs in
    /// flight finish and are kept, and the sweep ends with
    /// [`BatchError::Interrupted`].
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

/// Runs shard `shard` of the sweep `args` describes.
pub fn sweep(
    args: &SweepOptions,
    shard: Shard,
    progress: &dyn Progress,
) -> Result<SweepResult, BatchError> {
    let mut setup = Setup::load(args)?;
    setup.varies = varied::resolve(&setup)?;
    let layouts = setup.layouts(shard)?;
    record::create_folders(args)?;
    let spec = setup.spec();
    let runs = layouts.len() * setup.planners.len();
    let (journal, mut rows) = resume::open(&setup, shard, &spec, runs, progress)?;
    let work = pool::work(&setup, &layouts, &rows);
    let pool = thread_pool(args.jobs)?;
    progress.start_from("sweep", (runs - work.len()) as u64, runs as u64);
    let started = Instant::now();
    let (new_rows, failed_write) = pool::run(&setup, &pool, work, journal.as_ref(), progress);
    progress.finish();
    let ran = new_rows.len();
    rows.extend(new_rows);
    stop::ended(journal.as_ref(), failed_write, rows.len(), runs)?;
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
        record::failures(&setup, &pool, dir, &rows, progress);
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

/// FNV-1a, 64 bits, as hex: stable across versions and machines (unlike
/// std's hasher), and plenty to tell two scene files apart.
pub fn fingerprint(bytes: &[u8]) -> String {
    format!("{:016x}", crate::rng::fnv1a(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fingerprint_is_fnv1a() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(fingerprint(b""), "cbf29ce484222325");
        assert_eq!(fingerprint(b"a"), "af63dc4c8601ec8c");
    }
}
