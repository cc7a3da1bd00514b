//! Regression baselines for a check: [`Baseline::of`] keeps each scene's
//! numbers ([`Baseline::to_toml`] writes them), [`Baseline::compare`]
//! compares a later check with them.
//!
//! A scene's `[expect]` table states bounds a human chose; a baseline
//! states what the code did last time, so that any drift shows, not only
//! drift past a bound. The file is TOML, like the scenes, and states its
//! own tolerances: a reviewer sees in the diff both the numbers that moved
//! and how much movement is allowed. Fewer steps, replans, expansions or
//! collisions and smaller errors are improvements: reported, not failed,
//! so that a better planner does not break CI until its baseline is saved
//! again. A changed outcome is always a regression, whichever way it went:
//! a scene built to be unreachable that is suddenly placed is as much news
//! as the reverse.

use super::check::{CheckSummary, SceneOutcome, Verdict};
pub use super::comparison::{BaselineSummary, Change, NotRun, SceneComparison};
use crate::batch::BatchError;
use crate::report::RunOutcome;
use crate::scene::FieldError;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

/// What the file says at the top, for a reader who finds it in a repo.
const HEADER: &str = "\
# armtwin check baseline: each scene's numbers as `armtwin check --save-baseline` saw them.
# `armtwin check --baseline FILE` fails a scene whose outcome changed or whose numbers grew
# beyond [tolerance] (counts in units, errors in metres); smaller numbers are reported as
# improvements and pass. Save it again to accept a change.
";

/// A saved baseline: the file `--save-baseline` writes and `--baseline`
/// reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Baseline {
    /// The armtwin version that saved it (informative; required, so that
    /// another TOML file given by mistake is rejected at once).
    pub armtwin_version: String,
    /// How far each number may move before it is a regression.
    #[serde(default)]
    pub tolerance: Tolerance,
    /// One entry per scene, in the order they were checked.
    #[serde(default)]
    pub scenes: Vec<SceneNumbers>,
}

/// How far each number may grow before it is a regression (and shrink
/// before it is reported as an improvement).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Tolerance {
    /// Lattice moves.
    pub steps: u64,
    /// Replans.
    pub replans: u64,
    /// Planner expansions.
    pub expansions: u64,
    /// Contacts with obstacles.
    pub collisions: u64,
    /// The body's final distance from B, metres.
    pub placement_error_m: f64,
    /// The calibration's error at A or B, metres.
    pub calibration_error_m: f64,
}

impl Default for Tolerance {
    /// Counts exact: runs are deterministic, so any change in a count is a
    /// change in behaviour. Errors 0.5 mm: they come out of the physics
    /// and the camera model, whose last digits may differ between
    /// machines, and 0.5 mm is well inside what a placement needs.
    fn default() -> Self {
        Self {
            steps: 0,
            replans: 0,
            expansions: 0,
            collisions: 0,
            placement_error_m: 0.0005,
            calibration_error_m: 0.0005,
        }
    }
}

/// One scene's numbers. A number the run did not have (no run at all, a
/// body not placed, no ground truth for the calibration) is left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneNumbers {
    /// The scene's name; a second scene of the same name is `NAME-2`, a
    /// third `NAME-3`, in the order given (as their recordings are).
    pub name: String,
    /// The scene file it came from (informative: the name is the key).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub file: String,
    /// How the run ended (`rejected`: it could not run).
    pub outcome: RunOutcome,
    /// Lattice moves.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<u64>,
    /// Replans.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replans: Option<u64>,
    /// Planner expansions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expansions: Option<u64>,
    /// Contacts with obstacles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collisions: Option<u64>,
    /// The body's final distance from B, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub placement_error_m: Option<f64>,
    /// The calibration's error at A or B, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration_error_m: Option<f64>,
}

/// The key of each scene of `scenes`: its name, with `-2`, `-3`, ... for
/// later scenes of the same name.
fn keys(scenes: &[SceneOutcome]) -> Vec<String> {
    let mut seen: HashMap<&str, usize> = HashMap::new();
    scenes
        .iter()
        .map(|s| {
            let n = seen.entry(s.name.as_str()).or_insert(0);
            *n += 1;
            if *n == 1 {
                s.name.clone()
            } else {
                format!("{}-{n}", s.name)
            }
        })
        .collect()
}

impl Baseline {
    /// The numbers of `summary`, with the default tolerances.
    #[must_use]
    pub fn of(summary: &CheckSummary) -> Self {
        let scenes = summary
            .scenes
            .iter()
            .zip(keys(&summary.scenes))
            .map(|(s, name)| numbers(s, name))
            .collect();
        Self {
            armtwin_version: env!("CARGO_PKG_VERSION").to_string(),
            tolerance: Tolerance::default(),
            scenes,
        }
    }

