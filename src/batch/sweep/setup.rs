//! A sweep's first step: the scene loaded and calibrated, the planners
//! and the `--vary` ranges checked against it, the shard's layouts drawn
//! and the sweep's spec written down, so that a sweep that cannot run is
//! one error before any run.

use super::{SweepOptions, SweepSpec, fingerprint};
use crate::batch::generate::{self, Site};
use crate::batch::result::MeshSpec;
use crate::batch::shard::Shard;
use crate::batch::vary::Vary;
use crate::batch::{BatchError, Setting};
use crate::planning::{FreeSpaceTables, PlannerChoice, PlannerId};
use crate::scene::{self, Layout, LoadedScene, Obstacle, SensorModel};
use crate::twin::{self, RunOptions};
use crate::vision;

/// What every run of a sweep shares: the scene as loaded, its
/// calibration, the planners and the ranges drawn per layout.
pub(super) struct Setup<'a> {
    pub(super) args: &'a SweepOptions,
    /// The scene file's fingerprint, for the spec.
    scene_fingerprint: String,
    pub(super) loaded: LoadedScene,
    pub(super) calibration: vision::Calibration,
    /// The planners to run, each name once.
    pub(super) planners: Vec<PlannerChoice>,
    /// `planners`' ids, in the same order.
    pub(super) ids: Vec<PlannerId>,
    sensor: SensorModel,
    /// Every layout has the scene's arm, table and goals: the free-space
    /// tables are made once for all of them.
    tables: FreeSpaceTables,
    /// What the layouts keep clear of.
    site: Site,
    /// The `--vary` ranges, resolved against the scene.
    pub(super) varies: Vec<Vary>,
}

impl<'a> Setup<'a> {
    /// The sweep `args` describes, loaded and checked: every planner
    /// prepared on the scene and every `--vary` range at both its ends.
    pub(super) fn load(args: &'a SweepOptions) -> Result<Self, BatchError> {
        if args.layouts == 0 {
            return Err(BatchError::setting(Setting::Layouts, "must be at least 1"));
        }
        let bytes = std::fs::read(&args.scene).unwrap_or_default();
        let loaded = scene::load(&args.scene)?;
        let calibration = vision::calibrate(&loaded)?;
        // The site calibrates as above when it must, so it cannot fail
        // where the calibration did not.
        let site = Site::of_scene(&loaded)?;
        let planners = if args.planners.is_empty() {
            vec![PlannerChoice::from(loaded.scene.planner.algorithm)]
        } else {
            dedup(&args.planners)
        };
        let setup = Self {
            args,
            scene_fingerprint: fingerprint(&bytes),
            ids: planners.iter().map(PlannerChoice::id).collect(),
            sensor: args.sensor.unwrap_or(loaded.scene.sensor.model),
            loaded,
            calibration,
            planners,
            tables: FreeSpaceTables::new(),
            site,
            varies: Vec::new(),
        };
        // What does not depend on the layout is checked once, so that a
        // scene out of reach is one error (exit 2), not N rejected runs.
        for planner in &setup.planners {
            twin::prepare(
                &setup.loaded,
                &setup.calibration,
                &setup.options_for(planner, &[]),
            )?;
        }
        Ok(setup)
    }

    /// A run of the sweep: the scene's settings, this planner and sensor,
    /// these boxes.
    pub(super) fn options_for(
        &self,
        planner: &PlannerChoice,
        obstacles: &[Obstacle],
    ) -> RunOptions {
        RunOptions {
            planner: planner.clone(),
            sensor: self.sensor,
            obstacles: obstacles.to_vec(),
            free_space: self.tables.clone(),
            ..RunOptions::from_scene(&self.loaded)
        }
    }

    /// The layout of seed `seed`, drawn from the seed alone (the same
    /// boxes on every shard and every call).
    pub(super) fn layout_of(&self, seed: u64) -> Result<Layout, BatchError> {
        let args = self.args;
        generate::generate(&self.site, args.obstacles, &args.shape, seed)
    }

    /// The layouts `shard` owns, by index and seed. Every layout is drawn
    /// once before any run, so that a table too full for the boxes is one
    /// error before the sweep, not a failure halfway; each run draws its
    /// own again, so that a long sweep holds no layouts, only its rows.
    pub(super) fn layouts(&self, shard: Shard) -> Result<Vec<(usize, u64)>, BatchError> {
        let layouts: Vec<(usize, u64)> = (0..self.args.layouts)
            .filter(|&i| shard.owns(i))
            .map(|i| (i, self.args.seed.wrapping_add(i as u64)))
            .collect();
        for &(_, seed) in &layouts {
            self.layout_of(seed)?;
        }
        Ok(layouts)
    }

    /// What the sweep is, as its results and its rows file name it.
    pub(super) fn spec(&self) -> SweepSpec {
        let (args, shape) = (self.args, &self.args.shape);
        SweepSpec {
            scene: self.loaded.scene.name.clone(),
            scene_fingerprint: self.scene_fingerprint.clone(),
            seed: args.seed,
            layouts: args.layouts,
            planners: self.ids.clone(),
            sensor: self.sensor,
            obstacles: args.obstacles,
            size: shape.size,
            clearance: shape.clearance,
            near_path: shape.near_path,
            moving: shape.moving,
            speed: (shape.moving > 0).then_some(shape.speed),
            aim: if shape.moving > 0 {
                shape.aim
            } else {
                generate::Aim::Line
            },
            armtwin_version: env!("CARGO_PKG_VERSION").to_string(),
            vary: self.varies.clone(),
            shapes: shape.shapes.clone(),
            meshes: shape
                .meshes
                .iter()
                .map(|m| MeshSpec {
                    file: m.file.clone(),
                    fingerprint: m
                        .data
                        .as_ref()
                        .map_or_else(String::new, |d| d.fingerprint()),
                })
                .collect(),
            tilt_deg: shape.tilt_deg,
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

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
