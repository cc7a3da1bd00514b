//! One run of a sweep: a layout's boxes and varied scene, run with one
//! planner into one row (outcome `rejected` when it cannot start).

use super::setup::Setup;
use crate::batch::progress::Progress;
use crate::batch::round_trip::quantize;
use crate::batch::stats::RunRow;
use crate::batch::vary::Values;
use crate::planning::PlannerChoice;
use crate::record::Recorder;
use crate::report::{Event, RunOutcome};
use crate::scene::LoadedScene;
use crate::twin::{self, RunOptions};
use crate::vision;
use std::path::Path;

impl Setup<'_> {
    /// The run of layout `i` (of seed `seed`) with `planner`: its boxes
    /// and varied scene (or the scene as it is), recorded into
    /// `recording` if given, its events to `progress` when traced.
    pub(super) fn run_layout(
        &self,
        planner: &PlannerChoice,
        (i, seed): (usize, u64),
        recording: Option<&Path>,
        progress: &dyn Progress,
    ) -> RunRow {
        let log = |event: &Event<'_>| {
            if self.args.trace {
                progress.event(event);
            }
        };
        let obstacles = match self.layout_of(seed) {
            Ok(layout) => layout.obstacles,
            Err(e) => {
                let options = self.options_for(planner, &[]);
                return RunRow {
                    error: Some(e.to_string()),
                    ..blank_row(&options, i, seed)
                };
            }
        };
        let options = self.options_for(planner, &obstacles);
        let Some(v) = self.varied_of(seed) else {
            return run_one(
                &self.loaded,
                &self.calibration,
                &options,
                (i, seed),
                recording,
                &log,
            );
        };
        let mut row = match &v.scene {
            Ok((scene, own)) => {
                let calibration = own.as_ref().unwrap_or(&self.calibration);
                run_one(scene, calibration, &options, (i, seed), recording, &log)
            }
            Err(e) => RunRow {
                error: Some(e.clone()),
                ..blank_row(&options, i, seed)
            },
        };
        row.vary = v.values;
        row
    }
}

/// The row of a run that has not (or could not) run: outcome `rejected`.
pub(super) fn blank_row(options: &RunOptions, layout: usize, layout_seed: u64) -> RunRow {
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
        retreats: 0,
        min_separation_m: None,
        under_margin_s: None,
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
            row.retreats = r.retreats;
            row.min_separation_m = r.min_separation_m.map(quantize);
            row.under_margin_s = r.under_margin_s.map(quantize);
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
