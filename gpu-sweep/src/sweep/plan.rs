//! `acrl sweep SPEC --plan`: what a sweep (or one shard of it) will run and
//! how long it will take on this machine, before running it.
//!
//! The counts come from the spec alone: configurations per algorithm,
//! instances, and the most instance-steps the length allows. How many steps
//! the instances really take (runs stop at divergence; a mountain-car
//! episode ends when the car is out) and how fast the backend runs them
//! come from a **pilot**: a systematic sample of the instances still to run
//! (every k-th in canonical order, from a fixed offset, so each algorithm
//! and each step size is represented in proportion), run on the chosen
//! backend and timed. The estimate is the pilot's wall time per instance
//! times the number of instances, with a 95 % interval from the spread of
//! the pilot's steps per instance (sampling error only: a machine busier
//! than during the pilot runs slower).
//!
//! `--pilot-seconds S` bounds the pilot by its time. A short gauge round
//! (the first [`GAUGE_STEPS`] steps, or the first episode, of
//! [`PILOT_GAUGE`] instances) measures the backend's time per
//! instance-step; the measured round then runs as many whole instances as
//! fit in S seconds, at least [`PILOT_MIN`]. When even that many whole
//! instances would not fit, it runs a **prefix** of each instead: its first
//! steps (or episodes), as many as fit in S seconds, which are bit for bit
//! the first steps of the instance the sweep will run. The estimate is then
//! per instance-step: the pilot's wall time per step run, times the steps a
//! whole instance is estimated to take. A prefix that diverged gives the
//! instance's steps exactly; one that did not is counted as running to the
//! end of its `length.steps` (exact unless it diverges later, so an upper
//! bound), or, for `length.episodes`, as taking the prefix's steps per
//! episode for every episode (an extrapolation: episodes usually shorten as
//! the agent learns, so likely an overestimate). The divergence fraction is
//! then a lower bound. The plan's output says when the pilot ran prefixes,
//! how long, and how many instance-steps it sampled.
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
pub const PILOT_GAUGE: usize = 16;
/// The gauge round runs at most this many steps of each of its instances
/// (of a `length.steps` spec; of a `length.episodes` spec, one episode).
pub const GAUGE_STEPS: u64 = 10_000;

