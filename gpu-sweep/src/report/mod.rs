//! `acrl report`: a finished sweep turned into the paper's Fig. 1 and its
//! four findings (Degris, Pilarski & Sutton 2012, Section V).
//!
//! - [`read`] reads the results directory (every error names file and line);
//! - [`score`] scores each run, with the divergence rule;
//! - [`select`] picks each algorithm's best configuration and the
//!   sensitivity curves;
//! - [`curves`] smooths the learning curves as the paper does and puts
//!   standard-error bands on them;
//! - [`stats`] is the small statistics (mean, standard error, Welch's t-test);
//! - [`findings`] checks the four findings;
//! - [`figures`] draws the PNG and SVG pictures; [`markdown`] writes
//!   `report.md` and the text printed on stdout.

pub mod curves;
pub mod figures;
pub mod findings;
pub mod markdown;
pub mod read;
pub mod score;
pub mod select;
pub mod stats;

use std::fs;
use std::path::{Path, PathBuf};

use acrl_reference::algorithm::Algorithm;
use clap::Args;

use crate::cli_error::CliError;
use crate::experiment::Task;
use curves::Band;
use findings::Finding;
use read::SweepResults;
use score::{RunScore, Scoring};
use select::{Axis, ConfigStats, SensitivityPoint};

/// The flags of `acrl report`.
#[derive(Args, Clone, Debug)]
#[command(
    about = "Turn a finished sweep into the paper's Fig. 1 and check its four findings",
    long_about = "Reads a finished sweep directory (spec.toml, configs.csv, instances.csv, \
        curves.csv, summary.json) and writes into --out: report.md (the best configuration of \
        each algorithm with its average reward per run ± standard error, the four findings of \
        the paper's Section V with their Welch t-tests, the sensitivity tables), \
        learning-curves.png/.svg (Fig. 1 top, ± one standard error over runs) and \
        sensitivity.png/.svg. Prints the table and the findings.\n\n\
        A run's score is the mean of its curve (pendulum: average reward per step; mountain \
        car: mean return per episode); a diverged run's points after its divergence count as \
        the task's worst value (−1 per step; −5,000 per episode). The best configuration of an \
        algorithm has the largest mean score over runs.\n\n\
        An unfinished sweep (no summary.json), a missing or malformed file exits with status 2 \
        and names the file (and line); a failed write exits with status 1."
)]
pub struct ReportArgs {
    /// The results directory `acrl sweep` wrote.
    #[arg(value_name = "RESULTS_DIR")]
    pub dir: PathBuf,

    /// Where to write the report [default: RESULTS_DIR/report].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,

    /// How to name the results directory in report.md [default: as given].
    #[arg(long, value_name = "TEXT")]
    pub source_label: Option<String>,
}

/// One algorithm's best configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct BestRow {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Its best configuration (`None` when the sweep has none of it).
    pub config: Option<usize>,
    /// Configurations of it in the sweep.
    pub configs: usize,
    /// Its diverged runs over all its configurations.
    pub diverged_runs: usize,
    /// Its runs over all its configurations.
    pub runs: usize,
}

/// Each algorithm's sensitivity curve along one axis.
pub type AxisCurves = Vec<(Algorithm, Vec<SensitivityPoint>)>;

/// A sweep, analysed.
#[derive(Debug)]
pub struct Report {
    /// The results read.
    pub results: SweepResults,
    /// How runs are scored.
    pub scoring: Scoring,
    /// Every run scored, per configuration.
    pub runs: Vec<Vec<RunScore>>,
    /// Every configuration's performance.
    pub stats: Vec<ConfigStats>,
    /// Each algorithm of the spec, in its order, with its best configuration.
    pub best: Vec<BestRow>,
    /// The learning curve of each best configuration.
    pub bands: Vec<(Algorithm, Band)>,
    /// The sensitivity curves: per axis swept (more than one value), per algorithm.
    pub sensitivity: Vec<(Axis, AxisCurves)>,
    /// The four findings.
    pub findings: Vec<Finding>,
}

/// Analyses a finished sweep.
pub fn analyse(results: SweepResults) -> Result<Report, CliError> {
    let scoring = score::scoring(&results)?;
    let runs = score::score_runs(&results, &scoring)?;
    let stats = select::config_stats(&runs);
    let configs = &results.configs;
    let mut best = Vec::new();
    let mut bands = Vec::new();
    for &algorithm in &results.spec.algorithms {
        let of: Vec<&ConfigStats> = stats
            .iter()
            .filter(|s| configs[s.config].algorithm == algorithm)
            .collect();
        let config = select::best_of(configs, &stats, algorithm);
        if let Some(c) = config {
            bands.push((algorithm, curves::band(&runs[c], &scoring)));
        }
        best.push(BestRow {
            algorithm,
            config,
            configs: of.len(),
            diverged_runs: of.iter().map(|s| s.diverged).sum(),
            runs: of.iter().map(|s| s.scores.len()).sum(),
        });
    }
    let mut sensitivity = Vec::new();
    for axis in Axis::ALL {
        let mut values: Vec<f64> = configs.iter().filter_map(|c| axis.value(c)).collect();
        values.sort_by(f64::total_cmp);
        values.dedup();
        // α_w tied to α_v (the paper's choice) is not a separate axis.
        let tied = axis == Axis::AlphaW
            && configs
                .iter()
                .all(|c| c.alpha_w.is_none() || c.alpha_w == c.alpha_v);
        if values.len() < 2 || tied {
            continue;
        }
        let per_alg: Vec<(Algorithm, Vec<SensitivityPoint>)> = results
            .spec
            .algorithms
            .iter()
            .map(|&a| (a, select::sensitivity(configs, &stats, a, axis)))
            .filter(|(_, p)| !p.is_empty())
            .collect();
        sensitivity.push((axis, per_alg));
    }
    let task: Task = results.spec.task;
    let findings = findings::findings(task, configs, &stats);
    Ok(Report {
        results,
        scoring,
        runs,
        stats,
        best,
        bands,
        sensitivity,
        findings,
    })
}

/// Writes report.md and the pictures into `out` (created if needed);
/// returns the paths written.
pub fn write(report: &Report, out: &Path, source_label: &str) -> Result<Vec<PathBuf>, CliError> {
    fs::create_dir_all(out).map_err(|e| CliError::io("cannot create", out, e))?;
    let mut written = Vec::new();
    written.extend(figures::write_curves(
        out,
        &markdown::curves_figure(report),
    )?);
    if !report.sensitivity.is_empty() {
        written.extend(figures::write_sensitivity(
            out,
            &markdown::sensitivity_figure(report),
        )?);
    }
    let md = out.join("report.md");
    fs::write(&md, markdown::render(report, source_label))
        .map_err(|e| CliError::io("cannot write", &md, e))?;
    written.push(md);
    Ok(written)
}

/// `acrl report`.
pub fn main(args: &ReportArgs) -> Result<(), CliError> {
    let results = read::read(&args.dir)?;
    let report = analyse(results)?;
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("report"));
    let label = args
        .source_label
        .clone()
        .unwrap_or_else(|| args.dir.display().to_string());
    let written = write(&report, &out, &label)?;
    print!("{}", markdown::text(&report));
    let names: Vec<String> = written
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    println!("wrote {} in {}", names.join(", "), out.display());
    Ok(())
}
