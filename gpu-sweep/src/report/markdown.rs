//! `report.md`, and the text `acrl report` prints: every number is read
//! from the analysed results ([`super::Report`]), none is typed in.

use std::fmt::Write as _;

use super::Report;
use super::bootstrap::{Interval, LEVEL, RESAMPLES};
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

/// A side's cell: its IQM with its 95 % interval, mean ± SE, diverged
/// runs, and the configuration.
fn side_cell(report: &Report, config: Option<usize>, samples: &Samples<'_>) -> String {
    let task = report.scoring.task;
    match config {
        Some(k) => match samples.stats(k) {
            Some(st) => format!(
                "IQM {}; mean {}; {} of {} diverged (config {k}: {})",
                iqm_cell(task, samples.iqm(k)),
                mean_se(task, &st.perf),
                st.diverged,
                st.scores.len(),
                describe(&report.results.configs[k])
            ),
            None => format!("config {k}: no runs"),
        },
        None => "not in the sweep".into(),
    }
}

/// The runs a finding is tested on: each configuration's summary and IQM.
struct Samples<'a> {
    stats: &'a dyn Fn(usize) -> Option<&'a ConfigStats>,
    iqm: &'a dyn Fn(usize) -> Option<&'a Interval>,
}

impl<'a> Samples<'a> {
    fn stats(&self, c: usize) -> Option<&'a ConfigStats> {
        (self.stats)(c)
    }
    fn iqm(&self, c: usize) -> Option<&'a Interval> {
        (self.iqm)(c)
    }
}

/// `Δ [lo, hi]` at the comparison's level.
fn delta_cell(task: Task, c: &Comparison) -> String {
    c.delta.as_ref().map_or("–".into(), |d| {
        format!(
            "{} [{}, {}] ({})",
            perf(task, d.point),
            perf(task, d.lo),
            perf(task, d.hi),
            level_name(c.level)
        )
    })
}

/// A confidence level as a percentage: `95 %`, `98.75 %`.
pub fn level_name(level: f64) -> String {
    let p = format!("{:.2}", level * 100.0);
    format!("{} %", p.trim_end_matches('0').trim_end_matches('.'))
}

fn comparison_row(report: &Report, c: &Comparison, samples: &Samples<'_>) -> String {
    let task = report.scoring.task;
    let poi = c.poi.as_ref().map_or("–".into(), |i| {
        format!("{:.2} [{:.2}, {:.2}]", i.point, i.lo, i.hi)
    });
    let means = match &c.welch {
        Some(w) => format!("{} / {}", p_value(w.p_greater), p_value(w.p_less())),
        None => "–".into(),
    };
    let decides = if c.decides { "" } else { " (context)" };
    let note = c.note.as_ref().map_or(String::new(), |n| format!(" — {n}"));
    format!(
        "| {} | {} | {} | {} | {poi} | {means} | **{}**: {}{decides}{note} |",
        c.claim_text(),
        side_cell(report, c.x.config, samples),
        side_cell(report, c.y.config, samples),
        delta_cell(task, c),
        c.result_text(),
        c.outcome.name()
    )
}

fn comparisons_table(report: &Report, f: &Finding, samples: &Samples<'_>) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| claim | first side | second side | Δ = IQM difference [interval] (deciding) | P(first > second) [95 %] | Welch p, means (first > / first <) | result |"
    );
    let _ = writeln!(s, "|---|---|---|---:|---:|---:|---|");
    for c in &f.comparisons {
        let _ = writeln!(s, "{}", comparison_row(report, c, samples));
    }
    s
}

/// The finding's caveats: where the test of means disagrees with the IQM.
fn disagreement_lines(f: &Finding) -> String {
    let mut s = String::new();
    for c in f.comparisons.iter().filter(|c| c.decides) {
        if let Some(t) = c.disagreement() {
            let _ = writeln!(s, "- {t}.");
        }
    }
    s
}

