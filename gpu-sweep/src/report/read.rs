//! Reading a finished sweep's results directory for a report, from its
//! journal: `summary.json` (its presence means the directory is complete),
//! `spec.toml` (parsed for the task, the run length and the bin size, and
//! checked against the fingerprint `summary.json` records), and
//! `journal.jsonl`, every line checksummed and admitted against the spec
//! ([`crate::sweep::admit`]). `configs.csv`, `instances.csv`, `curves.csv`
//! and `summary.json` are written from the journal, so they are held to
//! what it gives, byte for byte ([`crate::sweep::derived`]); the report's
//! numbers come from the journal's records, never from an edited CSV.
//!
//! Every error names the file, and the line where there is one:
//! `sweeps/x/curves.csv:17: differs from what the journal gives …`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use acrl_reference::algorithm::Algorithm;

use crate::cli_error::CliError;
use crate::curve::Curve;
use crate::experiment::RunResult;
use crate::sweep::configs::{SweepConfig, config_and_run};
use crate::sweep::derived;
use crate::sweep::results::{Finished, SPEC_TOML, SUMMARY_JSON, Summary};
use crate::sweep::spec::{self, SweepSpec};

use super::score;

/// One row of `configs.csv`: the factors (step sizes before division by the
/// active features), `None` on an axis the algorithm does not use.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigRow {
    /// The configuration's number.
    pub id: u64,
    /// Its algorithm.
    pub algorithm: Algorithm,
    /// τ = 1 / (1 − λ).
    pub tau: f64,
    /// The critic's step-size factor (none for A).
    pub alpha_v: Option<f64>,
    /// The actor's step-size factor.
    pub alpha_u: f64,
    /// The average reward's step-size factor (pendulum only).
    pub alpha_r: Option<f64>,
    /// INAC's α_w factor.
    pub alpha_w: Option<f64>,
}

/// One row of `instances.csv`, the columns the report uses.
#[derive(Clone, Debug, PartialEq)]
pub struct InstanceRow {
    /// The instance's number, `config × runs + run`.
    pub instance: u64,
    /// The configuration.
    pub config: u64,
    /// The run number.
    pub run: u32,
    /// The steps it ran.
    pub steps: u64,
    /// Completed curve points (bins or episodes).
    pub curve_points: u64,
    /// The mean of those points (`None`: no point, or not finite).
    pub curve_mean: Option<f64>,
    /// `curve_final` (`None`: an empty cell).
    pub curve_final: Option<f64>,
    /// Whether the run stopped because it diverged.
    pub diverged: bool,
    /// The step it diverged at.
    pub divergence_step: Option<u64>,
}

/// A finished sweep, read back.
#[derive(Debug)]
pub struct SweepResults {
    /// The directory.
    pub dir: PathBuf,
    /// The spec as run.
    pub spec: SweepSpec,
    /// Its text, `spec.toml` verbatim.
    pub spec_text: String,
    /// `summary.json`.
    pub summary: Summary,
    /// Every configuration, in `configs.csv` order (its id is its index).
    pub configs: Vec<ConfigRow>,
    /// Every instance.
    pub instances: Vec<InstanceRow>,
    /// Each instance's curve (`(config, run)` → each bin's mean reward per
    /// step, or each episode's return), in order, cut at its first
    /// non-finite point; an instance without a row has no entry.
    pub curves: HashMap<(u64, u32), Vec<f64>>,
}

fn usage(msg: String) -> CliError {
    CliError::Usage(msg)
}

fn read_text(path: &Path) -> Result<String, CliError> {
    crate::regular_file::read_to_string(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::InvalidInput | std::io::ErrorKind::InvalidData => {
            usage(format!("`{}`: {e}", path.display()))
        }
        _ => CliError::io("cannot read", path, e),
    })
}

/// Reads the finished sweep directory `dir` ([`read_verified`]) for a
/// report: a shard's directory is refused (merge the shards first, or keep
/// them as compact results).
///
/// Errors: a directory that does not exist, one without `summary.json` (an
/// unfinished sweep), a shard, a `spec.toml` that is not the one the
/// results were made with, a journal line that cannot stand for a result,
/// and a file that differs from what the journal gives are usage errors
/// (exit status 2) naming the path, and the line where there is one.
pub fn read(dir: &Path) -> Result<SweepResults, CliError> {
    let results = read_verified(dir)?;
    if let Some(shard) = results.summary.shard {
        return Err(usage(format!(
            "`{}` holds only shard {} of a sweep: merge the shards first (`acrl merge`), or keep \
             them as compact results (`acrl compact`) and report those",
            dir.display(),
            shard.dir_name()
        )));
    }
    Ok(results)
}

