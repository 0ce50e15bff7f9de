//! The measured gap: when a backend cannot promise bit-exact results (the
//! wgpu backend on an adapter without SPIR-V passthrough, or one whose
//! self-check failed), a sample of the instances it ran is run again on the
//! CPU and the largest difference, in ULPs of f32, is reported.

use std::collections::BTreeMap;

use serde::Serialize;

use super::configs::{SweepConfig, config_and_run};
use super::record::InstanceRecord;
use super::spec::SweepSpec;
use crate::cli_error::CliError;
use crate::experiment::{self, RunResult, RunSpec};

/// Instances rerun on the CPU to measure the gap.
pub const SAMPLE: usize = 16;

/// The gap between a backend's results and the CPU's on a sample.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Gap {
    /// The instances compared.
    pub sampled: Vec<u64>,
    /// The largest ULP difference over the curves and weight sums of the
    /// sampled instances whose results have the same shape.
    pub max_ulp: u64,
    /// Instances whose results differ in shape (steps, episode or bin
    /// counts, divergence), which no ULP count measures.
    pub shape_differs: Vec<u64>,
    /// Sampled instances equal to the CPU's bit for bit.
    pub bit_identical: usize,
}

impl std::fmt::Display for Gap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "on {} sampled instances rerun on the CPU: {} bit-identical, largest difference {} ULP",
            self.sampled.len(),
            self.bit_identical,
            self.max_ulp
        )?;
        if !self.shape_differs.is_empty() {
            write!(
                f,
                "; {} differ in shape (steps, episodes or divergence): {:?}",
                self.shape_differs.len(),
                self.shape_differs
            )?;
        }
        Ok(())
    }
}

/// Reruns up to [`SAMPLE`] of `ran` (spread evenly) on the CPU in f32 and
/// compares them with `done`.
pub fn measure(
    spec: &SweepSpec,
    configs: &[SweepConfig],
    done: &BTreeMap<u64, InstanceRecord>,
    ran: &[u64],
) -> Result<Gap, CliError> {
    let step = ran.len().div_ceil(SAMPLE).max(1);
    let sampled: Vec<u64> = ran.iter().step_by(step).copied().collect();
    let mut gap = Gap {
        sampled: sampled.clone(),
        max_ulp: 0,
        shape_differs: Vec::new(),
        bit_identical: 0,
    };
    for index in sampled {
        let (config, run) = config_and_run(spec, index);
        let run_spec = RunSpec {
            run,
            ..configs[config as usize].run_spec::<f32>(spec, 0)
        };
        let cpu = experiment::run(&run_spec)
            .map_err(|e| CliError::Io(format!("instance {index} on the CPU: {e}")))?;
        let got = done
            .get(&index)
            .and_then(InstanceRecord::result)
            .ok_or_else(|| CliError::Io(format!("instance {index} has no result to compare")))?;
        gap.bit_identical += usize::from(got == cpu);
        match max_ulp(&got, &cpu) {
            Some(ulp) => gap.max_ulp = gap.max_ulp.max(ulp),
            None => gap.shape_differs.push(index),
        }
    }
    Ok(gap)
}

/// Distance in ULP between two f64-widened f32 values (their ordered bit
/// patterns as f32); NaN against NaN is 0, NaN against a number `u64::MAX`.
pub fn ulp_f32(a: f64, b: f64) -> u64 {
    let ord = |x: f32| {
        let bits = x.to_bits();
        if bits & 0x8000_0000 != 0 {
            -((bits & 0x7fff_ffff) as i64)
        } else {
            bits as i64
        }
    };
    let (a, b) = (a as f32, b as f32);
    match (a.is_nan(), b.is_nan()) {
        (true, true) => 0,
        (false, false) => (ord(a) - ord(b)).unsigned_abs(),
        _ => u64::MAX,
    }
}

/// The largest ULP difference between two results' curves (episode rewards,
/// reward bins) and weight sums, or `None` when they differ in shape
/// (episode or bin counts, steps, divergence), which no ULP count measures.
pub fn max_ulp(a: &RunResult, b: &RunResult) -> Option<u64> {
    if a.episodes.len() != b.episodes.len()
        || a.reward_bins.len() != b.reward_bins.len()
        || a.steps != b.steps
        || a.diverged != b.diverged
    {
        return None;
    }
    let episodes = a
        .episodes
        .iter()
        .zip(&b.episodes)
        .map(|(x, y)| ulp_f32(x.total_reward, y.total_reward));
    let bins = a
        .reward_bins
        .iter()
        .zip(&b.reward_bins)
        .map(|(x, y)| ulp_f32(*x, *y));
    let sums = a
        .weight_sums
        .iter()
        .zip(&b.weight_sums)
        .map(|(x, y)| ulp_f32(*x, *y));
    Some(episodes.chain(bins).chain(sums).max().unwrap_or(0))
}
