//! Replaying an agent trace through `acrl-crosscheck`.
//!
//! - `crosscheck_replay/<rule>/100000`: a 100,000-step AC trace of mountain
//!   car (the reference's own learning run, λ = 0.9, cut after 400 steps,
//!   1,001 features, every value reported), held in memory, checked under
//!   the fixed tolerance and under the envelope with K = 4, 8 and 16
//!   randomised-rounding replays (the default is 8). The envelope's
//!   replays run on every core (`std::thread::available_parallelism`).
//!
//! `cargo bench -p acrl-benches --bench crosscheck_replay` (about ten
//! minutes on two cores: each sample is one whole replay).

use acrl_crosscheck::{Envelope, Options, check_reader};
use acrl_envs::TimeLimit;
use acrl_gpu_sweep::crosscheck::recorder::{AgentRun, RunEnv, agent_trace};
use acrl_gpu_sweep::experiment::Task;
use acrl_reference::agent::AgentConfig;
use acrl_reference::algorithm::{Algorithm, Setting};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::time::Duration;

const STEPS: u64 = 100_000;

fn trace() -> Vec<u8> {
    let n = Task::MountainCar.tile_coder::<f64>().n_features();
    let cfg = AgentConfig::<f64>::new(
        Algorithm::AC,
        Setting::StartingState,
        n,
        0.9,
        0.1 / 11.0,
        0.001 / 11.0,
        0.0,
    );
    let run = AgentRun {
        env: RunEnv::MountainCar {
            max_steps: 400,
            time_limit: TimeLimit::Truncate,
        },
        cfg,
        seed: 1,
        run: 0,
        steps: STEPS,
    };
    let mut out = Vec::new();
    agent_trace(&run, &mut out).expect("trace");
    out
}

fn bench(c: &mut Criterion) {
    let text = trace();
    let mut g = c.benchmark_group("crosscheck_replay");
    g.sample_size(10).measurement_time(Duration::from_secs(60));
    let fixed = Options {
        fixed: true,
        ..Options::default()
    };
    g.bench_with_input(BenchmarkId::new("fixed", STEPS), &fixed, |b, opts| {
        b.iter(|| check_reader("t", text.as_slice(), opts).expect("replay"))
    });
    for replays in [4, 8, 16] {
        let opts = Options {
            envelope: Envelope {
                replays,
                ..Envelope::default()
            },
            ..Options::default()
        };
        g.bench_with_input(
            BenchmarkId::new(format!("envelope-k{replays}"), STEPS),
            &opts,
            |b, opts| b.iter(|| check_reader("t", text.as_slice(), opts).expect("replay")),
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
