//! A stop request for long calls driven from another thread: the Python
//! package sets it when Ctrl-C reaches the interpreter during `acrl.sweep`
//! or `acrl.run`, whose work runs with Python's lock released and so cannot
//! see the signal itself. The `acrl` command never sets it (there, Ctrl-C
//! ends the process and the journal keeps what finished).
//!
//! A run checks the request every 4,096 steps and stops with
//! [`ConfigError`] whose field is [`FIELD`]: the run is incomplete and its
//! result is never returned, so a sweep records only the instances that
//! finished before it (and, resumed, runs the rest). The request is
//! process-wide: it stops every run in flight.

use std::sync::atomic::{AtomicBool, Ordering};

use acrl_reference::agent::ConfigError;

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// The [`ConfigError::field`] of a run stopped on request.
pub const FIELD: &str = "interrupted";

/// Asks every run in flight to stop.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Withdraws the request (before a new call starts).
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// Whether a stop was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// The error of a run stopped on request.
pub fn error() -> ConfigError {
    ConfigError {
        field: FIELD,
        reason: "stopped on request (Ctrl-C): the run is incomplete and was not recorded".into(),
    }
}
