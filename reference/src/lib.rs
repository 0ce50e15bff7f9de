//! # acrl-reference: the exact equations of continuous-action actor–critic
//!
//! The reference implementation of Degris, Pilarski & Sutton, "Model-Free
//! Reinforcement Learning with Continuous Action in Practice" (ACC 2012): the
//! algorithms A, AC, AC-S, INAC and INAC-S with eligibility traces, in the
//! average-reward and the starting-state settings, with the Gaussian policy of
//! Section IV and tile-coded features. Every other part of acrl (the sweep
//! backends, the GPU kernels, the trace checker) is checked against this crate.
//!
//! ## Where each equation lives
//! | paper | what | here |
//! |---|---|---|
//! | eq. (2)–(5) | policy-gradient theorem | checked by `proofs-tests/tests/natural_gradient.rs` |
//! | eq. (6) | λ-return | [`forward::lambda_returns`] |
//! | eq. (7) | forward-view actor update | [`forward::forward_view`] |
//! | eq. (8) | backward view, trace of compatible features | [`agent::Agent::update`] |
//! | §III-A | TD error δ | [`agent::Agent::update`] |
//! | AC listing | r̄, TD(λ) critic, actor | [`agent::Agent::update`] |
//! | INAC listing | w and u updates | [`agent::Agent::update`] |
//! | §IV | μ(s), σ(s) | [`policy::Gaussian::at`] |
//! | eq. (9)–(10) | compatible features | [`policy::Gaussian::compatible`] |
//! | §IV (Williams) | σ² scaling (AC-S, INAC-S) | [`policy::SigmaScaling`] |
//! | §V | tile coding, 10 tilings 10×10 + bias | [`tiles::TileCoder::paper_2d`] |
//! | §VI | 50 tilings 10×10×10 + bias | [`tiles::TileCoder::new`] |
//!
//! ## Arithmetic
//! Everything is generic over [`Real`]. In `f32` the transcendental functions
//! come from [`detmath`] (only `+ − × ÷`, `sqrt`, `floor` and bit casts, in a
//! fixed order) and random numbers from the counter-based [`rng`]
//! (Threefry-2x32-20), so the same run gives the same bits on every CPU thread
//! and on a conforming GPU backend. In `f64` std math is used, to cross-check
//! f64 implementations such as RLPark. No fused multiply-add is ever used.
//!
//! ## Example: one step
//! ```
//! use acrl_reference::{Agent, AgentConfig, Algorithm, Setting, TileCoder, Transition};
//!
//! let tiles = TileCoder::<f32>::paper_2d([(-1.2, 0.6), (-0.07, 0.07)]);
//! let m = tiles.n_active() as f32; // 11: step sizes are factors / m, as in the paper
//! let cfg = AgentConfig::new(Algorithm::ACS, Setting::StartingState,
//!                            tiles.n_features(), 0.75, 0.1 / m, 0.01 / m, 0.0);
//! let mut agent = Agent::new(cfg).unwrap();
//! let x = tiles.active(&[-0.5, 0.0]);
//! let x_next = tiles.active(&[-0.49, 0.001]);
//! let a = agent.policy(&x).sample(0.3);
//! let report = agent.update(&Transition { x: &x, a, r: -1.0, x_next: Some(&x_next) });
//! assert_eq!(report.delta, -1.0); // all weights start at 0
//! ```

#![warn(missing_docs)]

pub mod agent;
pub mod algorithm;
pub mod detmath;
pub mod fast;
pub mod forward;
pub mod mca;
pub mod policy;
pub mod real;
pub mod rng;
pub mod tiles;

pub use agent::{Agent, AgentConfig, StepReport, Transition};
pub use algorithm::{Algorithm, Setting};
pub use policy::{Gaussian, PolicyParams, SigmaScaling};
pub use real::Real;
pub use tiles::TileCoder;
