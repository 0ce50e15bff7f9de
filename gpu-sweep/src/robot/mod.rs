//! `acrl robot`: the paper's Section VI experiments on the simulated robot
//! (`acrl_envs::robot`).
//!
//! - `acrl robot cycle` — Fig. 2 left: AC-S at a 10 ms and a 250 ms control
//!   cycle, 800 episodes, 6 runs each (on the ground by default).
//! - `acrl robot transition` — Fig. 2 right: suspended for 200 episodes, then
//!   on the ground, 800 episodes in all; return, Σi², steps and σ per episode.
//!
//! Runs go in parallel over rayon's threads (each run is deterministic: the
//! same flags give the same CSV bytes on any number of threads). Each command
//! writes `episodes.csv`, a figure as PNG and SVG, and `summary.txt` (also
//! printed). `--realtime` paces every control cycle against the wall clock and
//! reports compute time per cycle (p50, p99, max) and missed deadlines.

pub mod learn;
pub mod limits;
pub mod plot;

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Duration;

use acrl_envs::robot::{Contact, RobotConfig};
use clap::{Args, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::cli_error::CliError;
use crate::experiment::Implementation;
use crate::output_dir::OutputDir;
use crate::run_args::whole_number;
use learn::{EpisodeRecord, RobotRunResult, RobotRunSpec, quantile};

/// Per-episode records.
pub const EPISODES_CSV: &str = "episodes.csv";
/// The summary, written last.
pub const SUMMARY_TXT: &str = "summary.txt";
/// Episodes per point of the figures (the paper bins by twenty).
pub const BIN: usize = 20;

/// The flags of `acrl robot`.
#[derive(Args, Debug)]
#[command(about = "The paper's Section VI experiments on the simulated omni-wheel robot (Fig. 2)")]
pub struct RobotArgs {
    /// Which experiment.
    #[command(subcommand)]
    pub experiment: RobotExperiment,
}

/// The experiments.
#[derive(Subcommand, Debug)]
pub enum RobotExperiment {
    /// Fig. 2 left: learning at a 10 ms and a 250 ms control cycle.
    Cycle(CycleArgs),
    /// Fig. 2 right: suspended, then on the ground.
    Transition(TransitionArgs),
}

/// The contact mode, on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ContactArg {
    /// Wheels in the air.
    Suspended,
    /// On the floor.
    Ground,
}

impl From<ContactArg> for Contact {
    fn from(c: ContactArg) -> Self {
        match c {
            ContactArg::Suspended => Contact::Suspended,
            ContactArg::Ground => Contact::Ground,
        }
    }
}

/// Flags every experiment has.
#[derive(Args, Debug, Clone)]
pub struct CommonArgs {
    /// Episodes per run (at most 2^32 steps in all: 2,147,483 at 10 ms).
    #[arg(long, default_value_t = 800, allow_negative_numbers = true, value_parser = whole_number::<u64>)]
    pub episodes: u64,
    /// The seed (the generator's first key word).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = whole_number::<u32>)]
    pub seed: u32,
    /// Pace each control cycle against the wall clock (sleep until each
    /// deadline) and report compute-time percentiles and missed deadlines.
    #[arg(long)]
    pub realtime: bool,
    /// No progress bar.
    #[arg(long)]
    pub no_progress: bool,
}

/// `acrl robot cycle`.
#[derive(Args, Debug)]
pub struct CycleArgs {
    /// Runs per cycle time.
    #[arg(long, default_value_t = 6, allow_negative_numbers = true, value_parser = whole_number::<u64>)]
    pub runs: u64,
    /// Control cycles to compare, ms (whole ms, 1 to 1000, as a sweep's `robot.cycle_ms`).
    #[arg(long, value_delimiter = ',', default_values_t = [10u32, 250], allow_negative_numbers = true, value_parser = whole_number::<u32>)]
    pub cycles: Vec<u32>,
    /// The contact mode.
    #[arg(long, value_enum, default_value_t = ContactArg::Ground)]
    pub contact: ContactArg,
    /// Output directory.
    #[arg(long, default_value = "runs/robot-cycle")]
    pub out: PathBuf,
    /// The shared flags.
    #[command(flatten)]
    pub common: CommonArgs,
}

