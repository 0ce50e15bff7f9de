//! `acrl figure1`: the paper's whole Fig. 1, both tasks, drawn from the
//! fresh runs of two finished reports.
//!
//! It reads two directories `acrl report … --confirm N` wrote, one per
//! task: from each, `findings.json`'s `best` entries (each algorithm's
//! best configuration: algorithm, config, τ, the step-size factors, and
//! `confirmation.{mean, se, runs, diverged_runs, iqm.{point, lo, hi}}`)
//! and `confirm/padded_curves.csv` (every curve point of every fresh run,
//! padded by the divergence rule). It writes into `--out`
//! `figure1.png`/`.svg` (mountain car left, the pendulum right, as the
//! paper: learning curves on top, best parameters and scores beneath) and,
//! last, `figure1.md` (the caption and the numbers; removed first, so a
//! directory without it is unfinished).
//!
//! Refused, naming the flag and the file: a directory that is not a
//! finished report (no `report.md` or `findings.json`), one of the other
//! task, a report made without `--confirm` (Fig. 1 is drawn from fresh
//! runs only), and curves that do not agree with `findings.json` (another
//! report's files: each best configuration's fresh runs must have the
//! count, the diverged runs and the mean score `findings.json` gives).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use acrl_reference::algorithm::Algorithm;
use clap::Args;
use serde_json::Value;

use super::confirm::CONFIRM_DIR;
use super::figure_data::{self, BestScore, Sample, task_title};
use super::figures::{self, Figure1, Figure1Task, FigureSize};
use super::score::{MOUNTAIN_CAR_WORST, PENDULUM_WORST, RunScore, Scoring};
use super::stats::t_quantile;
use super::tidy::{FINDINGS_JSON, PADDED_CURVES_CSV};
use crate::cli_error::CliError;
use crate::experiment::Task;
use crate::output_dir::OutputDir;

/// The flags of `acrl figure1`.
#[derive(Args, Clone, Debug)]
#[command(
    about = "Draw the paper's whole Fig. 1 (both tasks, both rows) from two reports' fresh runs",
    long_about = "Reads two report directories that `acrl report RESULTS --confirm N --out DIR` \
        wrote, one per task, and draws the paper's Fig. 1 from their fresh (confirmation) \
        runs: mountain car left, the pendulum right; on top each algorithm's best \
        configuration's learning curve with its 95 % confidence band (mean ± t·SE over the \
        fresh runs), beneath each algorithm's best parameters and its interquartile mean with \
        a 95 % stratified-bootstrap interval, its mean, and its diverged runs. Mountain car is \
        drawn in steps per episode (= −return) on a log axis.\n\n\
        Writes figure1.png, figure1.svg and, last, figure1.md (the caption and the numbers) \
        into --out.\n\n\
        From each directory it reads findings.json (the best configurations and their \
        confirmation statistics) and confirm/padded_curves.csv (the fresh runs' curves), and \
        refuses, with exit status 2, a directory that is no finished report, a report of the \
        other task, a report made without --confirm, or curves that do not match its \
        findings.json."
)]
pub struct Figure1Args {
    /// Mountain car's report directory (made with `--confirm N`).
    #[arg(long, value_name = "REPORT_DIR")]
    pub mountain_car: PathBuf,

    /// The pendulum's report directory (made with `--confirm N`).
    #[arg(long, value_name = "REPORT_DIR")]
    pub pendulum: PathBuf,

    /// Where to write figure1.png, figure1.svg and figure1.md.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,

    /// The figure's size in inches, WIDTHxHEIGHT, 1 to 40 each [default: 7x6.8].
    #[arg(long, value_name = "WxH", value_parser = FigureSize::parse_size)]
    pub figure_size: Option<(f64, f64)>,

    /// The PNG's resolution, pixels per inch.
    #[arg(long, value_name = "DPI", default_value_t = 200, value_parser = clap::value_parser!(u32).range(30..=1200))]
    pub dpi: u32,
}

