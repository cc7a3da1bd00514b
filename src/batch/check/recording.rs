//! `check --record` and `--record-failures`: the folder made up front and
//! one recording path per scene.

use super::Record;
use crate::batch::{BatchError, Setting};
use crate::planning::PlannerChoice;
use crate::scene::{LoadedScene, SceneError};
use std::collections::HashMap;
use std::path::PathBuf;

/// Makes the folder `record` names, if any, before any run.
pub(super) fn create_folder(record: &Record) -> Result<(), BatchError> {
    match record {
        Record::Into(Some(dir)) => crate::batch::create_folder(Setting::RecordDir, dir),
        Record::Failures(dir) => crate::batch::create_folder(Setting::RecordFailures, dir),
        _ => Ok(()),
    }
}

/// One recording path per scene (none for unreadable scenes or when not
/// recording). Scenes sharing a name (a copied file) get `-2`, `-3`, ...
/// after the first, so that no two runs write the same file.
pub(super) fn recording_paths(
    loaded: &[Result<LoadedScene, SceneError>],
    record: &Record,
    planner: Option<&PlannerChoice>,
) -> Vec<Option<PathBuf>> {
    let (dir, planner_suffix) = match record {
        Record::Off => return vec![None; loaded.len()],
        Record::Into(dir) => (dir.clone(), false),
        Record::Failures(dir) => (Some(dir.clone()), true),
    };
    let mut seen: HashMap<&str, usize> = HashMap::new();
    loaded
        .iter()
        .map(|l| {
            let scene = &l.as_ref().ok()?.scene;
            let name = scene.name.as_str();
            let n = seen.entry(name).or_insert(0);
            *n += 1;
            let mut stem = if *n == 1 {
                name.to_string()
            } else {
                format!("{name}-{n}")
            };
            if planner_suffix {
                let name = planner.map_or(scene.planner.algorithm.name(), |p| p.name());
                stem = format!("{stem}-{name}");
            }
            Some(match &dir {
                Some(dir) => dir.join(format!("{stem}.rrd")),
                None => crate::record::default_path(&stem),
            })
        })
        .collect()
}
