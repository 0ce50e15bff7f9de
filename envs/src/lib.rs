//! # acrl-envs: the paper's tasks
//!
//! - [`MountainCar`]: continuous-action mountain car (Section V), RLPark's
//!   `MountainCar` with the paper's 5,000-step limit; starting-state setting.
//! - [`Pendulum`]: the pendulum swing-up (Section V), RLPark's `SwingPendulum`,
//!   re-initialised every 1,000 steps inside one continuing task;
//!   average-reward setting.
//! - [`robot::Robot`]: the simulated omni-wheel robot of Section VI (DC
//!   motors, two contact modes, noisy quantised sensors); starting-state
//!   setting.
//!
//! Both are generic over [`Real`]: in `f32` they use `detmath` (bit-for-bit
//! reproducible on every backend), in `f64` std math (RLPark's arithmetic).
//! Every environment implements [`Environment`], which the learning loop,
//! the sweep backends and the trace checker drive.

#![warn(missing_docs)]

pub mod mountain_car;
pub mod pendulum;
pub mod robot;

pub use mountain_car::{MountainCar, TimeLimit};
pub use pendulum::Pendulum;

use acrl_reference::Real;
use acrl_reference::algorithm::Setting;

/// What the environment may draw random numbers from: the address of this
/// step in the counter-based generator (see `acrl_reference::rng`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepContext {
    /// The seed of the sweep or run.
    pub seed: u32,
    /// The run number.
    pub run: u32,
    /// The step number within the run (counted across episodes).
    pub step: u32,
}

/// What one step produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutcome<R> {
    /// The reward r.
    pub reward: R,
    /// s′ is terminal (absorbing, zero features): the episode ends.
    pub terminal: bool,
    /// The episode is cut after this step (a time limit) although s′ is not
    /// terminal: bootstrap from s′, then start a new episode.
    pub truncated: bool,
}

/// An environment with one continuous action, as the learning loop sees it.
pub trait Environment<R: Real> {
    /// The name the command line and trace format use (`"pendulum"`, …).
    fn name(&self) -> &'static str;
    /// The current observation (the tile coder's input).
    fn observation(&self) -> &[R];
    /// The ranges the tile coder uses for each observation entry.
    fn observation_ranges(&self) -> Vec<(R, R)>;
    /// The interval the action is clipped to.
    fn action_range(&self) -> (R, R);
    /// The paper's setting for this task.
    fn setting(&self) -> Setting;
    /// Starts a new episode from the start state.
    fn reset(&mut self);
    /// Applies action `a` (unclipped; the environment clips it).
    fn step(&mut self, a: R, ctx: StepContext) -> StepOutcome<R>;
    /// Puts the environment in the state whose observation is `obs`, for
    /// replaying recorded transitions. Errors name what is wrong.
    fn set_observation(&mut self, obs: &[R]) -> Result<(), String>;
}

/// Checks an observation's length, for [`Environment::set_observation`].
pub(crate) fn expect_len<R>(obs: &[R], n: usize, env: &str) -> Result<(), String> {
    if obs.len() == n {
        Ok(())
    } else {
        Err(format!(
            "{env}: observation has {} entries, expected {n}",
            obs.len()
        ))
    }
}
