//! `acrl sweep SPEC --plan`: what a sweep (or one shard of it) will run and
//! how long it will take on this machine, before running it.
//!
//! The counts come from the spec alone: configurations per algorithm,
//! instances, and the most instance-steps the length allows. How many steps
//! the instances really take (runs stop at divergence; a mountain-car
//! episode ends when the car is out) and how fast the backend runs them
//! come from a **pilot**: a systematic sample of the instances still to run
//! (every k-th in canonical order, from a fixed offset, so each algorithm
//! and each step size is represented in proportion), run in full on the
//! chosen backend and timed. The estimate is the pilot's wall time per
//! instance times the number of instances, with a 95 % interval from the
//! spread of the pilot's steps per instance (sampling error only: a machine
//! busier than during the pilot runs slower).
//!
//! `--pilot-instances N` instead runs exactly N instances of that sample,
//! with no gauge: the same instances at every call, so that two plans differ
//! only in how fast the machine and the engine ran them.
//!
//! Nothing is written: the pilot's results are thrown away (the sweep runs
//! those instances again), and a results directory is only read, to leave
//! out the instances its journal already holds; a directory the sweep would
//! refuse (another spec's `spec.toml`, or a journal without one) is refused
//! in the same words.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use acrl_reference::algorithm::Algorithm;

use super::admit::Rules;
use super::configs::{SweepConfig, config_and_run};
use super::journal;
use super::shard::Shard;
use super::spec::SweepSpec;
use crate::backend::Backend;
use crate::cli_error::CliError;
use crate::experiment::Length;

/// The pilot's sizes: at least this many instances (or all of them)…
pub const PILOT_MIN: usize = 48;
/// …and the first round's, which gauges how many fit in the time budget.
const PILOT_GAUGE: usize = 16;

/// How large a pilot to run.
#[derive(Clone, Copy, Debug)]
pub enum PilotSize {
    /// As many instances as fit in about this many seconds, gauged by a
    /// first round (at least [`PILOT_MIN`]).
    Seconds(f64),
    /// Exactly this many (or all of them), evenly spaced.
    Instances(usize),
}

/// What one pilot instance did.
#[derive(Clone, Copy, Debug)]
struct PilotRun {
    steps: u64,
    diverged: bool,
}

/// What the pilot measured.
#[derive(Clone, Debug)]
pub struct Pilot {
    /// Instances run (in the second, measured round).
    pub instances: usize,
    /// Their wall time, seconds.
    pub seconds: f64,
    /// Mean steps per instance.
    pub mean_steps: f64,
    /// Standard error of that mean, relative to it.
    pub relative_error: f64,
    /// Fraction of the pilot's instances that diverged.
    pub diverged: f64,
}

/// A sweep's plan: counts and, when a pilot ran, the estimate.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Instances still to run.
    pub todo: u64,
    /// The most instance-steps those can take.
    pub max_steps: u64,
    /// The pilot, when there was anything to run.
    pub pilot: Option<Pilot>,
}

impl Plan {
    /// Predicted wall time, seconds, and its 95 % interval.
    pub fn seconds(&self) -> Option<(f64, f64, f64)> {
        let p = self.pilot.as_ref()?;
        let t = p.seconds / p.instances as f64 * self.todo as f64;
        let half = 1.96 * p.relative_error * t;
        Some((t, (t - half).max(0.0), t + half))
    }
}

/// `n` of `todo`, evenly spaced: the middle of each of `n` equal stretches,
/// moved on by `offset` (0 or 1) where the stretches are long enough for
/// that to take no other stretch's element (2 or more).
fn systematic(todo: &[u64], n: usize, offset: usize) -> Vec<u64> {
    if n >= todo.len() {
        return todo.to_vec();
    }
    let stride = todo.len() as f64 / n as f64;
    let offset = if stride >= 2.0 { offset.min(1) } else { 0 };
    (0..n)
        .map(|j| {
            let at = ((j as f64 + 0.5) * stride) as usize + offset;
            todo[at.min(todo.len() - 1)]
        })
        .collect()
}

/// Runs the `indices` on `backend`, returning each one's steps and
/// divergence, and the wall time.
fn run_sample(
    backend: &mut dyn Backend,
    spec: &SweepSpec,
    configs: &[SweepConfig],
    indices: &[u64],
) -> Result<(Vec<PilotRun>, f64), CliError> {
    let items: Vec<(u64, usize, u32)> = indices
        .iter()
        .map(|&index| {
            let (config, run) = config_and_run(spec, index);
            (index, config as usize, run)
        })
        .collect();
    let mut runs = Vec::with_capacity(indices.len());
    let start = Instant::now();
    super::run_instances(
        backend,
        spec,
        configs,
        &items,
        &mut |_, r| {
            runs.push(PilotRun {
                steps: r.steps,
                diverged: r.diverged.is_some(),
            })
        },
        &mut |_| {},
    )
    .map_err(|e| CliError::Io(format!("the pilot failed: {e}")))?;
    Ok((runs, start.elapsed().as_secs_f64()))
}

