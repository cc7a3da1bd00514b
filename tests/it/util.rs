//! What several test modules need: the binary, and the outside tools that
//! CI installs (skipped here when absent, a failure in CI).

use std::process::{Command, Output};

/// Runs the release binary with `args` (a panic would print its backtrace,
/// which the bad-input tests look for).
pub fn armtwin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the armtwin binary runs")
}

/// `found`, or `None` after a note (a skip) when an outside tool is absent;
/// in CI (`CI` set) its absence fails the test, since `.ci/run` installs it.
/// `msg` says what is missing and how to install it.
pub fn outside_tool<T>(found: Option<T>, msg: &str) -> Option<T> {
    if found.is_none() {
        assert!(std::env::var_os("CI").is_none(), "{msg}");
        eprintln!("note: skipping: {msg}");
    }
    found
}