/// How large a pilot to run.
#[derive(Clone, Copy, Debug)]
pub enum PilotSize {
    /// As many instances as fit in about this many seconds, gauged by a
    /// short first round (at least [`PILOT_MIN`]; when so many whole
    /// instances do not fit, a prefix of each that does).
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
    /// Mean steps per whole instance: measured, or for a prefix pilot
    /// estimated from the prefixes (see the module's description).
    pub mean_steps: f64,
    /// Standard error of that mean, relative to it.
    pub relative_error: f64,
    /// Fraction of the pilot's instances that diverged (within their
    /// prefix, for a prefix pilot: a lower bound).
    pub diverged: f64,
    /// The length each instance ran for when shorter than the spec's (a
    /// prefix pilot); `None` when the instances ran whole.
    pub prefix: Option<Length>,
    /// Instance-steps the measured round ran, all instances together.
    pub steps_run: u64,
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
        let t = match p.prefix {
            None => p.seconds / p.instances as f64 * self.todo as f64,
            // Per instance-step: the prefixes' time per step run, times
            // the steps the whole instances are estimated to take.
            Some(_) => p.seconds / p.steps_run.max(1) as f64 * p.mean_steps * self.todo as f64,
        };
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

/// `length` cut to its first `n` steps or episodes (its own unit), or
/// `None` when that is all of it.
fn shortened(length: Length, n: u64) -> Option<Length> {
    match length {
        Length::Steps(full) if n < full => Some(Length::Steps(n.max(1))),
        Length::Episodes(full) if n < full => Some(Length::Episodes(n.max(1))),
        _ => None,
    }
}

/// The steps the whole instance of `spec` whose `prefix` (`None`: whole)
/// did `run` is estimated to take: a run that diverged, or ran whole, took
/// exactly its steps; a prefix of `length.steps` that did not diverge is
/// counted as running to the end, one of `length.episodes` as keeping its
/// steps per episode (at most the longest episode's).
fn whole_steps(spec: &SweepSpec, prefix: Option<Length>, run: PilotRun) -> f64 {
    match (prefix, spec.length) {
        (None, _) => run.steps as f64,
        _ if run.diverged => run.steps as f64,
        (Some(_), Length::Steps(n)) => n as f64,
        (Some(Length::Episodes(e)), Length::Episodes(n)) => {
            let per_episode = run.steps as f64 / e as f64;
            let longest = spec
                .task
                .longest_episode()
                .map_or(f64::INFINITY, |l| l as f64);
            per_episode.min(longest) * n as f64
        }
        (Some(Length::Steps(_)), Length::Episodes(_)) => {
            unreachable!("a prefix is in its spec's unit")
        }
    }
}

/// Runs the `indices` on `backend`, each cut to `prefix` when given,
/// returning each one's steps and divergence, and the wall time.
fn run_sample(
    backend: &mut dyn Backend,
    spec: &SweepSpec,
    configs: &[SweepConfig],
    indices: &[u64],
    prefix: Option<Length>,
) -> Result<(Vec<PilotRun>, f64), CliError> {
    let mut cut;
    let spec = match prefix {
        Some(length) => {
            cut = spec.clone();
            cut.length = length;
            &cut
        }
        None => spec,
    };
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

/// The pilot. For a time budget: a gauge round of the first
/// [`GAUGE_STEPS`] steps (or first episode) of [`PILOT_GAUGE`] instances,
/// then a measured round sized to take about that long: at least
/// [`PILOT_MIN`] instances, at most all of them, whole when they fit and
/// otherwise each cut to the prefix that fits. For a count: that many whole
/// instances, with no gauge.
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
    let (sample, prefix) = match size {
        PilotSize::Seconds(budget) => {
            let gauge = systematic(todo, PILOT_GAUGE, 0);
            let gauge_prefix = match spec.length {
                Length::Steps(_) => shortened(spec.length, GAUGE_STEPS),
                Length::Episodes(_) => shortened(spec.length, 1),
            };
            eprintln!("plan: gauging with {} instances…", gauge.len());
            let (runs, gauge_seconds) = run_sample(backend, spec, configs, &gauge, gauge_prefix)?;
            let gauge_steps = runs.iter().map(|r| r.steps).sum::<u64>().max(1);
            let per_step = gauge_seconds / gauge_steps as f64;
            let whole = runs
                .iter()
                .map(|&r| whole_steps(spec, gauge_prefix, r))
                .sum::<f64>()
                / runs.len().max(1) as f64;
            let per_instance = (per_step * whole).max(1e-9);
            let fit = (budget / per_instance) as usize;
            let sample = systematic(todo, fit.max(PILOT_MIN).min(todo.len()), 1);
            // Whole instances when they fit; otherwise the share of each
            // that does, no shorter than the gauge's.
            let share = budget / (per_instance * sample.len() as f64);
            let prefix = match spec.length {
                Length::Steps(n) | Length::Episodes(n) if share < 1.0 => {
                    let floor = match gauge_prefix {
                        Some(Length::Steps(g) | Length::Episodes(g)) => g,
                        None => n,
                    };
                    shortened(spec.length, ((n as f64 * share) as u64).max(floor))
                }
                _ => None,
            };
            let seconds = match prefix {
                Some(Length::Steps(m) | Length::Episodes(m)) => {
                    let n = match spec.length {
                        Length::Steps(n) | Length::Episodes(n) => n,
                    };
                    per_instance * m as f64 / n as f64 * sample.len() as f64
                }
                None => per_instance * sample.len() as f64,
            };
            match prefix {
                Some(p) => eprintln!(
                    "plan: pilot of the first {} of {} instances (about {seconds:.0} s)…",
                    length_words(p),
                    sample.len(),
                ),
                None => eprintln!(
                    "plan: pilot of {} instances (about {seconds:.0} s)…",
                    sample.len(),
                ),
            }
            (sample, prefix)
        }
        PilotSize::Instances(n) => {
            let sample = systematic(todo, n.min(todo.len()), 1);
            eprintln!("plan: pilot of {} instances…", sample.len());
            (sample, None)
        }
    };
    let (runs, seconds) = run_sample(backend, spec, configs, &sample, prefix)?;
    let k = runs.len() as f64;
    let whole: Vec<f64> = runs.iter().map(|&r| whole_steps(spec, prefix, r)).collect();
    let mean = whole.iter().sum::<f64>() / k;
    let var = if runs.len() > 1 {
        whole.iter().map(|w| (w - mean).powi(2)).sum::<f64>() / (k - 1.0)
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
        prefix,
        steps_run: runs.iter().map(|r| r.steps).sum(),
    })
}

