//! A sweep's rows file: every finished run appended as one line of JSON
//! the moment it finishes, so that a sweep killed at any point keeps every
//! run it finished, and `--resume` carries on from them.
//!
//! The file is JSON Lines. Its first line is a [`Header`]: what sweep
//! (and shard) the rows belong to, and which build ran them; every other
//! line is one [`RunRow`], in the order the runs finished. Each line is
//! written with one `write` call, so a kill leaves at most the last line
//! half written, and that line (no newline at its end, or not a row) is
//! dropped when the file is opened again: its run is done again.
//!
//! Beside it, a small status file (see [`status_path`]) says how far the
//! sweep has got, for a batch job that cannot see the terminal: runs done
//! of the total, runs per second and the time left, rewritten whole at
//! most once a second.

use super::progress::Pace;
use super::result::SweepSpec;
use super::shard::Shard;
use super::stats::RunRow;
use crate::batch::{BatchError, Refusal};
use crate::export::WriteError;
use crate::planning::PlannerId;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The rows file format's version, in every header.
pub const FORMAT: u32 = 1;

/// The first line of a rows file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// [`FORMAT`]; also what marks the file as a rows file.
    pub armtwin_rows: u32,
    /// The sweep the rows belong to.
    pub sweep: SweepSpec,
    /// The shard (`null`: the whole sweep).
    pub shard: Option<Shard>,
    /// Runs of this shard in all (layouts it owns times planners).
    pub runs: usize,
    /// The build that ran them (see [`build::identity`](crate::build::identity)): another build may give
    /// other numbers, so its rows are not mixed with this one's.
    pub build: String,
}

/// The rows file `path` is the default for: beside the first of the
/// sweep's output files (`r.json` -> `r.rows.jsonl`).
#[must_use]
pub fn default_path(output: &Path) -> PathBuf {
    let stem = output
        .file_stem()
        .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned());
    output.with_file_name(format!("{stem}.rows.jsonl"))
}

/// The status file beside rows file `rows` (`r.rows.jsonl` ->
/// `r.status.json`).
pub fn status_path(rows: &Path) -> PathBuf {
    let name = rows
        .file_name()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let stem = name
        .strip_suffix(".rows.jsonl")
        .or_else(|| name.strip_suffix(".jsonl"))
        .unwrap_or(&name);
    rows.with_file_name(format!("{stem}.status.json"))
}

/// How far a sweep has got, as the status file says it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Status {
    /// `running`, `interrupted` or `finished`.
    pub state: String,
    /// Runs with a row (earlier processes' included).
    pub done: usize,
    /// Runs of the shard in all.
    pub total: usize,
    /// Runs per second this process has finished.
    pub runs_per_second: f64,
    /// Seconds left at that rate (`null` before the first run).
    pub seconds_left: Option<f64>,
}

/// An open rows file, appended to by the sweep's workers.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
    progress: Mutex<Tally>,
}

/// What the status file is made from.
#[derive(Debug)]
struct Tally {
    /// Rows on disk before this process began.
    before: usize,
    /// Rows this process wrote.
    written_now: usize,
    total: usize,
    started: Instant,
    /// When the status file was last written.
    status_written: Option<Instant>,
}

impl Tally {
    fn status(&self, state: &str) -> Status {
        let pace = Pace::new(
            self.before as u64,
            self.written_now as u64,
            self.total as u64,
            self.started.elapsed().as_secs_f64(),
        );
        Status {
            state: state.into(),
            done: pace.done as usize,
            total: self.total,
            runs_per_second: (pace.per_second * 1000.0).round() / 1000.0,
            seconds_left: pace.seconds_left.map(f64::round),
        }
    }
}

/// What [`Journal::open`] found.
#[derive(Debug)]
pub struct Opened {
    /// The file, ready for the runs still to do.
    pub journal: Journal,
    /// The rows already on disk (empty unless resuming), each run once.
    pub done: Vec<RunRow>,
    /// Whether a half-written last line was dropped.
    pub dropped_partial: bool,
}

/// `path` opened for appending: every write lands at the file's end, in
/// one piece, even if another process (a misconfigured second job on the
/// same output) writes to it too.
fn append_to(path: &Path) -> std::io::Result<File> {
    std::fs::OpenOptions::new().append(true).open(path)
}

/// A rows file refused (exit code 2).
fn refused(path: &Path, field: &str, problem: Refusal) -> BatchError {
    BatchError::Refused {
        file: path.to_path_buf(),
        field: field.to_string(),
        problem,
    }
}

