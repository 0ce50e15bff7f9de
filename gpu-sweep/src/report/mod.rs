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
//!   [`bootstrap`] the interquartile means and their stratified-bootstrap
//!   intervals;
//! - [`findings`] checks the four findings; [`confirm`] reruns the compared
//!   configurations on fresh runs (`--confirm N`) and tests them there;
//! - [`edges`] flags best values on a grid edge; [`provenance`] names the
//!   acrl commits that made the results and the report;
//! - [`pool`] pools the configurations of further results of the same task
//!   (`--extend`);
//! - [`figures`] draws the PNG and SVG pictures, [`figure_data`] says
//!   what each draws (learning curves from the fresh runs when there are
//!   any), [`profiles`] computes the performance profiles; [`markdown`]
//!   writes `report.md` and the text printed on stdout; [`tidy`] writes
//!   `scores.csv`, `padded_curves.csv` and `findings.json`;
//! - [`figure1`] is `acrl figure1`: the paper's whole Fig. 1, both tasks,
//!   from two finished reports' fresh runs.
//!
//! `report.md` is written last, after every other file, and removed first:
//! an output directory without it is unfinished.

pub mod bootstrap;
pub mod compact;
pub mod confirm;
pub mod curves;
pub mod edges;
pub mod figure1;
pub mod figure_data;
pub mod figures;
pub mod findings;
pub mod markdown;
pub mod pool;
pub mod profiles;
pub mod provenance;
pub mod read;
pub mod score;
pub mod select;
pub mod stats;
pub mod tidy;
pub mod verify;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use acrl_reference::algorithm::Algorithm;
use clap::Args;

use crate::cli_error::CliError;
use crate::experiment::Task;
use crate::output_dir::OutputDir;
use bootstrap::Interval;
use confirm::Confirmation;
use curves::Band;
use edges::EdgeFlag;
use figures::FigureSize;
use findings::Finding;
use read::SweepResults;
use score::{RunScore, Scoring};
use select::{Axis, ConfigStats, SensitivityPoint};

