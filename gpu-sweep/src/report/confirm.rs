//! `acrl report --confirm N`: the findings tested on fresh runs.
//!
//! The configurations the findings compare ([`findings::compared_configs`]:
//! each algorithm's best, and its best with τ > 1 and with τ = 1) are chosen
//! on the sweep's runs, then rerun on N new runs each — runs `0..N` of the
//! **confirmation seed**, with the sweep's length and recording, on the CPU
//! backend (bit for bit the reference) — and the findings are tested on
//! those runs only. A configuration's best in-sample score is partly luck
//! (the winner's curse); fresh runs carry none of it.
//!
//! **The confirmation seed** (`--confirm-seed S`; by default
//! [`default_seed`], derived from the spec's fingerprint) is never the
//! sweep's own: a run's draws are keyed by (seed, run) alone, whatever the
//! configuration, so runs of the sweep's seed would be the very runs the
//! configurations were chosen on (and, across two sweeps with the same
//! seed, another grid's selection runs). Within the confirmation, run `r`
//! of every configuration shares its draws: the comparisons are paired
//! ([`super::findings`]).
//!
//! **Where the runs go.** `OUT/confirm/journal.jsonl`, one checksummed line
//! per finished run as it finishes (the sweep's journal format,
//! [`crate::sweep::journal`]), so a killed `--confirm` resumes where it
//! stopped; `OUT/confirm/summary.json` is written once every run is there.
//! Each line carries the sweep's spec fingerprint with `-confirm-seed-S`
//! appended ([`journal_key`]) and names its (configuration, run) as
//! `config · 2³² + run`. A line of another sweep or another confirmation
//! seed, an unknown configuration, or two different results for one run are
//! refused, naming the file and line. Lines of runs not needed now (a larger N before) are
//! kept and ignored. The directory is locked for the whole run, as a sweep's
//! is.
//!
//! **Longer runs** (`--confirm-length L`): the confirmation runs last L
//! steps (pendulum) or episodes instead of the spec's length, scored over
//! all of them; the journal key then ends in `-steps{L}` or `-episodes{L}`,
//! so that runs of one length are never taken for another's. Pooled
//! results (`--extend`) add each further source's fingerprint to the key
//! ([`super::pool::journal_suffix`]), as their numbering depends on them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::Report;
use super::findings::{self, Finding};
use super::score::{RunScore, Scoring, result_points, score_points};
use super::select::{ConfigStats, config_stats_of};
use crate::cli_error::CliError;
use crate::experiment::{Length, RunResult, Task};
use crate::output_dir::OutputDir;
use crate::sweep::CpuBackend;
use crate::sweep::dir_lock::DirLock;
use crate::sweep::journal::{self, Journal};
use crate::sweep::progress::Progress;
use crate::sweep::record::InstanceRecord;
use crate::sweep::spec::SweepSpec;

/// The confirmation runs' directory under the report's output.
pub const CONFIRM_DIR: &str = "confirm";

/// Written last in [`CONFIRM_DIR`]: its presence means every run is there.
pub const CONFIRM_SUMMARY: &str = "summary.json";

/// The fewest confirmation runs (Welch's test needs two per side).
pub const MIN_RUNS: u32 = 2;

/// The findings tested on fresh runs.
#[derive(Clone, Debug)]
pub struct Confirmation {
    /// Runs per configuration.
    pub n: u32,
    /// The confirmation seed (runs `0..n` of it).
    pub seed: u32,
    /// The configurations rerun, ascending.
    pub configs: Vec<usize>,
    /// Each configuration's runs, in run order.
    pub runs: BTreeMap<usize, Vec<RunScore>>,
    /// Each configuration's performance on them.
    pub stats: BTreeMap<usize, ConfigStats>,
    /// The findings, tested on these runs (sides chosen on the sweep's).
    pub findings: Vec<Finding>,
    /// The runs' length where it is not the spec's (`--confirm-length`).
    pub length: Option<Length>,
    /// How these runs are scored (the sweep's scoring, at their length).
    pub scoring: Scoring,
}

