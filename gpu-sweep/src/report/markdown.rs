//! `report.md`, and the text `acrl report` prints: every number is read
//! from the analysed results ([`super::Report`]), none is typed in.

use std::fmt::Write as _;

use super::Report;
use super::bootstrap::{Interval, LEVEL, RESAMPLES};
use super::figures::{CurvesFigure, SensitivityFigure};
use super::findings::{ALPHA, Comparison, Finding};
use super::score::{MOUNTAIN_CAR_WORST, PENDULUM_WORST, robot_worst};
use super::select::ConfigStats;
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

/// `report`'s panel of the paper's Fig. 1 layout: its learning curves,
/// titled by the task.
pub fn figure1_panel(report: &Report) -> CurvesFigure<'_> {
    let mut fig = curves_figure(report);
    let runs = report.results.spec.runs;
    fig.title = format!("{}, {runs} runs", task_title(report.scoring.task));
    (fig.x_desc, fig.y_desc) = match report.scoring.task {
        Task::Pendulum => ("time step".into(), "reward per step".into()),
        Task::MountainCar | Task::Robot(_) => ("episode".into(), "return per episode".into()),
    };
    fig
}

/// `md` with a section showing `figure1.png` (this sweep beside `other`,
/// the sweep `label`) after the learning curves.
pub fn with_figure1(md: &str, other: &Report, label: &str) -> String {
    let section = format!(
        "### Both tasks, as the paper's Fig. 1 (top)\n\nBeside the {} sweep `{label}` (its best \
         configurations chosen on its own runs, as in its own report). Each point is the mean \
         of the previous 10 episodes (mountain car) or of 10,000 steps (pendulum), ± one \
         standard error over runs.\n\n\
         ![Fig. 1](figure1.png)\n\n([SVG](figure1.svg))\n\n",
        task_title(other.scoring.task)
    );
    md.replacen(
        "## Best parameters (Fig. 1, bottom)",
        &format!("{section}## Best parameters (Fig. 1, bottom)"),
        1,
    )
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

/// `IQM [lo, hi]`.
pub fn iqm_cell(task: Task, i: Option<&Interval>) -> String {
    i.map_or("–".into(), |i| {
        format!(
            "{} [{}, {}]",
            perf(task, i.point),
            perf(task, i.lo),
            perf(task, i.hi)
        )
    })
}

/// `¹` marks for the values of configuration `c` on a grid edge.
fn edge_mark(report: &Report, c: usize, axis: super::select::Axis) -> &'static str {
    if report.edges.iter().any(|e| e.config == c && e.axis == axis) {
        " ⚠"
    } else {
        ""
    }
}