/// The flags of `acrl report`.
#[derive(Args, Clone, Debug)]
#[command(
    about = "Turn a finished sweep into the paper's Fig. 1 and check its four findings",
    long_about = "Reads a finished sweep directory (its journal, the checksummed record of \
        every run; spec.toml checked against summary.json; configs.csv, instances.csv, \
        curves.csv and summary.json held to what the journal gives, byte for byte) or compact \
        results (acrl compact) and writes into --out: report.md (the best configuration of \
        each algorithm with its average reward per run ± standard error, the four findings of \
        the paper's Section V with their intervals and verdicts, the sensitivity tables), \
        learning-curves.png/.svg (Fig. 1 top: the mean over runs with its 95 % confidence \
        band, from the fresh runs with --confirm), sensitivity.png/.svg and, with --confirm, \
        performance-profiles.png/.svg. Prints the table and the findings. The whole of \
        Fig. 1, both tasks, is drawn by `acrl figure1` from two such reports.\n\n\
        A run's score is the mean of its curve (pendulum: average reward per step; mountain \
        car: mean return per episode); a diverged run's points after its divergence count as \
        the task's worst value (−1 per step; −5,000 per episode). The best configuration of an \
        algorithm has the largest mean score over runs.\n\n\
        With --confirm N, the configurations the findings compare (each algorithm's best, and \
        its best with τ > 1 and with τ = 1) are rerun on N fresh runs (runs 0..N of the \
        confirmation seed, --confirm-seed, never the sweep's), into OUT/confirm/ (resumable: \
        run the same command again), and the findings are decided on those runs only, by the \
        protocol of docs/reproduction/protocol.md (interquartile-mean differences with paired \
        bootstrap intervals, Bonferroni within each finding); the in-sample verdicts are shown \
        beside them.\n\n\
        --confirm-length L makes each confirmation run L steps (pendulum) or episodes long \
        instead of the spec's length.\n\n\
        With --extend MORE (repeatable), the configurations of further results of the same \
        task, seed, runs, length and recording (a sweep directory or compact results, e.g. a \
        sub-grid) are pooled with RESULTS_DIR's, and the best configurations, findings and \
        confirmation are chosen over them all; a configuration (its parameters) found in two \
        of them must have the same runs bit for bit.\n\n\
        Also writes scores.csv (one row per run, the divergence rule applied, the parameters \
        joined), padded_curves.csv and findings.json. report.md is written last.\n\n\
        An unfinished sweep (no summary.json), a missing, malformed or altered file (a CSV that \
        differs from the journal, a compact file whose digest does not hold, a FIFO where a \
        file should be) exits with status 2 and names the file (and line); a failed read or \
        write exits with status 1. To audit results by rerunning them, see acrl verify."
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

    /// Rerun the compared configurations on N fresh runs (after the
    /// sweep's run numbers) and test the findings on those only.
    #[arg(long, value_name = "N")]
    pub confirm: Option<u32>,

    /// The confirmation runs' seed: never the sweep's own, and best one no
    /// other selection sweep used [default: derived from the spec's
    /// fingerprint].
    #[arg(long, value_name = "S", requires = "confirm")]
    pub confirm_seed: Option<u32>,

    /// CPU threads for the confirmation runs and, for compact results, the reruns of the
    /// best configurations [default: every core].
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,

    /// No progress bar for the confirmation runs and the reruns.
    #[arg(long)]
    pub no_progress: bool,

    /// Every figure's size in inches, WIDTHxHEIGHT, 1 to 40 each (PNG at
    /// --dpi; SVG in physical units) [default: learning curves and
    /// performance profiles 7x4.4, sensitivity 7 wide and 2.3 high per row
    /// of panels].
    #[arg(long, value_name = "WxH", value_parser = FigureSize::parse_size)]
    pub figure_size: Option<(f64, f64)>,

    /// Gone: `acrl figure1 --mountain-car REPORT_DIR --pendulum REPORT_DIR
    /// --out DIR` draws Fig. 1 from two reports' fresh runs. Refused with
    /// a message saying so.
    #[arg(long, value_name = "DIR", hide = true)]
    pub figure1_with: Option<PathBuf>,

    /// The PNG figures' resolution, pixels per inch.
    #[arg(long, value_name = "DPI", default_value_t = 200, value_parser = clap::value_parser!(u32).range(30..=1200))]
    pub dpi: u32,

    /// Pool the configurations of further results (a sweep directory or
    /// compact results, e.g. a sub-grid) of the same task, seed, runs,
    /// length and recording with RESULTS_DIR's, and select, test and
    /// confirm over them all; a configuration in two of them must have the
    /// same runs bit for bit. Repeatable.
    #[arg(long, value_name = "DIR")]
    pub extend: Vec<PathBuf>,

    /// With --confirm: each confirmation run lasts L steps (pendulum) or
    /// episodes (mountain car, the robot) instead of the spec's length.
    #[arg(long, value_name = "L", requires = "confirm")]
    pub confirm_length: Option<u64>,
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
    /// The four findings, selected and tested on the sweep's runs (in-sample).
    pub findings: Vec<Finding>,
    /// The IQM, with its bootstrap interval, of each compared
    /// configuration on the sweep's runs.
    pub iqm: BTreeMap<usize, Interval>,
    /// The same on the confirmation runs.
    pub iqm_confirm: BTreeMap<usize, Interval>,
    /// Every best value on a grid edge.
    pub edges: Vec<EdgeFlag>,
    /// The findings on fresh runs (`--confirm`).
    pub confirmation: Option<Confirmation>,
    /// Where the configurations came from, when pooled (`--extend`).
    pub pool: Option<pool::Pool>,
    /// The acrl commits that made the results and this report, as the
    /// results directory records them (set by [`load`]; `None` for results
    /// analysed from memory).
    pub provenance: Option<provenance::Provenance>,
}

/// The bootstrap stream of configuration `config`'s IQM: in-sample, or on
/// the confirmation runs.
fn iqm_key(config: usize, confirmation: bool) -> u32 {
    (config as u32 & 0x7fff_ffff) | if confirmation { 0x8000_0000 } else { 0 }
}

impl Report {
    /// Adds the confirmation (`--confirm`) to the report.
    pub fn confirm(&mut self, c: Confirmation) {
        self.iqm_confirm = c
            .stats
            .iter()
            .filter_map(|(&k, s)| Some((k, bootstrap::iqm_interval(&s.scores, iqm_key(k, true))?)))
            .collect();
        self.confirmation = Some(c);
    }
}

