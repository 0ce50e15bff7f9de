//! The wgpu backend against `experiment::run` (the CPU path), every bit of
//! every instance's `RunResult`, on the fallback adapter (lavapipe, or the
//! adapter `ACRL_TEST_ADAPTER` names, as `--adapter` spells it): all
//! five algorithms, both tasks in their settings, dense and thresholded
//! traces, step sizes that learn and step sizes that diverge, and runs that
//! cross the per-dispatch loop budget many times.

mod wgpu_support;
use wgpu_support as common;

use acrl_gpu_sweep::backend::{Backend, Guarantee, Instance};
use acrl_gpu_sweep::experiment::{self, Length, Recording, RunSpec, Task};
use acrl_gpu_sweep::wgpu_backend::WgpuBackend;
use acrl_gpu_sweep::wgpu_backend::kernel::steps_per_dispatch;
use acrl_reference::agent::AgentConfig;
use acrl_reference::algorithm::Algorithm;

/// One instance: `task` in its paper setting with `algorithm`, step-size
/// factor `alpha` (divided by the 11 active features, α_v = α_u = α_r
/// scaled as the paper's grid), trace decay `lambda`, threshold `theta`.
fn spec(
    task: Task,
    algorithm: Algorithm,
    alpha: f64,
    lambda: f32,
    theta: f32,
    run: u32,
    length: Length,
) -> RunSpec<f32> {
    let setting = task.setting();
    let a = (alpha / 11.0) as f32;
    let alpha_r = match setting {
        acrl_reference::algorithm::Setting::AverageReward => a,
        acrl_reference::algorithm::Setting::StartingState => 0.0,
    };
    let mut agent = AgentConfig::new(algorithm, setting, 1001, lambda, a, a, alpha_r);
    agent.trace_threshold = theta;
    RunSpec {
        task,
        agent,
        seed: 2012,
        run,
        length,
        recording: Recording { bin_steps: 1000 },
    }
}

/// The CI batch: 5 algorithms × 2 tasks × 4 step sizes × 2 thresholds × 2
/// trace decays × 2 runs = 320 instances, plus a few long ones.
fn instances(steps: u64, long_steps: u64) -> Vec<Instance> {
    let mut specs = Vec::new();
    for algorithm in Algorithm::ALL {
        for task in Task::ALL {
            // 0.01 and 0.1 learn; 1 is the top of the paper's grid; 30 diverges.
            for alpha in [0.01, 0.1, 1.0, 30.0] {
                for theta in [0.0, 1e-8] {
                    for lambda in [0.0, 0.75] {
                        for run in 0..2 {
                            specs.push(spec(
                                task,
                                algorithm,
                                alpha,
                                lambda,
                                theta,
                                run,
                                Length::Steps(steps),
                            ));
                        }
                    }
                }
            }
        }
    }
    // Long runs: the loop budget crossed many times.
    for algorithm in [Algorithm::ACS, Algorithm::INACS] {
        specs.push(spec(
            Task::Pendulum,
            algorithm,
            0.1,
            0.75,
            0.0,
            7,
            Length::Steps(long_steps),
        ));
        specs.push(spec(
            Task::MountainCar,
            algorithm,
            0.01,
            0.75,
            1e-8,
            7,
            Length::Steps(long_steps),
        ));
    }
    // Runs measured in episodes.
    specs.push(spec(
        Task::MountainCar,
        Algorithm::AC,
        1.0,
        0.75,
        0.0,
        9,
        Length::Episodes(3),
    ));
    specs.push(spec(
        Task::MountainCar,
        Algorithm::INAC,
        1.0,
        0.75,
        1e-8,
        9,
        Length::Episodes(3),
    ));
    specs
        .into_iter()
        .enumerate()
        .map(|(index, spec)| Instance {
            index: index as u64,
            spec,
        })
        .collect()
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn every_instance_equals_the_cpu_run_bit_for_bit() {
    let Some(ctx) = common::test_device() else {
        return;
    };
    let steps = env_u64("ACRL_WGPU_TEST_STEPS", 4000);
    let long_steps = env_u64("ACRL_WGPU_TEST_LONG_STEPS", 700_000);
    let batch = instances(steps, long_steps);
    assert!(batch.len() >= 256);
    assert!(long_steps > 10 * steps_per_dispatch() as u64);

    let adapter = ctx.info.name.clone();
    let mut backend = WgpuBackend::on(ctx).expect("backend");
    // Asserted after the count below, so that a hardware adapter
    // (ACRL_TEST_ADAPTER) still reports how many instances match.
    let guarantee = backend.guarantee();
    let (gpu, gpu_time) = common::run_indexed(&mut backend, &batch);

    let start = std::time::Instant::now();
    let mut mismatches = Vec::new();
    let (mut diverged, mut thresholded, mut long) = (0, 0, 0);
    for inst in &batch {
        let cpu = experiment::run(&inst.spec).expect("cpu run");
        let got = &gpu[inst.index as usize];
        if *got != cpu {
            mismatches.push(format!(
                "instance {} ({:?} {:?} α={} λ={} θ={} {:?}): gpu steps {} div {:?} fp {:016x} bins {} eps {}; cpu steps {} div {:?} fp {:016x} bins {} eps {}",
                inst.index, inst.spec.task, inst.spec.agent.algorithm, inst.spec.agent.alpha_v,
                inst.spec.agent.lambda, inst.spec.agent.trace_threshold, inst.spec.length,
                got.steps, got.diverged, got.fingerprint, got.reward_bins.len(), got.episodes.len(),
                cpu.steps, cpu.diverged, cpu.fingerprint, cpu.reward_bins.len(), cpu.episodes.len(),
            ));
        }
        diverged += cpu.diverged.is_some() as usize;
        thresholded += (inst.spec.agent.trace_threshold > 0.0) as usize;
        long += (cpu.steps > 10 * steps_per_dispatch() as u64) as usize;
    }
    let cpu_time = start.elapsed();
    println!(
        "{adapter} ({guarantee:?}): {} instances ({} diverged, {} thresholded, {} longer than 10 dispatches): {} bit-identical; gpu {:.1?}, cpu (1 thread) {:.1?}",
        batch.len(),
        diverged,
        thresholded,
        long,
        batch.len() - mismatches.len(),
        gpu_time,
        cpu_time
    );
    assert_eq!(
        guarantee,
        Guarantee::BitExact,
        "{adapter}: the self-check must find the kernel bit-exact (passthrough with NoContraction, probes equal)"
    );
    assert!(diverged > 0, "the batch must include diverging runs");
    assert!(long > 0, "the batch must include long runs");
    assert!(
        mismatches.is_empty(),
        "{} mismatches:\n{}",
        mismatches.len(),
        mismatches.join("\n")
    );
}
