//! The CPU backend: every instance on a rayon thread pool, each running
//! [`experiment::run_with_progress`] with the fast implementation (the same
//! bits as [`experiment::run`]). Results travel through a channel to the
//! calling thread, which alone calls `done` and `progress`, so the journal has
//! one writer.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use acrl_reference::Real;
use rayon::prelude::*;

use crate::backend::{Backend, BackendError, Guarantee, Instance, InstanceF64};
use crate::experiment::{self, Implementation, RunResult, RunSpec};

/// Instance-steps a worker accumulates before reporting progress.
const PROGRESS_STEPS: u64 = 16_384;

/// Runs instances on CPU threads, bit for bit as the reference does.
#[derive(Debug)]
pub struct CpuBackend {
    pool: rayon::ThreadPool,
    threads: usize,
}

enum Message<T> {
    Steps(u64),
    Done(T, Box<RunResult>),
    Failed(u64, String),
}

impl CpuBackend {
    /// A backend on every core this process may use.
    pub fn all_cores() -> Result<Self, BackendError> {
        let n = std::thread::available_parallelism().map_or(1, |n| n.get());
        Self::with_threads(n)
    }

    /// A backend on `threads` threads (at least 1).
    pub fn with_threads(threads: usize) -> Result<Self, BackendError> {
        let failed = |reason: String| BackendError::Failed {
            backend: "cpu".into(),
            reason,
        };
        if threads == 0 {
            return Err(failed("the thread count must be at least 1".into()));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("acrl-cpu-{i}"))
            .build()
            .map_err(|e| failed(format!("cannot start {threads} threads: {e}")))?;
        Ok(Self { pool, threads })
    }

    /// The number of worker threads.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Runs `batch` in `R`: `key(item)` gives each item's index and run.
    fn run_generic<R: Real, T: Copy + Send + Sync>(
        &self,
        batch: &[T],
        key: fn(&T) -> (u64, &RunSpec<R>),
        done: &mut dyn FnMut(T, RunResult),
        progress: &mut dyn FnMut(u64),
    ) -> Result<(), BackendError> {
        let (tx, rx) = mpsc::channel::<Message<T>>();
        let stop = AtomicBool::new(false);
        let mut first_error = None;
        std::thread::scope(|scope| {
            let stop = &stop;
            let pool = &self.pool;
            scope.spawn(move || {
                pool.install(|| {
                    batch.par_iter().for_each_with(tx, |tx, item| {
                        if stop.load(Ordering::Relaxed) {
                            return;
                        }
                        let (index, spec) = key(item);
                        let mut reported = 0;
                        let outcome =
                            experiment::run_with_progress(spec, Implementation::Fast, &mut |t| {
                                if t - reported >= PROGRESS_STEPS {
                                    let _ = tx.send(Message::Steps(t - reported));
                                    reported = t;
                                }
                            });
                        let message = match outcome {
                            Ok(result) => {
                                let _ = tx.send(Message::Steps(result.steps - reported));
                                Message::Done(*item, Box::new(result))
                            }
                            Err(e) => {
                                stop.store(true, Ordering::Relaxed);
                                Message::Failed(index, e.to_string())
                            }
                        };
                        let _ = tx.send(message);
                    });
                });
            });
            for message in rx {
                match message {
                    Message::Steps(n) => progress(n),
                    Message::Done(item, result) => done(item, *result),
                    Message::Failed(index, reason) => {
                        first_error.get_or_insert(BackendError::Instance { index, reason });
                    }
                }
            }
        });
        first_error.map_or(Ok(()), Err)
    }
}

impl Backend for CpuBackend {
    fn name(&self) -> String {
        let s = if self.threads == 1 { "" } else { "s" };
        format!("cpu ({} thread{s})", self.threads)
    }

    fn guarantee(&self) -> Guarantee {
        Guarantee::BitExact
    }

    fn run(
        &mut self,
        batch: &[Instance],
        done: &mut dyn FnMut(Instance, RunResult),
        progress: &mut dyn FnMut(u64),
    ) -> Result<(), BackendError> {
        self.run_generic(batch, |i| (i.index, &i.spec), done, progress)
    }

    fn supports_f64(&self) -> bool {
        true
    }

    fn run_f64(
        &mut self,
        batch: &[InstanceF64],
        done: &mut dyn FnMut(InstanceF64, RunResult),
        progress: &mut dyn FnMut(u64),
    ) -> Result<(), BackendError> {
        self.run_generic(batch, |i| (i.index, &i.spec), done, progress)
    }
}
