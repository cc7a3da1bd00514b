//! How a batch tells its caller how far it has got. The library only
//! reports; what the user sees (a bar on a terminal, a line per run in a
//! log) is the command layer's business (`cli::progress`).

/// Told about a batch as it runs, from its worker threads.
pub trait Progress: Sync {
    /// The batch `label` (the command) has `total` items.
    fn start(&self, label: &'static str, total: u64);
    /// One item finished: `what` names it, `verdict` says how it went
    /// (one short line either way).
    fn finished(&self, what: &str, verdict: &str);
    /// A line worth reading while the batch goes on (a collision, a
    /// recording that went wrong).
    fn note(&self, line: &str);
    /// The batch is over.
    fn finish(&self);
}

/// Reports nothing: for callers that do not watch the batch.
#[derive(Debug, Default, Clone, Copy)]
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _label: &'static str, _total: u64) {}
    fn finished(&self, _what: &str, _verdict: &str) {}
    fn note(&self, _line: &str) {}
    fn finish(&self) {}
}