/// `acrl robot transition`.
#[derive(Args, Debug)]
pub struct TransitionArgs {
    /// Runs (the paper averages two).
    #[arg(long, default_value_t = 2, allow_negative_numbers = true, value_parser = whole_number::<u64>)]
    pub runs: u64,
    /// Episodes suspended before the robot is put on the ground (at least 1,
    /// as a sweep's `robot.ground_after`).
    #[arg(long, default_value_t = 200, allow_negative_numbers = true, value_parser = whole_number::<u64>)]
    pub switch_at: u64,
    /// The control cycle, ms (1 to 1000, as a sweep's `robot.cycle_ms`).
    #[arg(long, default_value_t = 10, allow_negative_numbers = true, value_parser = whole_number::<u32>)]
    pub cycle: u32,
    /// Output directory.
    #[arg(long, default_value = "runs/robot-transition")]
    pub out: PathBuf,
    /// The shared flags.
    #[command(flatten)]
    pub common: CommonArgs,
}

/// One group of runs: a label and its specs.
struct Group {
    label: String,
    cycle_ms: u32,
    specs: Vec<RobotRunSpec<f32>>,
}

/// Runs `acrl robot` with `args`.
pub fn main(args: &RobotArgs) -> Result<(), CliError> {
    match &args.experiment {
        RobotExperiment::Cycle(a) => cycle(a),
        RobotExperiment::Transition(a) => transition(a),
    }
}

/// Checks `--episodes` at each of `cycles` (valid) and `--runs` against
/// the [`limits`] a sweep has too; returns the runs.
fn check_common(c: &CommonArgs, runs: u64, cycles: &[u32]) -> Result<u32, CliError> {
    for &ms in cycles {
        limits::episodes(c.episodes.into(), ms).map_err(|r| CliError::flag("--episodes", r))?;
    }
    limits::runs(runs, c.episodes, cycles.len()).map_err(|r| CliError::flag("--runs", r))
}

/// The robot at `cycle_ms` (checked as a sweep's `robot.cycle_ms`), in `contact`.
fn robot_config(cycle_ms: u32, contact: Contact, flag: &str) -> Result<RobotConfig, CliError> {
    limits::cycle_ms(cycle_ms.into()).map_err(|r| CliError::flag(flag, r))?;
    let cfg = RobotConfig::new(cycle_ms, contact);
    cfg.validate().map_err(|e| CliError::flag(flag, e))?;
    Ok(cfg)
}

fn specs(
    cfg: RobotConfig,
    runs: u32,
    c: &CommonArgs,
    switch: Option<u64>,
) -> Vec<RobotRunSpec<f32>> {
    (0..runs)
        .map(|run| RobotRunSpec {
            robot: cfg,
            agent: learn::paper_agent(),
            switch_after: switch,
            episodes: c.episodes,
            seed: c.seed,
            run,
        })
        .collect()
}

fn cycle(a: &CycleArgs) -> Result<(), CliError> {
    if a.cycles.is_empty() {
        return Err(CliError::flag("--cycles", "needs at least one cycle time"));
    }
    let configs = a
        .cycles
        .iter()
        .map(|&ms| robot_config(ms, a.contact.into(), "--cycles"))
        .collect::<Result<Vec<_>, _>>()?;
    let runs = check_common(&a.common, a.runs, &a.cycles)?;
    let mut groups = Vec::new();
    for (&ms, cfg) in a.cycles.iter().zip(configs) {
        groups.push(Group {
            label: format!("{ms} ms cycle"),
            cycle_ms: ms,
            specs: specs(cfg, runs, &a.common, None),
        });
    }
    let title = format!(
        "AC-S on the simulated robot ({}): control cycle, {} runs each, bins of {BIN} episodes",
        Contact::from(a.contact).name(),
        a.runs
    );
    execute(&a.out, &a.common, groups, title, None)
}

fn transition(a: &TransitionArgs) -> Result<(), CliError> {
    let cfg = robot_config(a.cycle, Contact::Suspended, "--cycle")?;
    let runs = check_common(&a.common, a.runs, &[a.cycle])?;
    limits::ground_after(a.switch_at.into()).map_err(|r| {
        CliError::flag(
            "--switch-at",
            format!("{r} (`acrl robot cycle --contact ground` starts on the ground)"),
        )
    })?;
    if a.switch_at >= a.common.episodes {
        return Err(CliError::flag(
            "--switch-at",
            format!(
                "must be below --episodes ({}), got {}",
                a.common.episodes, a.switch_at
            ),
        ));
    }
    let groups = vec![Group {
        label: format!("{} ms, mean over the runs that finished", a.cycle),
        cycle_ms: a.cycle,
        specs: specs(cfg, runs, &a.common, Some(a.switch_at)),
    }];
    let title = format!(
        "AC-S on the simulated robot: suspended, then on the ground after episode {}",
        a.switch_at
    );
    execute(&a.out, &a.common, groups, title, Some(a.switch_at))
}

