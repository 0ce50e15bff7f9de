//! `acrl report RESULTS --extend MORE`: the configurations of further
//! results of the same task pooled with the first's, for the report to
//! select from.
//!
//! A sub-grid swept where a grid's optima sit on its edge, or along an axis
//! the grid ties (INAC's α_w), is a sweep with a spec of its own. Its runs
//! are nonetheless the grid's wherever its parameters are: a configuration
//! is its parameters (algorithm, σ² scaling, λ and τ, α_v, α_u, α_r and the
//! effective α_w) and a run is keyed by (seed, run) only. So results of the
//! same task, seed, runs per configuration, length, recording, precision
//! and agent options can be pooled:
//!
//! - every source is read and checked as it would be alone (a sweep
//!   directory from its journal, compact results with their digests and
//!   rows, [`super::compact`]);
//! - a source that differs from the first in one of those is refused,
//!   naming the field and both values;
//! - the pool's configurations are the first source's, numbered as there,
//!   then each further source's configurations not seen before, in its
//!   order, numbered on; a configuration found in two sources must have
//!   the same runs bit for bit (every column of its compact rows but the
//!   spec, instance and configuration numbers), else the results are
//!   refused, naming the configuration and the run;
//! - selection, the findings and `--confirm` then work on the pool as on
//!   one sweep (ties go to the lowest number, so to the earliest source);
//!   the best configurations of compact sources are rerun for their
//!   learning curves, each on its own source's instance numbers and
//!   checked bit for bit against that source's rows.
//!
//! `report.md` and `findings.json` list the sources and say which source
//! each compared configuration came from ([`sources_md`],
//! [`sources_json`]).

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use acrl_reference::Algorithm;
use serde_json::{Value, json};

use super::Report;
use super::compact::{self, Compact};
use super::read::{ConfigRow, SweepResults};
use super::score::{RunScore, Scoring};
use super::select::{self, describe};
use crate::cli_error::CliError;
use crate::experiment::{Length, Task};
use crate::sweep::configs::{self, SweepConfig};
use crate::sweep::spec::SweepSpec;

/// One of the pooled results.
#[derive(Clone, Debug)]
pub struct Source {
    /// How it is named (the base: `--source-label`; the others: as given).
    pub label: String,
    /// Its directory.
    pub dir: PathBuf,
    /// Its spec's fingerprint.
    pub fingerprint: String,
    /// Its `spec.toml`, verbatim.
    pub spec_text: String,
    /// Its configurations.
    pub configs: usize,
    /// Its instances.
    pub instances: u64,
    /// Of its configurations, those not in an earlier source.
    pub new_configs: usize,
}

/// Where the pool's configurations came from.
#[derive(Clone, Debug)]
pub struct Pool {
    /// The sources, the base first.
    pub sources: Vec<Source>,
    /// Each pooled configuration's first source and its number there.
    pub origin: Vec<(usize, usize)>,
    /// Each pooled configuration's later sources and its numbers there.
    pub also: Vec<Vec<(usize, usize)>>,
    /// The pooled configurations, as they run, numbered as pooled.
    pub configs: Vec<SweepConfig>,
}

impl Pool {
    /// `config 17 of `DIR``: where pooled configuration `c` came from.
    pub fn where_from(&self, c: usize) -> String {
        let (s, k) = self.origin[c];
        format!("config {k} of `{}`", self.sources[s].label)
    }
}

/// What identifies a configuration's runs: its parameters, as bits.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct Key {
    algorithm: Algorithm,
    sigma: acrl_reference::SigmaScaling,
    lambda: u64,
    tau: u64,
    v: Option<u64>,
    u: u64,
    r: Option<u64>,
    w: Option<u64>,
}

fn key(c: &SweepConfig) -> Key {
    Key {
        algorithm: c.algorithm,
        sigma: c.sigma_scaling,
        lambda: c.decay.lambda.to_bits(),
        tau: c.decay.tau.to_bits(),
        v: c.alpha_v.map(|s| s.factor.to_bits()),
        u: c.alpha_u.factor.to_bits(),
        r: c.alpha_r.map(|s| s.factor.to_bits()),
        w: c.alpha_w.map(|s| s.factor.to_bits()),
    }
}

/// `100 episodes`, `100000 steps`.
pub fn length_text(l: Length) -> String {
    match l {
        Length::Steps(n) => format!("{n} steps"),
        Length::Episodes(n) => format!("{n} episodes"),
    }
}

