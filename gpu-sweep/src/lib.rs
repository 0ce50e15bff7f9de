//! # acrl-gpu-sweep: learning runs and parameter sweeps
//!
//! [`experiment`] is the learning loop every backend implements; the `acrl`
//! command (`src/bin/acrl.rs`) runs it from the command line.
//!
//! The wgpu backend (module `wgpu_backend`, `--backend wgpu`, `acrl
//! devices`) is behind the default cargo feature `wgpu`; without it the crate
//! builds with no GPU dependency, runs sweeps on the CPU and refuses `--backend
//! wgpu` with a message.

#![warn(missing_docs)]

pub mod backend;
pub mod build_info;
pub mod cli_error;
pub mod cli_run;
pub mod crosscheck;
pub mod curve;
pub mod experiment;
pub mod interrupt;
pub mod migrate;
pub mod notes;
pub mod output_dir;
pub mod plot;
pub mod regular_file;
pub mod report;
pub mod robot;
pub mod run_args;
pub mod run_record;
pub mod sweep;
#[cfg(feature = "wgpu")]
pub mod wgpu_backend;