/// Refuses a `spec.toml` (at `spec_path`, parsed as `spec`, text
/// `spec_text`) that is not the one the results were made with, whose
/// fingerprint `summary.json` records as `recorded`. A `recorded` of the
/// fingerprint's old form (of the file's bytes) is sent to `acrl migrate`.
pub fn check_fingerprint(
    spec_path: &Path,
    spec: &SweepSpec,
    spec_text: &str,
    recorded: &str,
) -> Result<(), CliError> {
    let fp = crate::sweep::fingerprint::spec_fingerprint(spec);
    if fp == recorded {
        return Ok(());
    }
    let dir = spec_path.parent().unwrap_or(spec_path);
    if recorded == crate::sweep::fingerprint::legacy_fingerprint(spec_text) {
        let at = dir.join(SUMMARY_JSON).display().to_string();
        return Err(crate::sweep::fingerprint::needs_migration(
            dir, &at, recorded, &fp,
        ));
    }
    Err(usage(format!(
        "`{}` is not the spec these results were made with: its fingerprint is {fp}, and \
         summary.json, written with the results, records {}: a value of spec.toml was changed \
         after the sweep ran; restore it (the results belong to the spec that made them)",
        spec_path.display(),
        crate::sweep::location::quoted(recorded, '`')
    )))
}

/// The report's rows of `configs`.
pub fn config_rows(configs: &[SweepConfig]) -> Vec<ConfigRow> {
    configs
        .iter()
        .map(|c| ConfigRow {
            id: c.id,
            algorithm: c.algorithm,
            tau: c.decay.tau,
            alpha_v: c.alpha_v.map(|s| s.factor),
            alpha_u: c.alpha_u.factor,
            alpha_r: c.alpha_r.map(|s| s.factor),
            alpha_w: c.alpha_w.map(|s| s.factor),
        })
        .collect()
}

/// Instance `index` of `spec`, whose run gave `result`, as `instances.csv`
/// and `curves.csv` record it: its row and its curve points (cut at the
/// first non-finite one, as the files leave such a point empty).
pub fn instance_of(spec: &SweepSpec, index: u64, result: &RunResult) -> (InstanceRow, Vec<f64>) {
    let (config, run) = config_and_run(spec, index);
    let curve = Curve::from_result(result, spec.bin_steps);
    let row = InstanceRow {
        instance: index,
        config,
        run,
        steps: result.steps,
        curve_points: curve.len() as u64,
        curve_mean: curve.mean().filter(|m| m.is_finite()),
        curve_final: curve.final_value().filter(|m| m.is_finite()),
        diverged: result.diverged.is_some(),
        divergence_step: result.diverged.map(|d| d.step),
    };
    (row, score::result_points(result, spec.bin_steps.is_some()))
}

/// Reads the finished sweep or shard directory `dir` from its journal, the
/// checksummed record of every instance, after checking that `spec.toml` is
/// the one `summary.json` was written for and that every other file is
/// what the journal gives, byte for byte ([`derived`]): what is reported
/// is what the engine wrote, never an edited CSV.
pub fn read_verified(dir: &Path) -> Result<SweepResults, CliError> {
    if !dir.is_dir() {
        return Err(usage(format!(
            "results directory `{}` does not exist",
            dir.display()
        )));
    }
    let _lock = crate::sweep::dir_lock::DirLock::shared(dir)?;
    let summary_path = dir.join(SUMMARY_JSON);
    if !summary_path.exists() {
        return Err(usage(format!(
            "`{}` is not a finished sweep: `{}` is missing (the sweep is unfinished or still \
             running: run the same `acrl sweep` command again to finish it)",
            dir.display(),
            summary_path.display()
        )));
    }
    let summary: Summary = serde_json::from_str(&read_text(&summary_path)?)
        .map_err(|e| usage(format!("{}: {e}", summary_path.display())))?;
    let spec_path = dir.join(SPEC_TOML);
    let spec_text = read_text(&spec_path)?;
    let spec = spec::parse(&spec_path.display().to_string(), &spec_text)?;
    check_fingerprint(&spec_path, &spec, &spec_text, &summary.spec_fingerprint)?;
    crate::sweep::limits::check(&spec)?;
    let (configs, records) = derived::records(dir, &spec, &spec_text, summary.shard)?;
    derived::check_files(
        dir,
        &Finished {
            spec: &spec,
            spec_text: &spec_text,
            configs: &configs,
            records: &records,
            shard: summary.shard,
        },
    )?;
    let mut instances = Vec::with_capacity(records.len());
    let mut curves = HashMap::with_capacity(records.len());
    for r in &records {
        let result = r.result().expect("admitted records have known causes");
        let (row, points) = instance_of(&spec, r.index, &result);
        if !points.is_empty() {
            curves.insert((row.config, row.run), points);
        }
        instances.push(row);
    }
    Ok(SweepResults {
        dir: dir.to_path_buf(),
        spec,
        spec_text,
        summary,
        configs: config_rows(&configs),
        instances,
        curves,
    })
}