/// The pilot. For a time budget: a gauge round of [`PILOT_GAUGE`]
/// instances, then a measured round sized to take about that long (at
/// least [`PILOT_MIN`] instances, at most all of them). For a count: that
/// many, with no gauge.
fn pilot(
    backend: &mut dyn Backend,
    spec: &SweepSpec,
    configs: &[SweepConfig],
    todo: &[u64],
    size: PilotSize,
) -> Result<Pilot, CliError> {
    // The measured round's offset differs from the gauge's, so that its
    // instances are not the ones just run (the CPU's caches are warm
    // either way).
    let sample = match size {
        PilotSize::Seconds(budget) => {
            let gauge = systematic(todo, PILOT_GAUGE, 0);
            eprintln!("plan: gauging with {} instances…", gauge.len());
            let (_, gauge_seconds) = run_sample(backend, spec, configs, &gauge)?;
            let per_instance = gauge_seconds / gauge.len() as f64;
            let fit = (budget / per_instance.max(1e-9)) as usize;
            let sample = systematic(todo, fit.max(PILOT_MIN).min(todo.len()), 1);
            eprintln!(
                "plan: pilot of {} instances (about {:.0} s)…",
                sample.len(),
                per_instance * sample.len() as f64
            );
            sample
        }
        PilotSize::Instances(n) => {
            let sample = systematic(todo, n.min(todo.len()), 1);
            eprintln!("plan: pilot of {} instances…", sample.len());
            sample
        }
    };
    let (runs, seconds) = run_sample(backend, spec, configs, &sample)?;
    let k = runs.len() as f64;
    let mean = runs.iter().map(|r| r.steps as f64).sum::<f64>() / k;
    let var = if runs.len() > 1 {
        runs.iter()
            .map(|r| (r.steps as f64 - mean).powi(2))
            .sum::<f64>()
            / (k - 1.0)
    } else {
        0.0
    };
    // Sampling without replacement: the finite-population correction.
    let fpc = (1.0 - k / todo.len() as f64).max(0.0);
    let relative_error = if mean > 0.0 {
        (var / k * fpc).sqrt() / mean
    } else {
        0.0
    };
    Ok(Pilot {
        instances: runs.len(),
        seconds,
        mean_steps: mean,
        relative_error,
        diverged: runs.iter().filter(|r| r.diverged).count() as f64 / k,
    })
}

/// The most steps one instance of `spec` takes.
fn max_steps_per_instance(spec: &SweepSpec) -> u64 {
    match spec.length {
        Length::Steps(n) => n,
        Length::Episodes(n) => spec
            .task
            .longest_episode()
            .map_or(u64::MAX, |e| e.saturating_mul(n)),
    }
}

/// Seconds as `1 h 02 min`, `4 min 05 s` or `12.3 s`.
pub fn human_duration(s: f64) -> String {
    if s >= 3600.0 {
        let m = (s / 60.0).round() as u64;
        format!("{} h {:02} min", m / 60, m % 60)
    } else if s >= 60.0 {
        let r = s.round() as u64;
        format!("{} min {:02} s", r / 60, r % 60)
    } else {
        format!("{s:.1} s")
    }
}

/// `acrl sweep --plan`: prints the plan of `spec` (its shard `shard`, less
/// what the journal in `dir` already holds) on stdout. The pilot runs on
/// `backend`, sized by `size`.
#[allow(clippy::too_many_arguments)]
pub fn main(
    spec: &SweepSpec,
    spec_text: &str,
    configs: &[SweepConfig],
    shard: Option<Shard>,
    dir: &Path,
    backend: &mut dyn Backend,
    size: PilotSize,
) -> Result<(), CliError> {
    // A directory of another spec is refused as the sweep would refuse it,
    // rather than have its journal counted as this spec's work done.
    super::sweep_dir::check_spec(dir, spec_text)?;
    let total = configs.len() as u64 * u64::from(spec.runs);
    let rules = Rules::new(spec, spec_text, total, shard);
    let journal_path = dir.join(journal::JOURNAL);
    let done = if journal_path.exists() {
        let recovered = journal::read(&journal_path)?;
        rules.admit(&journal_path, recovered.records)?
    } else {
        BTreeMap::new()
    };
    let todo: Vec<u64> = (0..total)
        .filter(|&i| rules.holds(i) && !done.contains_key(&i))
        .collect();
    let per = max_steps_per_instance(spec);
    let mut plan = Plan {
        todo: todo.len() as u64,
        max_steps: per.saturating_mul(todo.len() as u64),
        pilot: None,
    };
    if !todo.is_empty() {
        plan.pilot = Some(pilot(backend, spec, configs, &todo, size)?);
    }
    print!(
        "{}",
        describe(
            spec,
            configs,
            shard,
            dir,
            done.len(),
            &plan,
            &backend.name()
        )
    );
    Ok(())
}

