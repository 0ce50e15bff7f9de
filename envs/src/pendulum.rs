//! The pendulum swing-up of the paper's Section V, as RLPark's `SwingPendulum`.
//!
//! ## Description
//! A pendulum on a motorised pivot must be swung up and balanced upright.
//! θ = 0 is upright; θ = ±π hangs down. Average-reward setting.
//!
//! ## Dynamics (one step, RLPark `SwingPendulum.update`)
//! ```text
//! τ   = clip(a, −2, 2)
//! acc = (−0.01·ω + (m·g·l)·sin θ) + τ          m = l = 1, g = 9.8
//! ω   ← clip(ω + acc, −ω_max, ω_max)            ω_max = (π/4)/0.01 ≈ 78.54
//! θ   ← θ + ω·0.01                              (the new ω)
//! if θ ≥ π: θ ← θ − 2π;  if θ < −π: θ ← θ + 2π  (once each)
//! ```
//! The velocity step is **not** multiplied by the time step (RLPark's code,
//! which is what makes the paper's ±78.54 bound meaningful); the −0.01·ω term
//! is the time step times ω, as RLPark writes it.
//!
//! | | |
//! |---|---|
//! | observation | (θ, ω) ∈ [−π, π] × [−78.54, 78.54] |
//! | action | torque, clipped to [−2, 2] |
//! | reward | cos θ of the new state, in [−1, 1] |
//! | start | θ = π/2 (horizontal), ω = 0 |
//! | reset | every `reset_period` steps (paper: 1,000) the step at t with t mod 1000 = 0 ignores its action and moves to the start state with reward cos(π/2) ≈ 6.1e-17; it is an ordinary transition (RLPark's `SwingPendulumWithReset`) |
//! | termination | never |

use crate::{Environment, StepContext, StepOutcome, expect_len};
use acrl_reference::Real;
use acrl_reference::algorithm::Setting;

/// The paper's reset period, in steps.
pub const PAPER_RESET_PERIOD: u64 = 1000;

/// The pendulum swing-up task.
#[derive(Clone, Debug)]
pub struct Pendulum<R> {
    state: [R; 2],
    /// sin θ of `state`, when [`Environment::step`] computed it with the
    /// reward's cos θ (one argument reduction for both); `None` after a
    /// reset or `set_observation`.
    sin_theta: Option<R>,
    reset_period: Option<u64>,
    steps: u64,
}

impl<R: Real> Pendulum<R> {
    /// Maximum torque.
    pub fn u_max() -> R {
        R::from_f64(2.0)
    }
    /// The velocity bound (π/4)/0.01.
    pub fn max_velocity() -> R {
        R::from_f64(std::f64::consts::FRAC_PI_4 / 0.01)
    }
    /// The start state (π/2, 0).
    pub fn start() -> [R; 2] {
        [R::from_f64(std::f64::consts::FRAC_PI_2), R::ZERO]
    }

    /// The paper's pendulum: reset every 1,000 steps.
    pub fn paper() -> Self {
        Self::new(Some(PAPER_RESET_PERIOD))
    }

    /// A pendulum re-initialised every `reset_period` steps (`None`: never,
    /// RLPark's plain `SwingPendulum(null)`).
    pub fn new(reset_period: Option<u64>) -> Self {
        Self {
            state: Self::start(),
            sin_theta: None,
            reset_period,
            steps: 0,
        }
    }

    /// θ and ω.
    pub fn state(&self) -> [R; 2] {
        self.state
    }

    /// The dynamics of one step from `state` under action `a`, RLPark's order.
    pub fn dynamics(state: [R; 2], a: R) -> [R; 2] {
        let torque = a.clamp_to(-Self::u_max(), Self::u_max());
        Self::integrate(state, torque, R::from_f64(0.01))
    }

    /// One step with an already clipped `torque` and a velocity damping
    /// coefficient `friction` (RLPark: the time step, 0.01): semi-implicit
    /// Euler, ω first, then θ with the new ω.
    pub fn integrate(state: [R; 2], torque: R, friction: R) -> [R; 2] {
        Self::integrate_with_sin(state, state[0].sin(), torque, friction)
    }

