//! `check`'s first step: the scene files a command line names, folders
//! expanded to their scenes.

use crate::batch::BatchError;
use crate::scene::{self, SceneError};
use std::path::PathBuf;

/// The scene files named by `paths`: files as given, folders expanded to
/// their `*.toml` files in name order. A folder without any is bad input;
/// a file that cannot be read is left for [`check`](super::check) to report as a row.
pub fn collect_scenes(paths: &[PathBuf]) -> Result<Vec<PathBuf>, BatchError> {
    let mut files = Vec::new();
    for path in paths {
        if !path.is_dir() {
            files.push(path.clone());
            continue;
        }
        let entries = std::fs::read_dir(path).map_err(|e| {
            SceneError::new(
                path,
                scene::FieldError::new("", format!("cannot read the folder: {e}")),
            )
        })?;
        let mut found: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml"))
            .collect();
        if found.is_empty() {
            return Err(SceneError::new(
                path,
                scene::FieldError::new("", "no *.toml scene files in this folder"),
            )
            .into());
        }
        found.sort();
        files.extend(found);
    }
    Ok(files)
}
