//! # acrl-reference: the exact equations of continuous-action actor-critic
//!
//! (crate docs are completed once the modules land)

#![warn(missing_docs)]

pub mod agent;
pub mod algorithm;
pub mod detmath;
pub mod forward;
pub mod policy;
pub mod real;
pub mod rng;
pub mod tiles;

pub use agent::{Agent, AgentConfig, StepReport, Transition};
pub use algorithm::{Algorithm, Setting};
pub use policy::{Gaussian, PolicyParams, SigmaScaling};
pub use real::Real;
pub use tiles::TileCoder;
