//! What commands print: the JSON contracts the README and docs/batch.md document (`run`, the batch commands), and their
//! human-readable forms.

use crate::kinematics::{Arm, IkKind, IkSolutions};
use crate::planning::Outcome;
use crate::planning::PlannerId;
use crate::scene::SensorModel;
use crate::vision::{Calibration, PixelSource};
use nalgebra::Point3;
use serde::Serialize;
use std::fmt;

/// A and B in table coordinates.
#[derive(Debug, Clone, Serialize)]
pub struct TaskPoints {
    /// Pick point A, `[x, y]` metres.
    #[serde(rename = "A")]
    pub a: [f64; 2],
    /// Place point B, `[x, y]` metres.
    #[serde(rename = "B")]
    pub b: [f64; 2],
}

/// `calibrate --json`.
#[derive(Debug, Clone, Serialize)]
pub struct CalibrationReport {
    /// The scene's name.
    pub scene: String,
    /// `given`, `rendered` or `image`.
    pub source: String,
    /// Rows of H: image pixels -> table metres.
    pub homography: [[f64; 3]; 3],
    /// RMS of the markers mapped through H against their table positions.
    pub rms_reprojection_m: f64,
    /// A and B on the table.
    pub points: TaskPoints,
    /// A's and B's pixels.
    pub pixels: TaskPoints,
    /// Marker pixels in the scene's order.
    pub marker_pixels: Vec<[f64; 2]>,
    /// The larger distance of A or B from its true position, when known.
    pub calibration_error_m: Option<f64>,
}

impl CalibrationReport {
    /// The report of `calibration` of scene `scene`.
    #[must_use]
    pub fn new(scene: &str, c: &Calibration) -> Self {
        let source = match c.source {
            PixelSource::Given => "given",
            PixelSource::Rendered => "rendered",
            PixelSource::Image(_) => "image",
        };
        Self {
            scene: scene.to_string(),
            source: source.to_string(),
            homography: c.homography.rows(),
            rms_reprojection_m: c.rms_reprojection_m,
            points: TaskPoints {
                a: c.a.table.into(),
                b: c.b.table.into(),
            },
            pixels: TaskPoints {
                a: c.a.pixel.into(),
                b: c.b.pixel.into(),
            },
            marker_pixels: c.marker_pixels.iter().map(|&p| p.into()).collect(),
            calibration_error_m: c.error_m(),
        }
    }
}

impl fmt::Display for CalibrationReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "scene {}: {} marker pixels ({})",
            self.scene,
            self.marker_pixels.len(),
            self.source
        )?;
        writeln!(f, "homography (image px -> table m):")?;
        for row in &self.homography {
            writeln!(
                f,
                "  [{:>14.6e} {:>14.6e} {:>14.6e}]",
                row[0], row[1], row[2]
            )?;
        }
        writeln!(
            f,
            "marker reprojection RMS: {:.3} mm",
            self.rms_reprojection_m * 1e3
        )?;
        for (name, px, xy) in [
            ("A", self.pixels.a, self.points.a),
            ("B", self.pixels.b, self.points.b),
        ] {
            writeln!(
                f,
                "{name}: pixel ({:.2}, {:.2}) -> table ({:.4}, {:.4}) m",
                px[0], px[1], xy[0], xy[1]
            )?;
        }
        match self.calibration_error_m {
            Some(e) => writeln!(f, "error against the true A and B: {:.3} mm", e * 1e3),
            None => writeln!(
                f,
                "error against the true A and B: unknown (no truth in the scene)"
            ),
        }
    }
}

/// `ik --json`.
#[derive(Debug, Clone, Serialize)]
pub struct IkReport {
    /// The gripper point asked for, table frame.
    pub target: [f64; 3],
    /// `[alpha_deg, beta_deg, gamma_deg]` per solution.
    pub solutions: Vec<[f64; 3]>,
    /// `none`, `finite` or `infinite`.
    pub kind: IkKind,
}

impl IkReport {
    /// The report of `solutions` for `target`.
    #[must_use]
    pub fn new(target: [f64; 3], solutions: &IkSolutions) -> Self {
        Self {
            target,
            solutions: solutions.solutions.iter().map(|q| q.to_degrees()).collect(),
            kind: solutions.kind,
        }
    }

