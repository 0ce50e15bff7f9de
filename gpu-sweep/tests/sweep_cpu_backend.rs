//! The CPU backend gives every instance exactly what `experiment::run` gives,
//! whatever the thread count, and in f64 too.

mod sweep_support;

use std::collections::BTreeMap;

use acrl_gpu_sweep::backend::{Backend, Guarantee, Instance, InstanceF64};
use acrl_gpu_sweep::experiment::{self, RunResult};
use acrl_gpu_sweep::sweep::{CpuBackend, configs, spec};
use sweep_support::*;

fn instances(text: &str) -> (spec::SweepSpec, Vec<configs::SweepConfig>) {
    let s = spec::parse("t.toml", text).unwrap();
    let c = configs::enumerate(&s).unwrap();
    (s, c)
}

fn run_f32(backend: &mut CpuBackend, batch: &[Instance]) -> (BTreeMap<u64, RunResult>, u64) {
    let mut got = BTreeMap::new();
    let mut steps = 0;
    backend
        .run(
            batch,
            &mut |i, r| assert!(got.insert(i.index, r).is_none()),
            &mut |n| steps += n,
        )
        .unwrap();
    (got, steps)
}

#[test]
fn results_equal_the_reference_run_bit_for_bit() {
    let (s, c) = instances(&small_spec(1500));
    let batch: Vec<Instance> = c
        .iter()
        .flat_map(|c| (0..s.runs).map(move |run| (c, run)))
        .map(|(c, run)| Instance {
            index: configs::instance_index(&s, c.id, run),
            spec: c.run_spec(&s, run),
        })
        .collect();
    for threads in [1, 2] {
        let mut backend = CpuBackend::with_threads(threads).unwrap();
        assert_eq!(backend.guarantee(), Guarantee::BitExact);
        let (got, steps) = run_f32(&mut backend, &batch);
        assert_eq!(got.len(), batch.len());
        let mut total = 0;
        for i in &batch {
            let want = experiment::run(&i.spec).unwrap();
            total += want.steps;
            assert!(
                got[&i.index] == want,
                "instance {} differs with {threads} threads",
                i.index
            );
        }
        assert_eq!(steps, total, "progress counts every instance-step");
        assert!(
            got.values().any(|r| r.diverged.is_some()),
            "the grid includes divergent step sizes"
        );
    }
}

#[test]
fn f64_instances_run_too() {
    let (s, c) = instances(&small_spec(500).replace("seed = 7", "seed = 7\nprecision = \"f64\""));
    let batch: Vec<InstanceF64> = (0..4)
        .map(|k| InstanceF64 {
            index: k,
            spec: c[k as usize].run_spec(&s, 0),
        })
        .collect();
    let mut backend = CpuBackend::with_threads(2).unwrap();
    assert!(backend.supports_f64());
    let mut got = BTreeMap::new();
    backend
        .run_f64(
            &batch,
            &mut |i, r| {
                got.insert(i.index, r);
            },
            &mut |_| {},
        )
        .unwrap();
    for i in &batch {
        assert!(got[&i.index] == experiment::run(&i.spec).unwrap());
    }
}

#[test]
fn zero_threads_is_refused() {
    assert!(CpuBackend::with_threads(0).is_err());
}

#[test]
fn one_and_two_threads_write_identical_files() {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(1000));
    let spec = spec.to_str().unwrap();
    let one = dir.path().join("one");
    let two = dir.path().join("two");
    acrl_ok(&sweep_args(
        spec,
        one.to_str().unwrap(),
        &["--threads", "1"],
    ));
    acrl_ok(&sweep_args(
        spec,
        two.to_str().unwrap(),
        &["--threads", "2"],
    ));
    assert_same_results(&one, &two);
}
