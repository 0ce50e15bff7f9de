//! `report.md`, and the text `acrl report` prints: every number is read
//! from the analysed results ([`super::Report`]), none is typed in.

use std::fmt::Write as _;

use super::Report;
use super::figures::{CurvesFigure, SensitivityFigure};
use super::findings::{ALPHA, Comparison, Finding};
use super::score::{MOUNTAIN_CAR_WORST, PENDULUM_WORST, robot_worst};
use super::select::describe;
use super::stats::MeanSe;
use crate::experiment::Task;

/// The task's name in titles.
fn task_title(task: Task) -> &'static str {
    match task {
        Task::Pendulum => "pendulum",
        Task::MountainCar => "mountain car",
        Task::Robot(_) => "robot",
    }
}

/// A performance figure: 4 decimals on the pendulum's [−1, 1] scale, 1 on
/// mountain car's returns.
pub fn perf(task: Task, x: f64) -> String {
    match task {
        Task::Pendulum => format!("{x:.4}"),
        Task::MountainCar | Task::Robot(_) => format!("{x:.1}"),
    }
}

/// `mean ± se`.
pub fn mean_se(task: Task, m: &MeanSe) -> String {
    format!("{} ± {}", perf(task, m.mean), perf(task, m.se))
}

/// A p-value: 3 significant digits, scientific below 0.001.
pub fn p_value(p: f64) -> String {
    if p < 1e-3 {
        format!("{p:.2e}")
    } else {
        format!("{p:.3}")
    }
}

/// The learning-curve figure of `report`.
pub fn curves_figure(report: &Report) -> CurvesFigure<'_> {
    let task = report.scoring.task;
    let runs = report.results.spec.runs;
    let (x_desc, smoothing) = match task {
        Task::Pendulum => ("time step", "10,000-step bins"),
        Task::MountainCar | Task::Robot(_) => ("episode", "mean of the previous 10 episodes"),
    };
    let bands = report
        .bands
        .iter()
        .map(|(alg, band)| {
            let row = report.best.iter().find(|b| b.algorithm == *alg);
            let label = match row.and_then(|r| r.config) {
                Some(c) => format!("{} ({})", alg.name(), describe(&report.results.configs[c])),
                None => alg.name().to_string(),
            };
            (*alg, label, band)
        })
        .collect();
    CurvesFigure {
        title: format!(
            "{}: best configuration of each algorithm, mean ± SE over {runs} runs",
            task_title(task)
        ),
        x_desc: x_desc.into(),
        y_desc: format!("{} ({smoothing})", report.scoring.point_name()),
        bands,
    }
}

/// The sensitivity figure of `report`.
pub fn sensitivity_figure(report: &Report) -> SensitivityFigure<'_> {
    SensitivityFigure {
        title: format!(
            "{}: best {} at each parameter value, ± SE",
            task_title(report.scoring.task),
            report.scoring.score_name()
        ),
        y_desc: match report.scoring.task {
            Task::Pendulum => "average reward per step".into(),
            Task::MountainCar | Task::Robot(_) => "mean return per episode".into(),
        },
        panels: report
            .sensitivity
            .iter()
            .map(|(axis, per)| (*axis, per.iter().map(|(a, p)| (*a, p.as_slice())).collect()))
            .collect(),
    }
}

fn cell(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v}"))
}

/// The best-parameter table (Fig. 1 bottom), Markdown.
pub fn best_table(report: &Report) -> String {
    let task = report.scoring.task;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| algorithm | config | τ | α_v | α_u | α_r | α_w | {} ± SE | diverged runs, best config | diverged runs, all its configs |",
        report.scoring.score_name()
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for b in &report.best {
        match b.config {
            Some(c) => {
                let row = &report.results.configs[c];
                let st = &report.stats[c];
                let _ = writeln!(
                    s,
                    "| {} | {c} | {} | {} | {} | {} | {} | {} | {} / {} | {} / {} |",
                    b.algorithm.name(),
                    row.tau,
                    cell(row.alpha_v),
                    row.alpha_u,
                    cell(row.alpha_r),
                    cell(row.alpha_w),
                    mean_se(task, &st.perf),
                    st.diverged,
                    st.scores.len(),
                    b.diverged_runs,
                    b.runs
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "| {} | – | | | | | | no configuration | | |",
                    b.algorithm.name()
                );
            }
        }
    }
    s
}

