//! # acrl-reference: the exact equations of continuous-action actor-critic
//!
//! (placeholder crate docs, written below once the modules land)

#![warn(missing_docs)]

pub mod detmath;
pub mod real;
pub mod rng;

pub use real::Real;
