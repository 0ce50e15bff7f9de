//! The algorithms learn the paper's tasks (issue 2's acceptance runs):
//! - RLPark's own unit-test setting for the pendulum: average-reward AC-S,
//!   λ = 0.5, α_v = 0.1/11, α_u = 0.05/11, α_r = 0.01, RLPark's policy
//!   (ε = 1e-7) and trace threshold (1e-8), 50 episodes of 5,000 steps from
//!   θ = π/2, traces cleared at each episode start. RLPark's test asks for
//!   more than 0.75 reward per step in the last episode.
//! - AC-S on mountain car (γ = 1, starting state, 5,000-step limit) brings the
//!   mean length of episodes 91–100 below 1,000 steps.

use acrl_envs::{Environment, Pendulum, StepContext};
use acrl_gpu_sweep::experiment::{Length, Recording, RunSpec, Task, run};
use acrl_reference::agent::{Agent, AgentConfig, Transition};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::policy::PolicyParams;
use acrl_reference::rng::{DrawKey, Stream, gaussian};
use acrl_reference::{Real, TileCoder};

fn rlpark_pendulum_last_episode<R: Real>(seed: u32) -> f64 {
    let tiles: TileCoder<R> = Task::Pendulum.tile_coder();
    let m = R::from_f64(tiles.n_active() as f64);
    let mut cfg = AgentConfig::new(
        Algorithm::ACS,
        Setting::AverageReward,
        tiles.n_features(),
        R::from_f64(0.5),
        R::from_f64(0.1) / m,
        R::from_f64(0.05) / m,
        R::from_f64(0.01),
    );
    cfg.policy = PolicyParams::rlpark();
    cfg.trace_threshold = R::from_f64(1e-8);
    let mut agent = Agent::new(cfg).unwrap();
    let mut env = Pendulum::<R>::new(None);
    let mut t = 0u32;
    let mut last = 0.0;
    for _episode in 0..50 {
        env.reset();
        agent.begin_episode();
        let mut x = tiles.active(env.observation());
        let mut total = 0.0;
        for _ in 0..5000 {
            let key = DrawKey {
                seed,
                run: 0,
                step: t,
                stream: Stream::Action as u32,
            };
            let a = agent.policy(&x).sample(gaussian::<R>(key));
            let out = env.step(
                a,
                StepContext {
                    seed,
                    run: 0,
                    step: t,
                },
            );
            let x_next = tiles.active(env.observation());
            let report = agent.update(&Transition {
                x: &x,
                a,
                r: out.reward,
                x_next: Some(&x_next),
            });
            assert!(report.diverged.is_none(), "diverged at step {t}");
            total += out.reward.to_f64();
            x = x_next;
            t += 1;
        }
        last = total / 5000.0;
    }
    last
}

#[test]
fn rlpark_unit_test_setting_swings_the_pendulum_up() {
    for seed in [1, 2] {
        let (r32, r64) = (
            rlpark_pendulum_last_episode::<f32>(seed),
            rlpark_pendulum_last_episode::<f64>(seed),
        );
        println!("seed {seed}: last episode's reward per step {r32:.4} (f32), {r64:.4} (f64)");
        assert!(r32 > 0.75 && r64 > 0.75, "RLPark's threshold is 0.75");
    }
}

#[test]
fn acs_learns_mountain_car_within_100_episodes() {
    let tiles: TileCoder<f32> = Task::MountainCar.tile_coder();
    let m = tiles.n_active() as f32;
    // τ = 4 (λ = 0.75), α_v = 0.1/11, α_u = 0.001/11: `acrl run`'s defaults
    // for mountain car.
    let agent = AgentConfig::new(
        Algorithm::ACS,
        Setting::StartingState,
        tiles.n_features(),
        0.75,
        0.1 / m,
        0.001 / m,
        0.0,
    );
    for seed in [1, 2] {
        let spec = RunSpec {
            task: Task::MountainCar,
            agent,
            seed,
            run: 0,
            length: Length::Episodes(100),
            recording: Recording::default(),
        };
        let result = run(&spec).unwrap();
        assert!(result.diverged.is_none());
        let lengths: Vec<u64> = result.episodes.iter().map(|e| e.steps).collect();
        let late = lengths[90..].iter().sum::<u64>() as f64 / 10.0;
        let early = lengths[..10].iter().sum::<u64>() as f64 / 10.0;
        println!("seed {seed}: mean episode length, episodes 1–10: {early:.0}, 91–100: {late:.0}");
        assert!(late < 1000.0, "episodes 91–100 average {late} steps");
    }
}