fn comparison_row(report: &Report, c: &Comparison) -> String {
    let task = report.scoring.task;
    let side = |config: Option<usize>| match config {
        Some(k) => format!(
            "{} (config {k}: {})",
            mean_se(task, &report.stats[k].perf),
            describe(&report.results.configs[k])
        ),
        None => "not in the sweep".into(),
    };
    let (t, df, p) = match &c.welch {
        Some(w) => (
            format!("{:.2}", w.t),
            format!("{:.1}", w.df),
            format!("{} / {}", p_value(w.p_greater), p_value(w.p_less())),
        ),
        None => ("–".into(), "–".into(), "–".into()),
    };
    let decides = if c.decides { "" } else { " (context)" };
    let note = c.note.as_ref().map_or(String::new(), |n| format!(" — {n}"));
    format!(
        "| {} | {} | {} | {t} | {df} | {p} | **{}**{decides}{note} |",
        c.claim_text(),
        side(c.x.config),
        side(c.y.config),
        c.outcome.name()
    )
}

/// One finding, Markdown.
pub fn finding_md(report: &Report, f: &Finding) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "### Finding {}: {} — **{}**\n",
        f.number,
        f.claim,
        f.verdict.name()
    );
    let _ = writeln!(s, "Rule: {}.\n", f.rule);
    let _ = writeln!(
        s,
        "| claim | first side: mean ± SE | second side: mean ± SE | Welch t | df | one-sided p (first > second / first < second) | outcome |"
    );
    let _ = writeln!(s, "|---|---|---|---:|---:|---:|---|");
    for c in &f.comparisons {
        let _ = writeln!(s, "{}", comparison_row(report, c));
    }
    if f.number == 2 {
        let taus: Vec<String> = report
            .best
            .iter()
            .filter_map(|b| {
                b.config.map(|c| {
                    format!(
                        "{} τ = {}",
                        b.algorithm.name(),
                        report.results.configs[c].tau
                    )
                })
            })
            .collect();
        let _ = writeln!(s, "\nBest τ overall: {}.", taus.join(", "));
    }
    s
}

/// The sensitivity tables, Markdown: per axis, the best performance at each
/// value, per algorithm (diverged runs of that configuration in brackets).
pub fn sensitivity_tables(report: &Report) -> String {
    let task = report.scoring.task;
    let mut s = String::new();
    for (axis, per) in &report.sensitivity {
        let _ = writeln!(s, "**{}** (best over the other parameters)\n", axis.name());
        let mut values: Vec<f64> = per
            .iter()
            .flat_map(|(_, p)| p.iter().map(|q| q.value))
            .collect();
        values.sort_by(f64::total_cmp);
        values.dedup();
        let _ = write!(s, "| {} |", axis.name());
        for (a, _) in per {
            let _ = write!(s, " {} |", a.name());
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "|---:|{}", "---:|".repeat(per.len()));
        for v in values {
            let _ = write!(s, "| {v} |");
            for (_, points) in per {
                match points.iter().find(|p| p.value == v) {
                    Some(p) => {
                        let _ = write!(
                            s,
                            " {} ({}/{}) |",
                            mean_se(task, &p.perf),
                            p.diverged,
                            p.perf.n
                        );
                    }
                    None => {
                        let _ = write!(s, " – |");
                    }
                }
            }
            let _ = writeln!(s);
        }
        let _ = writeln!(s);
    }
    s
}

fn method(report: &Report) -> String {
    let sc = &report.scoring;
    let worst = match sc.task {
        Task::Pendulum => format!("{PENDULUM_WORST} (the reward is cos θ ≥ −1)"),
        Task::MountainCar => {
            format!("{MOUNTAIN_CAR_WORST} (−1 per step, episodes cut after 5,000 steps)")
        }
        Task::Robot(r) => format!(
            "{} (at most −(1 + 0.5·10²) = −51 per step with the current sensor's ±10 A, \
             episodes cut after {} steps)",
            robot_worst(r),
            r.config().max_episode_steps
        ),
    };
    let curve = match sc.task {
        Task::Pendulum => format!("{} bins of {} steps", sc.planned, sc.bin_steps.unwrap_or(0)),
        Task::MountainCar | Task::Robot(_) => format!("{} episodes", sc.planned),
    };
    format!(
        "- **Score of a run**: the {} — the mean of its curve of {curve}.\n\
         - **Divergence rule**: a diverged run keeps the points it completed; every later point \
         counts as the task's worst value, {worst}. Diverged runs are counted in every mean, \
         standard error and test, and shown in the tables.\n\
         - **Best configuration** of an algorithm: the largest mean score over its runs (ties: \
         the lowest configuration number).\n\
         - **Learning curves**: each run's padded curve smoothed as the paper's Fig. 1 (mountain \
         car: mean of the previous 10 episodes; pendulum: 10,000-step bins), then mean ± one \
         standard error (s/√n, n − 1 variance) over runs.\n\
         - **Tests**: Welch's two-sample t-test, one-sided, α = {ALPHA}, on the runs' scores of \
         the two best configurations compared (Student t CDF through the regularized incomplete \
         beta function). The best configurations are chosen on the same runs that are tested, so \
         p-values are optimistic (the winner's curse favours algorithms with more \
         configurations); there is no correction for multiple comparisons.\n",
        sc.score_name()
    )
}

