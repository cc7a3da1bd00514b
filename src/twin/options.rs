//! What a run is asked to do: the planner, the sensor, the hidden
//! obstacles and how it reports, from the scene or from its caller.

use crate::planning;
use crate::planning::PlannerChoice;
use crate::scene::{LoadedScene, Obstacle, SensorModel};

/// What to run: the scene's settings, possibly overridden on the command
/// line. Made by [`RunOptions::from_scene`] and changed with the `with_`
/// methods; new settings may be added without breaking callers.
///
/// ```no_run
/// # let loaded = armtwin::scene::load(std::path::Path::new("scenes/seed.toml")).unwrap();
/// use armtwin::scene::{PlannerKind, SensorModel};
/// use armtwin::twin::RunOptions;
/// let options = RunOptions::from_scene(&loaded)
///     .with_planner(PlannerKind::Astar.into())
///     .with_sensor(SensorModel::Object)
///     .with_verify_verdicts(true);
/// ```
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct RunOptions {
    /// The planner: a built-in one (`PlannerKind::Astar.into()`) or one of
    /// the caller's ([`CustomPlanner`](crate::planning::CustomPlanner)
    /// `.into()`), made once for the run.
    pub planner: PlannerChoice,
    /// The sensor model.
    pub sensor: SensorModel,
    /// The hidden obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The layout file they came from, when not the scene (for errors).
    pub obstacles_file: Option<std::path::PathBuf>,
    /// Check every "no path" verdict with an independent exhaustive search
    /// on the same knowledge (slow where the lattice is open on both sides;
    /// for regression suites and tests).
    pub verify_verdicts: bool,
    /// The free-space cost-to-go tables the planner's heuristic draws on
    /// (`planner.free_space_heuristic`): share one set between the runs of
    /// a sweep that have the same scene, and each table is made once.
    pub free_space: planning::FreeSpaceTables,
}

impl RunOptions {
    /// The scene's own settings.
    #[must_use]
    pub fn from_scene(loaded: &LoadedScene) -> Self {
        let s = &loaded.scene;
        Self {
            planner: s.planner.algorithm.into(),
            sensor: s.sensor.model,
            obstacles: s.obstacles.clone(),
            obstacles_file: None,
            verify_verdicts: false,
            free_space: planning::FreeSpaceTables::new(),
        }
    }

    with_setters! {
        /// The planner (see [`RunOptions::planner`]).
        with_planner => planner: PlannerChoice;
        /// The sensor model.
        with_sensor => sensor: SensorModel;
    }

    /// The hidden obstacles, and the layout file they came from (for
    /// errors; `None` when they are the scene's own).
    #[must_use]
    pub fn with_obstacles(
        mut self,
        obstacles: Vec<Obstacle>,
        file: Option<std::path::PathBuf>,
    ) -> Self {
        self.obstacles = obstacles;
        self.obstacles_file = file;
        self
    }

    with_setters! {
        /// Whether every "no path" verdict is checked (see [`RunOptions::verify_verdicts`]).
        with_verify_verdicts => verify_verdicts: bool;
        /// The free-space tables to draw the heuristic from (shared between runs).
        with_free_space => free_space: planning::FreeSpaceTables;
    }
}