fn execute(
    out_dir: &std::path::Path,
    common: &CommonArgs,
    groups: Vec<Group>,
    title: String,
    switch: Option<u64>,
) -> Result<(), CliError> {
    let out = OutputDir::create(out_dir, SUMMARY_TXT)?;
    let total: u64 = groups.iter().map(|g| g.specs.len() as u64).sum::<u64>() * common.episodes;
    let bar = if common.no_progress {
        ProgressBar::hidden()
    } else {
        let style = ProgressStyle::with_template(
            "[{elapsed_precise}] {wide_bar} {human_pos}/{human_len} episodes · ETA {eta}",
        )
        .expect("a valid template");
        ProgressBar::new(total).with_style(style)
    };
    let started = std::time::Instant::now();
    let jobs: Vec<(usize, RobotRunSpec<f32>, u32)> = groups
        .iter()
        .enumerate()
        .flat_map(|(g, group)| group.specs.iter().map(move |s| (g, *s, group.cycle_ms)))
        .collect();
    let run_one = |(g, spec, ms): &(usize, RobotRunSpec<f32>, u32)| {
        let pace = common
            .realtime
            .then(|| Duration::from_millis(u64::from(*ms)));
        let result = learn::run(spec, Implementation::Fast, pace, &mut |_| bar.inc(1));
        (*g, spec.run, result)
    };
    // Paced runs sleep most of the time: one OS thread each, not rayon's pool.
    let results: Vec<_> = if common.realtime {
        std::thread::scope(|s| {
            let handles: Vec<_> = jobs.iter().map(|j| s.spawn(move || run_one(j))).collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a robot run panicked"))
                .collect()
        })
    } else {
        jobs.par_iter().map(run_one).collect()
    };
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();

    let mut per_group: Vec<Vec<(u32, RobotRunResult)>> =
        groups.iter().map(|_| Vec::new()).collect();
    for (g, run, result) in results {
        let result = result.map_err(|e| CliError::Usage(e.to_string()))?;
        per_group[g].push((run, result));
    }
    for runs in &mut per_group {
        runs.sort_by_key(|r| r.0);
    }
    // Means and figures are over the runs that finished every episode; a run
    // stopped by the divergence rule is reported, not averaged in (unless
    // every run of a group diverged).
    let complete: Vec<Vec<(u32, RobotRunResult)>> = per_group
        .iter()
        .map(|runs| {
            let done: Vec<_> = runs
                .iter()
                .filter(|r| r.1.diverged_at.is_none())
                .cloned()
                .collect();
            if done.is_empty() { runs.clone() } else { done }
        })
        .collect();

    out.stage(EPISODES_CSV, episodes_csv(&groups, &per_group).as_bytes())?;
    out.commit(EPISODES_CSV)?;
    let fig = figure(&groups, &complete, title, common.episodes, switch);
    let png = out.staging_path("figure.png");
    plot::write_png(&png, &fig).map_err(|e| CliError::io("cannot draw", &png, e))?;
    out.commit("figure.png")?;
    let svg = plot::svg(&fig)
        .map_err(|e| CliError::io("cannot draw", &out.path().join("figure.svg"), e))?;
    out.stage("figure.svg", svg.as_bytes())?;
    out.commit("figure.svg")?;

    let text = summary(&groups, &per_group, &complete, switch, wall, out.path());
    out.stage(SUMMARY_TXT, text.as_bytes())?;
    out.commit(SUMMARY_TXT)?;
    print!("{text}");
    Ok(())
}

/// The CSV: one line per (group, run, episode); floats in shortest round-trip form.
fn episodes_csv(groups: &[Group], per_group: &[Vec<(u32, RobotRunResult)>]) -> String {
    let mut s = String::from(
        "cycle_ms,run,episode,contact,steps,total_reward,sum_current_sq,sigma_start,sigma_mean,energy_j,reached\n",
    );
    for (group, runs) in groups.iter().zip(per_group) {
        for (run, result) in runs {
            for (k, e) in result.episodes.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "{},{run},{},{},{},{},{},{},{},{},{}",
                    group.cycle_ms,
                    k + 1,
                    e.contact.name(),
                    e.steps,
                    e.total_reward,
                    e.sum_current_sq,
                    e.sigma_start,
                    e.sigma_mean,
                    e.energy,
                    e.reached
                );
            }
        }
    }
    s
}

