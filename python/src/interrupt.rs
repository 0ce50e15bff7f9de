//! Ctrl-C during long calls (`acrl.sweep`, `acrl.run`): the work runs on a
//! thread of its own with Python's lock released, while the calling thread
//! checks Python's signals every 20 ms; a signal's exception (Ctrl-C's
//! `KeyboardInterrupt`) asks the work to stop ([`acrl_gpu_sweep::interrupt`]),
//! waits for it (a run stops within 4,096 steps) and is raised. A stopped
//! sweep has recorded every instance that finished, and resumes.

use std::time::Duration;

use acrl_gpu_sweep::interrupt;
use pyo3::prelude::*;

/// How often the calling thread looks for signals.
const POLL: Duration = Duration::from_millis(20);

/// Runs `work` on its own thread, stopping it on a Python signal (whose
/// exception is returned instead of its result).
pub fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    interrupt::clear();
    let (result, signal) = py.detach(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(work);
            let mut signal = None;
            while !worker.is_finished() {
                std::thread::sleep(POLL);
                if signal.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    interrupt::request();
                    signal = Some(e);
                }
            }
            (worker.join(), signal)
        })
    });
    interrupt::clear();
    if let Some(e) = signal {
        return Err(e);
    }
    result.map_err(|_| {
        pyo3::exceptions::PyRuntimeError::new_err("internal error in acrl (please report it)")
    })
}
