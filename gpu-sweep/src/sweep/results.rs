//! The final files of a sweep directory, written from the journal's records
//! in canonical order, so that they depend only on the results, never on the
//! order instances finished in, on the thread count or on interruptions.
//!
//! Floats use Rust's shortest round-trip form (`{}`; `{:e}` below 1e-5 or
//! from 1e16 on); a non-finite value is an empty cell, never `NaN`, except
//! τ = ∞ (λ = 1), written `inf`.

use std::fs::File;
use std::io::{BufWriter, Write};

use serde::Serialize;

use super::configs::{SweepConfig, config_and_run};
use super::fingerprint::spec_fingerprint;
use super::record::InstanceRecord;
use super::shard::Shard;
use super::spec::SweepSpec;
use crate::cli_error::CliError;
use crate::curve::Curve;
use crate::output_dir::OutputDir;
use crate::run_args::StepSize;

/// The spec as run, verbatim.
pub const SPEC_TOML: &str = "spec.toml";
/// One row per configuration.
pub const CONFIGS_CSV: &str = "configs.csv";
/// One row per instance.
pub const INSTANCES_CSV: &str = "instances.csv";
/// The learning curves, long format.
pub const CURVES_CSV: &str = "curves.csv";
/// Counts; written last, so its presence means the directory is complete.
pub const SUMMARY_JSON: &str = "summary.json";
/// Timings of the last invocation (not part of the reproducible results).
pub const TIMING_JSON: &str = "timing.json";

/// A float cell.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        String::new()
    } else if x != 0.0 && !(1e-5..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// What `summary.json` holds.
#[derive(Clone, Debug, Serialize, serde::Deserialize, PartialEq)]
pub struct Summary {
    /// This file's format version.
    pub format: u32,
    /// The spec's fingerprint ([`super::fingerprint::spec_fingerprint`]).
    pub spec_fingerprint: String,
    /// The task.
    pub task: String,
    /// f32 or f64.
    pub precision: String,
    /// The slice this directory holds; `None` for a whole sweep.
    pub shard: Option<Shard>,
    /// Configurations in the sweep.
    pub configs: u64,
    /// Runs per configuration.
    pub runs: u32,
    /// Instances in the whole sweep.
    pub instances_in_sweep: u64,
    /// Instances in this directory.
    pub instances: u64,
    /// Instances that diverged.
    pub diverged: u64,
    /// Total steps over all instances.
    pub instance_steps: u64,
    /// Whether every instance came from a backend that promised bit-exact
    /// results (else: measured against the CPU).
    pub bit_exact: bool,
    /// What a point of `curves.csv` measures.
    pub curve: String,
    /// The files.
    pub files: Vec<String>,
}

/// Everything the final files are made from.
#[derive(Debug)]
pub struct Finished<'a> {
    /// The spec.
    pub spec: &'a SweepSpec,
    /// Its text.
    pub spec_text: &'a str,
    /// Every configuration.
    pub configs: &'a [SweepConfig],
    /// The instances of this directory, sorted by index.
    pub records: &'a [InstanceRecord],
    /// The slice, if sharded.
    pub shard: Option<Shard>,
}

fn create(dir: &OutputDir, name: &str) -> Result<(BufWriter<File>, std::path::PathBuf), CliError> {
    // A new file, never one written through whatever had the name.
    dir.stage(name, b"")?;
    let path = dir.staging_path(name);
    let file = std::fs::OpenOptions::new()
        .write(true)
        .open(&path)
        .map_err(|e| CliError::io("cannot create", &path, e))?;
    Ok((BufWriter::new(file), path))
}

fn io(path: &std::path::Path, e: std::io::Error) -> CliError {
    CliError::io("cannot write", path, e)
}

fn finish(w: BufWriter<File>, path: &std::path::Path) -> Result<(), CliError> {
    let file = w
        .into_inner()
        .map_err(|e| CliError::io("cannot write", path, e.error()))?;
    file.sync_all()
        .map_err(|e| CliError::io("cannot sync", path, e))
}

/// Writes `configs.csv`, `instances.csv`, `curves.csv` (if recorded) and
/// `summary.json` under staging names, then renames them into place,
/// `summary.json` last.
pub fn write_final(dir: &OutputDir, f: &Finished<'_>) -> Result<Summary, CliError> {
    let mut names = vec![CONFIGS_CSV, INSTANCES_CSV];
    if f.spec.write_curves {
        names.push(CURVES_CSV);
    }

    let (mut w, path) = create(dir, CONFIGS_CSV)?;
    write_configs(&mut w, f.configs).map_err(|e| io(&path, e))?;
    finish(w, &path)?;

    let (mut w, path) = create(dir, INSTANCES_CSV)?;
    write_instances(&mut w, f).map_err(|e| io(&path, e))?;
    finish(w, &path)?;

    if f.spec.write_curves {
        let (mut w, path) = create(dir, CURVES_CSV)?;
        write_curves(&mut w, f).map_err(|e| io(&path, e))?;
        finish(w, &path)?;
    }

    let summary = summary(f);
    dir.stage(SUMMARY_JSON, summary_text(&summary).as_bytes())?;

    for name in names {
        dir.commit(name)?;
    }
    dir.commit(SUMMARY_JSON)?;
    Ok(summary)
}