/// The journal sweep key of `report`'s confirmation runs on `seed`, of
/// `length` (`None`: the spec's).
pub fn journal_key(report: &Report, seed: u32, length: Option<Length>) -> String {
    let len = match length {
        None => String::new(),
        Some(Length::Steps(n)) => format!("-steps{n}"),
        Some(Length::Episodes(n)) => format!("-episodes{n}"),
    };
    format!(
        "{}{}-confirm-seed-{seed}{len}",
        report.results.summary.spec_fingerprint,
        super::pool::journal_suffix(report)
    )
}

/// The confirmation seed when none is given: the first word of
/// Threefry-2x32 at counter `["conf", "irm\0"]` under the key of the spec
/// fingerprint's two 32-bit halves (its second word if the first is the
/// sweep's seed). A pure function of the spec, distinct for two specs that
/// differ, and never the sweep's own seed.
pub fn default_seed(report: &Report) -> u32 {
    let fp = &report.results.summary.spec_fingerprint;
    let bits = u64::from_str_radix(fp, 16).unwrap_or_else(|_| {
        // Not hex (never written so): hash its bytes instead.
        fp.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
        })
    });
    let [a, b] = acrl_reference::rng::threefry2x32(
        [0x636f_6e66, 0x6972_6d00],
        [(bits >> 32) as u32, bits as u32],
    );
    if a != report.results.spec.seed { a } else { b }
}

/// Checks a confirmation seed: never the sweep's own.
pub fn check_seed(report: &Report, seed: u32) -> Result<(), CliError> {
    if seed == report.results.spec.seed {
        return Err(CliError::flag(
            "--confirm-seed",
            format!(
                "{seed} is the sweep's own seed: its runs are the runs the configurations were chosen on (a run's draws depend on the seed and run number only); choose a seed no selection sweep used, or leave the flag out for one derived from the spec"
            ),
        ));
    }
    Ok(())
}

/// `--confirm-length L` for `report`: L steps on the pendulum, L episodes
/// on the other tasks; `None` when that is the spec's own length. Refused:
/// 0, a length the generator's 32-bit step key cannot reach, a pendulum
/// length that is not a whole number of the spec's bins, and a run of more
/// curve points than a run may record.
pub fn length(report: &Report, l: u64) -> Result<Option<Length>, CliError> {
    let spec = &report.results.spec;
    let bad = |why: String| CliError::flag("--confirm-length", why);
    let max_steps = u64::from(u32::MAX);
    let length = match (spec.task, spec.bin_steps) {
        (Task::Pendulum, Some(bin)) => {
            if !(1..=max_steps).contains(&l) {
                return Err(bad(format!("must be in 1..={max_steps} steps, got {l}")));
            }
            if !l.is_multiple_of(bin) {
                return Err(bad(format!(
                    "{l} steps is not a whole number of the spec's {bin}-step bins"
                )));
            }
            Length::Steps(l)
        }
        (task, _) => {
            let max = max_steps / task.longest_episode().unwrap_or(1).max(1);
            if !(1..=max).contains(&l) {
                return Err(bad(format!(
                    "must be in 1..={max} episodes (the generator's step key is 32 bits), got {l}"
                )));
            }
            Length::Episodes(l)
        }
    };
    let points = crate::sweep::limits::points_per_run(&spec_at(report, Some(length)));
    if points > crate::sweep::limits::MAX_POINTS_PER_RUN {
        return Err(bad(format!(
            "a run of {l} would record up to {points} curve points, more than {}",
            crate::sweep::limits::MAX_POINTS_PER_RUN
        )));
    }
    Ok((length != spec.length).then_some(length))
}

/// The spec the confirmation runs run: the sweep's, at `length` if given.
fn spec_at(report: &Report, length: Option<Length>) -> SweepSpec {
    let mut spec = report.results.spec.clone();
    if let Some(l) = length {
        spec.length = l;
    }
    spec
}

