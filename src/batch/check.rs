//! `armtwin check`: every scene against its `[expect]` table, in parallel,
//! with a summary table, JUnit XML and one exit code for CI.
//!
//! Verdicts and exit codes: a scene *passes* when its run meets every
//! expectation (and reaches B, unless `expect.reached = false`); it
//! *fails* (exit 1) otherwise; it is *bad input* (exit 2) when it cannot be
//! run at all (unreadable or invalid file, a point out of reach). Bad input
//! does not stop the batch: a user checking a folder wants the whole table,
//! so every scene runs, a bad one is a row and a JUnit `<error>` named after
//! its file, and the exit code is 2 if any scene was bad input, else 1 if
//! any failed, else 0. A scene that exists to show an error says so with
//! `expect.error = "FIELD"`: it passes when the run is rejected as bad input
//! naming that field (or a field inside it) and fails otherwise.

use super::comparison::{BaselineSummary, SceneComparison};
use super::junit::{CaseResult, TestCase, TestSuite};
use super::progress::Progress;
use super::{human_duration, thread_pool};
use crate::error::{Error, Setting};
use crate::planning::{FreeSpaceTables, PlannerChoice};
use crate::record::Recorder;
use crate::report::{Event, RunReport};
use crate::scene::{self, LoadedScene, SceneError};
use crate::twin::{self, RunOptions};
use crate::vision;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Where `check` looks when given no paths.
pub const DEFAULT_SCENES_DIR: &str = "scenes";

/// How a scene did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every expectation met.
    Pass,
    /// An expectation failed (exit code 1).
    Fail,
    /// The scene could not be run (exit code 2).
    BadInput,
}

impl Verdict {
    /// The word in the table.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "FAIL",
            Verdict::BadInput => "BAD INPUT",
        }
    }
}

/// One scene's result.
#[derive(Debug, Clone, Serialize)]
pub struct SceneOutcome {
    /// The scene file.
    pub file: PathBuf,
    /// The scene's name (the file stem when the file cannot be read).
    pub name: String,
    /// How it did.
    pub verdict: Verdict,
    /// Why it failed: one line per failed expectation, or the input error.
    pub reasons: Vec<String>,
    /// Something worth knowing about a pass (an expected rejection).
    pub note: Option<String>,
    /// The run, when there was one.
    pub report: Option<RunReport>,
    /// The recording written, when there was one.
    pub recording: Option<PathBuf>,
    /// Wall time spent on this scene.
    pub wall_time_s: f64,
    /// How it compares with the baseline (`check --baseline`); absent
    /// without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline: Option<SceneComparison>,
}

impl SceneOutcome {
    /// Why it failed: the failed expectations (or the input error), then
    /// the regressions against the baseline.
    pub fn all_reasons(&self) -> Vec<String> {
        let regressions = self.baseline.iter().flat_map(|b| &b.regressions);
        self.reasons
            .iter()
            .cloned()
            .chain(regressions.map(|c| format!("baseline: {c}")))
            .collect()
    }
}

/// The whole batch.
#[derive(Debug, Clone, Serialize)]
pub struct CheckSummary {
    /// Per scene, in the order the scenes were given.
    pub scenes: Vec<SceneOutcome>,
    /// Scenes that passed.
    pub passed: usize,
    /// Scenes that failed an expectation.
    pub failed: usize,
    /// Scenes that could not be run.
    pub bad_input: usize,
    /// Wall time of the batch.
    pub wall_time_s: f64,
    /// The comparison with the baseline (`check --baseline`); absent
    /// without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline: Option<BaselineSummary>,
}

impl CheckSummary {
    /// The summary of `scenes`, counted, which took `wall_time_s`.
    #[must_use]
    pub fn new(scenes: Vec<SceneOutcome>, wall_time_s: f64) -> Self {
        let mut summary = Self {
            passed: 0,
            failed: 0,
            bad_input: 0,
            scenes,
            wall_time_s,
            baseline: None,
        };
        summary.recount();
        summary
    }

    /// Counts the verdicts again (after a baseline failed some scenes).
    pub(crate) fn recount(&mut self) {
        let count = |v| self.scenes.iter().filter(|s| s.verdict == v).count();
        (self.passed, self.failed, self.bad_input) = (
            count(Verdict::Pass),
            count(Verdict::Fail),
            count(Verdict::BadInput),
        );
    }
}