/// What must be equal for two specs' runs of one configuration to be the
/// same: (field, its value as text; floats in their shortest round-trip
/// form, so that equal text is equal bits).
fn run_fields(spec: &SweepSpec) -> Vec<(&'static str, String)> {
    let o = &spec.options;
    vec![
        (
            "task",
            match spec.task {
                Task::Robot(_) => format!("{:?}", spec.task),
                t => t.name().into(),
            },
        ),
        ("seed", spec.seed.to_string()),
        ("runs", spec.runs.to_string()),
        ("length", length_text(spec.length)),
        (
            "record.bin_steps",
            spec.bin_steps.map_or("none".into(), |b| b.to_string()),
        ),
        ("precision", spec.precision.name().into()),
        ("options.gamma", format!("{:?}", o.gamma)),
        (
            "options.sigma_scaling",
            o.sigma_scaling
                .map_or("each algorithm's own".into(), |s| format!("{s:?}")),
        ),
        (
            "options.trace_threshold",
            format!("{:?}", o.trace_threshold),
        ),
        ("options.sigma0", format!("{:?}", o.sigma0)),
        ("options.sigma_epsilon", format!("{:?}", o.sigma_epsilon)),
        ("options.sigma_min", format!("{:?}", o.sigma_min)),
        ("options.mu0", format!("{:?}", o.mu0)),
    ]
}

/// Refuses `other` (labelled `lo`) unless its runs are keyed as `base`'s
/// (labelled `lb`) are.
fn check_same_runs(
    lb: &str,
    base: &SweepSpec,
    lo: &str,
    other: &SweepSpec,
) -> Result<(), CliError> {
    for ((field, b), (_, o)) in run_fields(base).into_iter().zip(run_fields(other)) {
        if b != o {
            return Err(CliError::flag(
                "--extend",
                format!(
                    "`{lo}` cannot extend `{lb}`: its `{field}` is {o}, `{lb}`'s is {b}; --extend \
                     pools results of the same task, seed, runs, length, recording, precision and \
                     options (only then do the same parameters give the same runs)"
                ),
            ));
        }
    }
    Ok(())
}

/// One source read: its results as compact rows, its configurations as
/// they run, and whether its runs carry their curves (a sweep directory's
/// do; compact results' are rerun for them).
struct Read {
    label: String,
    compact: Compact,
    configs: Vec<SweepConfig>,
    curves: bool,
}

fn read_source(dir: &Path, label: String) -> Result<Read, CliError> {
    let (compact, curves) = if compact::is_compact(dir) {
        (compact::read(dir)?, false)
    } else {
        (Compact::from_sweep(dir)?, true)
    };
    let configs = configs::enumerate(&compact.results.spec)?;
    Ok(Read {
        label,
        compact,
        configs,
        curves,
    })
}

/// The columns of a compact row that a run's result gives (all but the
/// spec, instance and config numbers): `steps,…,curve_final`.
fn result_columns(row: &str) -> &str {
    row.trim_end().splitn(5, ',').nth(4).unwrap_or("")
}

/// Run `r` of configuration `k` of `src`: its row's [`result_columns`].
fn result_of(src: &Read, k: usize, r: u32) -> &str {
    let i = configs::instance_index(&src.compact.results.spec, k as u64, r);
    result_columns(src.compact.row(i))
}

/// The pool, before its best configurations are given their curves.
struct Joined {
    results: SweepResults,
    scoring: Scoring,
    runs: Vec<Vec<RunScore>>,
    pool: Pool,
    read: Vec<Read>,
}