    /// The file's text.
    pub fn to_toml(&self) -> String {
        // Serialising our own plain structs cannot fail.
        let body = toml::to_string(self).expect("a baseline serialises");
        format!("{HEADER}\n{body}")
    }

    /// Reads and checks the baseline at `path`; an error names the file
    /// and the field.
    pub fn read(path: &Path) -> Result<Self, BatchError> {
        let bad = |error: FieldError| BatchError::File {
            file: path.to_path_buf(),
            error,
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| bad(FieldError::new("", format!("cannot read: {e}"))))?;
        let baseline: Baseline = crate::scene::deserialize(&text).map_err(bad)?;
        baseline.validate().map_err(bad)?;
        Ok(baseline)
    }

    /// What serde cannot say: tolerances and errors that are not
    /// distances, and a scene given twice.
    fn validate(&self) -> Result<(), FieldError> {
        let distance = |field: String, x: f64| {
            if x.is_finite() && x >= 0.0 {
                Ok(())
            } else {
                Err(FieldError::new(
                    field,
                    format!("must be >= 0 metres, got {x}"),
                ))
            }
        };
        let t = &self.tolerance;
        distance("tolerance.placement_error_m".into(), t.placement_error_m)?;
        distance(
            "tolerance.calibration_error_m".into(),
            t.calibration_error_m,
        )?;
        let mut first: HashMap<&str, usize> = HashMap::new();
        for (i, s) in self.scenes.iter().enumerate() {
            if let Some(j) = first.insert(s.name.as_str(), i) {
                return Err(FieldError::new(
                    format!("scenes[{i}].name"),
                    format!("{:?} is also scenes[{j}]", s.name),
                ));
            }
            for (field, x) in [
                ("placement_error_m", s.placement_error_m),
                ("calibration_error_m", s.calibration_error_m),
            ] {
                if let Some(x) = x {
                    distance(format!("scenes[{i}].{field}"), x)?;
                }
            }
        }
        Ok(())
    }

    /// Compares `summary` with this baseline (read from `file`): fills in
    /// each scene's [`SceneOutcome::baseline`], fails the scenes that
    /// regressed (a scene that passed becomes a failure, exit code 1, as a
    /// failed expectation is) and records the totals in
    /// [`CheckSummary::baseline`].
    pub fn compare(&self, file: &Path, summary: &mut CheckSummary) {
        let saved: HashMap<&str, &SceneNumbers> =
            self.scenes.iter().map(|s| (s.name.as_str(), s)).collect();
        let keys = keys(&summary.scenes);
        let mut totals = BaselineSummary {
            file: file.to_path_buf(),
            regressed: 0,
            improved: 0,
            new: 0,
            not_run: Vec::new(),
        };
        for (scene, key) in summary.scenes.iter_mut().zip(&keys) {
            let comparison = match saved.get(key.as_str()) {
                None => SceneComparison {
                    new: true,
                    ..SceneComparison::default()
                },
                Some(old) => self.tolerance.compare(old, &numbers(scene, key.clone())),
            };
            totals.new += usize::from(comparison.new);
            totals.regressed += usize::from(!comparison.regressions.is_empty());
            totals.improved += usize::from(!comparison.improvements.is_empty());
            if !comparison.regressions.is_empty() && scene.verdict == Verdict::Pass {
                scene.verdict = Verdict::Fail;
            }
            scene.baseline = Some(comparison);
        }
        totals.not_run = self
            .scenes
            .iter()
            .filter(|s| !keys.contains(&s.name))
            .map(|s| NotRun {
                name: s.name.clone(),
                file: s.file.clone(),
            })
            .collect();
        summary.recount();
        summary.baseline = Some(totals);
    }
}

impl Tolerance {
    /// What moved from `old` to `now` beyond these tolerances.
    fn compare(&self, old: &SceneNumbers, now: &SceneNumbers) -> SceneComparison {
        let mut out = SceneComparison::default();
        let same_outcome = old.outcome == now.outcome;
        if !same_outcome {
            out.regressions.push(Change {
                field: "outcome",
                was: old.outcome.to_string(),
                now: now.outcome.to_string(),
                tolerance: None,
            });
        }
        let mut number = |field: &'static str, was: Option<f64>, is: Option<f64>, tol: f64| {
            let text = |v: Option<f64>| v.map_or("none".to_string(), |v| v.to_string());
            let change = Change {
                field,
                was: text(was),
                now: text(is),
                tolerance: Some(tol.to_string()),
            };
            match (was, is) {
                (Some(w), Some(n)) if n > w + tol => out.regressions.push(change),
                (Some(w), Some(n)) if n < w - tol => out.improvements.push(change),
                (Some(_), Some(_)) | (None, None) => {}
                // A number that appeared or vanished: news, unless the
                // outcome change (already a regression) explains it.
                _ if same_outcome => out.regressions.push(change),
                _ => {}
            }
        };
        let count = |v: Option<u64>| v.map(|v| v as f64);
        number(
            "steps",
            count(old.steps),
            count(now.steps),
            self.steps as f64,
        );
        number(
            "replans",
            count(old.replans),
            count(now.replans),
            self.replans as f64,
        );
        number(
            "expansions",
            count(old.expansions),
            count(now.expansions),
            self.expansions as f64,
        );
        number(
            "collisions",
            count(old.collisions),
            count(now.collisions),
            self.collisions as f64,
        );
        number(
            "placement_error_m",
            old.placement_error_m,
            now.placement_error_m,
            self.placement_error_m,
        );
        number(
            "calibration_error_m",
            old.calibration_error_m,
            now.calibration_error_m,
            self.calibration_error_m,
        );
        out
    }
}

