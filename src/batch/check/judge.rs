//! `check`'s verdicts: how far a scene got, judged against its
//! `[expect]` table (an expected rejection included).

use super::{SceneOutcome, Verdict};
use crate::batch::BatchError;
use crate::report::RunReport;
use crate::scene::Expect;
use std::path::PathBuf;

/// How far a scene got.
pub(super) enum Attempt {
    /// It ran: the report and the recording written, if any.
    Ran(Box<RunReport>, Option<PathBuf>),
    /// It was accepted, but `expect.error` says it should have been
    /// rejected.
    Accepted,
    /// It could not run.
    Refused(BatchError),
}

/// Fills in `outcome`'s verdict and reasons from how far its scene got,
/// against the scene's expectations `expect`.
pub(super) fn judge(expect: &Expect, attempt: Attempt, outcome: &mut SceneOutcome) {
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
        Attempt::Refused(BatchError::Input(e)) => match &expect.error {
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
