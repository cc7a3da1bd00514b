//! Where a recording goes: armtwin's own streams (their application id and
//! name) and the default file of a scene.

use super::RecordError;
use rerun::{RecordingStream, RecordingStreamBuilder};
use std::path::Path;

/// Rerun application id of armtwin's own recordings. The viewer applies a
/// recording's layout by application id, so every run shares one.
pub const APPLICATION_ID: &str = "armtwin";

/// Folder of the default recordings (`runs/<scene name>.rrd`), for `run`
/// and `check` alike.
pub const RUNS_DIR: &str = "runs";

/// The default recording file of scene `scene_name`: `runs/<name>.rrd`.
#[must_use]
pub fn default_path(scene_name: &str) -> std::path::PathBuf {
    let name = if scene_name.trim().is_empty() {
        "recording"
    } else {
        scene_name
    };
    std::path::Path::new(RUNS_DIR).join(format!("{name}.rrd"))
}

/// The builder of armtwin's own streams: its application id (so that the
/// layout applies) and the recording's name as the viewer lists it.
pub fn stream_builder(name: &str) -> RecordingStreamBuilder {
    RecordingStreamBuilder::new(APPLICATION_ID).recording_name(name)
}

/// A stream into the `.rrd` file at `path`, named `name`; the file's folder
/// is created if needed, so that `runs/` need not exist beforehand.
pub fn file_stream(path: &Path, name: &str) -> Result<RecordingStream, RecordError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| RecordError::CreateFolder {
            dir: dir.to_path_buf(),
            source,
        })?;
    }
    stream_builder(name)
        .save(path)
        .map_err(|source| RecordError::Save {
            path: path.to_path_buf(),
            source,
        })
}