/// How confirmation runs of `length` are scored: the sweep's scoring with
/// the points such a run plans.
pub fn scoring_at(report: &Report, length: Option<Length>) -> Scoring {
    let mut s = report.scoring;
    match (length, s.bin_steps) {
        (Some(Length::Steps(n)), Some(bin)) => s.planned = (n / bin) as usize,
        (Some(Length::Episodes(n)), _) => s.planned = n as usize,
        _ => {}
    }
    s
}

/// A confirmation run's journal index: `config · 2³² + run`.
pub fn index(config: usize, run: u32) -> u64 {
    ((config as u64) << 32) | u64::from(run)
}

/// The (config, run) of a journal index.
pub fn config_and_run(index: u64) -> (usize, u32) {
    ((index >> 32) as usize, index as u32)
}

/// Checks `n`: at least [`MIN_RUNS`].
pub fn check_n(n: u32) -> Result<(), CliError> {
    if n < MIN_RUNS {
        return Err(CliError::flag(
            "--confirm",
            format!(
                "needs at least {MIN_RUNS} runs per configuration (a paired comparison and \
                 Welch's test need two), got {n}"
            ),
        ));
    }
    Ok(())
}

/// Scores a confirmation run as the sweep's runs are scored (`scoring`: at
/// the confirmation's length); an error names the journal when the run's
/// shape is not the spec's.
fn score(
    report: &Report,
    scoring: &Scoring,
    run: u32,
    result: &RunResult,
    at: &str,
) -> Result<RunScore, CliError> {
    let pts = result_points(result, report.results.spec.bin_steps.is_some());
    score_points(run, result.diverged.is_some(), &pts, scoring)
        .map_err(|e| CliError::Usage(format!("{at}: run {run} {e}")))
}

/// The confirmation of `report` from `runs` (each compared configuration's
/// runs of `seed`, in run order): checks that every configuration
/// [`findings::compared_configs`] names has exactly the runs `0..n`, that
/// `seed` is not the sweep's, and tests the findings on them.
pub fn apply(
    report: &Report,
    n: u32,
    seed: u32,
    runs: BTreeMap<usize, Vec<RunScore>>,
) -> Result<Confirmation, CliError> {
    apply_at(report, n, seed, None, runs)
}

/// [`apply`] to runs of `length` (`None`: the spec's; `--confirm-length`).
pub fn apply_at(
    report: &Report,
    n: u32,
    seed: u32,
    length: Option<Length>,
    mut runs: BTreeMap<usize, Vec<RunScore>>,
) -> Result<Confirmation, CliError> {
    check_n(n)?;
    check_seed(report, seed)?;
    let wanted = findings::compared_configs(&report.results.configs, &report.stats);
    runs.retain(|c, _| wanted.contains(c));
    for &c in &wanted {
        let got: Vec<u32> = runs
            .get(&c)
            .map_or(Vec::new(), |r| r.iter().map(|s| s.run).collect::<Vec<_>>());
        let want: Vec<u32> = (0..n).collect();
        if got != want {
            return Err(CliError::Io(format!(
                "confirmation runs of config {c}: runs {got:?}, expected 0..{n} of seed {seed}"
            )));
        }
    }
    let stats: BTreeMap<usize, ConfigStats> = runs
        .iter()
        .map(|(&c, r)| (c, config_stats_of(c, r)))
        .collect();
    let findings = findings::findings_on(
        report.scoring.task,
        report.scoring.worst,
        &report.results.configs,
        &report.stats,
        &|c| stats.get(&c),
    );
    Ok(Confirmation {
        n,
        seed,
        configs: wanted,
        runs,
        stats,
        findings,
        length,
        scoring: scoring_at(report, length),
    })
}

