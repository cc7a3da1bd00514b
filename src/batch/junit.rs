//! JUnit XML: the report format that CI systems (GitLab, Jenkins, GitHub
//! test reporters) display as a list of test cases with their failures.
//!
//! Written by hand: the format is small, and the only subtle part is
//! escaping, which is done here for every piece of text and attribute.

use std::fmt::Write;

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
    /// The JUnit XML document.
    pub fn to_xml(&self) -> String {
        let failures = self
            .cases
            .iter()
            .filter(|c| matches!(c.result, CaseResult::Failure { .. }))
            .count();
        let errors = self
            .cases
            .iter()
            .filter(|c| matches!(c.result, CaseResult::Error { .. }))
            .count();
        let time: f64 = self.cases.iter().map(|c| c.time_s).sum();
        let counts = format!(
            "tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" skipped=\"0\" time=\"{time:.3}\"",
            self.cases.len()
        );
        let name = escape(&self.name);
        let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        // Writing to a String cannot fail.
        let _ = writeln!(xml, "<testsuites name=\"{name}\" {counts}>");
        let _ = writeln!(xml, "  <testsuite name=\"{name}\" {counts}>");
        for case in &self.cases {
            let _ = write!(
                xml,
                "    <testcase name=\"{}\" classname=\"{}\" file=\"{}\" time=\"{:.3}\"",
                escape(&case.name),
                escape(&case.classname),
                escape(&case.file),
                case.time_s
            );
            if case.result == CaseResult::Passed && case.system_out.is_empty() {
                xml.push_str("/>\n");
                continue;
            }
            xml.push_str(">\n");
            match &case.result {
                CaseResult::Passed => {}
                CaseResult::Failure { message, text } => {
                    let _ = writeln!(
                        xml,
                        "      <failure message=\"{}\" type=\"expectation\">{}</failure>",
                        escape(message),
                        escape(text)
                    );
                }
                CaseResult::Error { message, text } => {
                    let _ = writeln!(
                        xml,
                        "      <error message=\"{}\" type=\"bad_input\">{}</error>",
                        escape(message),
                        escape(text)
                    );
                }
            }
            if !case.system_out.is_empty() {
                let _ = writeln!(
                    xml,
                    "      <system-out>{}</system-out>",
                    escape(&case.system_out)
                );
            }
            xml.push_str("    </testcase>\n");
        }
        xml.push_str("  </testsuite>\n</testsuites>\n");
        xml
    }
}

/// Escapes text for both element content and double- or single-quoted
/// attributes. Characters XML 1.0 cannot carry at all (most control
/// characters) become `?`, because an error message quoting a binary file
/// must not make the whole report unreadable.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Kept literally in content, but an attribute would normalise
            // them to spaces: a character reference survives both.
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            c if allowed_in_xml(c) => out.push(c),
            _ => out.push('?'),
        }
    }
    out
}

/// XML 1.0's `Char` production.
fn allowed_in_xml(c: char) -> bool {
    matches!(c, '\u{20}'..='\u{D7FF}' | '\u{E000}'..='\u{FFFD}' | '\u{10000}'..='\u{10FFFF}')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup_quotes_and_control_characters() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>\u{1}\n"),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;?&#10;"
        );
    }

    #[test]
    fn counts_failures_and_errors() {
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
                        message: "x".into(),
                        text: "x".into(),
                    },
                ),
            ],
        };
        let xml = suite.to_xml();
        assert!(xml.contains("tests=\"3\" failures=\"1\" errors=\"1\""));
        assert!(xml.contains("<failure message=\"steps: 2 &gt; 1\""));
        assert_eq!(xml.matches("<testcase ").count(), 3);
    }
}