/// A rows file as read: its header and its whole rows.
#[derive(Debug)]
pub(crate) struct Kept {
    /// The first line.
    pub header: Header,
    /// Every whole row, each (layout, planner) once, in file order.
    pub rows: Vec<RunRow>,
    /// Whether a half-written last line was dropped.
    pub dropped_partial: bool,
    /// Bytes up to the end of the last whole line.
    kept: usize,
}

/// What [`read`] found at a path.
#[derive(Debug)]
pub(crate) enum Reading {
    /// No file there.
    Missing,
    /// A file whose first line is not a rows file's header.
    NotRows,
    /// A rows file.
    Rows(Box<Kept>),
}

/// Reads the rows file `path` without changing it: its header and every
/// whole row, a half-written last line dropped. A damaged line elsewhere
/// is an error naming it.
pub(crate) fn read(path: &Path) -> Result<Reading, BatchError> {
    let file = match File::open(path) {
        Ok(file) => file,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Reading::Missing),
        Err(e) => return Err(BatchError::file(path, "", format!("cannot read: {e}"))),
    };
    let unreadable = |e: std::io::Error| BatchError::file(path, "", format!("cannot read: {e}"));
    let mut reader = BufReader::new(file);
    let mut line = Vec::new();
    reader.read_until(b'\n', &mut line).map_err(unreadable)?;
    let Ok(header) = serde_json::from_slice::<Header>(line.trim_ascii_end()) else {
        return Ok(Reading::NotRows);
    };
    // Whole lines that are rows, read one at a time (a long sweep's
    // file is tens of megabytes); a half-written last one is dropped.
    let mut rows = Vec::new();
    let mut kept = line.len();
    let mut dropped_partial = false;
    let mut seen = BTreeSet::new();
    let mut number = 1;
    loop {
        line.clear();
        if reader.read_until(b'\n', &mut line).map_err(unreadable)? == 0 {
            break;
        }
        number += 1;
        let row = line
            .strip_suffix(b"\n")
            .and_then(|l| serde_json::from_slice::<RunRow>(l).ok());
        match row {
            Some(row) => {
                kept += line.len();
                if seen.insert((row.layout, row.planner.clone())) {
                    rows.push(row);
                }
            }
            // Only the last line lacks its newline.
            None if !line.ends_with(b"\n") => dropped_partial = true,
            None => {
                return Err(BatchError::file(
                    path,
                    &format!("line {number}"),
                    "is not a run's row: the file is damaged (remove it to start over)",
                ));
            }
        }
    }
    Ok(Reading::Rows(Box::new(Kept {
        header,
        rows,
        dropped_partial,
        kept,
    })))
}

impl Journal {
    /// Opens the rows file `path` for the sweep `header` describes.
    ///
    /// With `resume`, a file that holds rows of the same sweep, shard and
    /// build gives them back and is appended to; one of another sweep is
    /// refused, naming the first field that differs; no file starts the
    /// sweep afresh. Without `resume`, a file of a finished sweep is
    /// replaced, but one holding an unfinished sweep's rows is refused
    /// rather than thrown away. A file that is not a rows file is never
    /// overwritten. `owns` says which (layout, planner) runs are this
    /// sweep's: a row of any other is refused.
    pub fn open(
        path: &Path,
        header: &Header,
        resume: bool,
        owns: impl Fn(usize, &PlannerId) -> bool,
    ) -> Result<Opened, BatchError> {
        let Kept {
            header: theirs,
            rows,
            dropped_partial,
            kept,
        } = match read(path)? {
            Reading::Missing => return Self::create(path, header),
            Reading::NotRows => return Err(refused(path, "", Refusal::NotRows)),
            Reading::Rows(kept) => *kept,
        };
        if !resume {
            if rows.len() < theirs.runs {
                return Err(refused(
                    path,
                    "",
                    Refusal::Unfinished {
                        done: rows.len(),
                        total: theirs.runs,
                    },
                ));
            }
            return Self::create(path, header);
        }
        if let Some((field, ours, theirs)) = difference(header, &theirs) {
            return Err(refused(path, &field, Refusal::OtherSweep { ours, theirs }));
        }
        if let Some(row) = rows.iter().find(|r| !owns(r.layout, &r.planner)) {
            return Err(BatchError::file(
                path,
                "rows",
                format!(
                    "layout {} with {} is not a run of this sweep",
                    row.layout, row.planner
                ),
            ));
        }
        // Cut the half-written line, so that the next row starts a line.
        let cut = |e: std::io::Error| BatchError::file(path, "", format!("cannot write: {e}"));
        std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .and_then(|f| f.set_len(kept as u64))
            .map_err(cut)?;
        let file = append_to(path).map_err(cut)?;
        let before = rows.len();
        Ok(Opened {
            journal: Journal::with_file(path, file, before, header.runs),
            done: rows,
            dropped_partial,
        })
    }

