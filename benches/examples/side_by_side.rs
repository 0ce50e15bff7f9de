//! acrl's half of the side-by-side timing against RLPark
//! (`scripts/rlpark-side-by-side.sh`, docs/performance.md): AC-S on the
//! paper's pendulum with RLPark's configuration (λ = 0.5, γ = 1, α_v =
//! 0.1/11, α_u = 0.005/11, α_r = 0.001/11, σ0 = 1, ε = 1e-7, trace threshold
//! 1e-8; ten 10×10 tilings and a bias), timed the way the Java driver in
//! docs/performance.md times RLPark:
//! - **whole loop**: policy, Gaussian draw, pendulum, tile coder and update,
//!   per step, as `acrl run` and the sweeps' CPU backend run them (the
//!   experiment module's loop: `learning_step_drawn`, the draws made a block
//!   of eight steps ahead by `ActionDraws`), after as many steps of
//!   JIT-equivalent warm-up;
//! - **agent step**: a fresh agent fed the transitions recorded from such a
//!   run, each step the update, the policy at s′ and the action's draw (what
//!   RLPark's `ActorCritic.step` does; the draw again through
//!   `ActionDraws`).
//!
//! Prints `NAME_cpu_ns VALUE` lines (thread CPU time per step), in f32 (what
//! sweeps use) and f64 (RLPark's precision).
//!
//! `cargo run --release -p acrl-benches --example side_by_side [STEPS]`
use std::hint::black_box;

use acrl_gpu_sweep::experiment::{ActionDraws, Task, learning_step_drawn};
use acrl_reference::Real;
use acrl_reference::agent::{AgentConfig, Transition};
use acrl_reference::algorithm::Algorithm;
use acrl_reference::fast::FastAgent;
use acrl_reference::policy::PolicyParams;
use cpu_time::ThreadTime;

fn agent<R: Real>() -> FastAgent<R> {
    let mut cfg = AgentConfig::new(
        Algorithm::ACS,
        Task::Pendulum.setting(),
        1001,
        R::from_f64(0.5),
        R::from_f64(0.1 / 11.0),
        R::from_f64(0.005 / 11.0),
        R::from_f64(0.001 / 11.0),
    );
    cfg.policy = PolicyParams::rlpark();
    cfg.trace_threshold = R::from_f64(1e-8);
    FastAgent::new(cfg).expect("a valid configuration")
}

/// One recorded transition: x, a, r, x′.
struct Recorded<R> {
    x: Vec<u32>,
    a: R,
    r: R,
    x_next: Vec<u32>,
}

/// `steps` steps of the whole loop from a fresh agent and pendulum, each
/// transition copied into `record` when given (so the timed runs copy
/// nothing); the thread CPU time they took, in ns.
fn whole_loop<R: Real>(steps: u64, run: u32, mut record: Option<&mut Vec<Recorded<R>>>) -> f64 {
    let mut agent = agent::<R>();
    let mut env = Task::Pendulum.environment::<R>();
    let tiles = Task::Pendulum.tile_coder::<R>();
    let mut x = tiles.active(env.observation());
    let mut x_next = Vec::with_capacity(x.len());
    let mut draws = ActionDraws::new(1, run);
    let start = ThreadTime::now();
    for t in 0..steps {
        let z = draws.at(t);
        let done =
            learning_step_drawn(&mut agent, &mut *env, &tiles, &x, &mut x_next, 1, run, t, z);
        assert!(done.report.diverged.is_none(), "the timing run diverged");
        if let Some(out) = record.as_deref_mut() {
            out.push(Recorded {
                x: x.clone(),
                a: done.action,
                r: done.outcome.reward,
                x_next: x_next.clone(),
            });
        }
        std::mem::swap(&mut x, &mut x_next);
    }
    start.elapsed().as_nanos() as f64
}

fn measure<R: Real>(steps: u64, label: &str) {
    // Warm-up (caches, branch predictors, CPU frequency), as long as the
    // timed run, like the Java driver's JIT warm-up.
    whole_loop::<R>(steps, 0, None);
    let loop_ns = whole_loop::<R>(steps, 1, None);
    let mut recorded = Vec::with_capacity(steps as usize);
    whole_loop::<R>(steps, 2, Some(&mut recorded));

    let mut fresh = agent::<R>();
    let mut draws = ActionDraws::new(1, 3);
    let start = ThreadTime::now();
    for (t, s) in recorded.iter().enumerate() {
        let report = fresh.update(&Transition {
            x: &s.x,
            a: s.a,
            r: s.r,
            x_next: Some(&s.x_next),
        });
        let pi = fresh.policy(&s.x_next);
        black_box((report, pi.sample(draws.at(t as u64))));
    }
    let step_ns = start.elapsed().as_nanos() as f64;
    println!("whole_loop_{label}_cpu_ns {:.1}", loop_ns / steps as f64);
    println!("agent_step_{label}_cpu_ns {:.1}", step_ns / steps as f64);
}

fn main() {
    let steps: u64 = match std::env::args().nth(1) {
        None => 1_000_000,
        Some(s) => s.parse().unwrap_or_else(|_| {
            eprintln!("side_by_side: STEPS must be a whole number, got `{s}`");
            std::process::exit(2)
        }),
    };
    measure::<f32>(steps, "f32");
    measure::<f64>(steps, "f64");
}
