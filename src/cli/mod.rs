//! The command layer: what the command line's flags mean, turned into the
//! library's own types, and what each command prints. No module outside
//! this one (and `main.rs`) knows of clap; a program that uses armtwin as
//! a library builds the option structs itself and makes its own
//! [`rerun::RecordingStream`] for [`armtwin::record::Recorder::new`].

pub mod calibrate;
pub mod check;
#[cfg(test)]
mod documented;
pub mod generate;
pub mod ik;
pub mod interrupt;
pub mod merge;
pub mod progress;
pub mod record;
pub mod run;
pub mod shard;
pub mod sweep;
pub mod urdf;
pub mod values;

use armtwin::batch::{BatchError, Remedies, Setting};
use armtwin::export::WriteError;
use armtwin::scene::SceneError;
use armtwin::twin::RunError;
use record::SinkError;

/// Whether runs print their event log to stderr as it happens: the
/// `ARMTWIN_TRACE` variable (README, "run"), read by the command layer.
pub fn trace() -> bool {
    std::env::var_os("ARMTWIN_TRACE").is_some()
}

/// The free-space tables of a single run: kept on disk between runs
/// (README, "run"), in `ARMTWIN_CACHE` if set (`off`: nowhere), else in
/// the user's cache folder.
pub fn free_space_tables() -> armtwin::planning::FreeSpaceTables {
    use armtwin::planning::FreeSpaceTables;
    let dir = match std::env::var_os("ARMTWIN_CACHE") {
        Some(v) if v == "off" => None,
        Some(v) if !v.is_empty() => Some(std::path::PathBuf::from(v)),
        _ => FreeSpaceTables::default_cache_dir(),
    };
    dir.map_or_else(FreeSpaceTables::new, FreeSpaceTables::with_disk_cache)
}

/// Prints a report to stdout, as JSON or as text. A closed pipe
/// (`armtwin run ... | head`) is the reader's choice, not an error worth a
/// panic.
pub fn print<T: serde::Serialize + std::fmt::Display>(report: &T, json: bool) {
    use std::io::Write;
    let text = if json {
        // Serialising our own plain structs cannot fail.
        format!(
            "{}\n",
            serde_json::to_string_pretty(report).expect("report serialises")
        )
    } else {
        report.to_string()
    };
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

/// Why a command failed: the library could not do the job, a flag's
/// value is unusable, or the recording flags name no usable sink.
#[derive(Debug, thiserror::Error)]
pub enum CommandError {
    /// What the library said, with the settings it names spelt as flags.
    #[error("{}", describe(.0))]
    Library(#[from] BatchError),
    /// A flag's value, or the environment variable that stands in for a
    /// flag (`JOB_COMPLETION_INDEX`, ...), is unusable: bad input. Shown
    /// as `FLAG: message`, so that the one line names what to fix, as a
    /// scene error names its field.
    #[error("{flag}: {message}")]
    Flag {
        /// The flag (`--layouts`) or variable, as the user spells it.
        flag: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// What the recording flags got wrong.
    #[error(transparent)]
    Sink(#[from] SinkError),
}

/// The flag that gives `setting`.
pub fn flag_of(setting: Setting) -> &'static str {
    match setting {
        Setting::Layouts => "--layouts",
        Setting::Obstacles => "--obstacles",
        Setting::Moving => "--moving",
        Setting::Clearance => "--clearance",
        Setting::Vary => "--vary",
        Setting::RecordDir => "--record-dir",
        Setting::RecordFailures => "--record-failures",
    }
}

/// A library error as the command line shows it: a setting by its flag.
fn describe(e: &BatchError) -> String {
    match e {
        BatchError::Setting { setting, message } => format!("{}: {message}", flag_of(*setting)),
        BatchError::Crowded(c) => format!(
            "{}: {}",
            flag_of(c.setting()),
            c.describe(flag_of(Setting::Clearance))
        ),
        BatchError::Refused {
            file,
            field,
            problem,
        } => problem.line(file, field, &FLAGS),
        BatchError::MergeRefused(problem) => format!("merge: {}", problem.describe(&FLAGS)),
        e => e.to_string(),
    }
}

/// What a refused file's reason tells the user to do, as flags.
const FLAGS: Remedies = Remedies {
    resume: "--resume",
    rows: "--rows",
    allow_partial: "--allow-partial",
    result: "`armtwin sweep --json` or --out",
};

/// Checks, before a batch starts, that `path`, the value of `flag`, can
/// be written ([`armtwin::export::check_writable`]); a path that cannot
/// is a bad flag.
pub fn writable(flag: &'static str, path: &std::path::Path) -> Result<(), CommandError> {
    armtwin::export::check_writable(path).map_err(|e| CommandError::flag(flag, e))
}

impl From<SceneError> for CommandError {
    fn from(e: SceneError) -> Self {
        CommandError::Library(e.into())
    }
}

impl From<RunError> for CommandError {
    fn from(e: RunError) -> Self {
        CommandError::Library(e.into())
    }
}

impl From<WriteError> for CommandError {
    fn from(e: WriteError) -> Self {
        CommandError::Library(e.into())
    }
}

impl CommandError {
    /// A bad value of `flag` (or of the environment variable `flag`).
    pub fn flag(flag: &'static str, message: impl std::fmt::Display) -> Self {
        CommandError::Flag {
            flag,
            message: message.to_string(),
        }
    }

    /// The process exit code (README, "Exit codes"): 2 when the input is
    /// at fault (a file, a flag, the recording flags), 1 when good input
    /// could not be finished (an output that cannot be written).
    pub fn exit_code(&self) -> u8 {
        match self {
            CommandError::Library(e) if !e.is_bad_input() => 1,
            CommandError::Library(_) | CommandError::Flag { .. } | CommandError::Sink(_) => 2,
        }
    }
}