    /// Why there is no solution, in the user's terms.
    pub fn unreachable_reason(&self, arm: &Arm) -> String {
        let d = (Point3::from(self.target) - arm.shoulder()).norm();
        let (lo, hi) = ((arm.upper_arm - arm.forearm).abs(), arm.reach());
        let t = self.target;
        if d > hi || d < lo {
            format!(
                "({}, {}, {}) is outside the arm's workspace: {d:.3} m from the shoulder, reachable {lo:.3} .. {hi:.3} m",
                t[0], t[1], t[2]
            )
        } else {
            format!(
                "({}, {}, {}) is within reach but every configuration reaching it violates a joint limit",
                t[0], t[1], t[2]
            )
        }
    }
}

impl fmt::Display for IkReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = self.target;
        let kind = match self.kind {
            IkKind::None => "no solution",
            IkKind::Finite => "finitely many solutions",
            IkKind::Infinite => "infinitely many solutions (on the base axis: yaw is free)",
        };
        writeln!(f, "target ({}, {}, {}) m: {kind}", t[0], t[1], t[2])?;
        if !self.solutions.is_empty() {
            writeln!(
                f,
                "  {:>10} {:>10} {:>10}  (deg)",
                "yaw", "shoulder", "elbow"
            )?;
        }
        for q in &self.solutions {
            writeln!(f, "  {:>10.4} {:>10.4} {:>10.4}", q[0], q[1], q[2])?;
        }
        Ok(())
    }
}

/// Statistics of one (re)plan.
#[derive(Debug, Clone, Serialize)]
pub struct PlanReport {
    /// How it ended.
    pub outcome: Outcome,
    /// Lattice moves in the plan (0 unless found).
    pub moves: u64,
    /// Its cost (edge costs summed); null unless found.
    pub cost: Option<f64>,
    /// Node expansions it took.
    pub expansions: u64,
    /// Wall time it took, seconds.
    pub time_s: f64,
    /// For a plan that found no path, when the run was asked to check
    /// verdicts: whether an independent exhaustive search on the same
    /// knowledge agrees that none exists. Absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub confirmed: Option<bool>,
}

/// A phase of the mission, as reports and the event log spell it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Phase {
    /// Home to above A, on the lattice.
    #[serde(rename = "to A")]
    ToA,
    /// Straight down from above A.
    #[serde(rename = "down to A")]
    DownToA,
    /// Taking the body with the suction cup.
    #[serde(rename = "grasp")]
    Grasp,
    /// Straight up from A with the body.
    #[serde(rename = "lift at A")]
    LiftAtA,
    /// Above A to above B, on the lattice.
    #[serde(rename = "to B")]
    ToB,
    /// Straight down to B.
    #[serde(rename = "down to B")]
    DownToB,
    /// Straight up from B, the body left there.
    #[serde(rename = "lift at B")]
    LiftAtB,
    /// Above B back home, on the lattice.
    #[serde(rename = "home")]
    Home,
}

impl Phase {
    /// Its name in reports (`to A`, `down to A`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Phase::ToA => "to A",
            Phase::DownToA => "down to A",
            Phase::Grasp => "grasp",
            Phase::LiftAtA => "lift at A",
            Phase::ToB => "to B",
            Phase::DownToB => "down to B",
            Phase::LiftAtB => "lift at B",
            Phase::Home => "home",
        }
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How much an entry of the event log matters (the recording's text log
/// levels).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// What happened, as planned.
    Info,
    /// Something found in the way, a hold, a replan that did not find.
    Warn,
    /// The run ended without placing the body.
    Error,
}

impl Level {
    /// Its name as the event log writes it (`INFO`, `WARN`, `ERROR`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Level::Info => "INFO",
            Level::Warn => "WARN",
            Level::Error => "ERROR",
        }
    }
}

impl fmt::Display for Level {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One entry of a run's event log, given as it happens to the caller of
/// [`Mission::run_logged`](crate::twin::Mission::run_logged) (the
/// recording gets every entry either way).
#[derive(Debug, Clone, Copy)]
pub struct Event<'a> {
    /// Simulated time, seconds.
    pub time_s: f64,
    /// How much it matters.
    pub level: Level,
    /// What happened.
    pub text: &'a str,
}

impl fmt::Display for Event<'_> {
    /// The line the command line prints under `ARMTWIN_TRACE`:
    /// `[   1.234 s] WARN found ...`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{:8.3} s] {:5} {}", self.time_s, self.level, self.text)
    }
}

