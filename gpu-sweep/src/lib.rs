//! # acrl-gpu-sweep: learning runs and parameter sweeps
//!
//! [`experiment`] is the learning loop every backend implements; the `acrl`
//! command (`src/bin/acrl.rs`) runs it from the command line.

#![warn(missing_docs)]

pub mod experiment;
