//! Why a library call could not do its job. Which of these the command
//! line reports with exit code 2 and which with 1 is the command layer's
//! business (`CommandError::exit_code` in the binary's `src/cli/`); the library only
//! says which are the input's fault ([`Error::is_bad_input`]).

use crate::scene::SceneError;
use std::path::PathBuf;

/// Why a command could not do its job.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An input file is unusable (unreadable or invalid, a point out of
    /// reach): bad input.
    #[error(transparent)]
    Input(#[from] SceneError),
    /// A flag's value, or the environment variable that stands in for a
    /// flag (`JOB_COMPLETION_INDEX`, ...), is unusable: bad input. Shown as
    /// `FLAG: message`, so that the one line names what to fix, as a scene
    /// error names its field.
    #[error("{flag}: {message}")]
    Flag {
        /// The flag (`--layouts`) or variable, as the user spells it.
        flag: String,
        /// What is wrong with it.
        message: String,
    },
    /// Shard results that are each readable but together are not one
    /// whole sweep (one missing, a run twice): bad input.
    #[error("merge: {0}")]
    Merge(String),
    /// An output file could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// An output file the user named cannot be written where they asked
    /// (`urdf --out`, ...): bad input, since the path is what to fix.
    #[error("{}: {what}: {source}", path.display())]
    Output {
        /// The file.
        path: PathBuf,
        /// What could not be done ("cannot write", "cannot create its folder").
        what: &'static str,
        /// What went wrong.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The sweep's plot could not be drawn.
    #[error("{}: cannot draw the plot: {message}", path.display())]
    Plot {
        /// The PNG file.
        path: PathBuf,
        /// What the plotting library said.
        message: String,
    },
    /// The worker threads of a batch could not be started.
    #[error("cannot start {jobs} worker threads: {source}")]
    Workers {
        /// How many were asked for.
        jobs: usize,
        /// What rayon said.
        source: rayon::ThreadPoolBuildError,
    },
    /// A recording could not be opened.
    #[error("recording: {0}")]
    Recording(#[source] RecordError),
    /// A batch was told to stop before it was done: what it finished is
    /// kept (in `rows`, when it had a rows file), its outputs are not
    /// written.
    #[error("interrupted: {done} of {total} runs done{}", rows.as_ref().map_or(String::new(), |p| format!(", kept in {}", p.display())))]
    Interrupted {
        /// Runs with a row (earlier processes' included).
        done: usize,
        /// Runs in all.
        total: usize,
        /// The rows file that holds them.
        rows: Option<PathBuf>,
    },
}

impl Error {
    /// A bad value of `flag` (or of the environment variable `flag`).
    pub fn flag(flag: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Flag {
            flag: flag.into(),
            message: message.into(),
        }
    }

    /// Whether the input is at fault (a file, a flag, a set of shards),
    /// as opposed to the job failing on good input (an output that
    /// cannot be written).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Error::Input(_) | Error::Flag { .. } | Error::Merge(_) | Error::Output { .. }
        )
    }
}

/// Why a recording file could not be opened. The message names the path,
/// so that it can be shown to the user as it is.
#[derive(Debug, thiserror::Error)]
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
