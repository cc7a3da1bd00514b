//! What the user sees of a batch's progress: a bar on a terminal, plain
//! lines elsewhere.
//!
//! CI logs are not terminals: a redrawn bar there is either invisible or a
//! wall of control characters, while one line per finished run is exactly
//! what a log reader wants. So the choice is made once, from whether stderr
//! is a terminal.

use armtwin::batch::human_duration;
use armtwin::batch::progress::Progress;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Shows the finished items of a batch on stderr; shared by the worker
/// threads.
#[derive(Default)]
pub struct Terminal {
    batch: OnceLock<Batch>,
    done: AtomicU64,
}

/// The batch being shown.
struct Batch {
    label: &'static str,
    total: u64,
    bar: Option<ProgressBar>,
    started: Instant,
}

impl Batch {
    /// A bar when stderr is a terminal, else one line per item.
    fn new(label: &'static str, total: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            // The template is a literal: it parses, or the tests fail.
            let style = ProgressStyle::with_template(
                "{prefix} [{bar:30.cyan/blue}] {pos}/{len} {per_sec} {elapsed_precise} eta {eta} {msg}",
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
            bar,
            started: Instant::now(),
        }
    }

    /// `3.1 runs/s, 1 m 25 s left` after `done` items, for a log line.
    fn pace(&self, done: u64) -> String {
        let elapsed = self.started.elapsed().as_secs_f64();
        if elapsed <= 0.0 {
            return String::new();
        }
        let rate = done as f64 / elapsed;
        let left = self.total.saturating_sub(done) as f64 / rate;
        format!(", {rate:.2}/s, {} left", human_duration(left))
    }
}

impl Progress for Terminal {
    fn start(&self, label: &'static str, total: u64) {
        let _ = self.batch.set(Batch::new(label, total));
    }

    fn finished(&self, what: &str, verdict: &str) {
        let Some(batch) = self.batch.get() else {
            return;
        };
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &batch.bar {
            Some(bar) => {
                bar.set_message(format!("{what}: {verdict}"));
                bar.inc(1);
            }
            None => {
                // One write per line so that parallel workers do not
                // interleave within a line.
                let line = format!(
                    "{}: [{done}/{}{}] {what}: {verdict}\n",
                    batch.label,
                    batch.total,
                    batch.pace(done)
                );
                let _ = std::io::stderr().lock().write_all(line.as_bytes());
            }
        }
    }

    /// Prints the line without tearing the bar.
    fn note(&self, line: &str) {
        match self.batch.get().and_then(|b| b.bar.as_ref()) {
            Some(bar) if !bar.is_finished() => bar.println(line),
            _ => eprintln!("{line}"),
        }
    }

    /// Removes the bar, so that the summary that follows starts on a clean
    /// line.
    fn finish(&self) {
        if let Some(bar) = self.batch.get().and_then(|b| b.bar.as_ref()) {
            bar.finish_and_clear();
        }
    }
}