/// `1000 steps` or `3 episodes`.
fn length_words(length: Length) -> String {
    match length {
        Length::Steps(n) => format!("{n} steps"),
        Length::Episodes(n) => format!("{n} episodes"),
    }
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
    let run_text = super::sweep_dir::check_spec(dir, spec)?;
    let total = configs.len() as u64 * u64::from(spec.runs);
    let rules = Rules::new(spec, run_text.as_deref().unwrap_or(spec_text), total, shard);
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
    match p.prefix {
        None => {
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
        }
        Some(prefix) => {
            let whole = match spec.length {
                Length::Steps(_) => "a prefix that did not diverge counted as running to the end",
                Length::Episodes(_) => {
                    "a prefix that did not diverge extrapolated at its steps per episode"
                }
            };
            let _ = writeln!(
                s,
                "pilot: the first {} of {} instances on {backend} in {:.1} s (whole instances \
                 would not fit in the time budget): {} instance-steps sampled, {:.3} M \
                 instance-steps/s; estimated mean {:.0} steps per whole instance (± {:.1} %; \
                 {whole}), {:.0} % diverged within the prefix",
                length_words(prefix),
                p.instances,
                p.seconds,
                p.steps_run,
                p.steps_run as f64 / p.seconds / 1e6,
                p.mean_steps,
                100.0 * p.relative_error,
                100.0 * p.diverged,
            );
        }
    }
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
                prefix: None,
                steps_run: 50,
            }),
        };
        let (t, lo, hi) = plan.seconds().unwrap();
        assert_eq!(t, 200.0);
        assert!((lo - 180.4).abs() < 1e-9 && (hi - 219.6).abs() < 1e-9);
    }

    #[test]
    fn a_prefix_pilot_scales_per_instance_step() {
        // 50 prefixes of 1000 steps (50,000 steps in 10 s) of instances
        // estimated at 4000 steps each: 0.2 ms a step, 0.8 s an instance.
        let plan = Plan {
            todo: 1000,
            max_steps: 0,
            pilot: Some(Pilot {
                instances: 50,
                seconds: 10.0,
                mean_steps: 4000.0,
                relative_error: 0.0,
                diverged: 0.0,
                prefix: Some(Length::Steps(1000)),
                steps_run: 50_000,
            }),
        };
        let (t, _, _) = plan.seconds().unwrap();
        assert!((t - 800.0).abs() < 1e-9, "{t}");
    }

    #[test]
    fn prefixes_are_shorter_and_estimate_the_whole() {
        assert_eq!(shortened(Length::Steps(100), 10), Some(Length::Steps(10)));
        assert_eq!(shortened(Length::Steps(100), 100), None);
        assert_eq!(shortened(Length::Episodes(5), 0), Some(Length::Episodes(1)));
        assert_eq!(shortened(Length::Episodes(5), 9), None);
    }
}
