//! `progress=` arguments: a Python callable told `(done, total)` as parallel work finishes.

use pyo3::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Calls a Python `progress(done, total)` from the worker threads (taking the GIL for each
/// call). The first exception it raises is kept, later calls are skipped, and [`finish`]
/// raises it once the work is done.
///
/// [`finish`]: Progress::finish
pub struct Progress {
    callback: Option<Py<PyAny>>,
    total: AtomicUsize,
    done: AtomicUsize,
    error: Mutex<Option<PyErr>>,
}

impl Progress {
    /// A progress that calls `callback` (nothing when None).
    pub fn new(callback: Option<Py<PyAny>>) -> Self {
        Progress {
            callback,
            total: AtomicUsize::new(0),
            done: AtomicUsize::new(0),
            error: Mutex::new(None),
        }
    }

    /// Sets the total, once it is known (before the first [`Progress::tick`]).
    pub fn set_total(&self, total: usize) {
        self.total.store(total, Ordering::Relaxed);
    }

    /// One item done.
    pub fn tick(&self) {
        let Some(cb) = &self.callback else { return };
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let total = self.total.load(Ordering::Relaxed);
        let mut error = self.error.lock().unwrap_or_else(|p| p.into_inner());
        if error.is_some() {
            return;
        }
        if let Err(e) = Python::attach(|py| cb.call1(py, (done, total)).map(drop)) {
            *error = Some(e);
        }
    }

    /// The callback's first exception, if it raised one.
    pub fn finish(self) -> PyResult<()> {
        match self.error.into_inner().unwrap_or_else(|p| p.into_inner()) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}
