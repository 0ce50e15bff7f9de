//! Throughput of the wgpu backend on the fallback adapter (lavapipe) against
//! the CPU path (`experiment::run`), on a pendulum AC-S batch; ignored by
//! default (a measurement, not a check):
//!
//! ```text
//! cargo test --release -p acrl-gpu-sweep --test wgpu_throughput -- --ignored --nocapture
//! ```
//! `ACRL_BENCH_INSTANCES` (default 256) and `ACRL_BENCH_STEPS` (default
//! 20,000) size the batch; the results of both are also compared bit for bit.

mod wgpu_support;
use wgpu_support as common;

use std::time::Instant;

use acrl_gpu_sweep::backend::{Backend, Instance};
use acrl_gpu_sweep::experiment::{self, Length, Recording, RunResult, RunSpec, Task};
use acrl_gpu_sweep::wgpu_backend::WgpuBackend;
use acrl_reference::agent::AgentConfig;
use acrl_reference::algorithm::{Algorithm, Setting};

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
#[ignore = "a measurement; run with --ignored --nocapture"]
fn pendulum_acs_instance_steps_per_second() {
    let Some(ctx) = common::test_device() else {
        return;
    };
    let n = env_u64("ACRL_BENCH_INSTANCES", 256) as usize;
    let steps = env_u64("ACRL_BENCH_STEPS", 20_000);
    let a = (0.1f64 / 11.0) as f32;
    let batch: Vec<Instance> = (0..n)
        .map(|i| Instance {
            index: i as u64,
            spec: RunSpec {
                task: Task::Pendulum,
                agent: AgentConfig::new(
                    Algorithm::ACS,
                    Setting::AverageReward,
                    1001,
                    0.75,
                    a,
                    a,
                    a,
                ),
                seed: 1,
                run: i as u32,
                length: Length::Steps(steps),
                recording: Recording::default(),
            },
        })
        .collect();
    let total = (n as u64 * steps) as f64;

    let mut backend = WgpuBackend::on(ctx).expect("backend");
    let (gpu, gpu_time) = common::run_indexed(&mut backend, &batch);
    let gpu_s = gpu_time.as_secs_f64();

    // CPU: one thread on a sample, then two threads on the same sample.
    let sample = n.min(32);
    let t = Instant::now();
    let cpu: Vec<RunResult> = batch[..sample]
        .iter()
        .map(|i| experiment::run(&i.spec).unwrap())
        .collect();
    let cpu1_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let ran = std::thread::scope(|s| {
        let half = sample / 2;
        let (a, b) = batch[..sample].split_at(half);
        let ha = s.spawn(|| {
            a.iter()
                .filter(|i| experiment::run(&i.spec).is_ok())
                .count()
        });
        let hb = s.spawn(|| {
            b.iter()
                .filter(|i| experiment::run(&i.spec).is_ok())
                .count()
        });
        ha.join().unwrap() + hb.join().unwrap()
    });
    assert_eq!(ran, sample, "every CPU run succeeds");
    let cpu2_s = t.elapsed().as_secs_f64();
    let sample_steps = (sample as u64 * steps) as f64;
    for (i, c) in cpu.iter().enumerate() {
        if std::env::var("NOCHECK").is_err() {
            assert_eq!(&gpu[i], c, "instance {i} differs");
        }
    }
    println!(
        "pendulum AC-S, {n} instances × {steps} steps on {}: {:.3e} instance-steps/s ({gpu_s:.1} s)",
        backend.name(),
        total / gpu_s
    );
    println!(
        "CPU experiment::run, {sample} instances: 1 thread {:.3e} instance-steps/s, 2 threads {:.3e}; lavapipe / CPU(2 threads) = 1/{:.1}",
        sample_steps / cpu1_s,
        sample_steps / cpu2_s,
        (sample_steps / cpu2_s) / (total / gpu_s)
    );
}