/// The mean over runs of `f` per episode, then over bins of [`BIN`] episodes:
/// (last episode of the bin, value).
fn binned(runs: &[(u32, RobotRunResult)], f: impl Fn(&EpisodeRecord) -> f64) -> Vec<(f64, f64)> {
    let n = runs.iter().map(|r| r.1.episodes.len()).min().unwrap_or(0);
    let per_episode: Vec<f64> = (0..n)
        .map(|k| runs.iter().map(|r| f(&r.1.episodes[k])).sum::<f64>() / runs.len() as f64)
        .collect();
    per_episode
        .chunks(BIN)
        .enumerate()
        .map(|(b, c)| {
            (
                (b * BIN + c.len()) as f64,
                c.iter().sum::<f64>() / c.len() as f64,
            )
        })
        .collect()
}

/// The median over runs of the per-run bin means of `f`.
fn binned_median(
    runs: &[(u32, RobotRunResult)],
    f: impl Fn(&EpisodeRecord) -> f64,
) -> Vec<(f64, f64)> {
    let per_run: Vec<Vec<(f64, f64)>> = runs
        .iter()
        .map(|r| binned(std::slice::from_ref(r), &f))
        .collect();
    let n = per_run.iter().map(Vec::len).min().unwrap_or(0);
    (0..n)
        .map(|b| {
            let mut v: Vec<f64> = per_run.iter().map(|p| p[b].1).collect();
            v.sort_by(f64::total_cmp);
            (per_run[0][b].0, v[v.len() / 2])
        })
        .collect()
}

fn figure(
    groups: &[Group],
    per_group: &[Vec<(u32, RobotRunResult)>],
    title: String,
    episodes: u64,
    switch: Option<u64>,
) -> plot::Figure {
    let panel = |y_desc: &str, f: &dyn Fn(&EpisodeRecord) -> f64| plot::Panel {
        y_desc: y_desc.into(),
        series: groups
            .iter()
            .zip(per_group)
            .map(|(g, runs)| plot::Series {
                label: g.label.clone(),
                points: binned(runs, f),
            })
            .collect(),
    };
    let mut panels = vec![panel("return per episode", &|e| e.total_reward)];
    if switch.is_some() {
        panels.push(panel("Σ i² per episode (A²)", &|e| e.sum_current_sq));
        panels.push(panel("steps per episode", &|e| e.steps as f64));
        // Fig. 2d is one run: the first complete one, and the median over runs
        // (robust to runs whose mean sits beyond the command bound, where σ
        // drifts without effect).
        let runs = &per_group[0];
        let first = &runs[..runs.len().min(1)];
        let label = first
            .first()
            .map_or(String::new(), |r| format!("run {}", r.0));
        panels.push(plot::Panel {
            y_desc: "σ, mean over the episode".into(),
            series: vec![
                plot::Series {
                    label,
                    points: binned(first, |e| e.sigma_mean),
                },
                plot::Series {
                    label: "median over runs".into(),
                    points: binned_median(runs, |e| e.sigma_mean),
                },
            ],
        });
    } else {
        panels.push(panel("steps per episode", &|e| e.steps as f64));
        panels.push(panel("energy drawn per episode (J)", &|e| e.energy));
    }
    plot::Figure {
        title,
        panels,
        x_max: episodes as f64,
        marker: switch.map(|s| (s as f64, format!("on the ground after episode {s}"))),
    }
}

/// Mean of `f` over episodes `lo..hi` (0-based) of every run.
fn window_mean(
    runs: &[(u32, RobotRunResult)],
    lo: usize,
    hi: usize,
    f: impl Fn(&EpisodeRecord) -> f64,
) -> f64 {
    let values: Vec<f64> = runs
        .iter()
        .flat_map(|r| {
            r.1.episodes
                .iter()
                .skip(lo)
                .take(hi.saturating_sub(lo))
                .map(&f)
        })
        .collect();
    values.iter().sum::<f64>() / values.len().max(1) as f64
}

