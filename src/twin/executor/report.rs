//! The run's statistics turned into its report, in one place.

use super::{Executor, Stop};
use crate::report::{Level, MapReport, MotionReport, Phase, RunOutcome, RunReport, SensingReport};
use crate::scene::SensorModel;
use nalgebra::{Point3, Vector3};

/// What a run counts as it goes, turned into its report by
/// [`Executor::report`].
pub(super) struct RunStats {
    /// Lattice moves executed.
    pub steps: u64,
    /// Physics steps taken.
    pub ticks: u64,
    /// How far the gripper travelled (m).
    pub path_length: f64,
    /// Where the gripper was at the last physics step.
    pub last_gripper: Point3<f64>,
    /// The largest tracking error so far (m).
    pub max_tracking: f64,
    /// Each finished motion's counts.
    pub motions: Vec<MotionReport>,
    /// Time the planner spent taking in discoveries (s).
    pub update_time: f64,
    /// Time the oracle spent taking in discoveries (s).
    pub discover_time: f64,
    /// Lattice moves executed when the first reading with news reached
    /// the planner.
    pub first_news_step: Option<u64>,
    /// Holds begun (see [`Executor::hold`]).
    pub holds: u64,
    /// The simulated time spans (start, end) the arm held still.
    pub held: Vec<(f64, f64)>,
    /// Times the arm backed away from an obstacle that came within the
    /// margin.
    pub retreats: u64,
    /// The least distance from the arm (and the carried body) to an
    /// obstacle that moves, over the physics steps a moving obstacle was
    /// present at; `None` while none has been.
    pub min_separation: Option<f64>,
    /// Simulated time with a moving obstacle within the margin (s).
    pub under_margin: f64,
}

impl RunStats {
    /// Nothing counted yet, the gripper at `gripper`.
    pub fn new(gripper: Point3<f64>) -> Self {
        Self {
            steps: 0,
            ticks: 0,
            path_length: 0.0,
            last_gripper: gripper,
            max_tracking: 0.0,
            motions: Vec::new(),
            update_time: 0.0,
            discover_time: 0.0,
            first_news_step: None,
            holds: 0,
            held: Vec::new(),
            retreats: 0,
            min_separation: None,
            under_margin: 0.0,
        }
    }
}