/// Analyses a finished sweep.
pub fn analyse(results: SweepResults) -> Result<Report, CliError> {
    let scoring = score::scoring(&results)?;
    let runs = score::score_runs(&results, &scoring)?;
    Ok(analyse_scored(results, scoring, runs))
}

/// Analyses a sweep whose runs are already scored (`runs[config]`, in run
/// order); the learning curves are drawn from the best configurations'
/// padded curves.
pub fn analyse_scored(results: SweepResults, scoring: Scoring, runs: Vec<Vec<RunScore>>) -> Report {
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
    let findings = findings::findings(task, scoring.worst, configs, &stats);
    let iqm = findings::compared_configs(configs, &stats)
        .into_iter()
        .filter_map(|c| {
            Some((
                c,
                bootstrap::iqm_interval(&stats[c].scores, iqm_key(c, false))?,
            ))
        })
        .collect();
    let bests: Vec<(Algorithm, usize)> = best
        .iter()
        .filter_map(|b| Some((b.algorithm, b.config?)))
        .collect();
    let edges = edges::flags(configs, &bests);
    Report {
        results,
        scoring,
        runs,
        stats,
        best,
        bands,
        sensitivity,
        findings,
        iqm,
        iqm_confirm: BTreeMap::new(),
        edges,
        confirmation: None,
        pool: None,
        provenance: None,
    }
}

/// Reads and analyses `dir`: a finished sweep's results directory, or
/// compact results ([`compact`]), whose best configurations are then rerun
/// on `threads` (every core if `None`) for their learning curves.
pub fn load(dir: &Path, threads: Option<usize>, progress: bool) -> Result<Report, CliError> {
    if compact::is_compact(dir) {
        let mut c = compact::read(dir)?;
        crate::note!(
            "acrl report: compact results ({} shards); rerunning the best configurations for \
             their learning curves",
            c.shards()
        );
        c.rerun_best(threads, progress)?;
        let parts = provenance::of_compact(dir, c.shards() as u64, c.instances())?;
        let mut report = analyse_scored(c.results, c.scoring, c.runs);
        report.provenance = Some(provenance::Provenance::new(parts));
        Ok(report)
    } else {
        let results = read::read(dir)?;
        let parts = provenance::of_sweep(dir, &results.summary)?;
        let mut report = analyse(results)?;
        report.provenance = Some(provenance::Provenance::new(parts));
        Ok(report)
    }
}

/// Writes into `out` (created if needed) the pictures, the tidy files and,
/// last, report.md (removed first, so a directory without it is
/// unfinished); returns the paths written.
pub fn write(
    report: &Report,
    out: &Path,
    source_label: &str,
    size: &FigureSize,
) -> Result<Vec<PathBuf>, CliError> {
    let dir = OutputDir::create(out, "report.md")?;
    let mut written = Vec::new();
    written.extend(figures::write_curves(
        out,
        &figure_data::curves_figure(report),
        size,
    )?);
    if !report.sensitivity.is_empty() {
        written.extend(figures::write_sensitivity(
            out,
            &figure_data::sensitivity_figure(report),
            size,
        )?);
    }
    if let Some(fig) = figure_data::profiles_figure(report) {
        written.extend(figures::write_profiles(out, &fig, size)?);
    }
    let planned = report.scoring.planned;
    let bin = report.scoring.bin_steps;
    let all = || {
        report
            .runs
            .iter()
            .enumerate()
            .map(|(c, r)| (c, r.as_slice()))
    };
    let mut put = |d: &OutputDir, name: &str, text: String| -> Result<(), CliError> {
        d.stage(name, text.as_bytes())?;
        d.commit(name)?;
        written.push(d.path().join(name));
        Ok(())
    };
    put(
        &dir,
        tidy::SCORES_CSV,
        tidy::scores_csv(&report.results.configs, planned, all()),
    )?;
    put(
        &dir,
        tidy::PADDED_CURVES_CSV,
        tidy::padded_curves_csv(bin, all()),
    )?;
    if let Some(c) = &report.confirmation {
        let cdir = OutputDir::existing(&out.join(confirm::CONFIRM_DIR));
        let runs = || c.runs.iter().map(|(&k, r)| (k, r.as_slice()));
        put(
            &cdir,
            tidy::SCORES_CSV,
            tidy::scores_csv(&report.results.configs, c.scoring.planned, runs()),
        )?;
        put(
            &cdir,
            tidy::PADDED_CURVES_CSV,
            tidy::padded_curves_csv(bin, runs()),
        )?;
    }
    put(&dir, tidy::FINDINGS_JSON, tidy::findings_json(report))?;
    put(&dir, "report.md", markdown::render(report, source_label))?;
    Ok(written)
}