/// The findings and the table as plain text for stdout.
pub fn text(report: &Report) -> String {
    let task = report.scoring.task;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "acrl report: {} ({} configurations × {} runs; {} of {} runs diverged)",
        task_title(task),
        report.results.configs.len(),
        report.results.spec.runs,
        report.stats.iter().map(|c| c.diverged).sum::<usize>(),
        report.results.instances.len()
    );
    let _ = writeln!(
        s,
        "score of a run: {} (diverged runs: worst value after divergence)",
        report.scoring.score_name()
    );
    for b in &report.best {
        match b.config {
            Some(c) => {
                let st = &report.stats[c];
                let _ = writeln!(
                    s,
                    "best {}: config {c} ({}): {} over {} runs, {} diverged",
                    b.algorithm.name(),
                    describe(&report.results.configs[c]),
                    mean_se(task, &st.perf),
                    st.scores.len(),
                    st.diverged
                );
            }
            None => {
                let _ = writeln!(s, "best {}: no configuration", b.algorithm.name());
            }
        }
    }
    for f in &report.findings {
        let _ = writeln!(
            s,
            "finding {}: {}: {}",
            f.number,
            f.claim,
            f.verdict.name().to_uppercase()
        );
        for c in &f.comparisons {
            let stats = match &c.welch {
                Some(w) => format!(
                    "{} vs {}, Welch t = {:.2}, df = {:.1}, p(>) = {}, p(<) = {}",
                    mean_se(task, &w.x),
                    mean_se(task, &w.y),
                    w.t,
                    w.df,
                    p_value(w.p_greater),
                    p_value(w.p_less())
                ),
                None => "a side is not in the sweep or has fewer than two runs".into(),
            };
            let _ = writeln!(
                s,
                "  {}: {stats}: {}{}",
                c.claim_text(),
                c.outcome.name(),
                if c.decides { "" } else { " (context)" }
            );
        }
    }
    s
}

/// `report.md`.
pub fn render(report: &Report, source_label: &str) -> String {
    let task = report.scoring.task;
    let r = &report.results;
    let mut s = String::new();
    // The robot is Section VI's task: the analysis is Fig. 1's, the task not.
    let (figure, section) = match task {
        Task::Robot(_) => ("Fig. 1's analysis", "Sections V and VI"),
        _ => ("Fig. 1", "Section V"),
    };
    let _ = writeln!(
        s,
        "# {figure} on the {}: {} configurations × {} runs\n",
        task_title(task),
        r.configs.len(),
        r.spec.runs
    );
    let _ = writeln!(
        s,
        "Made by `acrl report` from the sweep `{source_label}` (spec fingerprint `{}`, {} instances, \
         {} diverged, {} instance-steps, bit-exact: {}). Degris, Pilarski & Sutton (2012), {section}.\n",
        r.summary.spec_fingerprint,
        r.summary.instances,
        r.summary.diverged,
        r.summary.instance_steps,
        r.summary.bit_exact
    );
    let _ = writeln!(s, "## Method\n\n{}", method(report));
    let _ = writeln!(s, "## Learning curves (Fig. 1, top)\n");
    let _ = writeln!(
        s,
        "![learning curves](learning-curves.png)\n\n([SVG](learning-curves.svg))\n"
    );
    let _ = writeln!(s, "## Best parameters (Fig. 1, bottom)\n");
    let _ = writeln!(
        s,
        "Step sizes are factors, divided by the {} active features; – marks an axis the algorithm does not use.\n",
        task.tile_coder::<f64>().n_active()
    );
    let _ = writeln!(s, "{}", best_table(report));
    let _ = writeln!(s, "## The paper's four findings\n");
    let verdicts: Vec<String> = report
        .findings
        .iter()
        .map(|f| format!("{}. {} — **{}**", f.number, f.claim, f.verdict.name()))
        .collect();
    let _ = writeln!(s, "{}\n", verdicts.join("\n"));
    for f in &report.findings {
        let _ = writeln!(s, "{}", finding_md(report, f));
    }
    if !report.sensitivity.is_empty() {
        let _ = writeln!(s, "## Sensitivity\n");
        let _ = writeln!(
            s,
            "Each point is the best configuration with that parameter value (over every other \
             parameter), mean ± SE over runs; in brackets its diverged runs of all runs. A narrow \
             peak is an algorithm that needs its step sizes tuned.\n"
        );
        let _ = writeln!(
            s,
            "![sensitivity](sensitivity.png)\n\n([SVG](sensitivity.svg))\n"
        );
        let _ = write!(s, "{}", sensitivity_tables(report));
    }
    let _ = writeln!(
        s,
        "## The sweep (`spec.toml`)\n\n```toml\n{}\n```\n",
        r.spec_text.trim_end()
    );
    s
}
