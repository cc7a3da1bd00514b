//! JUnit XML: the report format that CI systems (GitLab, Jenkins, GitHub
//! test reporters) display as a list of test cases with their failures.
//!
//! The document is [`quick_junit`]'s, which escapes every text and
//! attribute and drops the characters XML cannot carry (an error message
//! quoting a binary file must not make the whole report unreadable); this
//! module is only armtwin's own shape of a report, its conversion, and
//! `check`'s results in that shape.

use super::check::{CheckSummary, Verdict};
use quick_junit::{NonSuccessKind, Report, TestCaseStatus};
use std::fmt::Write as _;
use std::time::Duration;

/// How one test case ended.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseResult {
    /// Passed.
    Passed,
    /// An expectation failed: JUnit's `<failure>`.
    Failure {
        /// One line for the CI's list view.
        message: String,
        /// The full text (one reason per line).
        text: String,
    },
    /// The case could not run (bad input): JUnit's `<error>`, which CI
    /// systems show apart from failures.
    Error {
        /// One line for the CI's list view.
        message: String,
        /// The full text.
        text: String,
    },
    /// The case was not run: JUnit's `<skipped>`.
    Skipped {
        /// Why.
        message: String,
    },
}

/// One test case.
#[derive(Debug, Clone, PartialEq)]
pub struct TestCase {
    /// The case's name (a scene's name).
    pub name: String,
    /// Groups cases in CI views.
    pub classname: String,
    /// The file the case came from.
    pub file: String,
    /// Wall time, seconds.
    pub time_s: f64,
    /// How it ended.
    pub result: CaseResult,
    /// Extra output shown with the case (e.g. where its recording is).
    pub system_out: String,
}

/// A suite of test cases, written as one `<testsuites>` document.
#[derive(Debug, Clone, PartialEq)]
pub struct TestSuite {
    /// The suite's name.
    pub name: String,
    /// The cases, in the order they are shown.
    pub cases: Vec<TestCase>,
}

impl TestSuite {
    /// The JUnit XML document: one `<testsuites>` holding this one suite.
    pub fn to_xml(&self) -> String {
        let seconds = |s: f64| Duration::try_from_secs_f64(s).unwrap_or_default();
        let mut suite = quick_junit::TestSuite::new(self.name.as_str());
        let mut total = 0.0;
        for case in &self.cases {
            let status = match &case.result {
                CaseResult::Passed => TestCaseStatus::success(),
                CaseResult::Failure { message, text } => {
                    non_success(NonSuccessKind::Failure, "expectation", message, text)
                }
                CaseResult::Error { message, text } => {
                    non_success(NonSuccessKind::Error, "bad_input", message, text)
                }
                CaseResult::Skipped { message } => {
                    let mut status = TestCaseStatus::skipped();
                    status.set_message(message.as_str());
                    status
                }
            };
            let mut out = quick_junit::TestCase::new(case.name.as_str(), status);
            out.set_classname(case.classname.as_str())
                .set_time(seconds(case.time_s));
            out.extra.insert("file".into(), case.file.as_str().into());
            if !case.system_out.is_empty() {
                out.set_system_out(case.system_out.as_str());
            }
            suite.add_test_case(out);
            total += case.time_s;
        }
        suite.set_time(seconds(total));
        let mut report = Report::new(self.name.as_str());
        report.set_time(seconds(total)).add_test_suite(suite);
        // Writing XML into memory fails only on a bug in the writer.
        report.to_string().expect("the JUnit report serialises")
    }
}

/// A `<failure>` or `<error>` with CI's one-line `message` and the full
/// `text`.
fn non_success(kind: NonSuccessKind, ty: &str, message: &str, text: &str) -> TestCaseStatus {
    let mut status = TestCaseStatus::non_success(kind);
    status
        .set_message(message)
        .set_type(ty)
        .set_description(text);
    status
}

/// The JUnit report: one test case per scene, named after the scene (or
/// its file, when it could not be read).
pub fn check_suite(summary: &CheckSummary) -> TestSuite {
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
    fn counts_failures_and_errors_and_escapes() {
        let case = |name: &str, result| TestCase {
            name: name.into(),
            classname: "check".into(),
            file: format!("{name}.toml"),
            time_s: 1.0,
            result,
            system_out: String::new(),
        };
        let suite = TestSuite {
            name: "s".into(),
            cases: vec![
                case("ok", CaseResult::Passed),
                case(
                    "bad",
                    CaseResult::Failure {
                        message: "steps: 2 > 1".into(),
                        text: "steps: 2 > 1".into(),
                    },
                ),
                case(
                    "err",
                    CaseResult::Error {
                        message: "a<b & \"c\" \u{1}".into(),
                        text: "x".into(),
                    },
                ),
            ],
        };
        let xml = suite.to_xml();
        assert!(xml.contains("tests=\"3\""), "{xml}");
        assert!(xml.contains("failures=\"1\""), "{xml}");
        assert!(xml.contains("errors=\"1\""), "{xml}");
        assert!(xml.contains("message=\"steps: 2 &gt; 1\""), "{xml}");
        assert!(
            xml.contains("message=\"a&lt;b &amp; &quot;c&quot; \""),
            "{xml}"
        );
        assert_eq!(xml.matches("<testcase ").count(), 3);
    }
}