/// The plan in words.
fn describe(
    spec: &SweepSpec,
    configs: &[SweepConfig],
    shard: Option<Shard>,
    dir: &Path,
    done: usize,
    plan: &Plan,
    backend: &str,
) -> String {
    let mut s = String::new();
    let mut per_algorithm: Vec<(Algorithm, u64)> = Vec::new();
    for c in configs {
        match per_algorithm.iter_mut().find(|(a, _)| *a == c.algorithm) {
            Some((_, n)) => *n += 1,
            None => per_algorithm.push((c.algorithm, 1)),
        }
    }
    let list = per_algorithm
        .iter()
        .map(|(a, n)| format!("{} {n}", a.name()))
        .collect::<Vec<_>>()
        .join(", ");
    let total = configs.len() as u64 * u64::from(spec.runs);
    let _ = writeln!(
        s,
        "plan: {} ({}), {}: {} configs ({list}) × {} runs = {total} instances",
        spec.task.name(),
        spec.precision.name(),
        spec.file,
        configs.len(),
        spec.runs,
    );
    let part = shard.map_or("the whole sweep".to_string(), |k| {
        format!("shard {}/{}", k.index, k.count)
    });
    let _ = writeln!(
        s,
        "to run: {} instances of {part} ({done} already done in {})",
        plan.todo,
        dir.display()
    );
    let length = match spec.length {
        Length::Steps(n) => format!("{n} steps per run"),
        Length::Episodes(n) => format!(
            "{n} episodes per run of at most {} steps",
            spec.task.longest_episode().unwrap_or(0)
        ),
    };
    let _ = writeln!(
        s,
        "length: {length}: at most {:.3e} instance-steps",
        plan.max_steps as f64
    );
    let (Some(p), Some((t, lo, hi))) = (&plan.pilot, plan.seconds()) else {
        let _ = writeln!(s, "nothing to run");
        return s;
    };
    let _ = writeln!(
        s,
        "pilot: {} instances on {backend} in {:.1} s: mean {:.0} steps per instance (± {:.1} %), {:.0} % diverged, {:.3} M instance-steps/s",
        p.instances,
        p.seconds,
        p.mean_steps,
        100.0 * p.relative_error,
        100.0 * p.diverged,
        p.mean_steps * p.instances as f64 / p.seconds / 1e6
    );
    let _ = writeln!(
        s,
        "estimate: {:.3e} instance-steps, {} on {backend} (95 %: {} to {}; from the pilot's spread of steps per instance, on a machine as loaded as during the pilot)",
        p.mean_steps * plan.todo as f64,
        human_duration(t),
        human_duration(lo),
        human_duration(hi),
    );
    let _ = writeln!(
        s,
        "nothing was written; the pilot's instances run again in the sweep"
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn systematic_samples_spread_over_the_list_and_stay_inside_it() {
        let todo: Vec<u64> = (100..1100).collect();
        let s = systematic(&todo, 10, 0);
        assert_eq!(s, vec![150, 250, 350, 450, 550, 650, 750, 850, 950, 1050]);
        let s = systematic(&todo, 10, 1);
        assert_eq!(s[0], 151);
        assert!(s.iter().all(|i| todo.contains(i)));
        // Asking for more than there is gives everything, once.
        assert_eq!(systematic(&todo[..5], 10, 1), todo[..5].to_vec());
        // Short stretches are not shifted (no element twice), and the last
        // element stays in range.
        assert_eq!(systematic(&todo[..3], 2, 1), vec![100, 102]);
        assert_eq!(systematic(&todo[..4], 2, 1), vec![102, 103]);
    }

    #[test]
    fn durations_read_as_people_write_them() {
        assert_eq!(human_duration(12.34), "12.3 s");
        assert_eq!(human_duration(245.0), "4 min 05 s");
        assert_eq!(human_duration(3720.0), "1 h 02 min");
        assert_eq!(human_duration(7199.0), "2 h 00 min");
    }

    #[test]
    fn the_estimate_scales_the_pilot_per_instance() {
        let plan = Plan {
            todo: 1000,
            max_steps: 0,
            pilot: Some(Pilot {
                instances: 50,
                seconds: 10.0,
                mean_steps: 1.0,
                relative_error: 0.05,
                diverged: 0.0,
            }),
        };
        let (t, lo, hi) = plan.seconds().unwrap();
        assert_eq!(t, 200.0);
        assert!((lo - 180.4).abs() < 1e-9 && (hi - 219.6).abs() < 1e-9);
    }
}
