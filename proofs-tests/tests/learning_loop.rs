//! The learning loop (`acrl_gpu_sweep::experiment`) follows its specification,
//! checked against a loop written here from the paper and the module docs:
//! actions a = z·σ + μ with z from stream 0 at the global step, the
//! environment clips a but the agent's compatible features see it unclipped,
//! terminal s′ has no features, truncation bootstraps, and starting-state
//! episodes clear the traces.

use acrl_envs::StepContext;
use acrl_gpu_sweep::experiment::{Length, Recording, RunSpec, Task, run};
use acrl_reference::agent::{Agent, AgentConfig, Transition};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::rng::{DrawKey, Stream, gaussian};
use acrl_reference::{Real, TileCoder};

fn by_hand<R: Real>(
    task: Task,
    cfg: AgentConfig<R>,
    seed: u32,
    run: u32,
    steps: u32,
) -> (u64, usize, u32) {
    let tiles: TileCoder<R> = task.tile_coder();
    let mut env = task.environment::<R>();
    let mut agent = Agent::new(cfg).unwrap();
    env.reset();
    let mut x = tiles.active(env.observation());
    let mut episodes = 0;
    let mut t = 0;
    while t < steps {
        let pi = agent.policy(&x);
        let z = gaussian::<R>(DrawKey {
            seed,
            run,
            step: t,
            stream: Stream::Action as u32,
        });
        let a = z * pi.sigma + pi.mu;
        let out = env.step(a, StepContext { seed, run, step: t });
        let x_next = (!out.terminal).then(|| tiles.active(env.observation()));
        let report = agent.update(&Transition {
            x: &x,
            a,
            r: out.reward,
            x_next: x_next.as_deref(),
        });
        if report.diverged.is_some() {
            break;
        }
        t += 1;
        if out.terminal || out.truncated {
            episodes += 1;
            env.reset();
            if cfg.setting == Setting::StartingState {
                agent.begin_episode();
            }
            x = tiles.active(env.observation());
        } else {
            x = x_next.unwrap();
        }
    }
    (agent.weights().fingerprint(), episodes, t)
}

fn check<R: Real>(task: Task, algorithm: Algorithm) {
    let tiles: TileCoder<R> = task.tile_coder();
    let m = tiles.n_active() as f64;
    // A large initial σ (σ0 = 3) makes many actions fall outside the
    // environment's action range, so clipping them before the update would show.
    let mut cfg = AgentConfig::new(
        algorithm,
        task.setting(),
        tiles.n_features(),
        R::from_f64(0.75),
        R::from_f64(0.1 / m),
        R::from_f64(0.005 / m),
        R::from_f64(if task == Task::Pendulum {
            0.001 / m
        } else {
            0.0
        }),
    );
    cfg.policy.sigma_scale = R::from_f64(3.0);
    let steps = 12_000;
    let spec = RunSpec {
        task,
        agent: cfg,
        seed: 9,
        run: 4,
        length: Length::Steps(steps as u64),
        recording: Recording { bin_steps: 1000 },
    };
    let result = run(&spec).unwrap();
    let (fingerprint, episodes, done) = by_hand(task, cfg, 9, 4, steps);
    let what = format!("{} {algorithm} {}", task.name(), R::NAME);
    assert_eq!(
        result.fingerprint, fingerprint,
        "{what}: loop differs from its spec"
    );
    assert_eq!(result.episodes.len(), episodes, "{what}");
    assert_eq!(result.steps, done as u64, "{what}");
    println!(
        "{what}: {done} steps, {episodes} episodes, diverged: {:?}",
        result.diverged
    );
}

#[test]
fn learning_loop_follows_its_specification() {
    for task in Task::ALL {
        for algorithm in [Algorithm::AC, Algorithm::INACS] {
            check::<f32>(task, algorithm);
            check::<f64>(task, algorithm);
        }
    }
}
