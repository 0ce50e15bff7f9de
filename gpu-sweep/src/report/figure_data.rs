//! What each picture draws, from analysed runs: the titles, axis labels,
//! legends and captions, every number read from the results.
//!
//! - [`curves_figure`]: `learning-curves`, from the fresh (confirmation)
//!   runs when the report has them, else from the sweep's own runs, and
//!   saying which;
//! - [`sensitivity_figure`]: `sensitivity`, from the sweep's runs;
//! - [`profiles_figure`]: `performance-profiles`, from the fresh runs;
//! - [`curves_of`] and [`best_panel`]: the pieces [`super::figure1`]
//!   assembles the paper's Fig. 1 from.

use acrl_reference::algorithm::Algorithm;

use super::Report;
use super::bootstrap::{LEVEL, RESAMPLES};
use super::curves::{self, PENDULUM_SMOOTHING_STEPS};
use super::figures::best::{BestEntry, BestPanel};
use super::figures::profiles::ProfileCurve;
use super::figures::{
    CurveBand, CurvesFigure, ProfilesFigure, SensitivityFigure, Unit, grid_label,
};
use super::profiles::profile;
use super::score::{RunScore, Scoring};
use super::stats::t_quantile;
use crate::curve::EPISODE_WINDOW;
use crate::experiment::Task;

/// The task's name in titles.
pub fn task_title(task: Task) -> &'static str {
    match task {
        Task::Pendulum => "pendulum",
        Task::MountainCar => "mountain car",
        Task::Robot(_) => "robot",
    }
}

/// What the band of the learning curves is, for a legend.
pub const BAND_LABEL: &str = "95 % CI of the mean";

/// Which runs a picture is drawn from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sample {
    /// Fresh runs: runs `0..n` of a confirmation seed, none of those the
    /// configurations were chosen on.
    Fresh {
        /// Runs per configuration.
        n: u32,
        /// The confirmation seed (`None`: not known).
        seed: Option<u32>,
    },
    /// The sweep's own `n` runs, on which the configurations were chosen.
    InSample {
        /// Runs per configuration.
        n: u32,
    },
}

impl Sample {
    /// `30 fresh runs`, `30 runs (in-sample)`.
    pub fn short(self) -> String {
        match self {
            Self::Fresh { n, .. } => format!("{n} fresh runs"),
            Self::InSample { n } => format!("{n} runs (in-sample)"),
        }
    }

    /// The sentence saying which runs these are.
    pub fn sentence(self) -> String {
        match self {
            Self::Fresh { n, seed } => format!(
                "Drawn from {n} fresh runs of each configuration ({}), not the runs it was chosen \
                 on (`acrl report --confirm {n}`).",
                seed.map_or("a confirmation seed, not the sweep's".into(), |s| format!(
                    "runs 0..{n} of confirmation seed {s}, not the sweep's seed"
                ))
            ),
            Self::InSample { n } => format!(
                "Drawn from the sweep's {n} runs, the runs the configurations were chosen on \
                 (in-sample, so optimistic; `acrl report --confirm N` draws fresh runs)."
            ),
        }
    }
}

/// The y axis' label of a learning curve of `task`.
fn curve_y_desc(task: Task) -> String {
    match task {
        Task::Pendulum => format!(
            "reward per step ({},000-step bins)",
            PENDULUM_SMOOTHING_STEPS / 1000
        ),
        Task::MountainCar => "steps per episode (log scale)".into(),
        Task::Robot(_) => format!("return per episode (mean of last {EPISODE_WINDOW})"),
    }
}

