//! One learning step of the reference agent on the paper's pendulum
//! (1001 features, 11 active, λ = 0.5), per algorithm and precision, with and
//! without RLPark's 1e-8 trace threshold; and a whole 10,000-step run.
//!
//! `cargo bench -p acrl-benches --bench agent_step`

use acrl_gpu_sweep::experiment::{Length, Recording, RunSpec, Task, run};
use acrl_reference::agent::{Agent, AgentConfig, Transition};
use acrl_reference::algorithm::Algorithm;
use acrl_reference::rng::{DrawKey, Stream, gaussian};
use acrl_reference::{Real, TileCoder};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn config<R: Real>(algorithm: Algorithm, threshold: f64) -> AgentConfig<R> {
    let tiles: TileCoder<R> = Task::Pendulum.tile_coder();
    let m = tiles.n_active() as f64;
    let mut cfg = AgentConfig::new(
        algorithm,
        Task::Pendulum.setting(),
        tiles.n_features(),
        R::from_f64(0.5),
        R::from_f64(0.1 / m),
        R::from_f64(0.01 / m),
        R::from_f64(0.01 / m),
    );
    cfg.trace_threshold = R::from_f64(threshold);
    cfg
}

/// A recorded stream of pendulum features and rewards to replay, so the
/// benchmark times the agent's update alone.
fn transitions<R: Real>(n: usize) -> Vec<(Vec<u32>, R, R, Vec<u32>)> {
    let tiles: TileCoder<R> = Task::Pendulum.tile_coder();
    let mut env = Task::Pendulum.environment::<R>();
    let ctx = acrl_envs::StepContext {
        seed: 0,
        run: 0,
        step: 0,
    };
    let mut x = tiles.active(env.observation());
    (0..n)
        .map(|t| {
            let z = gaussian::<R>(DrawKey {
                seed: 1,
                run: 0,
                step: t as u32,
                stream: Stream::Action as u32,
            });
            let out = env.step(z, ctx);
            let x_next = tiles.active(env.observation());
            let step = (x.clone(), z, out.reward, x_next.clone());
            x = x_next;
            step
        })
        .collect()
}

fn bench_step<R: Real>(c: &mut Criterion) {
    let data = transitions::<R>(4096);
    let mut group = c.benchmark_group(format!("pendulum_step_{}", R::NAME));
    for threshold in [0.0, 1e-8] {
        for algorithm in Algorithm::ALL {
            let id = BenchmarkId::new(
                algorithm.name(),
                if threshold > 0.0 {
                    "threshold-1e-8"
                } else {
                    "dense"
                },
            );
            group.bench_function(id, |b| {
                let mut agent = Agent::new(config::<R>(algorithm, threshold)).unwrap();
                let mut i = 0;
                b.iter(|| {
                    let (x, a, r, x_next) = &data[i % data.len()];
                    i += 1;
                    black_box(agent.update(&Transition {
                        x,
                        a: *a,
                        r: *r,
                        x_next: Some(x_next),
                    }))
                });
            });
        }
    }
    group.finish();
}

fn bench_run(c: &mut Criterion) {
    let mut group = c.benchmark_group("pendulum_run_10k_steps");
    group.sample_size(10);
    let spec = RunSpec {
        task: Task::Pendulum,
        agent: config::<f32>(Algorithm::ACS, 0.0),
        seed: 1,
        run: 0,
        length: Length::Steps(10_000),
        recording: Recording::default(),
    };
    group.bench_function("AC-S_f32", |b| b.iter(|| black_box(run(&spec).unwrap())));
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_step::<f32>(c);
    bench_step::<f64>(c);
    bench_run(c);
}

criterion_group!(agent_step, benches);
criterion_main!(agent_step);