/// Statistics of one lattice motion (home -> A, A -> B, B -> home).
#[derive(Debug, Clone, Serialize)]
pub struct MotionReport {
    /// Which motion.
    pub phase: Phase,
    /// Lattice moves executed.
    pub steps: u64,
    /// Plans after the first.
    pub replans: u64,
    /// Expansions over all its plans.
    pub expansions: u64,
    /// Expansions of the replans only.
    pub replan_expansions: u64,
    /// Distinct states its plans expanded: the rest of `expansions` went
    /// to states an earlier plan of the motion (or the same one) had
    /// already expanded.
    pub expanded_states: u64,
    /// Sensing steps that found something.
    pub discoveries: u64,
    /// Planning wall time, seconds.
    pub plan_time_s: f64,
    /// Each plan in order: the first, then the replans.
    pub plans: Vec<PlanReport>,
}

impl MotionReport {
    /// An empty report for `phase`.
    #[must_use]
    pub fn new(phase: Phase) -> Self {
        Self {
            phase,
            steps: 0,
            replans: 0,
            expansions: 0,
            replan_expansions: 0,
            expanded_states: 0,
            discoveries: 0,
            plan_time_s: 0.0,
            plans: Vec::new(),
        }
    }
}

/// How a run ended.
///
/// Declared in alphabetical order, so that counts keyed by it print in the
/// order they always did.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum RunOutcome {
    /// A straight move off the lattice (onto it, off it, down or up) came
    /// within the margin of a known obstacle.
    Blocked,
    /// A search hit `planner.max_expansions`, or a motion made 500
    /// lattice moves without reaching its goal (a map that keeps changing
    /// under the arm).
    GaveUp,
    /// The suction cup found no body where the camera said it was.
    GraspFailed,
    /// The body was placed at B.
    Placed,
    /// A sweep's run that could not start (bad input for that layout).
    Rejected,
    /// No path exists through what the planner knows.
    Unreachable,
}

impl RunOutcome {
    /// Its name in reports.
    pub const fn name(self) -> &'static str {
        match self {
            RunOutcome::Blocked => "blocked",
            RunOutcome::GaveUp => "gave_up",
            RunOutcome::GraspFailed => "grasp_failed",
            RunOutcome::Placed => "placed",
            RunOutcome::Rejected => "rejected",
            RunOutcome::Unreachable => "unreachable",
        }
    }
}

impl fmt::Display for RunOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `run --json`: what a run did (SI units; the README's `run` section lists
/// the fields, the first ones first).
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// The scene's name.
    pub scene: String,
    /// The planner (a custom planner by its name).
    pub planner: PlannerId,
    /// The sensor model.
    pub sensor: SensorModel,
    /// Whether the body was placed at B.
    pub reached: bool,
    /// Lattice moves executed.
    pub steps: u64,
    /// Plans after the first of each motion.
    pub replans: u64,
    /// Planner expansions over the whole run.
    pub expansions: u64,
    /// The part of `expansions` spent after the first plan of each motion.
    pub replan_expansions: u64,
    /// Distinct states expanded in each motion, summed over the motions:
    /// `expansions` minus this is the work spent expanding a state again.
    pub expanded_states: u64,
    /// Planning wall time, seconds.
    pub plan_time_s: f64,
    /// Length of the path the physical gripper travelled.
    pub path_length_m: f64,
    /// Hidden obstacles the sensor perceived any part of.
    pub discovered_obstacles: u64,
    /// Physics contacts of the arm or the body with an obstacle, or of an
    /// arm link with the table.
    pub collisions: u64,
    /// The body's final position against B (bottom centre vs B on the
    /// table); null when it was not placed.
    pub placement_error_m: Option<f64>,
    /// The larger of A's and B's calibration errors, when the truth is
    /// known.
    pub calibration_error_m: Option<f64>,
    /// Simulated time.
    pub sim_time_s: f64,
    /// Wall time of the run.
    pub wall_time_s: f64,
    /// How it ended.
    pub outcome: RunOutcome,
    /// The phase that failed, if any.
    pub failed_phase: Option<Phase>,
    /// Why it failed, in words (what blocks the start or the goal, or that
    /// no path joins them); null when placed.
    pub reason: Option<String>,
    /// Each counted collision: what touched what, when.
    pub collision_log: Vec<String>,
    /// Contacts that began while the arm held still for an obstacle that
    /// moves (a box that ran into it); not in `collisions`.
    pub struck: u64,
    /// Times the arm held still for an obstacle that moves to clear its way.
    pub holds: u64,
    /// Simulated time spent holding, seconds.
    pub hold_time_s: f64,
    /// Times the arm backed away from an obstacle that came within the
    /// margin (absent when 0, as in every still world).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub retreats: u64,
    /// Largest distance between the planned and the physical gripper.
    pub max_tracking_error_m: f64,
    /// The least distance, over the run's physics steps, between the arm
    /// or the carried body and an obstacle that moves; absent when no
    /// obstacle moves, so that a static scene reports what it always did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_separation_m: Option<f64>,
    /// Simulated time with an obstacle that moves within the planner's
    /// margin of the arm or the carried body, seconds; absent with
    /// `min_separation_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub under_margin_s: Option<f64>,
    /// Clearances the collision oracle computed at lattice states.
    pub oracle_state_queries: u64,
    /// Clearances it computed mid-edge, to prove sweeps.
    pub oracle_split_queries: u64,
    /// Wall time spent telling the planner about discoveries (D* Lite's
    /// repairs start here), seconds; included in `plan_time_s`.
    pub update_time_s: f64,
    /// Wall time the oracle spent taking in discoveries, seconds.
    pub discover_time_s: f64,
    /// Solids (whole boxes, or voxels' surface patches) the planner knew at
    /// the end.
    pub known_solids: u64,
    /// Hidden obstacles in the scene.
    pub obstacles: u64,
    /// What an imperfect sensor did; absent for a perfect one, so that a
    /// scene without imperfections reports exactly what it always did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensing: Option<SensingReport>,
    /// The proximity sensor's occupancy map; absent for the other models.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map: Option<MapReport>,
    /// Per-motion statistics.
    pub motions: Vec<MotionReport>,
    /// The recording written, if any.
    pub recording: Option<String>,
}