/// One task's report, as Fig. 1 reads it.
#[derive(Clone, Debug)]
pub struct FreshReport {
    /// The task.
    pub task: Task,
    /// Fresh runs per configuration.
    pub n: u32,
    /// Their confirmation seed (runs `0..n` of it), when findings.json gives it.
    pub seed: Option<u32>,
    /// How the curves are scored and smoothed.
    pub scoring: Scoring,
    /// Each algorithm's best configuration, in findings.json's order.
    pub best: Vec<BestScore>,
    /// Each best configuration's fresh runs, in the same order.
    pub runs: Vec<Vec<RunScore>>,
}

fn num(v: &Value, path: &str, at: &str) -> Result<f64, CliError> {
    let mut cur = v;
    for key in path.split('.') {
        cur = cur.get(key).unwrap_or(&Value::Null);
    }
    cur.as_f64()
        .ok_or_else(|| CliError::Usage(format!("{at}: `{path}` is missing or not a number")))
}

fn opt_num(v: &Value, key: &str, at: &str) -> Result<Option<f64>, CliError> {
    match v.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(x) => x
            .as_f64()
            .map(Some)
            .ok_or_else(|| CliError::Usage(format!("{at}: `{key}` is not a number"))),
    }
}

/// One run's points read from `padded_curves.csv`: `(point, x, value, padded)`.
type Points = Vec<(u64, u64, f64, bool)>;

/// The curve points of `configs`' runs in `path` (padded_curves.csv).
fn read_curves(
    path: &Path,
    configs: &[usize],
    flag: &str,
) -> Result<BTreeMap<(usize, u32), Points>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        CliError::flag(
            flag,
            format!(
                "cannot read `{}` ({e}): Fig. 1 is drawn from the fresh runs' curves, which \
                 `acrl report RESULTS --confirm N --out DIR` writes there",
                path.display()
            ),
        )
    })?;
    let mut lines = text.lines().enumerate();
    const HEADER: &str = "config,run,point,x,value,padded";
    match lines.next() {
        Some((_, h)) if h == HEADER => {}
        _ => {
            return Err(CliError::Usage(format!(
                "{}:1: expected the header `{HEADER}`",
                path.display()
            )));
        }
    }
    let mut out: BTreeMap<(usize, u32), Points> = BTreeMap::new();
    for (i, line) in lines {
        let at = || format!("{}:{}", path.display(), i + 1);
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 6 {
            return Err(CliError::Usage(format!(
                "{}: expected 6 fields, got {}",
                at(),
                f.len()
            )));
        }
        let bad = |what: &str| CliError::Usage(format!("{}: {what} `{line}`", at()));
        let config: usize = f[0].parse().map_err(|_| bad("bad config in"))?;
        if !configs.contains(&config) {
            continue;
        }
        let run: u32 = f[1].parse().map_err(|_| bad("bad run in"))?;
        let point: u64 = f[2].parse().map_err(|_| bad("bad point in"))?;
        let x: u64 = f[3].parse().map_err(|_| bad("bad x in"))?;
        let value: f64 = f[4]
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| bad("a value that is not a finite number in"))?;
        let padded = match f[5] {
            "true" => true,
            "false" => false,
            _ => return Err(bad("`padded` neither true nor false in")),
        };
        out.entry((config, run))
            .or_default()
            .push((point, x, value, padded));
    }
    Ok(out)
}