/// The best-parameter table (Fig. 1 bottom), Markdown. A ⚠ marks a value
/// on the edge of its grid.
pub fn best_table(report: &Report) -> String {
    use super::select::Axis;
    let task = report.scoring.task;
    let mut s = String::new();
    let conf = report.confirmation.is_some();
    let _ = write!(
        s,
        "| algorithm | config | τ | α_v | α_u | α_r | α_w | {} ± SE (in-sample) | diverged runs, best config | diverged runs, all its configs | IQM [{:.0} % CI] (in-sample) |",
        report.scoring.score_name(),
        LEVEL * 100.0
    );
    if conf {
        let _ = write!(
            s,
            " mean ± SE (confirmation) | IQM [{:.0} % CI] (confirmation) | diverged runs (confirmation) |",
            LEVEL * 100.0
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|{}",
        if conf { "---:|---:|---:|" } else { "" }
    );
    for b in &report.best {
        match b.config {
            Some(c) => {
                let row = &report.results.configs[c];
                let st = &report.stats[c];
                let _ = write!(
                    s,
                    "| {} | {c} | {}{} | {}{} | {}{} | {}{} | {}{} | {} | {} / {} | {} / {} | {} |",
                    b.algorithm.name(),
                    row.tau,
                    edge_mark(report, c, Axis::Tau),
                    cell(row.alpha_v),
                    edge_mark(report, c, Axis::AlphaV),
                    row.alpha_u,
                    edge_mark(report, c, Axis::AlphaU),
                    cell(row.alpha_r),
                    edge_mark(report, c, Axis::AlphaR),
                    cell(row.alpha_w),
                    edge_mark(report, c, Axis::AlphaW),
                    mean_se(task, &st.perf),
                    st.diverged,
                    st.scores.len(),
                    b.diverged_runs,
                    b.runs,
                    iqm_cell(task, report.iqm.get(&c))
                );
                if let Some(k) = &report.confirmation {
                    match k.stats.get(&c) {
                        Some(cs) => {
                            let _ = write!(
                                s,
                                " {} | {} | {} / {} |",
                                mean_se(task, &cs.perf),
                                iqm_cell(task, report.iqm_confirm.get(&c)),
                                cs.diverged,
                                cs.scores.len()
                            );
                        }
                        None => {
                            let _ = write!(s, " – | – | – |");
                        }
                    }
                }
                let _ = writeln!(s);
            }
            None => {
                let _ = writeln!(
                    s,
                    "| {} | – | | | | | | no configuration | | | |{}",
                    b.algorithm.name(),
                    if conf { " | | |" } else { "" }
                );
            }
        }
    }
    s
}

/// The grid-edge check, Markdown: one line per best value on an edge.
pub fn edges_md(report: &Report) -> String {
    if report.edges.is_empty() {
        return "No best value sits on the edge of its grid.\n".into();
    }
    let mut s = String::from(
        "⚠ These best values sit on the edge of the grid tried: the grid may stop short of a \
         better value, so they are not known to be best values, and each algorithm's best \
         performance may be underestimated.\n\n",
    );
    for e in &report.edges {
        let _ = writeln!(s, "- {}", e.text());
    }
    s
}

fn comparison_row(
    report: &Report,
    c: &Comparison,
    stats: &dyn Fn(usize) -> Option<ConfigStats>,
) -> String {
    let task = report.scoring.task;
    let side = |config: Option<usize>| match config {
        Some(k) => match stats(k) {
            Some(st) => format!(
                "{} (config {k}: {})",
                mean_se(task, &st.perf),
                describe(&report.results.configs[k])
            ),
            None => format!("config {k}: no runs"),
        },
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
    let iqm = c.iqm_diff.as_ref().map_or("–".into(), |i| {
        format!(
            "{} [{}, {}]",
            perf(task, i.point),
            perf(task, i.lo),
            perf(task, i.hi)
        )
    });
    let decides = if c.decides { "" } else { " (context)" };
    let note = c.note.as_ref().map_or(String::new(), |n| format!(" — {n}"));
    format!(
        "| {} | {} | {} | {t} | {df} | {p} | {iqm} | **{}**: {}{decides}{note} |",
        c.claim_text(),
        side(c.x.config),
        side(c.y.config),
        c.result_text(),
        c.outcome.name()
    )
}

fn comparisons_table(
    report: &Report,
    f: &Finding,
    stats: &dyn Fn(usize) -> Option<ConfigStats>,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| claim | first side: mean ± SE | second side: mean ± SE | Welch t | df | one-sided p (first > second / first < second) | IQM difference [{:.0} % CI] | result |",
        LEVEL * 100.0
    );
    let _ = writeln!(s, "|---|---|---|---:|---:|---:|---:|---|");
    for c in &f.comparisons {
        let _ = writeln!(s, "{}", comparison_row(report, c, stats));
    }
    s
}

fn sensitivity_lines(report: &Report, f: &Finding) -> String {
    let task = report.scoring.task;
    let fmt = |x: f64| perf(task, x);
    let mut s = String::new();
    for c in f.comparisons.iter().filter(|c| c.decides) {
        if let Some(t) = c.sensitivity_text(&fmt) {
            let _ = writeln!(s, "  - {t}.");
        }
        if let (Some(w), Some(i)) = (c.welch, c.iqm_diff) {
            let mean_sig = w.p_greater < ALPHA || w.p_less() < ALPHA;
            let iqm_sig = i.lo > 0.0 || i.hi < 0.0;
            if mean_sig != iqm_sig {
                let _ = writeln!(
                    s,
                    "  - {} against {}: the IQM difference's interval {} zero while the test of \
                     means is {}significant: the result rests on a few runs (diverged runs pull \
                     the mean).",
                    c.x.label,
                    c.y.label,
                    if iqm_sig { "excludes" } else { "includes" },
                    if mean_sig { "" } else { "not " }
                );
            }
        }
    }
    s
}

/// One finding, Markdown: the verdict on the confirmation runs (when
/// there are any) and in-sample, each comparison's result in words, and
/// what would change the verdict.
pub fn finding_md(report: &Report, f: &Finding) -> String {
    let mut s = String::new();
    let confirmed = report.confirmation.as_ref().and_then(|k| {
        k.findings
            .iter()
            .find(|g| g.number == f.number)
            .map(|g| (k, g))
    });
    let heading = match confirmed {
        Some((k, g)) => format!(
            "confirmation ({} fresh runs): **{}**; in-sample: {}",
            k.n,
            g.verdict.name(),
            f.verdict.name()
        ),
        None => format!("in-sample: **{}**", f.verdict.name()),
    };
    let _ = writeln!(s, "### Finding {}: {} — {heading}\n", f.number, f.claim);
    let _ = writeln!(s, "Rule: {}.\n", f.rule);
    let in_sample = |c: usize| report.stats.get(c).cloned();
    if let Some((k, g)) = confirmed {
        let _ = writeln!(
            s,
            "**On the confirmation runs** (runs {}..{} of the configurations chosen on the sweep's \
             runs): {}.\n",
            k.first_run,
            k.first_run + k.n,
            g.summary()
        );
        let _ = writeln!(
            s,
            "{}",
            comparisons_table(report, g, &|c| k.stats.get(&c).cloned())
        );
        let _ = writeln!(
            s,
            "What would change the verdict: {}.\n\n{}",
            g.what_would_change(),
            sensitivity_lines(report, g)
        );
        let _ = writeln!(
            s,
            "**In-sample** (chosen and tested on the same runs: optimistic): {}.\n",
            f.summary()
        );
    } else {
        let _ = writeln!(
            s,
            "**In-sample** (chosen and tested on the same runs: optimistic; `--confirm N` tests \
             on fresh runs): {}.\n",
            f.summary()
        );
    }
    let _ = writeln!(s, "{}", comparisons_table(report, f, &in_sample));
    if confirmed.is_none() {
        let _ = writeln!(
            s,
            "What would change the verdict: {}.\n\n{}",
            f.what_would_change(),
            sensitivity_lines(report, f)
        );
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
        let _ = writeln!(s, "Best τ overall: {}.", taus.join(", "));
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
         the two configurations compared (Student t CDF through the regularized incomplete beta \
         function). A comparison's result is said in words: \"X is better than Y\" (p(X > Y) < α), \
         \"X is worse than Y\" (p(X < Y) < α), or \"no significant difference\"; a finding's \
         verdict is holds, contradicted or inconclusive. No correction for multiple comparisons.\n\
         - **Interquartile means** (rliable, Agarwal et al. 2021): the mean of the middle half of \
         the runs' scores (⌊n/4⌋ cut from each end), with a {:.0} % percentile interval from \
         {RESAMPLES} stratified bootstrap resamples (the runs of a configuration are one stratum; \
         seeded Threefry draws, so the intervals are reproducible). Less moved by a few diverged \
         runs than the mean.\n\
         - **Selection**: {}\n",
        sc.score_name(),
        LEVEL * 100.0,
        match &report.confirmation {
            Some(k) => format!(
                "the configurations compared are chosen on the sweep's {} runs, then rerun on {} \
                 fresh runs (run numbers {}..{}, same seed: `acrl report --confirm {}`); the \
                 verdicts come from the fresh runs only. The in-sample verdicts (chosen and tested \
                 on the same runs) are shown beside them: they are optimistic, since the winner of \
                 many configurations is partly the luckiest, and more so for an algorithm with \
                 more configurations to choose from.",
                report.results.spec.runs,
                k.n,
                k.first_run,
                k.first_run + k.n,
                k.n
            ),
            None => "the configurations compared are chosen on the same runs that are tested \
                     (in-sample), so p-values are optimistic (the winner's curse favours \
                     algorithms with more configurations). `acrl report --confirm N` tests \
                     the findings on N fresh runs instead."
                .into(),
        }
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
        report.runs.iter().map(Vec::len).sum::<usize>()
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
    for e in &report.edges {
        let _ = writeln!(s, "grid edge: {}", e.text());
    }
    let text_finding = |s: &mut String, f: &Finding, sample: &str| {
        let _ = writeln!(
            s,
            "finding {} ({sample}): {}: {}",
            f.number,
            f.claim,
            f.verdict.name().to_uppercase()
        );
        for c in &f.comparisons {
            let stats = match &c.welch {
                Some(w) => format!(
                    " ({} vs {}, Welch t = {:.2}, df = {:.1}, p(>) = {}, p(<) = {})",
                    mean_se(task, &w.x),
                    mean_se(task, &w.y),
                    w.t,
                    w.df,
                    p_value(w.p_greater),
                    p_value(w.p_less())
                ),
                None => " (a side is not in the sweep or has fewer than two runs)".into(),
            };
            let _ = writeln!(
                s,
                "  {}{stats}: {}{}",
                c.result_text(),
                c.outcome.name(),
                if c.decides { "" } else { " (context)" }
            );
        }
    };
    match &report.confirmation {
        Some(k) => {
            let sample = format!("confirmation, {} fresh runs", k.n);
            for (f, g) in report.findings.iter().zip(&k.findings) {
                text_finding(&mut s, g, &sample);
                let _ = writeln!(
                    s,
                    "  in-sample verdict: {} ({})",
                    f.verdict.name(),
                    f.summary()
                );
            }
        }
        None => {
            for f in &report.findings {
                text_finding(&mut s, f, "in-sample");
            }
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
    let _ = writeln!(s, "### Grid edges\n\n{}", edges_md(report));
    let _ = writeln!(s, "## The paper's four findings\n");
    let verdicts: Vec<String> = report
        .findings
        .iter()
        .map(|f| {
            let confirmed = report.confirmation.as_ref().and_then(|k| {
                k.findings
                    .iter()
                    .find(|g| g.number == f.number)
                    .map(|g| (k.n, g))
            });
            match confirmed {
                Some((n, g)) => format!(
                    "{}. {} — **{}** on {n} fresh runs ({}); in-sample: {}",
                    f.number,
                    f.claim,
                    g.verdict.name(),
                    g.summary(),
                    f.verdict.name()
                ),
                None => format!(
                    "{}. {} — in-sample: **{}** ({})",
                    f.number,
                    f.claim,
                    f.verdict.name(),
                    f.summary()
                ),
            }
        })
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
    if let Some(p) = &report.provenance {
        let _ = write!(s, "{}", p.markdown());
    }
    s
}