    /// [`Pendulum::integrate`] with sin θ of `state` already computed.
    fn integrate_with_sin(state: [R; 2], sin_theta: R, torque: R, friction: R) -> [R; 2] {
        let [theta, omega] = state;
        let dt = R::from_f64(0.01);
        let mgl = R::from_f64(9.8);
        let pi = R::from_f64(std::f64::consts::PI);
        let two_pi = R::from_f64(std::f64::consts::TAU);
        let acc = (-friction * omega + mgl * sin_theta) + torque;
        let omega = (omega + acc).clamp_to(-Self::max_velocity(), Self::max_velocity());
        let mut theta = theta + omega * dt;
        if theta >= pi {
            theta -= two_pi;
        }
        if theta < -pi {
            theta += two_pi;
        }
        [theta, omega]
    }
}

impl<R: Real> Environment<R> for Pendulum<R> {
    fn name(&self) -> &'static str {
        "pendulum"
    }
    fn observation(&self) -> &[R] {
        &self.state
    }
    fn observation_ranges(&self) -> Vec<(R, R)> {
        let pi = R::from_f64(std::f64::consts::PI);
        vec![(-pi, pi), (-Self::max_velocity(), Self::max_velocity())]
    }
    fn action_range(&self) -> (R, R) {
        (-Self::u_max(), Self::u_max())
    }
    fn setting(&self) -> Setting {
        Setting::AverageReward
    }
    fn reset(&mut self) {
        self.state = Self::start();
        self.sin_theta = None;
    }
    fn step(&mut self, a: R, _ctx: StepContext) -> StepOutcome<R> {
        let reinit = self
            .reset_period
            .is_some_and(|p| self.steps.is_multiple_of(p));
        self.steps += 1;
        self.state = if reinit {
            Self::start()
        } else {
            // `dynamics`, with the sin θ the previous step computed.
            let torque = a.clamp_to(-Self::u_max(), Self::u_max());
            let sin_theta = self.sin_theta.unwrap_or_else(|| self.state[0].sin());
            Self::integrate_with_sin(self.state, sin_theta, torque, R::from_f64(0.01))
        };
        let (sin_theta, cos_theta) = self.state[0].sin_cos();
        self.sin_theta = Some(sin_theta);
        StepOutcome {
            reward: cos_theta,
            terminal: false,
            truncated: false,
        }
    }
    fn set_observation(&mut self, obs: &[R]) -> Result<(), String> {
        expect_len(obs, 2, "pendulum")?;
        self.state = [obs[0], obs[1]];
        self.sin_theta = None;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx(step: u32) -> StepContext {
        StepContext {
            seed: 0,
            run: 0,
            step,
        }
    }

    /// Stepping reuses the sin θ the previous step computed; it must be the
    /// sin of the state stepped from, whatever moved the state in between:
    /// each step equals `dynamics` from the state before it, bit for bit,
    /// across re-initialisations, `set_observation` and `reset`.
    #[test]
    fn steps_follow_the_dynamics_from_the_current_state() {
        let mut env = Pendulum::<f32>::new(Some(50));
        for t in 0..400u32 {
            match t {
                120 => env.set_observation(&[-2.5, 3.0]).unwrap(),
                260 => env.reset(),
                _ => {}
            }
            let before = env.state();
            let a = ((t * 37) % 9) as f32 - 4.0;
            let out = env.step(a, ctx(t));
            let want = if u64::from(t).is_multiple_of(50) {
                Pendulum::<f32>::start()
            } else {
                Pendulum::dynamics(before, a)
            };
            let bits = |s: [f32; 2]| s.map(f32::to_bits);
            assert_eq!(bits(env.state()), bits(want), "step {t}");
            // Real::cos (detmath's), not the inherent f32::cos (the libm's).
            let cos = <f32 as Real>::cos(want[0]);
            assert_eq!(out.reward.to_bits(), cos.to_bits(), "step {t}");
        }
    }
}
