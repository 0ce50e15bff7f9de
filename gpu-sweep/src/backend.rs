//! The interface every sweep backend implements: run a batch of independent
//! learning runs ("instances") and report each result as it finishes.
//!
//! A backend must produce, for every instance, the [`RunResult`] that
//! [`crate::experiment::run`] produces for the same [`RunSpec`]: bit for bit
//! where [`Guarantee::BitExact`] is claimed, and measured against the CPU
//! otherwise.

use crate::experiment::{RunResult, RunSpec};

/// One (configuration, run) pair of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    /// The instance's position in the sweep's canonical order (stable across
    /// shards and restarts).
    pub index: u64,
    /// Everything the run depends on. Sweeps that run on a GPU are f32.
    pub spec: RunSpec<f32>,
}

/// An f64 instance (CPU only: the f64 path uses the standard library's math
/// and is not compared against a GPU).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InstanceF64 {
    /// As [`Instance::index`].
    pub index: u64,
    /// Everything the run depends on.
    pub spec: RunSpec<f64>,
}

/// What a backend promises about its results.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Guarantee {
    /// Equal to the reference bit for bit (CPU backend; wgpu on an adapter
    /// with SPIR-V passthrough where the kernel's arithmetic was verified).
    BitExact,
    /// Not promised: the sweep measures and reports the gap (largest ULP
    /// difference from the CPU backend on a sample of instances).
    Measured,
}

/// Why a backend could not run a batch.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    /// No adapter, device lost, shader rejected, …
    #[error("{backend} backend: {reason}")]
    Failed {
        /// The backend's name.
        backend: String,
        /// What went wrong.
        reason: String,
    },
    /// The instance cannot run (its configuration is invalid).
    #[error("instance {index}: {reason}")]
    Instance {
        /// The instance.
        index: u64,
        /// What is wrong with it.
        reason: String,
    },
}

/// A way to run instances.
pub trait Backend {
    /// A human-readable name, e.g. `cpu (2 threads)` or `wgpu: llvmpipe (LLVM 15.0.6, 256 bits)`.
    fn name(&self) -> String;
    /// What this backend promises.
    fn guarantee(&self) -> Guarantee;
    /// Why it cannot promise bit-exact results, when it cannot: which of
    /// the threats it checks for broke the promise.
    fn why_measured(&self) -> Option<String> {
        None
    }
    /// Runs every instance of `batch`, calling `done` once per instance as it
    /// finishes (in any order) and `progress(steps)` with the number of
    /// instance-steps completed since the previous call, at least every few
    /// seconds of work.
    fn run(
        &mut self,
        batch: &[Instance],
        done: &mut dyn FnMut(Instance, RunResult),
        progress: &mut dyn FnMut(u64),
    ) -> Result<(), BackendError>;

    /// Whether [`Backend::run_f64`] is implemented (default: no).
    fn supports_f64(&self) -> bool {
        false
    }

    /// [`Backend::run`] for f64 instances. The default refuses: only the CPU
    /// backend runs f64.
    fn run_f64(
        &mut self,
        batch: &[InstanceF64],
        done: &mut dyn FnMut(InstanceF64, RunResult),
        progress: &mut dyn FnMut(u64),
    ) -> Result<(), BackendError> {
        let _ = (batch, done, progress);
        Err(BackendError::Failed {
            backend: self.name(),
            reason: "f64 precision is not supported (CPU backend only)".into(),
        })
    }
}