/// Whether and where `check` records.
#[derive(Debug, Clone, PartialEq)]
pub enum Record {
    /// No recordings.
    Off,
    /// One per scene, in this folder (`None`: the default `runs/`).
    Into(Option<PathBuf>),
    /// Only the scenes that did not place the body, collided or failed,
    /// in this folder.
    Failures(PathBuf),
}

/// The scene files named by `paths`: files as given, folders expanded to
/// their `*.toml` files in name order. A folder without any is bad input;
/// a file that cannot be read is left for [`check`] to report as a row.
pub fn collect_scenes(paths: &[PathBuf]) -> Result<Vec<PathBuf>, Error> {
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

/// How [`check_with`] runs the scenes: [`CheckOptions::default`], changed
/// with the `with_` methods; new settings may be added without breaking
/// callers.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct CheckOptions {
    /// Scenes run in parallel (`None`: one per core).
    pub jobs: Option<usize>,
    /// Whether and where to record.
    pub record: Record,
    /// Give each run's event log to the check's [`Progress`], as it
    /// happens ([`Progress::event`]).
    pub trace: bool,
    /// Run every scene with this planner instead of its own
    /// `planner.algorithm` (a built-in one or the caller's
    /// [`CustomPlanner`](crate::planning::CustomPlanner)); `None`: each
    /// scene's. Failure recordings are then named after it.
    pub planner: Option<PlannerChoice>,
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self {
            jobs: None,
            record: Record::Off,
            trace: false,
            planner: None,
        }
    }
}

impl CheckOptions {
    with_setters! {
        /// Scenes run in parallel (`None`: one per core).
        with_jobs => jobs: Option<usize>;
        /// Whether and where to record.
        with_record => record: Record;
        /// Whether each run's event log goes to the check's [`Progress`].
        with_trace => trace: bool;
        /// Run every scene with this planner instead of its own (`None`: each scene's).
        with_planner => planner: Option<PlannerChoice>;
    }
}

/// Runs every scene of `files` against its expectations, `jobs` at a time,
/// telling `progress` of each scene as it finishes, and of each run's
/// events as they happen if `trace`. Each scene runs its
/// own planner: [`check_with`] runs them with another.
pub fn check(
    files: &[PathBuf],
    jobs: Option<usize>,
    record: &Record,
    trace: bool,
    progress: &dyn Progress,
) -> Result<CheckSummary, Error> {
    let options = CheckOptions {
        jobs,
        record: record.clone(),
        trace,
        planner: None,
    };
    check_with(files, &options, progress)
}

/// [`check`] as `options` say, with the planner they name if any.
pub fn check_with(
    files: &[PathBuf],
    options: &CheckOptions,
    progress: &dyn Progress,
) -> Result<CheckSummary, Error> {
    let CheckOptions {
        jobs,
        record,
        trace,
        planner,
    } = options;
    let (jobs, trace, planner) = (*jobs, *trace, planner.as_ref());
    let started = Instant::now();
    // Parsing is cheap and names the recordings, so it happens up front.
    let loaded: Vec<Result<LoadedScene, SceneError>> =
        files.iter().map(|f| scene::load(f)).collect();
    let recordings = recording_paths(&loaded, record, planner);
    let folder = match record {
        Record::Into(Some(dir)) => Some((Setting::RecordDir, dir)),
        Record::Failures(dir) => Some((Setting::RecordFailures, dir)),
        _ => None,
    };
    if let Some((setting, dir)) = folder {
        // A folder that cannot be made is one clear error, not a failure
        // of every scene.
        std::fs::create_dir_all(dir).map_err(|e| {
            Error::setting(
                setting,
                format!("{}: cannot create the folder: {e}", dir.display()),
            )
        })?;
    }

    let pool = thread_pool(jobs)?;
    // Scenes with the same arm, table and goals share their tables.
    let tables = FreeSpaceTables::new();
    let how = Shared {
        trace,
        progress,
        tables: &tables,
        planner,
    };
    progress.start("check", files.len() as u64);
    let work: Vec<_> = files.iter().zip(loaded).zip(recordings).collect();
    let scenes: Vec<SceneOutcome> = pool.install(|| {
        work.into_par_iter()
            .map(|((file, loaded), recording)| {
                let outcome = match (record, recording) {
                    (Record::Failures(_), Some(path)) => {
                        let first = check_one(file, &loaded, None, &how);
                        if failed(&first) {
                            record_again(file, &loaded, first, path, &how)
                        } else {
                            first
                        }
                    }
                    (_, recording) => check_one(file, &loaded, recording, &how),
                };
                let mut verdict = outcome.verdict.word().to_string();
                if let Some(first) = outcome.reasons.first() {
                    let _ = write!(verdict, " ({first})");
                }
                let _ = write!(verdict, " in {}", human_duration(outcome.wall_time_s));
                progress.finished(&outcome.name, &verdict);
                outcome
            })
            .collect()
    });
    progress.finish();
    Ok(CheckSummary::new(scenes, started.elapsed().as_secs_f64()))
}