/// How to run the confirmation runs.
#[derive(Clone, Debug)]
pub struct RunPlan {
    /// Runs per configuration.
    pub n: u32,
    /// The confirmation seed.
    pub seed: u32,
    /// The directory (`OUT/confirm`).
    pub dir: PathBuf,
    /// CPU threads (`None`: every core).
    pub threads: Option<usize>,
    /// Whether to draw the progress bar.
    pub progress: bool,
    /// Each run's length where it is not the spec's (`--confirm-length`,
    /// checked by [`length`]).
    pub length: Option<Length>,
}

/// Reads `dir`'s journal: the records of `key` (others of `key` than those
/// wanted now are kept and ignored; anything else is refused).
fn recover(
    path: &Path,
    key: &str,
    legacy_key: &str,
    n_configs: usize,
    journal: &journal::Recovered,
) -> Result<BTreeMap<(usize, u32), InstanceRecord>, CliError> {
    let mut out: BTreeMap<(usize, u32), InstanceRecord> = BTreeMap::new();
    for (line, r) in &journal.records {
        let at = format!("{}:{line}", path.display());
        if r.sweep == legacy_key && r.sweep != key {
            return Err(CliError::Usage(format!(
                "{at}: a record under the spec's fingerprint in its old form (`{}`, of \
                 spec.toml's bytes), written by an acrl from before the fingerprint of the \
                 parsed spec (`{key}`): remove `{}` (its runs are made again) or report into \
                 another --out",
                r.sweep,
                path.parent().unwrap_or(path).display()
            )));
        }
        if r.sweep != key {
            return Err(CliError::Io(format!(
                "{at}: a record of another sweep or confirmation seed (`{}`, this one is \
                 `{key}`): this directory holds other confirmation runs; remove `{}` or report \
                 into another --out",
                r.sweep,
                path.parent().unwrap_or(path).display()
            )));
        }
        let (config, run) = config_and_run(r.index);
        if config >= n_configs {
            return Err(CliError::Io(format!(
                "{at}: config {config} is not in the sweep ({n_configs} configurations)"
            )));
        }
        if r.result().is_none() {
            return Err(CliError::Io(format!(
                "{at}: unknown divergence cause in run {run} of config {config}"
            )));
        }
        if out.get(&(config, run)).is_some_and(|old| old != r) {
            return Err(CliError::Io(format!(
                "{at}: run {run} of config {config} is recorded twice with different results"
            )));
        }
        out.insert((config, run), r.clone());
    }
    Ok(out)
}

