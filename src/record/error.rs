//! Why a recording could not be opened.

use std::path::PathBuf;

/// Why a recording file could not be opened. The message names the path,
/// so that it can be shown to the user as it is.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordError {
    /// The folder the file goes in could not be created.
    #[error("{}: cannot create the folder: {source}", dir.display())]
    CreateFolder {
        /// The folder.
        dir: PathBuf,
        /// What the file system said.
        source: std::io::Error,
    },
    /// The file could not be opened for writing.
    #[error("{}: cannot write the recording: {source}", path.display())]
    Save {
        /// The file.
        path: PathBuf,
        /// What Rerun said.
        source: rerun::RecordingStreamError,
    },
}
