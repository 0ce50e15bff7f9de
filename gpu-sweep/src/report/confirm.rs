//! `acrl report --confirm N`: the findings tested on fresh runs.
//!
//! The configurations the findings compare ([`findings::compared_configs`]:
//! each algorithm's best, and its best with τ > 1 and with τ = 1) are chosen
//! on the sweep's runs, then rerun on N new runs each — run numbers
//! `runs..runs + N` after the sweep's `0..runs`, with the sweep's seed,
//! length and recording, on the CPU backend (bit for bit the reference) —
//! and the findings are tested on those runs only. A configuration's best
//! in-sample score is partly luck (the winner's curse); fresh runs carry
//! none of it.
//!
//! **Where the runs go.** `OUT/confirm/journal.jsonl`, one checksummed line
//! per finished run as it finishes (the sweep's journal format,
//! [`crate::sweep::journal`]), so a killed `--confirm` resumes where it
//! stopped; `OUT/confirm/summary.json` is written once every run is there.
//! Each line carries the sweep's spec fingerprint with `-confirm` appended
//! and names its (configuration, run) as `config · 2³² + run`. A line of
//! another sweep, a run number inside the sweep's `0..runs`, an unknown
//! configuration, or two different results for one run are refused, naming
//! the file and line. Lines of runs not needed now (a larger N before) are
//! kept and ignored. The directory is locked for the whole run, as a sweep's
//! is.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::Report;
use super::findings::{self, Finding};
use super::score::{RunScore, result_points, score_points};
use super::select::{ConfigStats, config_stats_of};
use crate::cli_error::CliError;
use crate::experiment::RunResult;
use crate::output_dir::OutputDir;
use crate::sweep::CpuBackend;
use crate::sweep::configs;
use crate::sweep::dir_lock::DirLock;
use crate::sweep::journal::{self, Journal};
use crate::sweep::progress::Progress;
use crate::sweep::record::InstanceRecord;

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
    /// The first run number (the sweep's `runs`).
    pub first_run: u32,
    /// The configurations rerun, ascending.
    pub configs: Vec<usize>,
    /// Each configuration's runs, in run order.
    pub runs: BTreeMap<usize, Vec<RunScore>>,
    /// Each configuration's performance on them.
    pub stats: BTreeMap<usize, ConfigStats>,
    /// The findings, tested on these runs (sides chosen on the sweep's).
    pub findings: Vec<Finding>,
}

/// The journal sweep key of `report`'s confirmation runs.
pub fn journal_key(report: &Report) -> String {
    format!("{}-confirm", report.results.summary.spec_fingerprint)
}

/// A confirmation run's journal index: `config · 2³² + run`.
pub fn index(config: usize, run: u32) -> u64 {
    ((config as u64) << 32) | u64::from(run)
}

/// The (config, run) of a journal index.
pub fn config_and_run(index: u64) -> (usize, u32) {
    ((index >> 32) as usize, index as u32)
}

/// Checks `n` against the sweep: at least [`MIN_RUNS`], and run numbers
/// that fit.
pub fn check_n(report: &Report, n: u32) -> Result<(), CliError> {
    if n < MIN_RUNS {
        return Err(CliError::flag(
            "--confirm",
            format!("needs at least {MIN_RUNS} runs per configuration (Welch's test), got {n}"),
        ));
    }
    if report.results.spec.runs.checked_add(n).is_none() {
        return Err(CliError::flag(
            "--confirm",
            format!(
                "{n} runs after the sweep's {} do not fit in 32-bit run numbers",
                report.results.spec.runs
            ),
        ));
    }
    Ok(())
}

/// Scores a confirmation run as the sweep's runs are scored; an error names
/// the journal when the run's shape is not the spec's.
fn score(report: &Report, run: u32, result: &RunResult, at: &str) -> Result<RunScore, CliError> {
    let pts = result_points(result, report.results.spec.bin_steps.is_some());
    score_points(run, result.diverged.is_some(), &pts, &report.scoring)
        .map_err(|e| CliError::Usage(format!("{at}: run {run} {e}")))
}