/// Runs (or resumes) `report`'s confirmation runs under `plan` and returns
/// them scored, per configuration in run order. Runs already in the
/// journal are not run again.
pub fn run(report: &Report, plan: &RunPlan) -> Result<BTreeMap<usize, Vec<RunScore>>, CliError> {
    check_n(plan.n)?;
    check_seed(report, plan.seed)?;
    // The confirmation's runs: the sweep's spec on the confirmation seed,
    // at the confirmation's length.
    let mut confirm_spec = spec_at(report, plan.length);
    confirm_spec.seed = plan.seed;
    let spec = &confirm_spec;
    let scoring = scoring_at(report, plan.length);
    let all = super::pool::run_configs(report)?;
    if all.len() != report.results.configs.len() {
        return Err(CliError::Usage(format!(
            "{}: the spec gives {} configurations, configs.csv has {}",
            report.results.dir.display(),
            all.len(),
            report.results.configs.len()
        )));
    }
    let wanted = findings::compared_configs(&report.results.configs, &report.stats);
    let key = journal_key(report, plan.seed, plan.length);
    // The key an acrl from before the fingerprint of the parsed spec (and
    // before confirmation seeds) wrote: refused with its own message.
    let legacy_key = format!(
        "{}-confirm",
        crate::sweep::fingerprint::legacy_fingerprint(&report.results.spec_text)
    );
    let _lock = DirLock::exclusive(&plan.dir)?;
    let out = OutputDir::existing(&plan.dir);
    // A summary says the runs are complete: gone until they are again.
    out.remove(CONFIRM_SUMMARY)?;
    let path = plan.dir.join(journal::JOURNAL);
    let recovered = journal::read(&path)?;
    let mut done = recover(&path, &key, &legacy_key, all.len(), &recovered)?;
    let mut journal = Journal::open(&path, &recovered)?;
    let todo: Vec<(usize, u32)> = wanted
        .iter()
        .flat_map(|&c| (0..plan.n).map(move |r| (c, r)))
        .filter(|k| !done.contains_key(k))
        .collect();
    let needed = wanted.len() as u64 * u64::from(plan.n);
    if !todo.is_empty() {
        let already = needed - todo.len() as u64;
        if already > 0 {
            crate::note!("confirmation: resuming, {already} of {needed} runs already done");
        }
        let mut progress = Progress::new(needed, already, plan.progress);
        let mut backend = match plan.threads {
            Some(0) => return Err(CliError::flag("--threads", "must be at least 1, got 0")),
            Some(t) => CpuBackend::with_threads(t),
            None => CpuBackend::all_cores(),
        }
        .map_err(|e| CliError::Io(e.to_string()))?;
        let sink = std::cell::RefCell::new(Sink {
            key: &key,
            journal: &mut journal,
            done: &mut done,
            progress: &mut progress,
            error: None,
        });
        let items: Vec<(u64, usize, u32)> =
            todo.iter().map(|&(c, r)| (index(c, r), c, r)).collect();
        let outcome = crate::sweep::run_instances(
            &mut backend,
            spec,
            &all,
            &items,
            &mut |i, res| sink.borrow_mut().finished(i, &res),
            &mut |n| sink.borrow_mut().progress.steps(n),
        );
        if let Some(e) = sink.into_inner().error {
            return Err(e);
        }
        outcome.map_err(|e| {
            CliError::Io(format!(
                "confirmation runs: {e}; the finished runs are kept in `{}`: run the same \
                 command again to resume",
                path.display()
            ))
        })?;
        journal.sync()?;
        progress.finish();
    }
    let mut runs: BTreeMap<usize, Vec<RunScore>> = BTreeMap::new();
    for &c in &wanted {
        let mut v = Vec::new();
        for r in 0..plan.n {
            let rec = done.get(&(c, r)).ok_or_else(|| {
                CliError::Io(format!(
                    "confirmation run {r} of config {c} did not finish; run the same command again"
                ))
            })?;
            let result = rec.result().expect("checked when read");
            v.push(score(
                report,
                &scoring,
                r,
                &result,
                &path.display().to_string(),
            )?);
        }
        runs.insert(c, v);
    }
    let mut summary = serde_json::json!({
        "sweep": key,
        "runs_per_config": plan.n,
        "seed": plan.seed,
        "configs": wanted,
        "instances": needed,
        "diverged": runs.values().flatten().filter(|r| r.diverged).count(),
    });
    if let Some(l) = plan.length {
        summary["length"] = super::pool::length_text(l).into();
    }
    out.stage(CONFIRM_SUMMARY, format!("{summary:#}\n").as_bytes())?;
    out.commit(CONFIRM_SUMMARY)?;
    Ok(runs)
}

/// Where finished confirmation runs go: the journal first, then memory.
struct Sink<'a> {
    key: &'a str,
    journal: &'a mut Journal,
    done: &'a mut BTreeMap<(usize, u32), InstanceRecord>,
    progress: &'a mut Progress,
    error: Option<CliError>,
}

impl Sink<'_> {
    fn finished(&mut self, i: u64, result: &RunResult) {
        if self.error.is_some() {
            return;
        }
        let record = InstanceRecord::new(self.key, i, true, result);
        match self.journal.append(&record) {
            Ok(()) => {
                self.done.insert(config_and_run(i), record);
                self.progress.instance_done();
            }
            Err(e) => self.error = Some(e),
        }
    }
}
