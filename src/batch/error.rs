//! Why a library call could not do its job. Which of these the command
//! line reports with exit code 2 and which with 1 is the command layer's
//! business (`CommandError::exit_code` in the binary's `src/cli/`); the library only
//! says which are the input's fault ([`BatchError::is_bad_input`]).

use crate::export::WriteError;
use crate::record::RecordError;
use crate::scene::{FieldError, SceneError};
use crate::twin::RunError;
use std::path::PathBuf;

/// Why a batch could not do its job. New kinds may be added: a match on
/// it needs a catch-all arm.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BatchError {
    /// An input file is unusable (unreadable or invalid, a point out of
    /// reach): bad input.
    #[error(transparent)]
    Input(#[from] SceneError),
    /// A file a batch reads that is not a scene (a rows file, a shard's
    /// result, a baseline) is unusable: bad input. Shown as a scene error
    /// is, `file: field: reason`.
    #[error("{}: {error}", file.display())]
    File {
        /// The file as the caller named it.
        file: PathBuf,
        /// The field at fault (empty for the whole file), and why.
        error: FieldError,
    },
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
    /// A file a batch would not use or overwrite (a rows file of another
    /// sweep, a shard that did not finish): bad input. Its reason names
    /// what to do in the library's terms; the command line spells its
    /// flags ([`Refusal::describe`]).
    #[error("{}", problem.line(file, field, &Remedies::OPTIONS))]
    Refused {
        /// The file.
        file: PathBuf,
        /// The field at fault, or empty for the whole file.
        field: String,
        /// Why it was refused.
        problem: Refusal,
    },
    /// A merge of shards with some missing: bad input.
    #[error("merge: {}", .0.describe(&Remedies::OPTIONS))]
    MergeRefused(Refusal),
    /// An output file could not be written, or cannot be where the
    /// caller asked.
    #[error(transparent)]
    Write(#[from] WriteError),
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

impl From<RunError> for BatchError {
    fn from(e: RunError) -> Self {
        match e {
            RunError::Input(e) => BatchError::Input(e),
        }
    }
}

impl BatchError {
    /// An unusable file that is not a scene: `field` of `file` (empty:
    /// the whole file) is wrong, as `message` says.
    pub fn file(file: &std::path::Path, field: &str, message: impl Into<String>) -> Self {
        BatchError::File {
            file: file.to_path_buf(),
            error: FieldError::new(field, message),
        }
    }

    /// A bad value of `setting`.
    pub fn setting(setting: Setting, message: impl Into<String>) -> Self {
        BatchError::Setting {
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
            BatchError::Input(_)
                | BatchError::File { .. }
                | BatchError::Setting { .. }
                | BatchError::Crowded(_)
                | BatchError::Merge(_)
                | BatchError::Refused { .. }
                | BatchError::MergeRefused(_)
        ) || matches!(self, BatchError::Write(w) if w.is_bad_input())
    }
}

/// Why a batch would not use a file it was given, or would not overwrite
/// one ([`BatchError::Refused`], [`BatchError::MergeRefused`]).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Refusal {
    /// The file is not a sweep's rows file: not overwritten.
    NotRows,
    /// The rows file holds `done` of the `total` runs of an unfinished
    /// sweep, and this sweep does not resume it.
    Unfinished {
        /// Runs with a row.
        done: usize,
        /// Runs in all.
        total: usize,
    },
    /// The rows file is of another sweep: the first field that differs
    /// (the field is the error's), as there and as here.
    OtherSweep {
        /// Its value in this sweep.
        ours: String,
        /// Its value in the file.
        theirs: String,
    },
    /// The file is not a sweep's result.
    NotAResult {
        /// What the parser said.
        reason: String,
    },
    /// A shard's rows file holds `have` of its `total` runs.
    ShardUnfinished {
        /// Runs with a row.
        have: usize,
        /// Runs of the shard.
        total: usize,
        /// Which shard (`shard 2/3`, `the whole sweep`).
        shard: String,
    },
    /// Shards missing from a merge (`2/3, 3/3`).
    MissingShards(String),
}

/// How a [`Refusal`] spells what the user can do: the library's option
/// names ([`Remedies::OPTIONS`]) or the command line's flags.
#[derive(Debug, Clone, Copy)]
pub struct Remedies {
    /// Carry on with the runs a rows file holds.
    pub resume: &'static str,
    /// The rows file itself.
    pub rows: &'static str,
    /// Merge the runs and shards given, whole or not.
    pub allow_partial: &'static str,
    /// What writes a sweep's result.
    pub result: &'static str,
}

impl Remedies {
    /// The library's own words: the options' fields.
    pub const OPTIONS: Remedies = Remedies {
        resume: "`resume`",
        rows: "`rows` file",
        allow_partial: "`allow_partial`",
        result: "a sweep's result as JSON",
    };
}

impl Refusal {
    /// The whole line for refusing `field` of `file` (empty: the whole
    /// file), worded as a scene error is: `file: field: reason`.
    #[must_use]
    pub fn line(&self, file: &std::path::Path, field: &str, how: &Remedies) -> String {
        SceneError::new(
            file,
            crate::scene::FieldError::new(field, self.describe(how)),
        )
        .to_string()
    }

    /// The reason, with what to do spelt as `how` says.
    #[must_use]
    pub fn describe(&self, how: &Remedies) -> String {
        match self {
            Refusal::NotRows => format!(
                "exists and is not an armtwin sweep rows file: not overwritten (choose another {} or remove it)",
                how.rows
            ),
            Refusal::Unfinished { done, total } => format!(
                "holds {done} of {total} runs of an unfinished sweep: add {} to carry on with them, or remove the file to start over",
                how.resume
            ),
            Refusal::OtherSweep { ours, theirs } => format!(
                "is {theirs} there but {ours} in this sweep: {} carries on the same sweep only (remove the file to start over)",
                how.resume
            ),
            Refusal::NotAResult { reason } => {
                format!("not a sweep result ({}): {reason}", how.result)
            }
            Refusal::ShardUnfinished { have, total, shard } => format!(
                "holds {have} of the {total} runs of {shard}: the shard did not finish (resume it with its command and {}, or merge the runs it holds with {})",
                how.resume, how.allow_partial
            ),
            Refusal::MissingShards(shards) => format!(
                "missing shard {shards}: a merge needs every shard (or {}, to merge those given)",
                how.allow_partial
            ),
        }
    }
}

/// A setting of a batch job ([`crate::batch::sweep::SweepOptions`],
/// [`crate::batch::check`], [`crate::batch::generate::LayoutFamily`]) that an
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refusal_names_no_flag_in_the_library() {
        let all = [
            Refusal::NotRows,
            Refusal::Unfinished { done: 3, total: 16 },
            Refusal::OtherSweep {
                ours: "1".into(),
                theirs: "2".into(),
            },
            Refusal::NotAResult {
                reason: "EOF".into(),
            },
            Refusal::ShardUnfinished {
                have: 1,
                total: 4,
                shard: "shard 1/2".into(),
            },
            Refusal::MissingShards("2/3".into()),
        ];
        for r in &all {
            let text = r.describe(&Remedies::OPTIONS);
            assert!(!text.contains("--"), "{text}");
        }
        let e = BatchError::Refused {
            file: "r.rows.jsonl".into(),
            field: String::new(),
            problem: all[1].clone(),
        };
        assert_eq!(
            e.to_string(),
            "r.rows.jsonl: holds 3 of 16 runs of an unfinished sweep: add `resume` to carry on with them, or remove the file to start over"
        );
        assert!(e.is_bad_input());
    }
}
