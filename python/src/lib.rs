//! The `acrl` Python module's native part, `acrl._acrl`: thin wrappers of the
//! Rust crates, nothing re-implemented. The Python package (`python/pysrc/acrl/`)
//! adds the Gymnasium classes and pandas frames on top of what is here.
//!
//! - [`envs`]: the paper's pendulum and mountain car and the robot, with
//!   their tile coders (`acrl._acrl.Env`);
//! - [`vector`]: N of them stepped in one call (`acrl._acrl.VecEnv`);
//! - [`agent`]: the reference agent (`acrl._acrl.Agent`);
//! - [`trace`]: `TraceWriter` and `crosscheck`;
//! - [`conformance`]: the conformance driver on a Python agent;
//! - [`results`]: `read_sweep`'s tables, `sweep`, `run`, `load_spec`.
//!
//! **Errors.** Every error is a Python exception carrying the message the
//! `acrl` command prints after `error: `: [`TraceFormatError`] (a malformed
//! trace or trace line, a `ValueError`), [`SpecError`] (a bad spec or flag,
//! a `ValueError`), `ValueError` for a bad argument, `OSError` for a file
//! that cannot be read or written. Every input that the Rust code would
//! refuse with a panic (a feature index out of range, a wrong observation
//! length) is checked first, and every entry point also runs under
//! [`guard`], so a panic that slipped through becomes a `RuntimeError`
//! naming it, not a `pyo3_runtime.PanicException`.

// No `unsafe` here: PyO3's macros keep theirs out of the lint's reach, so
// the workspace's `unsafe_code = "deny"` applies to this crate unchanged.

pub mod agent;
pub mod conformance;
pub mod convert;
pub mod envs;
pub mod interrupt;
pub mod results;
pub mod trace;
pub mod vector;

use acrl_gpu_sweep::cli_error::CliError;
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

// Module `acrl` (where the package exports them), so that tracebacks and
// reprs say `acrl.TraceFormatError`, not `_acrl.TraceFormatError`.
create_exception!(
    acrl,
    TraceFormatError,
    PyValueError,
    "A malformed acrl-trace file or line: the message is `FILE:LINE: reason`, as `acrl crosscheck` prints it."
);
create_exception!(
    acrl,
    SpecError,
    PyValueError,
    "A sweep spec, flag or results directory the `acrl` command would refuse with exit status 2, with its message."
);

/// A [`CliError`] as the Python exception of its kind: usage errors (the
/// command's exit status 2) as [`SpecError`], I/O errors as `OSError`.
pub fn cli_err(e: CliError) -> PyErr {
    match e {
        CliError::Usage(m) => SpecError::new_err(m),
        CliError::Io(m) => PyOSError::new_err(m),
    }
}

/// A `ValueError` with `msg`.
pub fn value_err(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// Runs `f`, turning a Rust panic into a `RuntimeError` that names it as a
/// bug (every known bad input is refused before it can panic).
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in acrl (please report it): {what}"
            )))
        }
    }
}

/// The module `acrl._acrl`.
#[pymodule]
fn _acrl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("TraceFormatError", py.get_type::<TraceFormatError>())?;
    m.add("SpecError", py.get_type::<SpecError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<envs::Env>()?;
    m.add_class::<vector::VecEnv>()?;
    m.add_class::<agent::Agent>()?;
    m.add_class::<trace::TraceWriter>()?;
    m.add_function(wrap_pyfunction!(trace::crosscheck, m)?)?;
    m.add_function(wrap_pyfunction!(conformance::conformance, m)?)?;
    m.add_function(wrap_pyfunction!(agent::action_noise, m)?)?;
    m.add_function(wrap_pyfunction!(results::sweep_tables, m)?)?;
    m.add_function(wrap_pyfunction!(results::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(results::run, m)?)?;
    m.add_function(wrap_pyfunction!(results::load_spec, m)?)?;
    Ok(())
}