/// `run --json`'s `map`: the evidence the proximity sensor's occupancy map
/// weighed over the run.
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
pub struct MapReport {
    /// Voxels at or above `map.occupied` at the end: what the planner knew.
    pub occupied: u64,
    /// Times a voxel became occupied.
    pub became_occupied: u64,
    /// Times an occupied voxel fell below the threshold and was freed.
    pub freed: u64,
    /// Hit updates: one per voxel a reading reported something in.
    pub hits: u64,
    /// Miss updates: one per voxel the map holds, per reading that saw the
    /// whole voxel and reported nothing in it (a voxel's misses before its
    /// first hit are counted when it is first hit, up to the lower clamp).
    pub misses: u64,
}

/// `run --json`'s `sensing`: an imperfect proximity sensor's work.
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
pub struct SensingReport {
    /// Readings taken (each lattice state reached, and each motion's start).
    pub readings: u64,
    /// Voxels real surface samples (where noise put them) made occupied.
    pub reported_cells: u64,
    /// Voxels phantom returns (on no obstacle) made occupied.
    pub phantom_cells: u64,
    /// Phantom returns that hit a voxel, whether or not the map then
    /// held it occupied.
    pub phantom_returns: u64,
    /// Samples within range, in a voxel nothing else hit in that reading,
    /// dropped.
    pub dropped_samples: u64,
    /// Displaced samples and phantoms discarded next to the arm.
    pub dead_zone_discards: u64,
    /// Displaced samples and phantoms discarded in a voxel not wholly
    /// within range (where no reading could see it empty).
    pub beyond_range_discards: u64,
    /// Lattice moves executed when the first reading with something new
    /// reached the planner; null if none did.
    pub first_news_step: Option<u64>,
    /// Readings still on their way to the planner when the run ended.
    pub undelivered_readings: u64,
}