/// Pools `sources` (the base first): see the module's description.
fn join(mut sources: Vec<Read>) -> Result<Joined, CliError> {
    let base_spec = sources[0].compact.results.spec.clone();
    let base_label = sources[0].label.clone();
    for s in &sources[1..] {
        check_same_runs(&base_label, &base_spec, &s.label, &s.compact.results.spec)?;
    }
    for (i, s) in sources.iter().enumerate() {
        let fp = &s.compact.results.summary.spec_fingerprint;
        if let Some(e) = sources[..i]
            .iter()
            .find(|e| &e.compact.results.summary.spec_fingerprint == fp)
        {
            return Err(CliError::flag(
                "--extend",
                format!(
                    "`{}` holds results of the same spec as `{}` (fingerprint {fp}): it adds no \
                     configuration",
                    s.label, e.label
                ),
            ));
        }
    }
    let runs_per = base_spec.runs;
    let mut index: HashMap<Key, usize> = HashMap::new();
    let mut origin: Vec<(usize, usize)> = Vec::new();
    let mut also: Vec<Vec<(usize, usize)>> = Vec::new();
    let mut configs: Vec<SweepConfig> = Vec::new();
    let mut rows: Vec<ConfigRow> = Vec::new();
    let mut runs: Vec<Vec<RunScore>> = Vec::new();
    let mut algorithms: Vec<Algorithm> = Vec::new();
    let mut infos = Vec::new();
    for s in 0..sources.len() {
        let mut new_configs = 0;
        for k in 0..sources[s].configs.len() {
            let c = sources[s].configs[k];
            match index.get(&key(&c)) {
                Some(&p) => {
                    let (s0, k0) = origin[p];
                    for r in 0..runs_per {
                        let first = result_of(&sources[s0], k0, r);
                        let here = result_of(&sources[s], k, r);
                        if first != here {
                            return Err(CliError::Usage(format!(
                                "config {k} of `{}` ({}: {}) is config {k0} of `{}`, the same \
                                 parameters, but its run {r} differs: `{}` has \
                                 steps,diverged,divergence_step,completed_points,score,curve_final \
                                 = {first}, `{}` has {here}. The same parameters and (seed, run) \
                                 give the same run, so one of these results is not what acrl \
                                 makes (edited, or made by an acrl whose results differ)",
                                sources[s].label,
                                c.algorithm.name(),
                                describe(&super::read::config_rows(&[c])[0]),
                                sources[s0].label,
                                sources[s0].label,
                                sources[s].label
                            )));
                        }
                    }
                    also[p].push((s, k));
                }
                None => {
                    let p = configs.len();
                    index.insert(key(&c), p);
                    origin.push((s, k));
                    also.push(Vec::new());
                    let mut row = super::read::config_rows(&[c]).remove(0);
                    row.id = p as u64;
                    rows.push(row);
                    configs.push(SweepConfig { id: p as u64, ..c });
                    runs.push(std::mem::take(&mut sources[s].compact.runs[k]));
                    if !algorithms.contains(&c.algorithm) {
                        algorithms.push(c.algorithm);
                    }
                    new_configs += 1;
                }
            }
        }
        let r = &sources[s].compact.results;
        infos.push(Source {
            label: sources[s].label.clone(),
            dir: r.dir.clone(),
            fingerprint: r.summary.spec_fingerprint.clone(),
            spec_text: r.spec_text.clone(),
            configs: sources[s].configs.len(),
            instances: r.summary.instances,
            new_configs,
        });
    }
    let base = &sources[0].compact;
    let results = SweepResults {
        dir: base.results.dir.clone(),
        spec: SweepSpec {
            algorithms,
            ..base_spec
        },
        spec_text: base.results.spec_text.clone(),
        summary: base.results.summary.clone(),
        configs: rows,
        instances: Vec::new(),
        curves: HashMap::new(),
    };
    Ok(Joined {
        results,
        scoring: base.scoring,
        runs,
        pool: Pool {
            sources: infos,
            origin,
            also,
            configs,
        },
        read: sources,
    })
}

impl Joined {
    /// Gives each algorithm's best configuration its learning curves: from
    /// its source's runs where that is a sweep directory, else by rerunning
    /// it on its source's instance numbers, checked bit for bit against
    /// that source's rows.
    fn rerun_best(&mut self, threads: Option<usize>, progress: bool) -> Result<(), CliError> {
        let stats = select::config_stats(&self.runs);
        let best: Vec<usize> = self
            .results
            .spec
            .algorithms
            .iter()
            .filter_map(|&a| select::best_of(&self.results.configs, &stats, a))
            .collect();
        for (s, src) in self.read.iter().enumerate() {
            if src.curves {
                continue;
            }
            let spec = &src.compact.results.spec;
            let mine: Vec<(usize, usize)> = best
                .iter()
                .filter(|&&c| self.pool.origin[c].0 == s)
                .map(|&c| (c, self.pool.origin[c].1))
                .collect();
            if mine.is_empty() {
                continue;
            }
            let instances: Vec<u64> = mine
                .iter()
                .flat_map(|&(_, k)| {
                    (0..spec.runs).map(move |r| configs::instance_index(spec, k as u64, r))
                })
                .collect();
            let reruns = src.compact.rerun_and_check(&instances, threads, progress)?;
            for (&i, rerun) in instances.iter().zip(reruns) {
                let (k, r) = configs::config_and_run(spec, i);
                let &(c, _) = mine
                    .iter()
                    .find(|&&(_, kk)| kk as u64 == k)
                    .expect("an instance of a best configuration");
                self.runs[c][r as usize].curve = rerun.curve;
            }
        }
        Ok(())
    }
}

