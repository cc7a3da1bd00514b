//! `--vary` in a sweep: the ranges checked at their ends before any run,
//! and each layout's scene with the values it draws.

use super::setup::Setup;
use crate::batch::vary::{self, Values, Vary};
use crate::batch::{BatchError, Setting};
use crate::scene::{self, LoadedScene};
use crate::twin;
use crate::vision;

/// One layout's varied scene: the values drawn and the scene they make
/// (or why it cannot run: a row with outcome `rejected`).
pub(super) struct Varied {
    pub(super) values: Values,
    pub(super) scene: Result<(LoadedScene, Option<vision::Calibration>), String>,
}

/// The sweep's `--vary` ranges, resolved against the scene. A drawn value
/// the scene accepts may still be one a run refuses (a sensor range too
/// short for the margin): checked at the range's ends too, so that it is
/// one error naming the flag, not N rejected runs.
pub(super) fn resolve(setup: &Setup<'_>) -> Result<Vec<Vary>, BatchError> {
    let varies = vary::resolve(&setup.args.vary, &setup.loaded.scene)?;
    for v in &varies {
        for end in [v.min, v.max] {
            let values = Values::from([(v.field.clone(), end)]);
            let bad = |e: &dyn std::fmt::Display| {
                BatchError::setting(Setting::Vary, format!("{v}: at {end}: {e}"))
            };
            let (scene, own) = varied_scene(&setup.loaded, &values).map_err(|e| bad(&e))?;
            let calibration = own.as_ref().unwrap_or(&setup.calibration);
            for planner in &setup.planners {
                twin::prepare(&scene, calibration, &setup.options_for(planner, &[]))
                    .map_err(|e| bad(&e))?;
            }
        }
    }
    Ok(varies)
}

impl Setup<'_> {
    /// The varied scene of the layout of seed `seed` (`None` when nothing
    /// is varied). Drawn from the layout's seed alone, so any shard draws
    /// the same; made when its run starts, so that a long sweep holds no
    /// more than its rows.
    pub(super) fn varied_of(&self, seed: u64) -> Option<Varied> {
        (!self.varies.is_empty()).then(|| {
            let values = vary::draw(&self.varies, seed);
            let scene = varied_scene(&self.loaded, &values).map_err(|e| e.to_string());
            Varied { values, scene }
        })
    }
}

/// `base` with `values` applied; a new calibration only when the camera
/// or the task changed, since that is all calibration reads.
fn varied_scene(
    base: &LoadedScene,
    values: &Values,
) -> Result<(LoadedScene, Option<vision::Calibration>), BatchError> {
    let scene = vary::apply(&base.scene, values)
        .map_err(|e| BatchError::Input(scene::SceneError::new(&base.path, e)))?;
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