    /// Writes a new file holding only `header`.
    fn create(path: &Path, header: &Header) -> Result<Opened, BatchError> {
        let fail = |e: std::io::Error| {
            BatchError::from(WriteError::Output {
                path: path.to_path_buf(),
                what: "cannot write",
                source: Box::new(e),
            })
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(fail)?;
        }
        // Serialising our own plain structs cannot fail.
        let line = serde_json::to_string(header).expect("header serialises") + "\n";
        std::fs::write(path, line).map_err(fail)?;
        let file = append_to(path).map_err(fail)?;
        Ok(Opened {
            journal: Journal::with_file(path, file, 0, header.runs),
            done: Vec::new(),
            dropped_partial: false,
        })
    }

    fn with_file(path: &Path, file: File, before: usize, total: usize) -> Self {
        Journal {
            path: path.to_path_buf(),
            file: Mutex::new(file),
            progress: Mutex::new(Tally {
                before,
                written_now: 0,
                total,
                started: Instant::now(),
                status_written: None,
            }),
        }
    }

    /// The rows file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends one finished run, whole, with one write, and brings the
    /// status file up to date (at most once a second).
    pub fn append(&self, row: &RunRow) -> Result<(), BatchError> {
        let line = serde_json::to_string(row).expect("row serialises") + "\n";
        {
            let mut file = self.file.lock().unwrap_or_else(|e| e.into_inner());
            file.write_all(line.as_bytes())
                .map_err(|e| WriteError::Write {
                    path: self.path.clone(),
                    source: Box::new(e),
                })?;
        }
        let mut tally = self.progress.lock().unwrap_or_else(|e| e.into_inner());
        tally.written_now += 1;
        let due = tally
            .status_written
            .is_none_or(|at| at.elapsed() >= Duration::from_secs(1));
        if due {
            tally.status_written = Some(Instant::now());
            let status = tally.status("running");
            drop(tally);
            self.write_status(&status);
        }
        Ok(())
    }

    /// Writes the status file as the sweep ends: `finished` or
    /// `interrupted`.
    pub fn close(&self, state: &str) -> Status {
        let status = self
            .progress
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .status(state);
        self.write_status(&status);
        status
    }

    /// Best effort: the status is a convenience, and a sweep is not
    /// stopped because it could not be written.
    fn write_status(&self, status: &Status) {
        let json = serde_json::to_string_pretty(status).expect("status serialises") + "\n";
        let _ = crate::export::write_atomically(&status_path(&self.path), json);
    }
}

/// The first field in which `ours` and `theirs` differ, with both values
/// (as JSON), or `None` when they are the same sweep: the sweep's own
/// fields first (what the user changed), then the shard, the build, and
/// the run count that follows from them.
fn difference(ours: &Header, theirs: &Header) -> Option<(String, String, String)> {
    fn json<T: Serialize>(v: &T) -> serde_json::Value {
        serde_json::to_value(v).unwrap_or_default()
    }
    let shard = |h: &Header| {
        h.shard
            .map_or("the whole sweep".to_string(), |s| format!("shard {s}"))
    };
    let sides = [
        ("sweep", json(&ours.sweep), json(&theirs.sweep)),
        ("shard", json(&shard(ours)), json(&shard(theirs))),
        ("build", json(&ours.build), json(&theirs.build)),
        ("runs", json(&ours.runs), json(&theirs.runs)),
        (
            "armtwin_rows",
            json(&ours.armtwin_rows),
            json(&theirs.armtwin_rows),
        ),
    ];
    sides
        .into_iter()
        .find_map(|(name, a, b)| super::result::json_difference(name, &a, &b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rows_and_status_files_go_beside_the_output() {
        assert_eq!(
            default_path(Path::new("out/r.json")),
            Path::new("out/r.rows.jsonl")
        );
        assert_eq!(
            status_path(Path::new("out/r.rows.jsonl")),
            Path::new("out/r.status.json")
        );
        assert_eq!(
            status_path(Path::new("mine.jsonl")),
            Path::new("mine.status.json")
        );
    }
}
