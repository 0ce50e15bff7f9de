//! A pendulum AC-S learning run with the fast agent, for profilers:
//! `valgrind --tool=callgrind target/release/examples/step_profile [dense|rlpark] [steps]`.
use acrl_gpu_sweep::experiment::Task;
use acrl_reference::TileCoder;
use acrl_reference::agent::{AgentConfig, Transition};
use acrl_reference::algorithm::Algorithm;
use acrl_reference::fast::FastAgent;
use acrl_reference::policy::PolicyParams;
use acrl_reference::rng::{DrawKey, gaussian};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rlpark = args.get(1).is_some_and(|a| a == "rlpark");
    let steps: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let tiles: TileCoder<f32> = Task::Pendulum.tile_coder();
    let mut cfg = AgentConfig::new(
        Algorithm::ACS,
        Task::Pendulum.setting(),
        1001,
        0.5f32,
        0.1 / 11.0,
        0.005 / 11.0,
        0.001 / 11.0,
    );
    if rlpark {
        cfg.policy = PolicyParams::rlpark();
        cfg.trace_threshold = 1e-8;
    }
    let mut agent = FastAgent::new(cfg).unwrap();
    let mut env = Task::Pendulum.environment::<f32>();
    let ctx = acrl_envs::StepContext {
        seed: 0,
        run: 0,
        step: 0,
    };
    let mut x = tiles.active(env.observation());
    let mut xn = Vec::with_capacity(11);
    let start = std::time::Instant::now();
    for t in 0..steps {
        let a = agent.policy(&x).sample(gaussian(DrawKey {
            seed: 1,
            run: 0,
            step: t,
            stream: 0,
        }));
        let out = env.step(a, ctx);
        tiles.active_into(env.observation(), &mut xn);
        let report = agent.update(&Transition {
            x: &x,
            a,
            r: out.reward,
            x_next: Some(&xn),
        });
        assert!(report.diverged.is_none());
        std::mem::swap(&mut x, &mut xn);
    }
    let dt = start.elapsed().as_secs_f64();
    println!(
        "{steps} steps in {dt:.3} s: {:.0} ns per step (env + tiles + agent)",
        dt * 1e9 / steps as f64
    );
}