/// The comparison as text for the end of check's table: a count, then
/// one line per regression, improvement, new scene and scene not run
/// (`None` without a baseline).
pub fn report(summary: &CheckSummary) -> Option<String> {
    use std::fmt::Write as _;
    let totals = summary.baseline.as_ref()?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "baseline {}: {} regressed, {} improved, {} new, {} not run",
        totals.file.display(),
        totals.regressed,
        totals.improved,
        totals.new,
        totals.not_run.len()
    );
    for s in &summary.scenes {
        let Some(b) = &s.baseline else { continue };
        if b.new {
            let _ = writeln!(out, "{}: new: not in the baseline", s.name);
        }
        for c in &b.regressions {
            let _ = writeln!(out, "{}: regressed: {c}", s.name);
        }
        for c in &b.improvements {
            let _ = writeln!(out, "{}: improved: {c}", s.name);
        }
    }
    for n in &totals.not_run {
        let _ = writeln!(
            out,
            "{}: not run: in the baseline, not in this run (not a failure)",
            n.name
        );
    }
    Some(out)
}

/// A scene's numbers under `name`; a scene that did not run is `rejected`
/// with no numbers.
fn numbers(scene: &SceneOutcome, name: String) -> SceneNumbers {
    let r = scene.report.as_ref();
    SceneNumbers {
        name,
        file: scene.file.display().to_string(),
        outcome: r.map_or(RunOutcome::Rejected, |r| r.outcome),
        steps: r.map(|r| r.steps),
        replans: r.map(|r| r.replans),
        expansions: r.map(|r| r.expansions),
        collisions: r.map(|r| r.collisions),
        placement_error_m: r.and_then(|r| r.placement_error_m),
        calibration_error_m: r.and_then(|r| r.calibration_error_m),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(outcome: RunOutcome, steps: u64, placement: Option<f64>) -> SceneNumbers {
        SceneNumbers {
            name: "s".into(),
            file: String::new(),
            outcome,
            steps: Some(steps),
            replans: Some(1),
            expansions: Some(100),
            collisions: Some(0),
            placement_error_m: placement,
            calibration_error_m: None,
        }
    }

    #[test]
    fn growth_beyond_tolerance_regresses_and_shrinkage_improves() {
        let t = Tolerance {
            steps: 2,
            ..Tolerance::default()
        };
        let old = scene(RunOutcome::Placed, 10, Some(0.001));
        let c = t.compare(&old, &scene(RunOutcome::Placed, 12, Some(0.0014)));
        assert_eq!(c, SceneComparison::default());
        let c = t.compare(&old, &scene(RunOutcome::Placed, 13, Some(0.0002)));
        assert_eq!(c.regressions.len(), 1);
        assert_eq!(
            c.regressions[0].to_string(),
            "steps: was 10, now 13 (tolerance 2)"
        );
        assert_eq!(c.improvements[0].field, "placement_error_m");
    }

    #[test]
    fn an_outcome_change_is_one_regression() {
        let t = Tolerance::default();
        let old = scene(RunOutcome::Placed, 10, Some(0.001));
        let c = t.compare(&old, &scene(RunOutcome::Unreachable, 10, None));
        assert_eq!(c.regressions.len(), 1, "{:?}", c.regressions);
        assert_eq!(
            c.regressions[0].to_string(),
            "outcome: was placed, now unreachable"
        );
    }

    #[test]
    fn the_file_reads_back_as_written() {
        let baseline = Baseline {
            armtwin_version: "0.1.0".into(),
            tolerance: Tolerance::default(),
            scenes: vec![
                scene(RunOutcome::Placed, 10, Some(0.000_123_456_789_012_3)),
                SceneNumbers {
                    name: "t".into(),
                    ..scene(RunOutcome::GaveUp, 3, None)
                },
            ],
        };
        let text = baseline.to_toml();
        let back: Baseline = crate::scene::deserialize(&text).unwrap();
        assert_eq!(back, baseline, "{text}");
        assert!(text.contains("placement_error_m = 0.0005"), "{text}");
    }
}
