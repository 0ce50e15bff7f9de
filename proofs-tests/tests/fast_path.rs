//! The fast agent (`acrl_reference::fast`) gives the reference agent's bits:
//! whole learning runs of all five algorithms, on both tasks (so both
//! settings), in f32 and f64, dense and with RLPark's 1e-8 trace threshold
//! (sparse traces), with step sizes that learn and step sizes that diverge.
//! Equality is `RunResult`'s bitwise equality: every curve value, the
//! divergence step and the FNV fingerprint of every final weight.

use acrl_gpu_sweep::experiment::{
    Implementation, Length, Recording, RunSpec, Task, run_with_progress,
};
use acrl_reference::agent::AgentConfig;
use acrl_reference::algorithm::Algorithm;
use acrl_reference::{Real, TileCoder};

fn spec<R: Real>(
    task: Task,
    algorithm: Algorithm,
    threshold: f64,
    factors: (f64, f64),
) -> RunSpec<R> {
    let tiles: TileCoder<R> = task.tile_coder();
    let m = tiles.n_active() as f64;
    let (alpha_v, alpha_u) = factors;
    let mut agent = AgentConfig::new(
        algorithm,
        task.setting(),
        tiles.n_features(),
        R::from_f64(0.75),
        R::from_f64(alpha_v / m),
        R::from_f64(alpha_u / m),
        R::from_f64(if task == Task::Pendulum {
            0.01 / m
        } else {
            0.0
        }),
    );
    agent.trace_threshold = R::from_f64(threshold);
    let length = match task {
        Task::Pendulum => Length::Steps(30_000),
        Task::MountainCar => Length::Episodes(3),
    };
    RunSpec {
        task,
        agent,
        seed: 2012,
        run: 5,
        length,
        recording: Recording { bin_steps: 1000 },
    }
}

fn check<R: Real>() {
    let (mut compared, mut diverged) = (0, 0);
    for task in Task::ALL {
        for algorithm in Algorithm::ALL {
            for threshold in [0.0, 1e-8] {
                for factors in [(0.1, 0.01), (1.0, 1.0)] {
                    let s = spec::<R>(task, algorithm, threshold, factors);
                    let reference =
                        run_with_progress(&s, Implementation::Reference, &mut |_| {}).unwrap();
                    let fast = run_with_progress(&s, Implementation::Fast, &mut |_| {}).unwrap();
                    assert_eq!(
                        reference,
                        fast,
                        "{} {} {} threshold {threshold} factors {factors:?}: fast path differs",
                        R::NAME,
                        task.name(),
                        algorithm
                    );
                    compared += 1;
                    diverged += reference.diverged.is_some() as usize;
                }
            }
        }
    }
    println!(
        "{}: {compared} runs bit-identical, {diverged} of them diverged",
        R::NAME
    );
    assert!(
        diverged > 0 && diverged < compared,
        "both learning and diverging runs are covered"
    );
}

#[test]
fn fast_agent_equals_reference_bit_for_bit_f32() {
    check::<f32>();
}

#[test]
fn fast_agent_equals_reference_bit_for_bit_f64() {
    check::<f64>();
}