/// The summary of the finished directory `f` describes.
pub fn summary(f: &Finished<'_>) -> Summary {
    let names: &[&str] = if f.spec.write_curves {
        &[
            SPEC_TOML,
            CONFIGS_CSV,
            INSTANCES_CSV,
            CURVES_CSV,
            SUMMARY_JSON,
        ]
    } else {
        &[SPEC_TOML, CONFIGS_CSV, INSTANCES_CSV, SUMMARY_JSON]
    };
    Summary {
        format: 1,
        spec_fingerprint: spec_fingerprint(f.spec),
        task: f.spec.task.name().into(),
        precision: f.spec.precision.name().into(),
        shard: f.shard,
        configs: f.configs.len() as u64,
        runs: f.spec.runs,
        instances_in_sweep: f.configs.len() as u64 * u64::from(f.spec.runs),
        instances: f.records.len() as u64,
        diverged: f.records.iter().filter(|r| r.diverged.is_some()).count() as u64,
        instance_steps: f.records.iter().map(|r| r.steps).sum(),
        bit_exact: f.records.iter().all(|r| r.bit_exact),
        curve: match f.spec.bin_steps {
            Some(_) => "mean reward per step".into(),
            None => "steps per episode".into(),
        },
        files: names.iter().map(|&n| n.into()).collect(),
    }
}

/// `summary.json`'s text for `summary`.
pub fn summary_text(summary: &Summary) -> String {
    let mut json = serde_json::to_string_pretty(summary).expect("summary serialises");
    json.push('\n');
    json
}

fn step_cells(s: Option<StepSize>) -> String {
    match s {
        Some(s) => format!("{},{}", num(s.factor), num(s.applied)),
        None => ",".into(),
    }
}

/// τ's cell: `inf` for λ = 1 (τ = ∞), where the rule for other non-finite
/// values (an empty cell, for "none") would read as a missing τ.
fn tau_cell(tau: f64) -> String {
    if tau == f64::INFINITY {
        "inf".into()
    } else {
        num(tau)
    }
}

/// `configs.csv`.
pub fn write_configs(w: &mut dyn Write, configs: &[SweepConfig]) -> std::io::Result<()> {
    writeln!(
        w,
        "config,algorithm,sigma_scaling,tau,lambda,alpha_v_factor,alpha_v,alpha_u_factor,alpha_u,\
         alpha_r_factor,alpha_r,alpha_w_factor,alpha_w"
    )?;
    for c in configs {
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{}",
            c.id,
            c.algorithm.name(),
            c.sigma_scaling.name(),
            tau_cell(c.decay.tau),
            num(c.decay.lambda),
            step_cells(c.alpha_v),
            step_cells(Some(c.alpha_u)),
            step_cells(c.alpha_r),
            step_cells(c.alpha_w),
        )?;
    }
    Ok(())
}

/// `instances.csv`. `curve_mean` is the mean of the curve's points,
/// `curve_final` its last point as the paper plots it (the last bin, or the
/// mean of the last 10 episodes).
pub fn write_instances(w: &mut dyn Write, f: &Finished<'_>) -> std::io::Result<()> {
    writeln!(
        w,
        "instance,config,run,steps,episodes,curve_points,curve_mean,curve_final,diverged,\
         divergence_step,divergence_cause,fingerprint,sum_v,sum_u_mu,sum_u_sigma,sum_w_mu,sum_w_sigma,r_bar"
    )?;
    for r in f.records {
        let (config, run) = config_and_run(f.spec, r.index);
        let result = r.result().expect("journal records were checked when read");
        let curve = Curve::from_result(&result, f.spec.bin_steps);
        let (dstep, dcause) = match &r.diverged {
            Some((step, cause)) => (step.to_string(), cause.as_str()),
            None => (String::new(), ""),
        };
        let sums: Vec<String> = r.sums.iter().map(|s| num(s.0)).collect();
        writeln!(
            w,
            "{},{config},{run},{},{},{},{},{},{},{dstep},{dcause},{:016x},{}",
            r.index,
            r.steps,
            r.episodes.len(),
            curve.len(),
            curve.mean().map_or(String::new(), num),
            curve.final_value().map_or(String::new(), num),
            r.diverged.is_some(),
            r.fingerprint,
            sums.join(","),
        )?;
    }
    Ok(())
}

/// `curves.csv`, long format: pendulum `config,run,bin,end_step,mean_reward`
/// (bins from 1); mountain car `config,run,episode,steps,total_reward,reached_terminal`
/// (episodes from 1).
pub fn write_curves(w: &mut dyn Write, f: &Finished<'_>) -> std::io::Result<()> {
    match f.spec.bin_steps {
        Some(_) => writeln!(w, "config,run,bin,end_step,mean_reward")?,
        None => writeln!(w, "config,run,episode,steps,total_reward,reached_terminal")?,
    }
    for r in f.records {
        let (config, run) = config_and_run(f.spec, r.index);
        match f.spec.bin_steps {
            Some(bin) => {
                for (i, m) in r.bins.iter().enumerate() {
                    let i = i as u64 + 1;
                    writeln!(w, "{config},{run},{i},{},{}", i * bin, num(m.0))?;
                }
            }
            None => {
                for (i, (total, steps, terminal)) in r.episodes.iter().enumerate() {
                    writeln!(
                        w,
                        "{config},{run},{},{steps},{},{terminal}",
                        i + 1,
                        num(total.0)
                    )?;
                }
            }
        }
    }
    Ok(())
}
