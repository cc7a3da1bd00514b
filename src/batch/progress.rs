//! Progress of a batch: a bar on a terminal, plain lines elsewhere.
//!
//! CI logs are not terminals: a redrawn bar there is either invisible or a
//! wall of control characters, while one line per finished run is exactly
//! what a log reader wants. So the choice is made once, from whether stderr
//! is a terminal.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicU64, Ordering};

/// Reports finished items of a batch of known size; shared by the worker
/// threads.
pub struct Progress {
    label: &'static str,
    total: u64,
    done: AtomicU64,
    bar: Option<ProgressBar>,
}

impl Progress {
    /// A progress display for `total` items, labelled `label` (the command).
    /// A bar when stderr is a terminal, else one line per item.
    pub fn new(label: &'static str, total: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            // The template is a literal: it parses, or the tests fail.
            let style = ProgressStyle::with_template(
                "{prefix} [{bar:30.cyan/blue}] {pos}/{len} {elapsed_precise} eta {eta} {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
            bar.set_style(style);
            bar.set_prefix(label);
            bar
        });
        Self {
            label,
            total,
            done: AtomicU64::new(0),
            bar,
        }
    }

    /// Records one finished item: `what` names it, `verdict` says how it
    /// went (one short line either way).
    pub fn finished(&self, what: &str, verdict: &str) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &self.bar {
            Some(bar) => {
                bar.set_message(format!("{what}: {verdict}"));
                bar.inc(1);
            }
            None => {
                // One write per line so that parallel workers do not
                // interleave within a line.
                let line = format!(
                    "{}: [{done}/{}] {what}: {verdict}\n",
                    self.label, self.total
                );
                let _ = std::io::stderr().lock().write_all(line.as_bytes());
            }
        }
    }

    /// Prints a line without tearing the bar (e.g. a failure worth reading
    /// while the batch goes on).
    pub fn println(&self, line: &str) {
        match &self.bar {
            Some(bar) => bar.println(line),
            None => eprintln!("{line}"),
        }
    }

    /// Removes the bar, so that the summary that follows starts on a clean
    /// line.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
