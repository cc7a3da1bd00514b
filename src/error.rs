//! The two ways a command fails, and the exit codes they map to.

use crate::scene::SceneError;
use std::fmt;

/// Why a command could not do its job.
#[derive(Debug)]
pub enum Error {
    /// The input is unusable (unreadable or invalid file, bad flag, target
    /// outside the workspace): exit code 2.
    Input(SceneError),
    /// Flags that cannot be used together or as given: exit code 2.
    Usage(String),
    /// The input is fine but the job failed unexpectedly (e.g. the output
    /// file could not be written): exit code 1.
    Failed(String),
}

impl Error {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Input(_) | Error::Usage(_) => 2,
            Error::Failed(_) => 1,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Input(e) => write!(f, "{e}"),
            Error::Usage(m) => write!(f, "{m}"),
            Error::Failed(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for Error {}

impl From<SceneError> for Error {
    fn from(e: SceneError) -> Self {
        Error::Input(e)
    }
}