/// How a finding is decided, in one sentence: rule, statistic, interval,
/// family and, on confirmation runs, the seed.
pub fn decision_line(f: &Finding, seed: Option<(u32, u32)>) -> String {
    let m = f.family();
    let on = match seed {
        Some((seed, n)) => format!("runs 0..{n} of confirmation seed {seed}"),
        None => "the sweep's own runs (in-sample)".into(),
    };
    format!(
        "Decided by rule *{}* over {m} deciding comparison(s): Δ = IQM(first) − IQM(second), \
         two-sided {} paired-bootstrap interval ({} resamples; α = {ALPHA} over the finding, \
         Bonferroni over {m}), on {on}",
        f.rule.name(),
        level_name(super::findings::level(m)),
        RESAMPLES
    )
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
    let _ = writeln!(s, "Rule: {}.\n", f.rule_text);
    let in_sample = Samples {
        stats: &|c| report.stats.get(c),
        iqm: &|c| report.iqm.get(&c),
    };
    if let Some((k, g)) = confirmed {
        let _ = writeln!(
            s,
            "**On the confirmation runs** (the configurations chosen on the sweep's runs): {}.\n",
            g.summary()
        );
        let _ = writeln!(s, "{}.\n", decision_line(g, Some((k.seed, k.n))));
        let fresh = Samples {
            stats: &|c| k.stats.get(&c),
            iqm: &|c| report.iqm_confirm.get(&c),
        };
        let _ = writeln!(s, "{}", comparisons_table(report, g, &fresh));
        let _ = writeln!(
            s,
            "What would change the verdict: {}.\n\n{}",
            g.what_would_change(),
            disagreement_lines(g)
        );
        let _ = writeln!(
            s,
            "**In-sample** (chosen and tested on the same runs: optimistic, not deciding): {}.\n",
            f.summary()
        );
    } else {
        let _ = writeln!(
            s,
            "**In-sample** (chosen and tested on the same runs: optimistic; `--confirm N` tests \
             on fresh runs): {}.\n",
            f.summary()
        );
        let _ = writeln!(s, "{}.\n", decision_line(f, None));
    }
    let _ = writeln!(s, "{}", comparisons_table(report, f, &in_sample));
    if confirmed.is_none() {
        let _ = writeln!(
            s,
            "What would change the verdict: {}.\n\n{}",
            f.what_would_change(),
            disagreement_lines(f)
        );
    }
    if let Some(p) = &f.paper_criterion {
        let _ = writeln!(
            s,
            "**By the paper's criterion** (the best τ of each algorithm; a point estimate, no \
             test): **{}** — {}.\n",
            p.verdict.name(),
            p.text
        );
    }
    s
}

