//! Reading a finished sweep's results directory: `spec.toml` (parsed again
//! for the task, the run length and the bin size), `summary.json` (its
//! presence means the sweep is complete), `configs.csv`, `instances.csv` and
//! `curves.csv` (the report needs the curves: a spec with `record.curves =
//! false` cannot be reported).
//!
//! Every error names the file, and the line where there is one:
//! `sweeps/x/curves.csv:17: column `run`: cannot parse `x``.

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};

use acrl_reference::algorithm::Algorithm;

use crate::cli_error::CliError;
use crate::sweep::results::{
    CONFIGS_CSV, CURVES_CSV, INSTANCES_CSV, SPEC_TOML, SUMMARY_JSON, Summary,
};
use crate::sweep::spec::{self, SweepSpec};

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
    fs::read_to_string(path).map_err(|e| CliError::io("cannot read", path, e))
}

/// A CSV reader over `path` with the header checked to start with `expected`.
fn csv_reader(
    path: &Path,
    expected: &[&str],
) -> Result<(csv::Reader<fs::File>, csv::StringRecord), CliError> {
    let file = fs::File::open(path).map_err(|e| CliError::io("cannot open", path, e))?;
    let mut r = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(file);
    let header = r.headers().map_err(|e| csv_error(path, &e))?.clone();
    for (i, want) in expected.iter().enumerate() {
        if header.get(i) != Some(want) {
            return Err(usage(format!(
                "{}:1: column {} should be `{want}`, found `{}`",
                path.display(),
                i + 1,
                header.get(i).unwrap_or("")
            )));
        }
    }
    Ok((r, header))
}

/// Parses a cell: `Ok(None)` for an empty cell.
fn cell<T: std::str::FromStr>(
    path: &Path,
    line: u64,
    rec: &csv::StringRecord,
    i: usize,
    name: &str,
) -> Result<Option<T>, CliError> {
    let s = rec.get(i).unwrap_or("");
    if s.is_empty() {
        return Ok(None);
    }
    s.parse().map(Some).map_err(|_| {
        usage(format!(
            "{}:{line}: column `{name}`: cannot parse `{s}`",
            path.display()
        ))
    })
}

fn required<T: std::str::FromStr>(
    path: &Path,
    line: u64,
    rec: &csv::StringRecord,
    i: usize,
    name: &str,
) -> Result<T, CliError> {
    cell(path, line, rec, i, name)?.ok_or_else(|| {
        usage(format!(
            "{}:{line}: column `{name}` is empty",
            path.display()
        ))
    })
}

/// A CSV error as `FILE:LINE: …` (a malformed file is a usage error, exit
/// status 2; a failed read an I/O error, exit status 1).
fn csv_error(path: &Path, e: &csv::Error) -> CliError {
    let line = e.position().map_or(1, |p| p.line());
    match e.kind() {
        csv::ErrorKind::Io(io) => CliError::io("cannot read", path, io),
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => usage(format!(
            "{}:{line}: malformed CSV: {len} fields where the header has {expected_len}",
            path.display()
        )),
        _ => usage(format!("{}:{line}: malformed CSV: {e}", path.display())),
    }
}

fn line_of(rec: &csv::StringRecord) -> u64 {
    rec.position().map_or(0, |p| p.line())
}

/// Reads the results directory `dir`.
///
/// Errors: a directory that does not exist, or one without `summary.json`
/// (an unfinished sweep), or a shard, are usage errors (exit status 2)
/// naming the path; unreadable or malformed files name the file and line.
pub fn read(dir: &Path) -> Result<SweepResults, CliError> {
    read_finished(dir, false)
}

/// [`read()`], also of a finished shard's directory when `shards` (its
/// instances are then a slice of the sweep's).
pub fn read_finished(dir: &Path, shards: bool) -> Result<SweepResults, CliError> {
    if !dir.is_dir() {
        return Err(usage(format!(
            "results directory `{}` does not exist (run `acrl sweep SPEC --out {}` first)",
            dir.display(),
            dir.display()
        )));
    }
    // Never read a directory a sweep is writing.
    let _lock = crate::sweep::dir_lock::DirLock::shared(dir)?;
    let summary_path = dir.join(SUMMARY_JSON);
    if !summary_path.is_file() {
        return Err(usage(format!(
            "`{}` is not a finished sweep: `{}` is missing (the sweep is unfinished or still \
             running: run the same `acrl sweep` command again to finish it; for shards, `acrl merge`)",
            dir.display(),
            summary_path.display()
        )));
    }
    let summary: Summary = serde_json::from_str(&read_text(&summary_path)?)
        .map_err(|e| usage(format!("{}: {e}", summary_path.display())))?;
    if let Some(shard) = summary.shard.filter(|_| !shards) {
        return Err(usage(format!(
            "`{}` holds only shard {} of a sweep: merge the shards first (`acrl merge`)",
            dir.display(),
            shard.dir_name()
        )));
    }
    let spec_path = dir.join(SPEC_TOML);
    let spec_text = read_text(&spec_path)?;
    let spec = spec::parse(&spec_path.display().to_string(), &spec_text)?;
    let configs = read_configs(&dir.join(CONFIGS_CSV))?;
    if configs.len() as u64 != summary.configs {
        return Err(usage(format!(
            "{}: {} configurations, but summary.json says {}",
            dir.join(CONFIGS_CSV).display(),
            configs.len(),
            summary.configs
        )));
    }
    let instances = read_instances(&dir.join(INSTANCES_CSV), configs.len() as u64)?;
    if instances.len() as u64 != summary.instances {
        return Err(usage(format!(
            "{}: {} instances, but summary.json says {}",
            dir.join(INSTANCES_CSV).display(),
            instances.len(),
            summary.instances
        )));
    }
    let curves_path = dir.join(CURVES_CSV);
    if !curves_path.is_file() {
        return Err(usage(format!(
            "`{}` is missing: the report needs the learning curves (run the sweep with \
             `record.curves = true`, the default)",
            curves_path.display()
        )));
    }
    let curves = read_curves(&curves_path, spec.bin_steps.is_some())?;
    Ok(SweepResults {
        dir: dir.to_path_buf(),
        spec,
        spec_text,
        summary,
        configs,
        instances,
        curves,
    })
}

