//! Long computations run with the GIL released, in a worker thread, while the calling thread
//! watches them: every 50 ms it takes the GIL for a moment to run Python's signal handlers
//! (`Python::check_signals`: Ctrl-C raises `KeyboardInterrupt`) and to pass the progress to an
//! optional Python callback. On an interrupt the analysis is asked to stop through
//! [`prv_analysis::Progress::stop_requested`], the worker is joined and the interrupt raised.

use prv_analysis::Progress;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

/// The progress of one computation and the caller's stop request; shared with the worker.
#[derive(Debug, Default)]
pub struct Watch {
    total: AtomicU64,
    done: AtomicU64,
    stop: AtomicBool,
}

impl Progress for Watch {
    fn add_total(&self, n: u64) {
        self.total.fetch_add(n, Ordering::Relaxed);
    }
    fn advance(&self, n: u64) {
        self.done.fetch_add(n, Ordering::Relaxed);
    }
    fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

impl Watch {
    /// Whether the caller interrupted the computation.
    pub fn interrupted(&self) -> bool {
        self.stop_requested()
    }

    /// (done, total) units of work.
    fn counts(&self) -> (u64, u64) {
        (
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
        )
    }
}

/// How often the calling thread looks at signals and progress.
const POLL: Duration = Duration::from_millis(50);

/// One look of the calling thread: signals (an interrupt sets the stop request and is kept in
/// `failure`), then the progress callback `on_progress(done, total)` if the counts changed.
fn poll(
    watch: &Watch,
    on_progress: Option<&Py<PyAny>>,
    reported: &mut (u64, u64),
    failure: &mut Option<PyErr>,
) {
    Python::attach(|py| {
        if let Err(e) = py.check_signals() {
            watch.stop.store(true, Ordering::Relaxed);
            *failure = Some(e);
            return;
        }
        let counts = watch.counts();
        if let (Some(callback), true) = (on_progress, counts != *reported) {
            *reported = counts;
            if let Err(e) = callback.call1(py, counts) {
                watch.stop.store(true, Ordering::Relaxed);
                *failure = Some(e);
            }
        }
    });
}

/// Runs `work` with the GIL released (see the module). `on_progress(done, total)` is called
/// from the calling thread as the work advances, and once at the end.
pub fn run_watched<T: Send>(
    py: Python<'_>,
    on_progress: Option<Py<PyAny>>,
    work: impl FnOnce(&Watch) -> T + Send,
) -> PyResult<T> {
    let watch = Watch::default();
    let (outcome, failure) = py.detach(|| {
        std::thread::scope(|s| {
            let caller = std::thread::current();
            let shared = &watch;
            let worker = s.spawn(move || {
                let out = work(shared);
                caller.unpark();
                out
            });
            let mut failure = None;
            let mut reported = (u64::MAX, u64::MAX);
            while !worker.is_finished() {
                std::thread::park_timeout(POLL);
                if failure.is_none() {
                    poll(&watch, on_progress.as_ref(), &mut reported, &mut failure);
                }
            }
            if failure.is_none() {
                poll(&watch, on_progress.as_ref(), &mut reported, &mut failure);
            }
            (worker.join(), failure)
        })
    });
    if let Some(e) = failure {
        return Err(e);
    }
    if watch.interrupted() {
        return Err(PyKeyboardInterrupt::new_err("interrupted"));
    }
    outcome.map_err(|_| PyRuntimeError::new_err("internal error: the computation panicked"))
}