/// The most pixels a PNG figure may have (a 7 × 4.2 in figure at 200 dpi
/// has 1.2 million).
pub const MAX_PIXELS: f64 = 100e6;

/// Refuses a `--threads` of 0 or more than [`crate::sweep::limits::max_threads`].
pub(crate) fn check_threads(threads: Option<usize>) -> Result<(), CliError> {
    match threads {
        Some(0) => Err(CliError::flag("--threads", "must be at least 1, got 0")),
        Some(t) if t > crate::sweep::limits::max_threads() => Err(CliError::flag(
            "--threads",
            format!(
                "at most {} on this machine (four per core), got {t}",
                crate::sweep::limits::max_threads()
            ),
        )),
        _ => Ok(()),
    }
}

/// `acrl report`.
pub fn main(args: &ReportArgs) -> Result<(), CliError> {
    let size = FigureSize {
        inches: args.figure_size,
        dpi: args.dpi,
    };
    let pixels = |(w, h): (f64, f64)| w * h * f64::from(size.dpi).powi(2);
    // The largest default: sensitivity's two rows of panels.
    let largest = size
        .inches
        .unwrap_or(figures::sensitivity::default_inches(Axis::ALL.len(), 2));
    if pixels(largest) > MAX_PIXELS {
        return Err(CliError::flag(
            "--figure-size",
            format!(
                "{}x{} in at --dpi {} is {:.0} million pixels per PNG, more than {:.0} million",
                largest.0,
                largest.1,
                size.dpi,
                pixels(largest) / 1e6,
                MAX_PIXELS / 1e6
            ),
        ));
    }
    check_threads(args.threads)?;
    if args.figure1_with.is_some() {
        return Err(CliError::flag(
            "--figure1-with",
            "is gone: Fig. 1 is drawn from two reports' fresh runs by `acrl figure1 \
             --mountain-car REPORT_DIR --pendulum REPORT_DIR --out DIR`, each report made by \
             `acrl report RESULTS --confirm N --out REPORT_DIR`",
        ));
    }
    if args.threads.is_some()
        && args.confirm.is_none()
        && !compact::is_compact(&args.dir)
        && !args.extend.iter().any(|d| compact::is_compact(d))
    {
        return Err(CliError::flag(
            "--threads",
            format!(
                "runs nothing here: it is for --confirm's runs and for the reruns of compact \
                 results, and `{}` is a sweep directory",
                args.dir.display()
            ),
        ));
    }
    let label = args
        .source_label
        .clone()
        .unwrap_or_else(|| args.dir.display().to_string());
    let mut report = if args.extend.is_empty() {
        load(&args.dir, args.threads, !args.no_progress)?
    } else {
        pool::load(
            &args.dir,
            &label,
            &args.extend,
            args.threads,
            !args.no_progress,
        )?
    };
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("report"));
    if let Some(n) = args.confirm {
        confirm::check_n(n)?;
        let seed = args
            .confirm_seed
            .unwrap_or_else(|| confirm::default_seed(&report));
        confirm::check_seed(&report, seed)?;
        let length = match args.confirm_length {
            Some(l) => confirm::length(&report, l)?,
            None => None,
        };
        // An earlier report.md must not outlive a confirmation that fails
        // or is killed: it would pass for this invocation's.
        if out.is_dir() {
            OutputDir::existing(&out).remove("report.md")?;
        }
        let plan = confirm::RunPlan {
            n,
            seed,
            dir: out.join(confirm::CONFIRM_DIR),
            threads: args.threads,
            progress: !args.no_progress,
            length,
        };
        let runs = confirm::run(&report, &plan)?;
        let c = confirm::apply_at(&report, n, seed, length, runs)?;
        report.confirm(c);
    }
    let written = write(&report, &out, &label, &size)?;
    print!("{}", markdown::text(&report));
    let names: Vec<String> = written
        .iter()
        .filter_map(|p| p.strip_prefix(&out).ok().map(|n| n.display().to_string()))
        .collect();
    println!("wrote {} in {}", names.join(", "), out.display());
    Ok(())
}