/// `dir`'s report, read and checked for Fig. 1 under `flag`, which must
/// be `want`'s.
pub fn read_report(dir: &Path, flag: &str, want: Task) -> Result<FreshReport, CliError> {
    if !dir.join("report.md").is_file() {
        return Err(CliError::flag(
            flag,
            format!(
                "`{}` holds no report.md: it is not a finished report directory (`acrl report \
                 RESULTS --confirm N --out DIR` makes one)",
                dir.display()
            ),
        ));
    }
    let fj = dir.join(FINDINGS_JSON);
    let at = fj.display().to_string();
    let text = std::fs::read_to_string(&fj)
        .map_err(|e| CliError::flag(flag, format!("cannot read `{at}`: {e}")))?;
    let doc: Value =
        serde_json::from_str(&text).map_err(|e| CliError::Usage(format!("{at}: not JSON: {e}")))?;
    let task = doc
        .get("task")
        .and_then(Value::as_str)
        .and_then(Task::from_name)
        .ok_or_else(|| {
            CliError::Usage(format!(
                "{at}: `task` is missing or not mountain-car or pendulum"
            ))
        })?;
    if task != want {
        return Err(CliError::flag(
            flag,
            format!(
                "`{}` is a {} report, not a {} one",
                dir.display(),
                task.name(),
                want.name()
            ),
        ));
    }
    let entries = doc
        .get("best")
        .and_then(Value::as_array)
        .ok_or_else(|| CliError::Usage(format!("{at}: `best` is missing or not a list")))?;
    if entries.is_empty() {
        return Err(CliError::Usage(format!("{at}: `best` is empty")));
    }
    let unconfirmed = |e: &Value| e.get("confirmation").is_none_or(Value::is_null);
    if entries.iter().all(unconfirmed) {
        return Err(CliError::flag(
            flag,
            format!(
                "`{}` was reported without fresh runs (its findings.json's best configurations \
                 have no confirmation): Fig. 1 is drawn from the confirmation runs, which decide \
                 the verdicts; report it again with `acrl report RESULTS --confirm 30 --out {}`",
                dir.display(),
                dir.display()
            ),
        ));
    }
    let seed = doc
        .get("confirmation")
        .and_then(|c| c.get("seed"))
        .and_then(Value::as_u64)
        .and_then(|f| u32::try_from(f).ok());
    let mut best = Vec::new();
    let mut configs = Vec::new();
    for (i, e) in entries.iter().enumerate() {
        let here = format!("{at}: best[{i}]");
        let algorithm = e
            .get("algorithm")
            .and_then(Value::as_str)
            .and_then(Algorithm::from_name)
            .ok_or_else(|| CliError::Usage(format!("{here}: `algorithm` is missing or unknown")))?;
        let config = e
            .get("config")
            .and_then(Value::as_u64)
            .ok_or_else(|| CliError::Usage(format!("{here}: `config` is missing")))?
            as usize;
        let c = e.get("confirmation").unwrap_or(&Value::Null);
        if c.is_null() {
            return Err(CliError::flag(
                flag,
                format!(
                    "{here} ({}, config {config}) has no confirmation runs",
                    algorithm.name()
                ),
            ));
        }
        let runs = num(c, "runs", &here)? as usize;
        best.push(BestScore {
            algorithm,
            tau: num(e, "tau", &here)?,
            alpha: [
                opt_num(e, "alpha_v_factor", &here)?,
                opt_num(e, "alpha_u_factor", &here)?,
                opt_num(e, "alpha_r_factor", &here)?,
                opt_num(e, "alpha_w_factor", &here)?,
            ],
            iqm: (
                num(c, "iqm.point", &here)?,
                num(c, "iqm.lo", &here)?,
                num(c, "iqm.hi", &here)?,
            ),
            mean: num(c, "mean", &here)?,
            diverged: num(c, "diverged_runs", &here)? as usize,
            runs,
        });
        configs.push(config);
    }
    let csv = dir.join(CONFIRM_DIR).join(PADDED_CURVES_CSV);
    let points = read_curves(&csv, &configs, flag)?;
    let (scoring, runs) = fresh_runs(task, &csv, &configs, &best, points)?;
    let n = best[0].runs as u32;
    Ok(FreshReport {
        task,
        n,
        seed,
        scoring,
        best,
        runs,
    })
}