/// Whether a scene's run is one `--record-failures` keeps: it did not
/// place the body, collided, or broke an expectation.
fn failed(outcome: &SceneOutcome) -> bool {
    outcome.verdict == Verdict::Fail
        || outcome
            .report
            .as_ref()
            .is_some_and(|r| !r.reached || r.collisions > 0)
}

/// What every run of the batch shares: the trace, the free-space tables
/// and the planner, if one replaces each scene's.
struct Shared<'a> {
    trace: bool,
    /// Where the runs' events go when traced.
    progress: &'a dyn Progress,
    tables: &'a FreeSpaceTables,
    /// The planner instead of each scene's, if any.
    planner: Option<&'a PlannerChoice>,
}

/// Runs the scene of `first` again, recording into `path`. Runs are
/// deterministic, so this is the same run; a difference is reported as
/// the bug it is.
fn record_again(
    file: &Path,
    loaded: &Result<LoadedScene, SceneError>,
    first: SceneOutcome,
    path: PathBuf,
    how: &Shared<'_>,
) -> SceneOutcome {
    let mut again = check_one(file, loaded, Some(path), how);
    let steps = |o: &SceneOutcome| o.report.as_ref().map(|r| (r.outcome, r.steps));
    if again.verdict != first.verdict || steps(&again) != steps(&first) {
        again.verdict = Verdict::Fail;
        again.reasons.push(format!(
            "the recorded run differs from the first ({:?} against {:?}): a determinism bug, please report it",
            steps(&again),
            steps(&first)
        ));
    }
    again.wall_time_s += first.wall_time_s;
    again
}

/// One recording path per scene (none for unreadable scenes or when not
/// recording). Scenes sharing a name (a copied file) get `-2`, `-3`, ...
/// after the first, so that no two runs write the same file.
fn recording_paths(
    loaded: &[Result<LoadedScene, SceneError>],
    record: &Record,
    planner: Option<&PlannerChoice>,
) -> Vec<Option<PathBuf>> {
    let (dir, planner_suffix) = match record {
        Record::Off => return vec![None; loaded.len()],
        Record::Into(dir) => (dir.clone(), false),
        Record::Failures(dir) => (Some(dir.clone()), true),
    };
    let mut seen: HashMap<&str, usize> = HashMap::new();
    loaded
        .iter()
        .map(|l| {
            let scene = &l.as_ref().ok()?.scene;
            let name = scene.name.as_str();
            let n = seen.entry(name).or_insert(0);
            *n += 1;
            let mut stem = if *n == 1 {
                name.to_string()
            } else {
                format!("{name}-{n}")
            };
            if planner_suffix {
                let name = planner.map_or(scene.planner.algorithm.name(), |p| p.name());
                stem = format!("{stem}-{name}");
            }
            Some(match &dir {
                Some(dir) => dir.join(format!("{stem}.rrd")),
                None => crate::record::default_path(&stem),
            })
        })
        .collect()
}