fn read_configs(path: &Path) -> Result<Vec<ConfigRow>, CliError> {
    let cols = [
        "config",
        "algorithm",
        "sigma_scaling",
        "tau",
        "lambda",
        "alpha_v_factor",
        "alpha_v",
        "alpha_u_factor",
        "alpha_u",
        "alpha_r_factor",
        "alpha_r",
        "alpha_w_factor",
        "alpha_w",
    ];
    let (mut r, _) = csv_reader(path, &cols)?;
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| csv_error(path, &e))?;
        let line = line_of(&rec);
        let id: u64 = required(path, line, &rec, 0, "config")?;
        if id != out.len() as u64 {
            return Err(usage(format!(
                "{}:{line}: configurations must be numbered 0, 1, …; found {id}",
                path.display()
            )));
        }
        let name = rec.get(1).unwrap_or("");
        let algorithm = Algorithm::from_name(name).ok_or_else(|| {
            usage(format!(
                "{}:{line}: unknown algorithm `{name}`",
                path.display()
            ))
        })?;
        out.push(ConfigRow {
            id,
            algorithm,
            tau: required(path, line, &rec, 3, "tau")?,
            alpha_v: cell(path, line, &rec, 5, "alpha_v_factor")?,
            alpha_u: required(path, line, &rec, 7, "alpha_u_factor")?,
            alpha_r: cell(path, line, &rec, 9, "alpha_r_factor")?,
            alpha_w: cell(path, line, &rec, 11, "alpha_w_factor")?,
        });
    }
    Ok(out)
}

fn read_instances(path: &Path, configs: u64) -> Result<Vec<InstanceRow>, CliError> {
    let cols = [
        "instance",
        "config",
        "run",
        "steps",
        "episodes",
        "curve_points",
        "curve_mean",
        "curve_final",
        "diverged",
        "divergence_step",
    ];
    let (mut r, _) = csv_reader(path, &cols)?;
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| csv_error(path, &e))?;
        let line = line_of(&rec);
        let config: u64 = required(path, line, &rec, 1, "config")?;
        if config >= configs {
            return Err(usage(format!(
                "{}:{line}: config {config} is not in configs.csv ({configs} configurations)",
                path.display()
            )));
        }
        let diverged = match rec.get(8).unwrap_or("") {
            "true" => true,
            "false" => false,
            other => {
                return Err(usage(format!(
                    "{}:{line}: column `diverged`: expected true or false, found `{other}`",
                    path.display()
                )));
            }
        };
        let curve_mean: Option<f64> = cell(path, line, &rec, 6, "curve_mean")?;
        out.push(InstanceRow {
            instance: required(path, line, &rec, 0, "instance")?,
            config,
            run: required(path, line, &rec, 2, "run")?,
            steps: required(path, line, &rec, 3, "steps")?,
            curve_points: required(path, line, &rec, 5, "curve_points")?,
            curve_mean: curve_mean.filter(|m| m.is_finite()),
            curve_final: cell::<f64>(path, line, &rec, 7, "curve_final")?.filter(|m| m.is_finite()),
            diverged,
            divergence_step: cell(path, line, &rec, 9, "divergence_step")?,
        });
    }
    Ok(out)
}

fn read_curves(path: &Path, binned: bool) -> Result<HashMap<(u64, u32), Vec<f64>>, CliError> {
    // Pendulum: config,run,bin,end_step,mean_reward (value column 4);
    // mountain car: config,run,episode,steps,total_reward,… (the return,
    // value column 4).
    let cols: &[&str] = if binned {
        &["config", "run", "bin", "end_step", "mean_reward"]
    } else {
        &["config", "run", "episode", "steps", "total_reward"]
    };
    let value_col = 4;
    let (mut r, _) = csv_reader(path, cols)?;
    let mut out: HashMap<(u64, u32), Vec<f64>> = HashMap::new();
    let mut rec = csv::StringRecord::new();
    loop {
        match r.read_record(&mut rec) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(csv_error(path, &e)),
        }
        let line = line_of(&rec);
        let config: u64 = required(path, line, &rec, 0, "config")?;
        let run: u32 = required(path, line, &rec, 1, "run")?;
        let point: u64 = required(path, line, &rec, 2, cols[2])?;
        let value: Option<f64> = cell(path, line, &rec, value_col, cols[value_col])?;
        let curve = out.entry((config, run)).or_default();
        if point != curve.len() as u64 + 1 {
            return Err(usage(format!(
                "{}:{line}: {} {point} of config {config} run {run} is out of order (expected {})",
                path.display(),
                cols[2],
                curve.len() + 1
            )));
        }
        // A non-finite point (an empty cell) ends the usable curve; the
        // divergence rule fills the rest.
        curve.push(value.filter(|v| v.is_finite()).unwrap_or(f64::NAN));
    }
    for curve in out.values_mut() {
        if let Some(i) = curve.iter().position(|v| v.is_nan()) {
            curve.truncate(i);
        }
    }
    Ok(out)
}
