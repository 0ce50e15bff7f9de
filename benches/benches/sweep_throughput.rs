//! Instance-steps per second of a pendulum AC-S sweep batch on the CPU
//! backend with one and with two threads (and on wgpu's fallback adapter,
//! lavapipe, when one opens), in one run, with the ratios.
//!
//! `cargo bench -p acrl-benches --bench sweep_throughput` (add `-- --steps N
//! --instances M` to change the batch). A bench binary rather than criterion:
//! one batch takes seconds, and the figure of merit is a rate. The wgpu
//! learner is compiled before the timed batch.

use acrl_gpu_sweep::backend::{Backend, Instance};
use acrl_gpu_sweep::experiment::{Length, Recording, RunSpec, Task};
use acrl_gpu_sweep::sweep::CpuBackend;
use acrl_reference::TileCoder;
use acrl_reference::agent::AgentConfig;
use acrl_reference::algorithm::Algorithm;
use std::time::Instant;

fn batch(instances: u64, steps: u64) -> Vec<Instance> {
    let tiles: TileCoder<f32> = Task::Pendulum.tile_coder();
    let m = tiles.n_active() as f32;
    (0..instances)
        .map(|index| {
            // A small grid of learning step sizes, as a sweep has.
            let alpha_u = [0.001f32, 0.005][index as usize % 2];
            let agent = AgentConfig::new(
                Algorithm::ACS,
                Task::Pendulum.setting(),
                tiles.n_features(),
                0.75,
                0.1 / m,
                alpha_u / m,
                0.001 / m,
            );
            let spec = RunSpec {
                task: Task::Pendulum,
                agent,
                seed: 1,
                run: index as u32,
                length: Length::Steps(steps),
                recording: Recording {
                    bin_steps: steps.min(10_000),
                },
            };
            Instance { index, spec }
        })
        .collect()
}

/// Runs the batch and returns instance-steps per second.
fn rate(backend: &mut dyn Backend, batch: &[Instance]) -> f64 {
    let start = Instant::now();
    let mut steps = 0u64;
    backend
        .run(batch, &mut |_, result| steps += result.steps, &mut |_| {})
        .expect("the batch runs");
    steps as f64 / start.elapsed().as_secs_f64()
}

fn arg(name: &str, default: u64) -> u64 {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let (instances, steps) = (arg("--instances", 32), arg("--steps", 100_000));
    let work = batch(instances, steps);
    println!("pendulum AC-S, {instances} instances × {steps} steps (f32)");
    let one = rate(&mut CpuBackend::with_threads(1).unwrap(), &work);
    println!("cpu, 1 thread : {one:>12.0} instance-steps/s");
    let two = rate(&mut CpuBackend::with_threads(2).unwrap(), &work);
    println!(
        "cpu, 2 threads: {two:>12.0} instance-steps/s  ({:.2}× one thread)",
        two / one
    );
    match acrl_gpu_sweep::sweep::open_wgpu(Some("fallback")) {
        Ok(mut gpu) => {
            let name = gpu.name();
            // The learner compiles on its first batch (seconds on llvmpipe
            // unless Mesa's shader cache has it): a small batch first keeps
            // the compile out of the timed one.
            let start = Instant::now();
            rate(gpu.as_mut(), &batch(1, 10));
            println!(
                "{name}: compile and warm-up {:.1} s (not timed)",
                start.elapsed().as_secs_f64()
            );
            let lavapipe = rate(gpu.as_mut(), &work);
            println!(
                "{name}: {lavapipe:>12.0} instance-steps/s  ({:.2}× the 2-thread CPU backend, {:.1}× slower)",
                lavapipe / two,
                two / lavapipe
            );
        }
        Err(e) => println!("wgpu fallback adapter: not measured ({e})"),
    }
}
