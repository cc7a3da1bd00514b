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
    /// A batch setting the caller gave is unusable: bad input. Shown as
    /// `setting: message`, so that the one line names what to fix, as a
    /// scene error names its field (the command line shows the flag).
    #[error("{setting}: {message}")]
    Setting {
        /// Which setting.
        setting: Setting,
        /// What is wrong with it.
        message: String,
    },
    /// The table has no room for the boxes a layout asks for: bad input
    /// (fewer, smaller or closer boxes would fit).
    #[error("{}: {}", .0.setting(), .0)]
    Crowded(Crowded),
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
    /// A bad value of `setting`.
    pub fn setting(setting: Setting, message: impl Into<String>) -> Self {
        Error::Setting {
            setting,
            message: message.into(),
        }
    }

    /// Whether the input is at fault (a file, a flag, a set of shards),
    /// as opposed to the job failing on good input (an output that
    /// cannot be written).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Error::Input(_)
                | Error::Setting { .. }
                | Error::Crowded(_)
                | Error::Merge(_)
                | Error::Output { .. }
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

/// A setting of a batch job ([`crate::batch::sweep::SweepOptions`],
/// [`crate::batch::check`], [`crate::batch::generate::Shape`]) that an
/// error can name. Shown as the option's own name (`layouts`); the command
/// line names its flag instead.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// How many layouts a sweep runs.
    Layouts,
    /// How many static boxes a layout has.
    Obstacles,
    /// How many boxes of a layout move.
    Moving,
    /// The gap kept between boxes.
    Clearance,
    /// The scene fields a sweep draws anew for every layout.
    Vary,
    /// The folder every run's recording goes in.
    RecordDir,
    /// The folder the failed runs' recordings go in.
    RecordFailures,
}

impl Setting {
    /// Its name in the library's options.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Setting::Layouts => "layouts",
            Setting::Obstacles => "obstacles",
            Setting::Moving => "moving",
            Setting::Clearance => "clearance",
            Setting::Vary => "vary",
            Setting::RecordDir => "record_dir",
            Setting::RecordFailures => "record_failures",
        }
    }
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How far a layout got before the table was full. Its [`Display`] names
/// settings by [`Setting::name`]; [`Crowded::describe`] lets a caller
/// spell them its own way (the command line: as flags).
///
/// [`Display`]: std::fmt::Display
#[derive(Debug, Clone, PartialEq)]
pub struct Crowded {
    /// Boxes placed before no place was left.
    pub placed: usize,
    /// Boxes asked for.
    pub wanted: usize,
    /// Their extents (`MIN..MAX`, metres), as given.
    pub size: String,
    /// The gap kept between boxes, metres.
    pub clearance: f64,
    /// The layout's seed.
    pub seed: u64,
    /// For moving boxes: the static ones placed beside them, and how many
    /// layouts were tried; `None` for the static boxes themselves.
    pub moving: Option<(usize, usize)>,
}

impl Crowded {
    /// Which setting asked for too much.
    #[must_use]
    pub fn setting(&self) -> Setting {
        if self.moving.is_some() {
            Setting::Moving
        } else {
            Setting::Obstacles
        }
    }

    /// The message, naming the clearance setting as `clearance` says.
    #[must_use]
    pub fn describe(&self, clearance: &str) -> String {
        let Crowded {
            placed,
            wanted,
            size,
            clearance: gap,
            seed,
            moving,
        } = self;
        match moving {
            None => format!(
                "could place only {placed} of {wanted} boxes of {size} m at clearance {gap} m on this table (seed {seed}); \
                 ask for fewer or smaller boxes or a smaller {clearance}"
            ),
            Some((beside, attempts)) => format!(
                "could place only {placed} of {wanted} moving boxes of {size} m at clearance {gap} m on this table beside {beside} \
                 static ones (seed {seed}, {attempts} layouts tried); ask for fewer or smaller boxes or a smaller {clearance}"
            ),
        }
    }
}

impl std::fmt::Display for Crowded {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe(Setting::Clearance.name()))
    }
}
