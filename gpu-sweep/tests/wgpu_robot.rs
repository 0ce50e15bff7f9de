//! The robot learner (robot_kernel.wgsl) against `experiment::run` (the CPU
//! path), every bit of every instance's `RunResult`, on the fallback adapter
//! (lavapipe): the paper's agent across the suspended → ground switch, both
//! cycle times (250 ms runs cross the per-dispatch loop budget every 22
//! steps), all five algorithms with dense and thresholded traces, and runs
//! that diverge.

mod wgpu_support;
use wgpu_support as common;

use acrl_envs::robot::Contact;
use acrl_gpu_sweep::backend::{Backend, Guarantee, Instance};
use acrl_gpu_sweep::experiment::{self, Length, Recording, RobotTask, RunSpec, Task};
use acrl_gpu_sweep::robot::learn::paper_agent;
use acrl_gpu_sweep::wgpu_backend::WgpuBackend;
use acrl_reference::algorithm::Algorithm;

fn robot(cycle_ms: u32, contact: Contact, ground_after: Option<u64>) -> Task {
    Task::Robot(RobotTask {
        cycle_ms,
        contact,
        ground_after,
    })
}

fn instances() -> Vec<RunSpec<f32>> {
    let mut specs = Vec::new();
    let base = |task, run, episodes| RunSpec {
        task,
        agent: paper_agent::<f32>(),
        seed: 1,
        run,
        length: Length::Episodes(episodes),
        recording: Recording { bin_steps: 100 },
    };
    // The paper's transition, switched early; and the cycle experiment.
    for run in 0..4 {
        specs.push(base(robot(10, Contact::Suspended, Some(12)), run, 30));
    }
    for run in 0..2 {
        specs.push(base(robot(250, Contact::Ground, None), run, 30));
    }
    // Every algorithm, thresholded and dense, and step sizes that diverge.
    for algorithm in Algorithm::ALL {
        for theta in [0.0, 1e-8] {
            for alpha_u in [0.1f32, 30.0] {
                let mut s = base(robot(10, Contact::Ground, None), 7, 12);
                s.agent.algorithm = algorithm;
                s.agent.sigma_scaling = algorithm.default_sigma_scaling();
                s.agent.trace_threshold = theta;
                s.agent.alpha_u = alpha_u / 51.0;
                s.agent.alpha_w = 0.1 / 51.0;
                if algorithm == Algorithm::A {
                    s.agent.alpha_v = 0.0;
                }
                s.length = Length::Steps(60);
                specs.push(s);
            }
        }
    }
    specs
}

#[test]
fn every_robot_instance_equals_the_cpu_run_bit_for_bit() {
    let Some(ctx) = common::test_device() else {
        return;
    };
    let batch: Vec<Instance> = instances()
        .into_iter()
        .enumerate()
        .map(|(k, spec)| Instance {
            index: k as u64,
            spec,
        })
        .collect();
    let mut backend = WgpuBackend::on(ctx).expect("backend");
    assert_eq!(backend.guarantee(), Guarantee::BitExact);
    let (gpu, gpu_time) = common::run_indexed(&mut backend, &batch);
    let (mut mismatches, mut diverged, mut switched, mut steps) = (Vec::new(), 0, 0, 0);
    for inst in &batch {
        let cpu = experiment::run(&inst.spec).expect("cpu run");
        let got = &gpu[inst.index as usize];
        if *got != cpu {
            mismatches.push(format!(
                "instance {} ({:?} {:?} θ={} α_u={}): gpu steps {} div {:?} fp {:016x} eps {}; cpu steps {} div {:?} fp {:016x} eps {}",
                inst.index, inst.spec.task, inst.spec.agent.algorithm,
                inst.spec.agent.trace_threshold, inst.spec.agent.alpha_u,
                got.steps, got.diverged, got.fingerprint, got.episodes.len(),
                cpu.steps, cpu.diverged, cpu.fingerprint, cpu.episodes.len(),
            ));
        }
        diverged += usize::from(cpu.diverged.is_some());
        if let Task::Robot(RobotTask {
            ground_after: Some(n),
            ..
        }) = inst.spec.task
        {
            switched += usize::from(cpu.episodes.len() as u64 > n);
        }
        steps += cpu.steps;
    }
    println!(
        "{} robot instances ({diverged} diverged, {switched} switched to the ground, {steps} steps): {} bit-identical; gpu {gpu_time:.1?}",
        batch.len(),
        batch.len() - mismatches.len()
    );
    assert!(diverged > 0, "the batch must include diverging runs");
    assert!(switched > 0, "the batch must cross the contact switch");
    assert!(
        mismatches.is_empty(),
        "{} mismatches:\n{}",
        mismatches.len(),
        mismatches.join("\n")
    );
}