/// `n` with a comma between each group of three digits: `10,000`.
pub fn thousands(n: u64) -> String {
    let d = n.to_string();
    let mut out = String::new();
    for (i, c) in d.chars().enumerate() {
        if i > 0 && (d.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// The divergence rule in the task's unit, for a caption.
fn divergence_rule(task: Task, worst: f64) -> String {
    match task {
        Task::MountainCar => format!(
            "A run that diverged counts {} steps for each episode from the one it diverged \
             in (the divergence rule), in every curve and score.",
            thousands((-worst) as u64)
        ),
        Task::Pendulum => "A run that diverged counts a reward of −1 per step from the bin it \
                           diverged in (the divergence rule), in every curve and score."
            .into(),
        Task::Robot(_) => format!(
            "A run that diverged counts a return of {worst} for each episode from the one it \
             diverged in (the divergence rule)."
        ),
    }
}

/// `A 0/30, AC 1/30, …`: the diverged runs of each algorithm's runs.
fn diverged_list(runs: &[(Algorithm, &[RunScore])]) -> String {
    runs.iter()
        .map(|(a, r)| {
            format!(
                "{} {}/{}",
                a.name(),
                r.iter().filter(|r| r.diverged).count(),
                r.len()
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// `1 degree of freedom`, `29 degrees of freedom`.
pub fn degrees_of_freedom(df: usize) -> String {
    format!("{df} degree{} of freedom", if df == 1 { "" } else { "s" })
}

/// The band's t factor for `n` runs, as a caption writes it.
fn t_text(n: usize) -> String {
    if n < 2 {
        return "no band (fewer than two runs)".into();
    }
    format!(
        "mean ± t·SE with t = {:.3} (the 97.5 % quantile of Student's t with {})",
        t_quantile(0.975, (n - 1) as f64),
        degrees_of_freedom(n - 1)
    )
}

/// The lowest and highest of `runs`' smoothed values at each point, in
/// `unit`.
fn value_range(runs: &[RunScore], scoring: &Scoring, unit: Unit) -> (Vec<f64>, Vec<f64>) {
    let smoothed: Vec<Vec<f64>> = runs
        .iter()
        .map(|r| curves::smooth_run(&r.curve, scoring).1)
        .collect();
    let points = smoothed.iter().map(Vec::len).max().unwrap_or(0);
    (0..points)
        .map(|i| {
            let column = smoothed.iter().filter_map(|c| c.get(i).copied());
            let (lo, hi) = column.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
            unit.interval(lo, hi)
        })
        .unzip()
}

/// The learning curves of `runs` (each algorithm's runs of its best
/// configuration, scored by `scoring`), drawn from `sample`.
pub fn curves_of(
    scoring: &Scoring,
    runs: &[(Algorithm, &[RunScore])],
    sample: Sample,
    title: String,
) -> CurvesFigure {
    let task = scoring.task;
    let unit = Unit::of(task);
    let curves = runs
        .iter()
        .map(|(a, r)| {
            let (lo, hi) = value_range(r, scoring, unit);
            CurveBand::t95(*a, &curves::band(r, scoring), r.len(), unit).clipped(&lo, &hi)
        })
        .collect();
    let n = runs.first().map_or(0, |r| r.1.len());
    let (x_desc, smoothing) = match task {
        Task::Pendulum => (
            "time step",
            format!(
                "Each point: the mean reward per step over a {},000-step bin.",
                PENDULUM_SMOOTHING_STEPS / 1000
            ),
        ),
        Task::MountainCar => (
            "episode",
            format!(
                "Each point: the mean of the previous {EPISODE_WINDOW} episodes' lengths in \
                 steps (the return is −1 per step, so steps = −return; fewer is better)."
            ),
        ),
        Task::Robot(_) => (
            "episode",
            format!("Each point: the mean return of the previous {EPISODE_WINDOW} episodes."),
        ),
    };
    let caption = vec![
        format!(
            "Each curve: the mean over the runs of the algorithm's best configuration; band: the \
             95 % confidence interval of that mean at each point, {}, cut to the range of the \
             runs' values there. {}",
            t_text(n),
            sample.sentence()
        ),
        format!(
            "{smoothing} {} Diverged runs: {}.",
            divergence_rule(task, scoring.worst),
            diverged_list(runs)
        ),
    ];
    CurvesFigure {
        title,
        x_desc: x_desc.into(),
        y_desc: curve_y_desc(task),
        unit,
        curves,
        band_label: BAND_LABEL.into(),
        caption,
    }
}

/// Each algorithm's runs of its best configuration: the fresh runs when
/// the report has them, else the sweep's.
pub fn best_runs(report: &Report) -> (Vec<(Algorithm, &[RunScore])>, Sample) {
    let best = report
        .best
        .iter()
        .filter_map(|b| Some((b.algorithm, b.config?)));
    match &report.confirmation {
        Some(k) => (
            best.filter_map(|(a, c)| Some((a, k.runs.get(&c)?.as_slice())))
                .collect(),
            Sample::Fresh {
                n: k.n,
                seed: Some(k.seed),
            },
        ),
        None => (
            best.map(|(a, c)| (a, report.runs[c].as_slice())).collect(),
            Sample::InSample {
                n: report.results.spec.runs,
            },
        ),
    }
}

/// The learning-curve figure of `report`.
pub fn curves_figure(report: &Report) -> CurvesFigure {
    let (runs, sample) = best_runs(report);
    let title = format!(
        "{}: best configuration of each algorithm, {}",
        task_title(report.scoring.task),
        sample.short()
    );
    curves_of(&report.scoring, &runs, sample, title)
}

/// The sensitivity figure of `report`.
pub fn sensitivity_figure(report: &Report) -> SensitivityFigure<'_> {
    let task = report.scoring.task;
    let features = task.tile_coder::<f64>().n_active();
    let runs = report.results.spec.runs;
    let tied = report
        .results
        .configs
        .iter()
        .any(|c| c.alpha_w.is_some() && c.alpha_w == c.alpha_v);
    let mut caption = vec![format!(
        "Each point: among the configurations with that value, the best (over the other \
         parameters), its mean score over the sweep's {runs} runs, the runs it was chosen on \
         (in-sample); bars: ± 1 standard error of that mean. Step sizes are factors: the \
         learner's step size is the factor ÷ {features}, the active features.{}",
        if tied {
            " INAC's α_w is tied to its α_v."
        } else {
            ""
        }
    )];
    caption.push(match task {
        Task::MountainCar => format!(
            "Mountain car's score in steps per episode over the run (= −return; fewer is \
             better), log scale. {}",
            divergence_rule(task, report.scoring.worst)
        ),
        _ => divergence_rule(task, report.scoring.worst),
    });
    SensitivityFigure {
        title: format!(
            "{}: best {} at each parameter value",
            task_title(task),
            score_desc(task)
        ),
        y_desc: match task {
            Task::Pendulum => "average reward per step".into(),
            Task::MountainCar => "mean steps per episode".into(),
            Task::Robot(_) => "mean return per episode".into(),
        },
        unit: Unit::of(task),
        features,
        panels: report
            .sensitivity
            .iter()
            .map(|(axis, per)| (*axis, per.iter().map(|(a, p)| (*a, p.as_slice())).collect()))
            .collect(),
        caption,
    }
}

/// A run's score as the figures name it.
fn score_desc(task: Task) -> &'static str {
    match task {
        Task::Pendulum => "average reward per step over the run",
        Task::MountainCar => "mean steps per episode over the run",
        Task::Robot(_) => "mean return per episode over the run",
    }
}

/// Thresholds for a profile of `scores` in `unit`: 400, evenly spaced on
/// the axis, from a little below the lowest to a little above the highest.
fn thresholds(unit: Unit, scores: impl Iterator<Item = f64>) -> Vec<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in scores {
        let y = unit.axis(unit.value(v));
        lo = lo.min(y);
        hi = hi.max(y);
    }
    if !lo.is_finite() {
        return Vec::new();
    }
    let (lo, hi) = unit.range(lo, hi);
    (0..400)
        .map(|i| unit.from_axis(lo + (hi - lo) * f64::from(i) / 399.0))
        .collect()
}

/// The performance profiles of `report`'s fresh runs (`None` without any).
pub fn profiles_figure(report: &Report) -> Option<ProfilesFigure> {
    let k = report.confirmation.as_ref()?;
    let task = report.scoring.task;
    let unit = Unit::of(task);
    let best: Vec<(Algorithm, usize, &[RunScore])> = report
        .best
        .iter()
        .filter_map(|b| {
            let c = b.config?;
            Some((b.algorithm, c, k.runs.get(&c)?.as_slice()))
        })
        .collect();
    let xs = thresholds(
        unit,
        best.iter().flat_map(|(_, _, r)| r.iter().map(|r| r.score)),
    );
    let curves = best
        .iter()
        .map(|(a, c, r)| {
            let scores: Vec<f64> = r.iter().map(|r| r.score).collect();
            // Better than x: a score above x, or fewer steps than x (a
            // return above −x).
            let at: Vec<f64> = xs.iter().map(|&x| unit.value(x)).collect();
            let p = profile(&scores, &at, *c as u32);
            ProfileCurve {
                algorithm: *a,
                x: xs.clone(),
                fraction: p.fraction,
                lo: p.lo,
                hi: p.hi,
            }
        })
        .collect();
    let (x_desc, y_desc, better) = match task {
        Task::MountainCar => (
            "x: mean steps per episode over the run (log scale)",
            "fraction of runs under x steps",
            "took fewer than x steps per episode on average",
        ),
        Task::Pendulum => (
            "x: average reward per step over the run",
            "fraction of runs scoring above x",
            "scored more than x",
        ),
        Task::Robot(_) => (
            "x: mean return per episode over the run",
            "fraction of runs scoring above x",
            "scored more than x",
        ),
    };
    Some(ProfilesFigure {
        title: format!(
            "{}: performance profiles of each algorithm's best configuration, {} fresh runs",
            task_title(task),
            k.n
        ),
        x_desc: x_desc.into(),
        y_desc: y_desc.into(),
        unit,
        curves,
        band_label: format!("{:.0} % bootstrap CI", LEVEL * 100.0),
        caption: vec![
            format!(
                "How to read it: at each x, a curve's height is the fraction of the algorithm's \
                 {n} fresh runs that {better}. The higher the curve, the better; a curve above \
                 another at every x is better whatever threshold one picks. Band: the {:.0} % \
                 percentile interval at each x over {} bootstrap resamples of the algorithm's \
                 runs (stratified: each algorithm's runs resampled apart; rliable, Agarwal et \
                 al. 2021).",
                LEVEL * 100.0,
                thousands(u64::from(RESAMPLES)),
                n = k.n
            ),
            divergence_rule(task, report.scoring.worst),
        ],
    })
}

/// One algorithm's best configuration and its score on fresh runs, as
/// [`best_panel`] reads it.
#[derive(Clone, Debug, PartialEq)]
pub struct BestScore {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Its best configuration's τ.
    pub tau: f64,
    /// Its step-size factors: α_v, α_u, α_r, α_w (`None`: unused).
    pub alpha: [Option<f64>; 4],
    /// The IQM and its bootstrap interval, `(point, lo, hi)`, in the
    /// task's own unit (return or reward).
    pub iqm: (f64, f64, f64),
    /// The mean.
    pub mean: f64,
    /// Runs that diverged.
    pub diverged: usize,
    /// Runs.
    pub runs: usize,
}

impl BestScore {
    /// `τ 2, α_v 0.5, α_u 0.001` (factors; unused axes, and α_w where it
    /// is α_v, left out).
    pub fn params(&self) -> String {
        let [v, u, r, w] = self.alpha;
        let mut parts = vec![format!("τ {}", grid_label(self.tau))];
        let w = w.filter(|&w| Some(w) != v);
        for (name, value) in [("α_v", v), ("α_u", u), ("α_r", r), ("α_w", w)] {
            if let Some(x) = value {
                parts.push(format!("{name} {}", grid_label(x)));
            }
        }
        parts.join(", ")
    }
}

/// The bottom panel of `task`'s column of Fig. 1.
pub fn best_panel(task: Task, best: &[BestScore]) -> BestPanel {
    let unit = Unit::of(task);
    BestPanel {
        x_desc: match task {
            Task::MountainCar => "mean steps per episode (log scale)".into(),
            Task::Pendulum => "average reward per step".into(),
            Task::Robot(_) => "mean return per episode".into(),
        },
        unit,
        entries: best
            .iter()
            .map(|b| {
                let (lo, hi) = unit.interval(b.iqm.1, b.iqm.2);
                BestEntry {
                    algorithm: b.algorithm,
                    params: b.params(),
                    iqm: (unit.value(b.iqm.0), lo, hi),
                    mean: unit.value(b.mean),
                    diverged: b.diverged,
                    runs: b.runs,
                }
            })
            .collect(),
        decimals: match task {
            Task::MountainCar => 0,
            Task::Pendulum => 3,
            Task::Robot(_) => 1,
        },
    }
}