impl Executor<'_> {
    pub(super) fn report(&mut self, outcome: Result<(), Stop>, wall_time_s: f64) -> RunReport {
        let scene = &self.cell.loaded.scene;
        let (reached, outcome_name, failed_phase, reason) = match &outcome {
            Ok(()) => (true, RunOutcome::Placed, None, None),
            Err(Stop::Unreachable {
                phase,
                gave_up,
                reason,
            }) => (
                false,
                if *gave_up {
                    RunOutcome::GaveUp
                } else {
                    RunOutcome::Unreachable
                },
                Some(*phase),
                Some(reason.clone()),
            ),
            Err(Stop::Blocked { phase }) => (
                false,
                RunOutcome::Blocked,
                Some(*phase),
                Some(
                    "a straight move off the lattice (onto it, off it, down or up) comes within the margin of a known obstacle"
                        .to_string(),
                ),
            ),
            Err(Stop::GraspFailed { distance_m }) => (
                false,
                RunOutcome::GraspFailed,
                Some(Phase::Grasp),
                Some(format!(
                    "the body is {:.1} mm from the suction cup",
                    distance_m * 1e3
                )),
            ),
        };
        let (center, _) = self.cell.world.body_pose();
        let b = self
            .cell
            .calibration
            .b
            .truth
            .unwrap_or(self.cell.calibration.b.table);
        let bottom = center - Vector3::z() * self.cell.world.body_half_extents()[2];
        let placement = (bottom - Point3::new(b.x, b.y, 0.0)).norm();
        // A contact that began while the arm held still is a box that
        // ran into it, not a move into a box.
        let holding = |t: f64| self.stats.held.iter().any(|&(a, b)| (a..=b).contains(&t));
        let contacts = self.cell.world.collisions();
        let struck: Vec<bool> = contacts.iter().map(|c| holding(c.time_s)).collect();
        let struck_count = struck.iter().filter(|&&s| s).count();
        let collisions = contacts.len() - struck_count;
        let sum = |f: fn(&MotionReport) -> u64| self.stats.motions.iter().map(f).sum::<u64>();
        let verdict = if reached { "placed" } else { "not placed" };
        self.event(
            if reached { Level::Info } else { Level::Error },
            &format!(
                "verdict: {verdict} ({outcome_name}); {collisions} collision(s); placement error {:.1} mm",
                placement * 1e3
            ),
        );
        RunReport {
            scene: scene.name.clone(),
            planner: self.cell.options.planner.id(),
            sensor: self.cell.options.sensor,
            reached,
            steps: self.stats.steps,
            replans: sum(|m| m.replans),
            expansions: sum(|m| m.expansions),
            replan_expansions: sum(|m| m.replan_expansions),
            expanded_states: sum(|m| m.expanded_states),
            plan_time_s: self
                .stats
                .motions
                .iter()
                .map(|m| m.plan_time_s)
                .sum::<f64>()
                + self.stats.update_time,
            path_length_m: self.stats.path_length,
            discovered_obstacles: self.cell.sensor.discovered_obstacles() as u64,
            collisions: collisions as u64,
            collision_log: contacts
                .iter()
                .zip(&struck)
                .map(|(c, &struck)| {
                    let how = if struck {
                        " (struck while holding)"
                    } else {
                        ""
                    };
                    format!("{} touched {} at {:.3} s{how}", c.ours, c.theirs, c.time_s)
                })
                .collect(),
            struck: struck_count as u64,
            holds: self.stats.holds,
            hold_time_s: self
                .stats
                .held
                .iter()
                .fold(0.0, |sum, (a, b)| sum + (b - a)),
            retreats: self.stats.retreats,
            min_separation_m: self.stats.min_separation,
            under_margin_s: self.stats.min_separation.map(|_| self.stats.under_margin),
            placement_error_m: reached.then_some(placement),
            calibration_error_m: self.cell.calibration.error_m(),
            sim_time_s: self.cell.world.time(),
            wall_time_s,
            outcome: outcome_name,
            failed_phase,
            reason,
            max_tracking_error_m: self.stats.max_tracking,
            oracle_state_queries: self.cell.oracle.stats().state_queries,
            oracle_split_queries: self.cell.oracle.stats().split_queries,
            update_time_s: self.stats.update_time,
            known_solids: self.cell.oracle.world().solid_set().live_count() as u64,
            obstacles: self.cell.options.obstacles.len() as u64,
            discover_time_s: self.stats.discover_time,
            sensing: self.cell.sensor.imperfection().map(|_| {
                let stats = self.cell.sensor.stats();
                SensingReport {
                    readings: stats.readings,
                    reported_cells: stats.reported_cells,
                    phantom_cells: stats.phantom_cells,
                    phantom_returns: stats.phantom_returns,
                    dropped_samples: stats.dropped_samples,
                    dead_zone_discards: stats.dead_zone_discards,
                    beyond_range_discards: stats.beyond_range_discards,
                    first_news_step: self.stats.first_news_step,
                    undelivered_readings: self
                        .cell
                        .delay
                        .as_ref()
                        .map_or(0, |line| line.in_flight() as u64),
                }
            }),
            map: (self.cell.options.sensor == SensorModel::Proximity).then(|| {
                let map = self.cell.sensor.map();
                let stats = map.stats();
                MapReport {
                    occupied: map.occupied_count() as u64,
                    became_occupied: stats.occupied,
                    freed: stats.freed,
                    hits: stats.hits,
                    misses: stats.misses,
                }
            }),
            motions: std::mem::take(&mut self.stats.motions),
            recording: None,
        }
    }
}