/// Each best configuration's runs from its `points`, checked against
/// findings.json's `best` (named `csv` in errors).
fn fresh_runs(
    task: Task,
    csv: &Path,
    configs: &[usize],
    best: &[BestScore],
    mut points: BTreeMap<(usize, u32), Points>,
) -> Result<(Scoring, Vec<Vec<RunScore>>), CliError> {
    let at = csv.display();
    let mut planned: Option<(usize, u64)> = None;
    let mut all = Vec::new();
    for (&config, b) in configs.iter().zip(best) {
        let keys: Vec<(usize, u32)> = points
            .range((config, 0)..=(config, u32::MAX))
            .map(|(k, _)| *k)
            .collect();
        let mut runs = Vec::new();
        for key in keys {
            let mut p = points.remove(&key).unwrap_or_default();
            p.sort_by_key(|q| q.0);
            let run = key.1;
            let bad =
                |what: String| CliError::Usage(format!("{at}: config {config} run {run}: {what}"));
            if p.iter().enumerate().any(|(i, q)| q.0 != i as u64 + 1) {
                return Err(bad("its points are not numbered 1, 2, … once each".into()));
            }
            let step = p.first().map_or(1, |q| q.1);
            if p.iter().any(|q| q.1 != q.0 * step) {
                return Err(bad(
                    "its x values are not evenly spaced from the first".into()
                ));
            }
            match planned {
                None => planned = Some((p.len(), step)),
                Some(pl) if pl != (p.len(), step) => {
                    return Err(bad(format!(
                        "{} points {step} apart, other runs have {} points {} apart",
                        p.len(),
                        pl.0,
                        pl.1
                    )));
                }
                Some(_) => {}
            }
            let completed = p.iter().take_while(|q| !q.3).count();
            if p[completed..].iter().any(|q| !q.3) {
                return Err(bad("a point after a padded one is not padded".into()));
            }
            let curve: Vec<f64> = p.iter().map(|q| q.2).collect();
            let score = curve.iter().sum::<f64>() / curve.len().max(1) as f64;
            runs.push(RunScore {
                run,
                diverged: completed < curve.len(),
                completed,
                curve,
                score,
            });
        }
        let mean = runs.iter().map(|r| r.score).sum::<f64>() / runs.len().max(1) as f64;
        let diverged = runs.iter().filter(|r| r.diverged).count();
        let close = (mean - b.mean).abs() <= 1e-9 * b.mean.abs().max(1.0);
        if runs.len() != b.runs || diverged != b.diverged || !close {
            return Err(CliError::Usage(format!(
                "{at} does not match findings.json: {} (config {config}) has {} fresh runs here, \
                 {diverged} diverged, mean score {mean}; findings.json says {} runs, {} \
                 diverged, mean {}: the files are from different reports (report again)",
                b.algorithm.name(),
                runs.len(),
                b.runs,
                b.diverged,
                b.mean
            )));
        }
        all.push(runs);
    }
    let (points_per_run, step) = planned.unwrap_or((0, 1));
    let scoring = Scoring {
        task,
        planned: points_per_run,
        worst: match task {
            Task::MountainCar => MOUNTAIN_CAR_WORST,
            _ => PENDULUM_WORST,
        },
        bin_steps: (task == Task::Pendulum).then_some(step),
    };
    Ok((scoring, all))
}

/// Fig. 1 from the two reports, mountain car first.
pub fn figure(mc: &FreshReport, p: &FreshReport) -> Figure1 {
    let column = |r: &FreshReport| {
        let runs: Vec<(Algorithm, &[RunScore])> = r
            .best
            .iter()
            .zip(&r.runs)
            .map(|(b, runs)| (b.algorithm, runs.as_slice()))
            .collect();
        let sample = Sample::Fresh {
            n: r.n,
            seed: r.seed,
        };
        let title = format!("{}: {}", task_title(r.task), sample.short());
        Figure1Task {
            curves: figure_data::curves_of(&r.scoring, &runs, sample, title),
            best_title: format!("{}: best parameters and score", task_title(r.task)),
            best: figure_data::best_panel(r.task, &r.best),
        }
    };
    let runs_text = |r: &FreshReport| match r.seed {
        Some(s) => format!("{} runs (0..{} of confirmation seed {s})", r.n, r.n),
        None => format!("{} runs", r.n),
    };
    let t = |n: u32| {
        if n >= 2 {
            format!(
                "t = {:.3}, the 97.5 % quantile of Student's t with {}",
                t_quantile(0.975, f64::from(n - 1)),
                figure_data::degrees_of_freedom((n - 1) as usize)
            )
        } else {
            "no band: fewer than two runs".into()
        }
    };
    let ts = if mc.n == p.n {
        t(mc.n)
    } else {
        format!("mountain car {}; pendulum {}", t(mc.n), t(p.n))
    };
    let features = Task::MountainCar.tile_coder::<f64>().n_active();
    let caption = vec![
        format!(
            "Top: the learning curve of each algorithm's best configuration, the mean over its \
             fresh runs (mountain car: {}; pendulum: {}; none of them the runs the \
             configurations were chosen on); band: the 95 % confidence interval of the mean, \
             mean ± t·SE ({ts}), cut to the range of the runs' values. Mountain car: each point \
             the mean length of the previous 10 episodes in steps (= −return; fewer is better), \
             log scale. Pendulum: the mean reward per step of a 10,000-step bin.",
            runs_text(mc),
            runs_text(p),
        ),
        format!(
            "Bottom: each algorithm's best parameters (τ, and the step-size factors: the \
             learner's step size is the factor ÷ {features}, the active features; INAC's α_w is \
             tied to its α_v) and its score on the same fresh runs: the interquartile mean \
             (marker, and the numbers) with its 95 % stratified-bootstrap interval (bar; \
             {} resamples), the mean (open circle), and the runs that diverged. A run that \
             diverged counts 5,000 steps per episode (mountain car) or a reward of −1 per step \
             (pendulum) from where it diverged, in every curve and score.",
            figure_data::thousands(u64::from(super::bootstrap::RESAMPLES))
        ),
    ];
    Figure1 {
        tasks: vec![column(mc), column(p)],
        band_label: figure_data::BAND_LABEL.into(),
        point_label: "IQM, bar: its 95 % bootstrap CI".into(),
        open_label: "mean".into(),
        caption,
    }
}