/// Each compared configuration's diverged runs with their 95 % Wilson
/// intervals, in-sample and on the confirmation runs: divergence analysed
/// on its own, beside performance.
pub fn divergence_table(report: &Report) -> String {
    use super::stats::wilson;
    let configs = super::findings::compared_configs(&report.results.configs, &report.stats);
    let rate = |st: Option<&ConfigStats>| match st.and_then(|st| {
        wilson(st.diverged, st.scores.len()).map(|w| (st.diverged, st.scores.len(), w))
    }) {
        Some((k, n, (_, lo, hi))) => {
            format!("{k} / {n} [{:.0} %, {:.0} %]", lo * 100.0, hi * 100.0)
        }
        None => "–".into(),
    };
    let mut s = String::new();
    let conf = report.confirmation.as_ref();
    let _ = writeln!(
        s,
        "| config | algorithm | parameters | diverged, in-sample [95 % Wilson] |{}",
        if conf.is_some() {
            " diverged, confirmation [95 % Wilson] |"
        } else {
            ""
        }
    );
    let _ = writeln!(
        s,
        "|---:|---|---|---:|{}",
        if conf.is_some() { "---:|" } else { "" }
    );
    for c in configs {
        let row = &report.results.configs[c];
        let _ = write!(
            s,
            "| {c} | {} | {} | {} |",
            row.algorithm.name(),
            describe(row),
            rate(report.stats.get(c))
        );
        if let Some(k) = conf {
            let _ = write!(s, " {} |", rate(k.stats.get(&c)));
        }
        let _ = writeln!(s);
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
         car: mean of the previous 10 episodes; pendulum: 10,000-step bins), then the mean over \
         runs with its 95 % confidence band, mean ± t₀.₉₇₅·SE (s/√n, n − 1 variance; Student's \
         t with n − 1 degrees of freedom), drawn from the fresh runs when there are any. The \
         figures show mountain car in steps per episode (= −return), on a log axis.\n\
         - **Decisions** (the protocol: `docs/reproduction/protocol.md` in acrl's repository): each comparison's statistic is Δ = IQM(first) − \
         IQM(second) of the runs' scores, its interval a two-sided paired percentile bootstrap \
         ({RESAMPLES} resamples of run numbers, both sides at the same runs: common random \
         numbers) at level 1 − α/m, with α = {ALPHA} and m the finding's deciding comparisons \
         (Bonferroni). \"X is better than Y\": the interval lies above 0; \"worse\": below 0; \
         else \"no clear difference\". Finding 4 has a margin δ = {} ({} % of the score range): \
         it holds where the natural gradient's interval lies wholly below δ. Beside each \
         comparison, not deciding: the probability of improvement P(X > Y) (rliable) with its \
         95 % interval, each side's diverged runs, and Welch's one-sided test of means (flagged \
         where it disagrees with the IQM).\n\
         - **Interquartile means** (rliable, Agarwal et al. 2021): the mean of the middle half of \
         the runs' scores (⌊n/4⌋ cut from each end), each configuration's with a {:.0} % \
         percentile interval from {RESAMPLES} bootstrap resamples (seeded Threefry draws, so \
         the intervals are reproducible). Less moved by a few diverged runs than the mean.\n\
         - **Selection**: {}\n{}",
        sc.score_name(),
        perf(sc.task, super::findings::margin(sc.task, sc.worst)),
        super::findings::MARGIN_FRACTION * 100.0,
        LEVEL * 100.0,
        match &report.confirmation {
            Some(k) => format!(
                "the configurations compared are chosen on the sweep's {} runs (seed {}), then \
                 rerun on {} fresh runs (runs 0..{} of confirmation seed {}: `acrl report \
                 --confirm {} --confirm-seed {}`); the verdicts come from the fresh runs only. The in-sample verdicts (chosen and tested \
                 on the same runs) are shown beside them: they are optimistic, since the winner of \
                 many configurations is partly the luckiest, and more so for an algorithm with \
                 more configurations to choose from.",
                report.results.spec.runs, report.results.spec.seed, k.n, k.n, k.seed, k.n, k.seed
            ),
            None => "the configurations compared are chosen on the same runs that are tested \
                     (in-sample), so p-values are optimistic (the winner's curse favours \
                     algorithms with more configurations). `acrl report --confirm N` tests \
                     the findings on N fresh runs instead."
                .into(),
        },
        match report.confirmation.as_ref().and_then(|k| k.length) {
            Some(l) => format!(
                "- **Confirmation length**: the confirmation runs last {} each, the sweep's {} \
                 (`--confirm-length`); their scores are over the whole of that length.\n",
                super::pool::length_text(l),
                super::pool::length_text(report.results.spec.length)
            ),
            None => String::new(),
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
            let stats = match &c.delta {
                Some(_) => format!(
                    " (IQM difference {}; P(>) {})",
                    delta_cell(task, c),
                    c.poi.map_or("–".into(), |p| format!(
                        "{:.2} [{:.2}, {:.2}]",
                        p.point, p.lo, p.hi
                    ))
                ),
                None => " (a side is not in the sweep or the runs cannot be paired)".into(),
            };
            let _ = writeln!(
                s,
                "  {}{stats}: {}{}",
                c.result_text(),
                c.outcome.name(),
                if c.decides { "" } else { " (context)" }
            );
        }
        if let Some(p) = &f.paper_criterion {
            let _ = writeln!(
                s,
                "  by the paper's criterion: {} ({})",
                p.verdict.name(),
                p.text
            );
        }
    };
    match &report.confirmation {
        Some(k) => {
            let sample = format!("confirmation, {} fresh runs of seed {}", k.n, k.seed);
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
    if let Some(sources) = super::pool::sources_md(report) {
        s.push_str(&sources);
    }
    let _ = writeln!(s, "## Method\n\n{}", method(report));
    let _ = writeln!(s, "## Learning curves (Fig. 1, top)\n");
    let _ = writeln!(
        s,
        "{}\n\n![learning curves](learning-curves.png)\n\n([SVG](learning-curves.svg))\n",
        match &report.confirmation {
            Some(k) => format!(
                "Each algorithm's best configuration on the {} fresh runs (not the runs it was \
                 chosen on): the mean over runs, with its 95 % confidence band (mean ± t·SE).",
                k.n
            ),
            None => format!(
                "Each algorithm's best configuration on the sweep's {} runs, the runs it was \
                 chosen on (in-sample: `--confirm N` draws them from fresh runs): the mean over \
                 runs, with its 95 % confidence band (mean ± t·SE).",
                r.spec.runs
            ),
        }
    );
    if let Some(k) = &report.confirmation {
        let _ = writeln!(
            s,
            "### Performance profiles\n\nFor each algorithm's best configuration, the fraction \
             of its {} fresh runs whose score is better than x, for every x, with a 95 % \
             stratified-bootstrap band (rliable, Agarwal et al. 2021). Read it as: the higher \
             the curve, the better; a curve above another at every x is better whatever \
             threshold one picks, and a curve that drops early has runs that did badly \
             (diverged runs sit at the task's worst end).\n\n\
             ![performance profiles](performance-profiles.png)\n\n([SVG](performance-profiles.svg))\n",
            k.n
        );
    }
    let _ = writeln!(s, "## Best parameters (Fig. 1, bottom)\n");
    let _ = writeln!(
        s,
        "Step sizes are factors, divided by the {} active features; – marks an axis the algorithm does not use.\n",
        task.tile_coder::<f64>().n_active()
    );
    let _ = writeln!(s, "{}", best_table(report));
    let _ = writeln!(s, "### Grid edges\n\n{}", edges_md(report));
    let _ = writeln!(
        s,
        "### Divergence\n\nDivergence analysed on its own, beside performance: each compared \
         configuration's diverged runs with a 95 % Wilson interval for the rate. A diverged run \
         counts in the scores by the divergence rule; the IQM that decides is moved by at most \
         a quarter of the runs diverging, a mean by one.\n\n{}",
        divergence_table(report)
    );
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
             peak is an algorithm that needs its step sizes tuned. The figure's step sizes are \
             factors (÷ {} active features), every panel on one y range.\n",
            task.tile_coder::<f64>().n_active()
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
