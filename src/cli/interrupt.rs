//! SIGINT and SIGTERM during a batch: the first asks the batch to stop
//! taking new runs (it keeps what it finished and says how to resume),
//! a second ends the process at once.
//!
//! A cluster's scheduler sends SIGTERM before it preempts a job (Slurm's
//! `--requeue`, a Kubernetes eviction), and a person presses Ctrl-C: both
//! should cost only the runs in flight. The exit codes are the shell's
//! for a death by that signal (128 + its number), so a job script tells an
//! interrupted sweep from a finished one.

use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The signals that stop a batch, once installed.
#[derive(Debug, Clone)]
pub struct Interrupt {
    stop: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

impl Interrupt {
    /// Installs the handlers. A second signal exits at once with its own
    /// code: the rows file loses at most the line being written, which a
    /// resume drops.
    pub fn install() -> std::io::Result<Self> {
        let stop = Arc::new(AtomicBool::new(false));
        let signal = Arc::new(AtomicUsize::new(0));
        for sig in [SIGINT, SIGTERM] {
            // Registered first, so it sees the flag as the earlier signal
            // left it.
            signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&stop))?;
            signal_hook::flag::register_usize(sig, Arc::clone(&signal), sig as usize)?;
            signal_hook::flag::register(sig, Arc::clone(&stop))?;
        }
        Ok(Self { stop, signal })
    }

    /// The flag the batch watches.
    pub fn flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.stop)
    }

    /// The exit code for the signal that stopped the batch: 130 for
    /// SIGINT, 143 for SIGTERM.
    pub fn exit_code(&self) -> u8 {
        match self.signal.load(Ordering::Relaxed) {
            0 => 1,
            sig => (128 + sig).min(255) as u8,
        }
    }
}
