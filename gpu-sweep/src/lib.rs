//! # acrl-gpu-sweep: learning runs and parameter sweeps
//!
//! [`experiment`] is the learning loop every backend implements; the `acrl`
//! command (`src/bin/acrl.rs`) runs it from the command line.

#![warn(missing_docs)]

pub mod backend;
pub mod cli_error;
pub mod cli_run;
pub mod crosscheck;
pub mod curve;
pub mod experiment;
pub mod output_dir;
pub mod plot;
pub mod report;
pub mod robot;
pub mod run_args;
pub mod run_record;
pub mod sweep;
pub mod wgpu_backend;
