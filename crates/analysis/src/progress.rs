//! Progress reporting: the analysis functions call a [`Progress`] (library code never prints);
//! the CLI implements it with a terminal progress bar.

/// Receives progress from long analyses; called from worker threads.
pub trait Progress: Sync {
    /// Announces `n` more units of work.
    fn add_total(&self, n: u64) {
        let _ = n;
    }
    /// `n` units are done.
    fn advance(&self, n: u64) {
        let _ = n;
    }
}

/// Ignores progress.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}
