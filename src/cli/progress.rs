//! What the user sees of a batch's progress: a bar on a terminal, plain
//! lines elsewhere.
//!
//! CI logs are not terminals: a redrawn bar there is either invisible or a
//! wall of control characters, while one line per finished run is exactly
//! what a log reader wants. So the choice is made once, from whether stderr
//! is a terminal.

use armtwin::batch::progress::{Collided, Pace, Progress};
use armtwin::report::Event;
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
    /// Items an earlier process finished (a resumed sweep).
    before: u64,
    total: u64,
    bar: Option<ProgressBar>,
    started: Instant,
}

impl Batch {
    /// A bar when stderr is a terminal, else one line per item.
    fn new(label: &'static str, before: u64, total: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            // The rate and time left are the status file's (`Pace`), not
            // indicatif's own estimate, which would count a resumed
            // sweep's earlier runs as done in no time. The template is a
            // literal: it parses, or the tests fail.
            let style = ProgressStyle::with_template(
                "{prefix} [{bar:30.cyan/blue}] {pos}/{len} {elapsed_precise} {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
            bar.set_style(style);
            bar.set_prefix(label);
            bar.set_position(before);
            bar
        });
        Self {
            label,
            before,
            total,
            bar,
            started: Instant::now(),
        }
    }

    /// `3.10/s, 1 m 25 s left` after this process finished `now` items.
    fn pace(&self, now: u64) -> (u64, String) {
        let pace = Pace::new(
            self.before,
            now,
            self.total,
            self.started.elapsed().as_secs_f64(),
        );
        (pace.done, pace.to_string())
    }
}

impl Progress for Terminal {
    fn start(&self, label: &'static str, total: u64) {
        self.start_from(label, 0, total);
    }

    fn start_from(&self, label: &'static str, done: u64, total: u64) {
        let _ = self.batch.set(Batch::new(label, done, total));
    }

    fn finished(&self, what: &str, verdict: &str) {
        let Some(batch) = self.batch.get() else {
            return;
        };
        let now = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let (done, pace) = batch.pace(now);
        match &batch.bar {
            Some(bar) => {
                bar.set_message(format!("{pace}  {what}: {verdict}"));
                bar.set_position(done);
            }
            None => {
                // One write per line so that parallel workers do not
                // interleave within a line.
                let line = format!(
                    "{}: [{done}/{}, {pace}] {what}: {verdict}\n",
                    batch.label, batch.total,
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

    fn collided(&self, run: &Collided<'_>) {
        self.note(&collided_line(run));
    }

    /// A traced run's event, as `run` prints it, without tearing the bar.
    fn event(&self, event: &Event<'_>) {
        self.note(&event.to_string());
    }

    /// Removes the bar, so that the summary that follows starts on a clean
    /// line.
    fn finish(&self) {
        if let Some(bar) = self.batch.get().and_then(|b| b.bar.as_ref()) {
            bar.finish_and_clear();
        }
    }
}
/// The line for a run that collided: the `armtwin gen` command that
/// writes its layout.
fn collided_line(run: &Collided<'_>) -> String {
    format!(
        "sweep: layout {} ({}) collided: reproduce with `armtwin gen --scene {} --seed {} --obstacles {} {}`{}",
        run.layout,
        run.planner,
        run.scene.display(),
        run.seed,
        run.obstacles,
        super::generate::shape_flags(run.shape),
        run.drawn_text()
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use armtwin::batch::generate::LayoutFamily;
    use armtwin::batch::vary::{Drawn, Values};
    use armtwin::planning::PlannerId;
    use armtwin::scene::PlannerKind;

    /// The line names the `gen` flags that write the same boxes, and the
    /// fields the sweep drew for the layout.
    #[test]
    fn a_collision_is_reported_with_the_command_that_reproduces_it() {
        let planner = PlannerId::from(PlannerKind::Mpaa);
        let shape = LayoutFamily {
            near_path: Some(0.05),
            ..LayoutFamily::default()
        };
        let drawn = Values::from([("sensor.dropout".to_string(), Drawn::Float(0.25))]);
        let run = Collided {
            layout: 7,
            planner: &planner,
            collisions: 1,
            scene: std::path::Path::new("scenes/seed.toml"),
            seed: 17,
            obstacles: 2,
            shape: &shape,
            drawn: &drawn,
        };
        assert_eq!(
            collided_line(&run),
            "sweep: layout 7 (mpaa) collided: reproduce with `armtwin gen --scene scenes/seed.toml \
             --seed 17 --obstacles 2 --size 0.03..0.12 --clearance 0.03 --near-path 0.05`, \
             with sensor.dropout = 0.25 in the scene"
        );
    }
}