fn check_one(
    file: &Path,
    loaded: &Result<LoadedScene, SceneError>,
    recording: Option<PathBuf>,
    how: &Shared<'_>,
) -> SceneOutcome {
    let started = Instant::now();
    let stem = file.file_stem().map_or_else(
        || file.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    let mut outcome = SceneOutcome {
        file: file.to_path_buf(),
        name: stem,
        verdict: Verdict::Pass,
        reasons: Vec::new(),
        note: None,
        report: None,
        recording: None,
        wall_time_s: 0.0,
        baseline: None,
    };
    match loaded {
        Err(e) => {
            outcome.verdict = Verdict::BadInput;
            outcome.reasons.push(e.to_string());
        }
        Ok(loaded) => {
            outcome.name = loaded.scene.name.clone();
            judge(loaded, recording, how, &mut outcome);
        }
    }
    outcome.wall_time_s = started.elapsed().as_secs_f64();
    outcome
}

/// Runs a loaded scene and fills in the verdict.
fn judge(
    loaded: &LoadedScene,
    recording: Option<PathBuf>,
    how: &Shared<'_>,
    outcome: &mut SceneOutcome,
) {
    let expect = &loaded.scene.expect;
    let mut options = RunOptions::from_scene(loaded).with_free_space(how.tables.clone());
    if let Some(planner) = how.planner {
        options.planner = planner.clone();
    }
    // The mission borrows the calibration, so it runs inside this match.
    let attempt = match vision::calibrate(loaded) {
        Err(e) => Attempt::Refused(e.into()),
        Ok(calibration) => match twin::prepare(loaded, &calibration, &options) {
            Err(e) => Attempt::Refused(e),
            Ok(_) if expect.error.is_some() => Attempt::Accepted,
            Ok(mission) => {
                let recorder = match &recording {
                    Some(path) => Recorder::to_file(path).map_err(Error::Recording),
                    None => Ok(Recorder::disabled()),
                };
                match recorder {
                    Err(e) => Attempt::Refused(e),
                    Ok(recorder) => {
                        let log = |event: &Event<'_>| {
                            if how.trace {
                                how.progress.event(event);
                            }
                        };
                        let mut report = mission.run_logged(recorder, &log);
                        report.recording = recording.as_ref().map(|p| p.display().to_string());
                        Attempt::Ran(Box::new(report), recording)
                    }
                }
            }
        },
    };
    match attempt {
        Attempt::Ran(report, path) => {
            let mut reasons = report.failed_expectations(expect);
            if !report.reached && expect.reached.is_none() {
                // A run that does not place the body fails, as for `run`,
                // unless the scene says that is the point.
                reasons.push(format!("reached: false ({})", report.outcome));
            }
            outcome.verdict = if reasons.is_empty() {
                Verdict::Pass
            } else {
                Verdict::Fail
            };
            outcome.reasons = reasons;
            outcome.report = Some(*report);
            outcome.recording = path;
        }
        Attempt::Accepted => {
            let field = expect.error.as_deref().unwrap_or_default();
            outcome.verdict = Verdict::Fail;
            outcome.reasons.push(format!(
                "error: expected the run to be rejected at {field}, but it was accepted"
            ));
        }
        Attempt::Refused(Error::Input(e)) => match &expect.error {
            Some(want) if names_field(&e.error.field, want) => {
                outcome.verdict = Verdict::Pass;
                outcome.note = Some(format!("rejected as expected: {e}"));
            }
            Some(want) => {
                outcome.verdict = Verdict::Fail;
                outcome
                    .reasons
                    .push(format!("error: expected a rejection at {want}, got: {e}"));
            }
            None => {
                outcome.verdict = Verdict::BadInput;
                outcome.reasons.push(e.to_string());
            }
        },
        Attempt::Refused(e) => {
            outcome.verdict = if e.is_bad_input() {
                Verdict::BadInput
            } else {
                Verdict::Fail
            };
            outcome.reasons.push(e.to_string());
        }
    }
}

/// How far a scene got.
enum Attempt {
    /// It ran: the report and the recording written, if any.
    Ran(Box<RunReport>, Option<PathBuf>),
    /// It was accepted, but `expect.error` says it should have been
    /// rejected.
    Accepted,
    /// It could not run.
    Refused(Error),
}

/// Whether an error about `field` is one about `want`: the field itself or
/// one inside it (`task.b` covers `task.b.table`, `obstacles` covers
/// `obstacles[2].size`).
fn names_field(field: &str, want: &str) -> bool {
    let want = want.trim();
    field == want
        || field
            .strip_prefix(want)
            .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
}

