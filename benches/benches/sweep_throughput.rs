//! Instance-steps per second of sweep batches on the CPU backend with one
//! and with two threads, and on wgpu's fallback adapter (lavapipe) when one
//! opens, in one run, with the ratios. Three workloads, the shapes of the
//! paper's Fig. 1 sweeps: pendulum AC-S, pendulum INAC (dense natural-
//! gradient passes) and mountain car AC-S (episodes).
//!
//! `cargo bench -p acrl-benches --bench sweep_throughput` (add `-- --steps N
//! --instances M --episodes E` to change the batches, `--only NAME` for one
//! workload, `--no-gpu` to skip lavapipe). A bench binary rather than
//! criterion: one batch takes seconds, and the figure of merit is a rate.
//! The wgpu learner is compiled before the timed batch.
//!
//! To compare with an earlier engine in the same run, `scripts/throughput-vs.sh
//! REV` builds this same file against commit REV's library and runs the two
//! interleaved.

use acrl_gpu_sweep::backend::{Backend, Instance};
use acrl_gpu_sweep::experiment::{Length, Recording, RunSpec, Task};
use acrl_gpu_sweep::sweep::CpuBackend;
use acrl_reference::TileCoder;
use acrl_reference::agent::AgentConfig;
use acrl_reference::algorithm::Algorithm;
use std::time::Instant;

/// One batch shape.
struct Workload {
    name: &'static str,
    task: Task,
    algorithm: Algorithm,
    /// Used by the lavapipe comparison (its kernel runs AC-S fastest).
    on_gpu: bool,
}

const WORKLOADS: [Workload; 3] = [
    Workload {
        name: "pendulum-acs",
        task: Task::Pendulum,
        algorithm: Algorithm::ACS,
        on_gpu: true,
    },
    Workload {
        name: "pendulum-inac",
        task: Task::Pendulum,
        algorithm: Algorithm::INAC,
        on_gpu: false,
    },
    Workload {
        name: "mountain-car-acs",
        task: Task::MountainCar,
        algorithm: Algorithm::ACS,
        on_gpu: false,
    },
];

/// `instances` runs of `w`, over a small grid of step sizes as a sweep has
/// (values near the paper's best, so that most runs learn rather than
/// diverge at once), λ = 0.75.
fn batch(w: &Workload, instances: u64, steps: u64, episodes: u64) -> Vec<Instance> {
    let tiles: TileCoder<f32> = w.task.tile_coder();
    let m = tiles.n_active() as f32;
    (0..instances)
        .map(|index| {
            let alpha_u = [0.001f32, 0.005][index as usize % 2];
            let alpha_r = if w.task == Task::Pendulum { 0.001 } else { 0.0 };
            let alpha_v = if w.algorithm.is_natural() { 0.005 } else { 0.1 };
            let mut agent = AgentConfig::new(
                w.algorithm,
                w.task.setting(),
                tiles.n_features(),
                0.75,
                alpha_v / m,
                alpha_u / m,
                alpha_r / m,
            );
            if w.algorithm.is_natural() {
                agent.alpha_w = alpha_v / m;
            }
            let (length, bin_steps) = match w.task {
                Task::Pendulum => (Length::Steps(steps), steps.min(10_000)),
                _ => (Length::Episodes(episodes), 10_000),
            };
            let spec = RunSpec {
                task: w.task,
                agent,
                seed: 1,
                run: index as u32,
                length,
                recording: Recording { bin_steps },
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

fn arg(name: &str) -> Option<String> {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .cloned()
}

fn number(name: &str, default: u64) -> u64 {
    arg(name).and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn main() {
    let instances = number("--instances", 32);
    let steps = number("--steps", 100_000);
    let episodes = number("--episodes", 20);
    let only = arg("--only");
    let no_gpu = std::env::args().any(|a| a == "--no-gpu");
    if let Some(name) = &only
        && !WORKLOADS.iter().any(|w| w.name == name)
    {
        let names: Vec<_> = WORKLOADS.iter().map(|w| w.name).collect();
        eprintln!("--only: no workload `{name}`; there are {names:?}");
        std::process::exit(2);
    }
    for w in WORKLOADS
        .iter()
        .filter(|w| only.as_deref().is_none_or(|o| o == w.name))
    {
        let work = batch(w, instances, steps, episodes);
        let length = match w.task {
            Task::Pendulum => format!("{steps} steps"),
            _ => format!("{episodes} episodes"),
        };
        println!("{}: {instances} instances × {length} (f32)", w.name);
        let one = rate(&mut CpuBackend::with_threads(1).unwrap(), &work);
        println!("  cpu, 1 thread : {one:>12.0} instance-steps/s");
        let two = rate(&mut CpuBackend::with_threads(2).unwrap(), &work);
        println!(
            "  cpu, 2 threads: {two:>12.0} instance-steps/s  ({:.2}× one thread)",
            two / one
        );
        if !w.on_gpu || no_gpu {
            continue;
        }
        // ACRL_TEST_ADAPTER (`--adapter`'s spelling) for a hardware adapter.
        let adapter = std::env::var("ACRL_TEST_ADAPTER").unwrap_or_else(|_| "fallback".into());
        match acrl_gpu_sweep::sweep::open_wgpu(Some(&adapter)) {
            Ok(mut gpu) => {
                let name = gpu.name();
                // The learner compiles on its first batch (seconds on
                // llvmpipe unless Mesa's shader cache has it): a small batch
                // first keeps the compile out of the timed one.
                let start = Instant::now();
                rate(gpu.as_mut(), &batch(w, 1, 10, 1));
                println!(
                    "  {name}: compile and warm-up {:.1} s (not timed)",
                    start.elapsed().as_secs_f64()
                );
                let lavapipe = rate(gpu.as_mut(), &work);
                println!(
                    "  {name}: {lavapipe:>12.0} instance-steps/s  ({:.2}× the 2-thread CPU backend)",
                    lavapipe / two,
                );
            }
            Err(e) if std::env::var_os("ACRL_TEST_ADAPTER").is_some() => {
                eprintln!("ACRL_TEST_ADAPTER={adapter}: {e}");
                std::process::exit(2);
            }
            Err(e) => println!("  wgpu fallback adapter: not measured ({e})"),
        }
    }
}