/// The confirmation of `report` from `runs` (each compared configuration's
/// runs, in run order): checks that every configuration [`findings::compared_configs`]
/// names has exactly the runs `first_run..first_run + n`, none of the
/// sweep's, and tests the findings on them.
pub fn apply(
    report: &Report,
    n: u32,
    mut runs: BTreeMap<usize, Vec<RunScore>>,
) -> Result<Confirmation, CliError> {
    check_n(report, n)?;
    let first_run = report.results.spec.runs;
    let wanted = findings::compared_configs(&report.results.configs, &report.stats);
    runs.retain(|c, _| wanted.contains(c));
    for &c in &wanted {
        let got: Vec<u32> = runs
            .get(&c)
            .map_or(Vec::new(), |r| r.iter().map(|s| s.run).collect::<Vec<_>>());
        let want: Vec<u32> = (first_run..first_run + n).collect();
        if got != want {
            return Err(CliError::Io(format!(
                "confirmation runs of config {c}: runs {:?}, expected {first_run}..{} \
                 (fresh run numbers after the sweep's 0..{first_run})",
                got,
                first_run + n
            )));
        }
    }
    let stats: BTreeMap<usize, ConfigStats> = runs
        .iter()
        .map(|(&c, r)| (c, config_stats_of(c, r)))
        .collect();
    let findings = findings::findings_on(
        report.scoring.task,
        &report.results.configs,
        &report.stats,
        &|c| stats.get(&c).map(|s| s.scores.as_slice()),
    );
    Ok(Confirmation {
        n,
        first_run,
        configs: wanted,
        runs,
        stats,
        findings,
    })
}

/// How to run the confirmation runs.
#[derive(Clone, Debug)]
pub struct RunPlan {
    /// Runs per configuration.
    pub n: u32,
    /// The directory (`OUT/confirm`).
    pub dir: PathBuf,
    /// CPU threads (`None`: every core).
    pub threads: Option<usize>,
    /// Whether to draw the progress bar.
    pub progress: bool,
}

/// Reads `dir`'s journal: the records of `key` for the configurations
/// `wanted` at runs `first..first + n` (others of `key` are kept and
/// ignored; anything else is refused).
fn recover(
    path: &Path,
    key: &str,
    legacy_key: &str,
    n_configs: usize,
    first: u32,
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
                "{at}: a record of another sweep (`{}`, this one is `{key}`): this directory \
                 holds another sweep's confirmation runs; remove `{}` or report into another --out",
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
        if run < first {
            return Err(CliError::Io(format!(
                "{at}: run {run} of config {config} is one of the sweep's runs (0..{first}); \
                 confirmation runs must be fresh"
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
    check_n(report, plan.n)?;
    let spec = &report.results.spec;
    let all = configs::enumerate(spec)?;
    if all.len() != report.results.configs.len() {
        return Err(CliError::Usage(format!(
            "{}: the spec gives {} configurations, configs.csv has {}",
            report.results.dir.display(),
            all.len(),
            report.results.configs.len()
        )));
    }
    let wanted = findings::compared_configs(&report.results.configs, &report.stats);
    let first = spec.runs;
    let key = journal_key(report);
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
    let mut done = recover(&path, &key, &legacy_key, all.len(), first, &recovered)?;
    let mut journal = Journal::open(&path, &recovered)?;
    let todo: Vec<(usize, u32)> = wanted
        .iter()
        .flat_map(|&c| (first..first + plan.n).map(move |r| (c, r)))
        .filter(|k| !done.contains_key(k))
        .collect();
    let needed = wanted.len() as u64 * u64::from(plan.n);
    if !todo.is_empty() {
        let already = needed - todo.len() as u64;
        if already > 0 {
            eprintln!("confirmation: resuming, {already} of {needed} runs already done");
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
        for r in first..first + plan.n {
            let rec = done.get(&(c, r)).ok_or_else(|| {
                CliError::Io(format!(
                    "confirmation run {r} of config {c} did not finish; run the same command again"
                ))
            })?;
            let result = rec.result().expect("checked when read");
            v.push(score(report, r, &result, &path.display().to_string())?);
        }
        runs.insert(c, v);
    }
    let summary = serde_json::json!({
        "sweep": key,
        "runs_per_config": plan.n,
        "first_run": first,
        "configs": wanted,
        "instances": needed,
        "diverged": runs.values().flatten().filter(|r| r.diverged).count(),
    });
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