/// Reads `base` (labelled `base_label`) and each of `more`, pools them
/// (see the module's description), gives the best configurations their
/// learning curves (rerunning those of compact results on `threads`) and
/// analyses the pool.
pub fn load(
    base: &Path,
    base_label: &str,
    more: &[PathBuf],
    threads: Option<usize>,
    progress: bool,
) -> Result<Report, CliError> {
    let mut read = vec![read_source(base, base_label.to_owned())?];
    for d in more {
        read.push(read_source(d, d.display().to_string())?);
    }
    let mut joined = join(read)?;
    crate::note!(
        "acrl report: {} configurations pooled from {} results; rerunning the best \
         configurations of compact results for their learning curves",
        joined.pool.configs.len(),
        joined.pool.sources.len()
    );
    joined.rerun_best(threads, progress)?;
    let mut report = super::analyse_scored(joined.results, joined.scoring, joined.runs);
    report.pool = Some(joined.pool);
    Ok(report)
}

/// The configurations of `report` as they run, numbered as in the report:
/// the pool's, or its spec's.
pub fn run_configs(report: &Report) -> Result<Vec<SweepConfig>, CliError> {
    match &report.pool {
        Some(p) => Ok(p.configs.clone()),
        None => configs::enumerate(&report.results.spec),
    }
}

/// What the confirmation journal's key adds for a pool: `+FINGERPRINT` of
/// each further source, in order (the pool's numbering depends on them);
/// empty without `--extend`.
pub fn journal_suffix(report: &Report) -> String {
    report.pool.as_ref().map_or(String::new(), |p| {
        p.sources[1..]
            .iter()
            .map(|s| format!("+{}", s.fingerprint))
            .collect()
    })
}

/// `findings.json`'s `sources`: each source, and where each compared
/// configuration came from; `null` without `--extend`.
pub fn sources_json(report: &Report) -> Value {
    let Some(p) = &report.pool else {
        return Value::Null;
    };
    let compared = super::findings::compared_configs(&report.results.configs, &report.stats);
    json!({
        "results": p.sources.iter().map(|s| json!({
            "label": s.label,
            "spec_fingerprint": s.fingerprint,
            "configs": s.configs,
            "new_configs": s.new_configs,
            "instances": s.instances,
        })).collect::<Vec<_>>(),
        "compared_configs": compared.iter().map(|&c| {
            let (s, k) = p.origin[c];
            json!({
                "config": c,
                "source": p.sources[s].label,
                "source_config": k,
                "also_in": p.also[c].iter().map(|&(s, k)| json!({
                    "source": p.sources[s].label, "source_config": k,
                })).collect::<Vec<_>>(),
            })
        }).collect::<Vec<_>>(),
    })
}

/// `report.md`'s section on the pooled sources; `None` without `--extend`.
pub fn sources_md(report: &Report) -> Option<String> {
    let p = report.pool.as_ref()?;
    let mut s = String::from(
        "## Sources (`--extend`)\n\nThe configurations of these results are pooled: a \
         configuration is its parameters, and its runs are keyed by (seed, run), so a \
         configuration found in two of them has the same runs there (checked bit for bit). \
         Configurations are numbered as in the first, then in each further one's order; \
         selection, findings and confirmation run over them all.\n\n\
         | results | spec fingerprint | configurations | new to the pool | instances |\n\
         |---|---|---:|---:|---:|\n",
    );
    for src in &p.sources {
        let _ = writeln!(
            s,
            "| `{}` | `{}` | {} | {} | {} |",
            src.label, src.fingerprint, src.configs, src.new_configs, src.instances
        );
    }
    let _ = writeln!(
        s,
        "\nWhere each configuration the findings compare came from:\n\n\
         | config | algorithm | parameters | from | also in |\n|---:|---|---|---|---|"
    );
    for c in super::findings::compared_configs(&report.results.configs, &report.stats) {
        let row = &report.results.configs[c];
        let others: Vec<String> = p.also[c]
            .iter()
            .map(|&(s, k)| format!("config {k} of `{}`", p.sources[s].label))
            .collect();
        let _ = writeln!(
            s,
            "| {c} | {} | {} | {} | {} |",
            row.algorithm.name(),
            describe(row),
            p.where_from(c),
            if others.is_empty() {
                "–".into()
            } else {
                others.join(", ")
            }
        );
    }
    for src in &p.sources[1..] {
        let _ = writeln!(
            s,
            "\n`{}/spec.toml`:\n\n```toml\n{}\n```",
            src.label,
            src.spec_text.trim_end()
        );
    }
    s.push('\n');
    Some(s)
}