/// The median over runs of each run's mean of `f` over episodes `lo..hi`.
fn window_median(
    runs: &[(u32, RobotRunResult)],
    lo: usize,
    hi: usize,
    f: impl Fn(&EpisodeRecord) -> f64,
) -> f64 {
    let mut v: Vec<f64> = runs
        .iter()
        .map(|r| window_mean(std::slice::from_ref(r), lo, hi, &f))
        .collect();
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

fn summary(
    groups: &[Group],
    all: &[Vec<(u32, RobotRunResult)>],
    per_group: &[Vec<(u32, RobotRunResult)>],
    switch: Option<u64>,
    wall: f64,
    dir: &std::path::Path,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "wrote {} ({wall:.1} s)", dir.display());
    for ((group, runs), every) in groups.iter().zip(per_group).zip(all) {
        let n = runs.iter().map(|r| r.1.episodes.len()).min().unwrap_or(0);
        let steps: u64 = every.iter().map(|r| r.1.steps).sum();
        let _ = writeln!(
            s,
            "{}: {} runs, {} steps; means below over the {} runs that finished all {} episodes",
            group.label,
            every.len(),
            steps,
            runs.len(),
            n
        );
        for (run, r) in every {
            if let Some(step) = r.diverged_at {
                let _ = writeln!(
                    s,
                    "  run {run} stopped by the divergence rule at step {step}, after {} episodes",
                    r.episodes.len()
                );
            }
        }
        let mut windows = vec![(0, BIN.min(n)), (n.saturating_sub(100), n)];
        if let Some(sw) = switch {
            let sw = sw as usize;
            windows = vec![
                (0, BIN.min(n)),
                (sw.saturating_sub(BIN), sw),
                (sw, (sw + BIN).min(n)),
                (n.saturating_sub(100), n),
            ];
        }
        windows.dedup();
        windows.retain(|&(lo, hi)| lo < hi);
        for (lo, hi) in windows {
            let _ = writeln!(
                s,
                "  episodes {:>4}–{:<4} return {:>9.2}  Σi² {:>8.2}  steps {:>7.1}  σ(start) {:>6.2}  σ(mean) {:>6.2} (median over runs {:>6.2})  energy {:>6.2} J  reached {:>5.1}%",
                lo + 1,
                hi,
                window_mean(runs, lo, hi, |e| e.total_reward),
                window_mean(runs, lo, hi, |e| e.sum_current_sq),
                window_mean(runs, lo, hi, |e| e.steps as f64),
                window_mean(runs, lo, hi, |e| e.sigma_start),
                window_mean(runs, lo, hi, |e| e.sigma_mean),
                window_median(runs, lo, hi, |e| e.sigma_mean),
                window_mean(runs, lo, hi, |e| e.energy),
                100.0 * window_mean(runs, lo, hi, |e| f64::from(u8::from(e.reached))),
            );
        }
        let mut compute: Vec<u64> = every
            .iter()
            .filter_map(|r| r.1.timing.as_ref())
            .flat_map(|t| t.compute_ns.iter().copied())
            .collect();
        if !compute.is_empty() {
            compute.sort_unstable();
            let missed: u64 = every
                .iter()
                .filter_map(|r| r.1.timing.as_ref())
                .map(|t| t.missed)
                .sum();
            let _ = writeln!(
                s,
                "  real time at {} ms: {} cycles, compute p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs, {} missed deadlines",
                group.cycle_ms,
                compute.len(),
                quantile(&compute, 0.5) as f64 / 1e3,
                quantile(&compute, 0.99) as f64 / 1e3,
                *compute.last().unwrap_or(&0) as f64 / 1e3,
                missed
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn common(episodes: u64) -> CommonArgs {
        CommonArgs {
            episodes,
            seed: 1,
            realtime: false,
            no_progress: true,
        }
    }

    #[test]
    fn cycle_writes_its_files_and_the_summary_last() {
        let dir = tempfile::tempdir().unwrap();
        let args = CycleArgs {
            runs: 2,
            cycles: vec![10, 250],
            contact: ContactArg::Ground,
            out: dir.path().join("c"),
            common: common(12),
        };
        cycle(&args).unwrap();
        for f in [EPISODES_CSV, "figure.png", "figure.svg", SUMMARY_TXT] {
            assert!(args.out.join(f).is_file(), "{f} missing");
        }
        let csv = std::fs::read_to_string(args.out.join(EPISODES_CSV)).unwrap();
        assert_eq!(csv.lines().count(), 1 + 2 * 2 * 12);
    }

    #[test]
    fn bad_flags_are_usage_errors_naming_the_flag() {
        let dir = tempfile::tempdir().unwrap();
        let t = |switch_at, episodes, runs, cycle| TransitionArgs {
            runs,
            switch_at,
            cycle,
            out: dir.path().join("t"),
            common: common(episodes),
        };
        let msg = |r: Result<(), CliError>| match r {
            Err(CliError::Usage(m)) => m,
            other => panic!("expected a usage error, got {other:?}"),
        };
        assert!(msg(transition(&t(900, 800, 2, 10))).starts_with("--switch-at:"));
        assert!(msg(transition(&t(10, 0, 2, 10))).starts_with("--episodes:"));
        assert!(msg(transition(&t(10, 20, 0, 10))).starts_with("--runs:"));
        assert!(msg(transition(&t(10, 20, 1, 0))).starts_with("--cycle:"));
        let c = CycleArgs {
            runs: 1,
            cycles: vec![],
            contact: ContactArg::Ground,
            out: dir.path().join("c"),
            common: common(5),
        };
        assert!(msg(cycle(&c)).starts_with("--cycles:"));
    }
}
