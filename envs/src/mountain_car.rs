//! Continuous-action mountain car of the paper's Section V, as RLPark's `MountainCar`.
//!
//! ## Description
//! An under-powered car in a valley must reach the top of the right hill.
//! Starting-state setting, γ = 1.
//!
//! ## Dynamics (one step, RLPark `MountainCar.update`)
//! ```text
//! throttle = clip(a, −1, 1)
//! v ← clip((v + 0.001·throttle) − 0.0025·cos(3p), −0.07, 0.07)
//! p ← p + v
//! if p < −1.2: v ← 0
//! p ← clip(p, −1.2, 0.6)
//! ```
//!
//! | | |
//! |---|---|
//! | observation | (p, v) ∈ [−1.2, 0.6] × [−0.07, 0.07] |
//! | action | throttle, clipped to [−1, 1] |
//! | reward | −1 on every step, the goal step included |
//! | start | p = −0.5, v = 0 |
//! | termination | p ≥ 0.6 (tested after the clip): terminal, s′ has zero features |
//! | time limit | 5,000 steps (the paper). [`TimeLimit::Truncate`] (default, RLPark's `Runner`): the last step bootstraps from the real s′, then a new episode starts. [`TimeLimit::Terminate`]: the cut is treated as terminal. |

use crate::{Environment, StepContext, StepOutcome, expect_len};
use acrl_reference::Real;
use acrl_reference::algorithm::Setting;

/// The paper's episode length limit.
pub const PAPER_MAX_STEPS: u32 = 5000;

/// How the time limit ends an episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimeLimit {
    /// Cut the episode, bootstrapping from the real s′ (RLPark).
    Truncate,
    /// Treat the cut as a terminal state (zero features).
    Terminate,
}

/// The mountain car task.
#[derive(Clone, Debug)]
pub struct MountainCar<R> {
    state: [R; 2],
    max_steps: u32,
    time_limit: TimeLimit,
    episode_steps: u32,
}

impl<R: Real> MountainCar<R> {
    /// The start state (−0.5, 0).
    pub fn start() -> [R; 2] {
        [R::from_f64(-0.5), R::ZERO]
    }

    /// The paper's car: 5,000-step limit, truncating as RLPark does.
    pub fn paper() -> Self {
        Self::new(PAPER_MAX_STEPS, TimeLimit::Truncate)
    }

    /// A car whose episodes are cut after `max_steps` steps.
    pub fn new(max_steps: u32, time_limit: TimeLimit) -> Self {
        Self {
            state: Self::start(),
            max_steps,
            time_limit,
            episode_steps: 0,
        }
    }

    /// Position and velocity.
    pub fn state(&self) -> [R; 2] {
        self.state
    }

    /// The dynamics of one step from `state` under action `a`, RLPark's order.
    pub fn dynamics(state: [R; 2], a: R) -> [R; 2] {
        let [p, v] = state;
        let (p_min, p_max) = (R::from_f64(-1.2), R::from_f64(0.6));
        let v_max = R::from_f64(0.07);
        let throttle = a.clamp_to(-R::ONE, R::ONE);
        let v = ((v + R::from_f64(0.001) * throttle)
            - R::from_f64(0.0025) * (R::from_f64(3.0) * p).cos())
        .clamp_to(-v_max, v_max);
        let p = p + v;
        let v = if p < p_min { R::ZERO } else { v };
        [p.clamp_to(p_min, p_max), v]
    }

    /// Whether `state` is at the goal, p ≥ 0.6.
    pub fn at_goal(state: [R; 2]) -> bool {
        state[0] >= R::from_f64(0.6)
    }
}

impl<R: Real> Environment<R> for MountainCar<R> {
    fn name(&self) -> &'static str {
        "mountain-car"
    }
    fn observation(&self) -> &[R] {
        &self.state
    }
    fn observation_ranges(&self) -> Vec<(R, R)> {
        vec![
            (R::from_f64(-1.2), R::from_f64(0.6)),
            (R::from_f64(-0.07), R::from_f64(0.07)),
        ]
    }
    fn action_range(&self) -> (R, R) {
        (-R::ONE, R::ONE)
    }
    fn setting(&self) -> Setting {
        Setting::StartingState
    }
    fn reset(&mut self) {
        self.state = Self::start();
        self.episode_steps = 0;
    }
    fn step(&mut self, a: R, _ctx: StepContext) -> StepOutcome<R> {
        self.state = Self::dynamics(self.state, a);
        self.episode_steps += 1;
        let goal = Self::at_goal(self.state);
        let cut = !goal && self.episode_steps >= self.max_steps;
        StepOutcome {
            reward: -R::ONE,
            terminal: goal || (cut && self.time_limit == TimeLimit::Terminate),
            truncated: cut && self.time_limit == TimeLimit::Truncate,
        }
    }
    fn set_observation(&mut self, obs: &[R]) -> Result<(), String> {
        expect_len(obs, 2, "mountain-car")?;
        self.state = [obs[0], obs[1]];
        Ok(())
    }
}
