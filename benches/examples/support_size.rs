//! Prints how many trace entries are non-zero on the pendulum, per setting.
use acrl_gpu_sweep::experiment::Task;
use acrl_reference::TileCoder;
use acrl_reference::agent::{Agent, AgentConfig, Transition};
use acrl_reference::algorithm::Algorithm;
use acrl_reference::policy::PolicyParams;
use acrl_reference::rng::{DrawKey, gaussian};

fn main() {
    for (lambda, theta) in [(0.5f32, 1e-8f32), (0.5, 0.0), (0.75, 0.0), (0.97, 0.0)] {
        let tiles: TileCoder<f32> = Task::Pendulum.tile_coder();
        let mut cfg = AgentConfig::new(
            Algorithm::AC,
            Task::Pendulum.setting(),
            1001,
            lambda,
            0.1 / 11.0,
            0.005 / 11.0,
            0.001 / 11.0,
        );
        cfg.policy = PolicyParams::rlpark();
        cfg.trace_threshold = theta;
        let mut agent = Agent::new(cfg).unwrap();
        let mut env = Task::Pendulum.environment::<f32>();
        let ctx = acrl_envs::StepContext {
            seed: 0,
            run: 0,
            step: 0,
        };
        let mut x = tiles.active(env.observation());
        let (mut nz, mut sub, mut n) = (0usize, 0usize, 0usize);
        for t in 0..50_000u32 {
            let a = agent.policy(&x).sample(gaussian(DrawKey {
                seed: 1,
                run: 0,
                step: t,
                stream: 0,
            }));
            let out = env.step(a, ctx);
            let xn = tiles.active(env.observation());
            agent.update(&Transition {
                x: &x,
                a,
                r: out.reward,
                x_next: Some(&xn),
            });
            x = xn;
            if t >= 10_000 {
                let e = &agent.traces().e_mu;
                nz += e.iter().filter(|v| **v != 0.0).count();
                sub += e.iter().filter(|v| **v != 0.0 && v.abs() < 1e-30).count();
                n += 1;
            }
        }
        println!(
            "λ = {lambda}, θ = {theta:e}: mean non-zero e_μ entries {:.0}, below 1e-30: {:.0}",
            nz as f64 / n as f64,
            sub as f64 / n as f64
        );
    }
}