/// `figure1.md`: the figure, its caption, where it came from, and its numbers.
pub fn markdown(fig: &Figure1, sources: &[(&str, &FreshReport)]) -> String {
    let mut s = String::from("# Fig. 1, both tasks, on fresh runs\n\n");
    let from: Vec<String> = sources
        .iter()
        .map(|(label, r)| format!("{} `{label}`", task_title(r.task)))
        .collect();
    let _ = writeln!(
        s,
        "Made by `acrl figure1` from the reports {} (their findings.json and \
         confirm/padded_curves.csv).\n",
        from.join(" and ")
    );
    let _ = writeln!(s, "![Fig. 1](figure1.png)\n\n([SVG](figure1.svg))\n");
    for p in &fig.caption {
        let _ = writeln!(s, "{p}\n");
    }
    let _ = writeln!(
        s,
        "| task | algorithm | best parameters (factors) | IQM [95 % CI] | mean | diverged runs |"
    );
    let _ = writeln!(s, "|---|---|---|---:|---:|---:|");
    for ((_, r), task) in sources.iter().zip(&fig.tasks) {
        for e in &task.best.entries {
            let d = task.best.decimals;
            let unit = match r.task {
                Task::MountainCar => " steps",
                _ => "",
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {}{unit} | {:.d$}{unit} | {}/{} |",
                task_title(r.task),
                e.algorithm.name(),
                e.params,
                e.numbers(d),
                e.mean,
                e.diverged,
                e.runs
            );
        }
    }
    s
}

/// `acrl figure1`.
pub fn main(args: &Figure1Args) -> Result<(), CliError> {
    let size = FigureSize {
        inches: args.figure_size,
        dpi: args.dpi,
    };
    let (w, h) = size.inches.unwrap_or(figures::FIGURE1_INCHES);
    let pixels = w * h * f64::from(size.dpi).powi(2);
    if pixels > super::MAX_PIXELS {
        return Err(CliError::flag(
            "--figure-size",
            format!(
                "{w}x{h} in at --dpi {} is {:.0} million pixels, more than {:.0} million",
                size.dpi,
                pixels / 1e6,
                super::MAX_PIXELS / 1e6
            ),
        ));
    }
    let mc = read_report(&args.mountain_car, "--mountain-car", Task::MountainCar)?;
    let p = read_report(&args.pendulum, "--pendulum", Task::Pendulum)?;
    let fig = figure(&mc, &p);
    let dir = OutputDir::create(&args.out, "figure1.md")?;
    let mut written = figures::write_figure1(&args.out, &fig, &size)?;
    let (mc_label, p_label) = (
        args.mountain_car.display().to_string(),
        args.pendulum.display().to_string(),
    );
    let md = markdown(&fig, &[(mc_label.as_str(), &mc), (p_label.as_str(), &p)]);
    dir.stage("figure1.md", md.as_bytes())?;
    dir.commit("figure1.md")?;
    written.push(args.out.join("figure1.md"));
    let names: Vec<String> = written
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    println!("wrote {} in {}", names.join(", "), args.out.display());
    Ok(())
}
