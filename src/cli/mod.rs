//! The command layer: what the command line's flags mean, turned into the
//! library's own types, and what each command prints. No module outside
//! this one (and `main.rs`) knows of clap; a program that uses armtwin as
//! a library builds the option structs itself and makes its own
//! [`rerun::RecordingStream`] for [`armtwin::record::Recorder::new`].

pub mod calibrate;
pub mod check;
pub mod generate;
pub mod ik;
pub mod interrupt;
pub mod merge;
pub mod progress;
pub mod record;
pub mod run;
pub mod sweep;
pub mod urdf;
pub mod values;

use armtwin::error::Error;
use armtwin::scene::SceneError;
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

/// Why a command failed: the library could not do the job, or the
/// recording flags name no usable sink.
#[derive(Debug, thiserror::Error)]
pub enum CommandError {
    /// What the library said.
    #[error(transparent)]
    Library(#[from] Error),
    /// What the recording flags got wrong.
    #[error(transparent)]
    Sink(#[from] SinkError),
}

impl From<SceneError> for CommandError {
    fn from(e: SceneError) -> Self {
        CommandError::Library(e.into())
    }
}

impl CommandError {
    /// The process exit code (README, "Exit codes"): 2 when the input is
    /// at fault (a file, a flag, the recording flags), 1 when good input
    /// could not be finished (an output that cannot be written).
    pub fn exit_code(&self) -> u8 {
        match self {
            CommandError::Library(e) if !e.is_bad_input() => 1,
            CommandError::Library(_) | CommandError::Sink(_) => 2,
        }
    }
}