impl RunReport {
    /// The expectations of `expect` this run violates, one message each.
    pub fn failed_expectations(&self, expect: &crate::scene::Expect) -> Vec<String> {
        let mut failed = Vec::new();
        let mut bound = |name: &str, got: f64, max: Option<f64>| {
            if let Some(max) = max
                && got > max
            {
                failed.push(format!("{name}: {got} > {max}"));
            }
        };
        bound(
            "steps",
            self.steps as f64,
            expect.max_steps.map(|v| v as f64),
        );
        bound(
            "replans",
            self.replans as f64,
            expect.max_replans.map(|v| v as f64),
        );
        bound(
            "expansions",
            self.expansions as f64,
            expect.max_expansions.map(|v| v as f64),
        );
        bound(
            "collisions",
            self.collisions as f64,
            Some(expect.max_collisions.unwrap_or(0) as f64),
        );
        if let Some(max) = expect.max_placement_error_m {
            match self.placement_error_m {
                Some(e) if e > max => failed.push(format!("placement_error_m: {e:.4} > {max}")),
                None if self.reached => failed.push("placement_error_m: unknown".into()),
                _ => {}
            }
        }
        if let Some(max) = expect.max_calibration_error_m {
            match self.calibration_error_m {
                Some(e) if e > max => failed.push(format!("calibration_error_m: {e:.6} > {max}")),
                None => {
                    failed.push("calibration_error_m: unknown (no true A, B in the scene)".into())
                }
                _ => {}
            }
        }
        if let Some(want) = expect.reached
            && want != self.reached
        {
            failed.push(format!("reached: {} (expected {want})", self.reached));
        }
        failed
    }
}

impl fmt::Display for RunReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "scene {} ({} planner, {} sensor): {}",
            self.scene,
            self.planner,
            self.sensor,
            if self.reached {
                "placed".to_string()
            } else {
                format!("NOT placed ({})", self.outcome)
            }
        )?;
        if let Some(reason) = &self.reason {
            writeln!(
                f,
                "  {}: {reason}",
                self.failed_phase.map_or("run", Phase::name)
            )?;
        }
        writeln!(
            f,
            "  steps {}  replans {}  expansions {} ({} in replans, {} distinct states)  plan time {:.3} s",
            self.steps,
            self.replans,
            self.expansions,
            self.replan_expansions,
            self.expanded_states,
            self.plan_time_s
        )?;
        writeln!(
            f,
            "  obstacles discovered {}/{}  collisions {}  max tracking error {:.2} mm",
            self.discovered_obstacles,
            self.obstacles,
            self.collisions,
            self.max_tracking_error_m * 1e3
        )?;
        if let (Some(d), Some(t)) = (self.min_separation_m, self.under_margin_s) {
            writeln!(
                f,
                "  closest a moving obstacle came: {:.1} mm, {:.2} s within the margin",
                d * 1e3,
                t
            )?;
        }
        if self.holds > 0 || self.struck > 0 {
            writeln!(
                f,
                "  held still {} time(s), {:.1} s in all, for a box that moves; struck while holding {}",
                self.holds, self.hold_time_s, self.struck
            )?;
        }
        if self.retreats > 0 {
            writeln!(
                f,
                "  backed away {} time(s) from an obstacle that came within the margin",
                self.retreats
            )?;
        }
        if let (Some(map), Some(_)) = (&self.map, &self.sensing) {
            writeln!(
                f,
                "  map: {} voxels occupied at the end, {} freed ({} hits, {} misses)",
                map.occupied, map.freed, map.hits, map.misses
            )?;
        }
        let mm = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.2} mm", v * 1e3));
        writeln!(
            f,
            "  placement error {}  calibration error {}  gripper path {:.3} m",
            mm(self.placement_error_m),
            mm(self.calibration_error_m),
            self.path_length_m
        )?;
        writeln!(
            f,
            "  simulated {:.2} s in {:.2} s wall ({:.0}x real time)",
            self.sim_time_s,
            self.wall_time_s,
            self.sim_time_s / self.wall_time_s.max(1e-9)
        )
    }
}

/// Whether a count is 0: such counts are left out of reports, so that a
/// still world's reads as it did before anything moved.
fn is_zero(n: &u64) -> bool {
    *n == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Run reports, sweep rows and the text tables spell every outcome the
    /// same way (serde's derived spelling and `name`), and the declared
    /// order is the alphabetical one that outcome counts print in.
    #[test]
    fn outcomes_have_one_spelling_in_alphabetical_order() {
        let all = [
            RunOutcome::Blocked,
            RunOutcome::GaveUp,
            RunOutcome::GraspFailed,
            RunOutcome::Placed,
            RunOutcome::Rejected,
            RunOutcome::Unreachable,
        ];
        for o in all {
            assert_eq!(
                serde_json::to_string(&o).unwrap(),
                format!("\"{}\"", o.name())
            );
            let back: RunOutcome = serde_json::from_str(&format!("\"{o}\"")).unwrap();
            assert_eq!(back, o);
        }
        for w in all.windows(2) {
            assert!(w[0] < w[1] && w[0].name() < w[1].name());
        }
    }
}