/// The summary table, one row per scene, then a count.
pub fn table(summary: &CheckSummary) -> String {
    let header = [
        "scene",
        "verdict",
        "steps",
        "replans",
        "expansions",
        "collisions",
        "placement mm",
        "calibration mm",
        "reason",
    ];
    let mm = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.2}", v * 1e3));
    let rows: Vec<[String; 9]> = summary
        .scenes
        .iter()
        .map(|s| {
            let r = s.report.as_ref();
            let num = |f: fn(&RunReport) -> u64| r.map_or("-".to_string(), |r| f(r).to_string());
            let reasons = s.all_reasons();
            let reason = if reasons.is_empty() {
                s.note.clone().unwrap_or_default()
            } else {
                reasons.join("; ")
            };
            [
                s.name.clone(),
                s.verdict.word().to_string(),
                num(|r| r.steps),
                num(|r| r.replans),
                num(|r| r.expansions),
                num(|r| r.collisions),
                mm(r.and_then(|r| r.placement_error_m)),
                mm(r.and_then(|r| r.calibration_error_m)),
                reason,
            ]
        })
        .collect();
    // Names and words left, numbers right, the reason last and left.
    let mut out = super::text_table(&header, &rows, 2..8);
    let _ = writeln!(
        out,
        "{} scenes: {} passed, {} failed, {} bad input ({} wall)",
        summary.scenes.len(),
        summary.passed,
        summary.failed,
        summary.bad_input,
        human_duration(summary.wall_time_s)
    );
    out
}

/// The JUnit report: one test case per scene, named after the scene (or
/// its file, when it could not be read).
pub fn junit(summary: &CheckSummary) -> TestSuite {
    let cases = summary
        .scenes
        .iter()
        .map(|s| {
            let mut out = String::new();
            if let Some(r) = &s.report {
                let _ = writeln!(
                    out,
                    "{} planner, {} sensor: {}; steps {}, replans {}, expansions {}, collisions {}",
                    r.planner, r.sensor, r.outcome, r.steps, r.replans, r.expansions, r.collisions
                );
            }
            if let Some(note) = &s.note {
                let _ = writeln!(out, "{note}");
            }
            if let Some(rec) = &s.recording {
                let _ = writeln!(out, "recording: {} (replay: rerun {0})", rec.display());
            }
            if let Some(b) = &s.baseline {
                if b.new {
                    let _ = writeln!(out, "baseline: new: not in the baseline");
                }
                for c in &b.improvements {
                    let _ = writeln!(out, "baseline: improved: {c}");
                }
            }
            let reasons = s.all_reasons();
            let message = reasons.join("; ");
            let text = reasons.join("\n");
            let result = match s.verdict {
                Verdict::Pass => CaseResult::Passed,
                Verdict::Fail => CaseResult::Failure { message, text },
                Verdict::BadInput => CaseResult::Error { message, text },
            };
            TestCase {
                name: s.name.clone(),
                classname: "armtwin.check".to_string(),
                file: s.file.display().to_string(),
                time_s: s.wall_time_s,
                result,
                system_out: out,
            }
        })
        .collect::<Vec<_>>();
    // A scene the baseline has and the run does not is shown as skipped:
    // not a failure, but visible where CI lists the cases.
    let not_run = summary.baseline.iter().flat_map(|b| {
        b.not_run.iter().map(move |n| TestCase {
            name: n.name.clone(),
            classname: "armtwin.check".to_string(),
            file: n.file.clone(),
            time_s: 0.0,
            result: CaseResult::Skipped {
                message: format!(
                    "in the baseline {} but not in this run (not a failure)",
                    b.file.display()
                ),
            },
            system_out: String::new(),
        })
    });
    TestSuite {
        name: "armtwin check".to_string(),
        cases: cases.into_iter().chain(not_run).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_field_covers_the_fields_inside_it() {
        assert!(names_field("task.b", "task.b"));
        assert!(names_field("task.b.table", "task.b"));
        assert!(names_field("obstacles[2].size", "obstacles"));
        assert!(!names_field("task.bb", "task.b"));
        assert!(!names_field("task.a", "task.b"));
    }
}
