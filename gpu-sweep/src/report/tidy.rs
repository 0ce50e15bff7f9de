//! The report's tidy outputs, for notebooks: the numbers the report uses,
//! with the divergence rule already applied, so that no reader can drop a
//! diverged run by accident.
//!
//! - `scores.csv`: one row per instance (every run of every
//!   configuration, diverged ones included), its configuration's parameters
//!   joined: `config,algorithm,tau,alpha_v_factor,alpha_u_factor,
//!   alpha_r_factor,alpha_w_factor,run,diverged,completed_points,
//!   planned_points,score`. `score` is the padded run's score, the number
//!   every mean, test and choice of the report starts from; step sizes are
//!   factors (an empty cell: an axis the algorithm does not use).
//! - `padded_curves.csv`: every planned curve point of every run:
//!   `config,run,point,x,value,padded` (`x`: the bin's last step, or the
//!   episode number; `padded`: the point is the task's worst value put in
//!   after the run diverged).
//! - `findings.json`: the best configurations (mean, SE, IQM with its
//!   interval), the grid-edge flags, and each finding's verdict and
//!   comparisons, in-sample and (with `--confirm`) on the confirmation runs.
//!
//! With `--confirm`, `confirm/scores.csv` and `confirm/padded_curves.csv`
//! hold the confirmation runs in the same columns; they are kept apart so
//! that a group-by over `scores.csv` never mixes the two samples.

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::Report;
use super::bootstrap::Interval;
use super::findings::{Claim, Comparison, Finding};
use super::read::ConfigRow;
use super::score::RunScore;
use crate::sweep::results::num;

/// `scores.csv`.
pub const SCORES_CSV: &str = "scores.csv";
/// `padded_curves.csv`.
pub const PADDED_CURVES_CSV: &str = "padded_curves.csv";
/// `findings.json`.
pub const FINDINGS_JSON: &str = "findings.json";

/// The header of `scores.csv`.
pub const SCORES_HEADER: &str = "config,algorithm,tau,alpha_v_factor,alpha_u_factor,\
     alpha_r_factor,alpha_w_factor,run,diverged,completed_points,planned_points,score";

fn tau_cell(tau: f64) -> String {
    if tau == f64::INFINITY {
        "inf".into()
    } else {
        num(tau)
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), num)
}

/// `scores.csv` for `runs` (configuration, its runs).
pub fn scores_csv<'a>(
    configs: &[ConfigRow],
    planned: usize,
    runs: impl Iterator<Item = (usize, &'a [RunScore])>,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{SCORES_HEADER}");
    for (c, rs) in runs {
        let row = &configs[c];
        let params = format!(
            "{c},{},{},{},{},{},{}",
            row.algorithm.name(),
            tau_cell(row.tau),
            opt(row.alpha_v),
            num(row.alpha_u),
            opt(row.alpha_r),
            opt(row.alpha_w)
        );
        for r in rs {
            let _ = writeln!(
                s,
                "{params},{},{},{},{planned},{}",
                r.run,
                r.diverged,
                r.completed,
                num(r.score)
            );
        }
    }
    s
}

/// `padded_curves.csv` for `runs`; `bin_steps` gives x (the bin's last
/// step), else x is the episode number.
pub fn padded_curves_csv<'a>(
    bin_steps: Option<u64>,
    runs: impl Iterator<Item = (usize, &'a [RunScore])>,
) -> String {
    let mut s = String::from("config,run,point,x,value,padded\n");
    for (c, rs) in runs {
        for r in rs {
            for (i, v) in r.curve.iter().enumerate() {
                let point = i as u64 + 1;
                let x = bin_steps.map_or(point, |b| point * b);
                let _ = writeln!(
                    s,
                    "{c},{},{point},{x},{},{}",
                    r.run,
                    num(*v),
                    i >= r.completed
                );
            }
        }
    }
    s
}

fn interval(i: Option<Interval>) -> Value {
    i.map_or(
        Value::Null,
        |i| json!({"point": i.point, "lo": i.lo, "hi": i.hi}),
    )
}

fn comparison(c: &Comparison) -> Value {
    let welch = c.welch.map_or(Value::Null, |w| {
        json!({
            "x_mean": w.x.mean, "x_se": w.x.se, "x_runs": w.x.n,
            "y_mean": w.y.mean, "y_se": w.y.se, "y_runs": w.y.n,
            // ±∞ (no spread on either side) is written as null.
            "t": w.t, "df": w.df, "p_greater": w.p_greater, "p_less": w.p_less(),
        })
    });
    let (claim, margin) = match c.claim {
        Claim::Greater => ("greater", None),
        Claim::NotGreater { margin } => ("not_greater_by_margin", Some(margin)),
    };
    let diverged = c.diverged.map_or(Value::Null, |[x, y]| {
        json!({
            "x": x.diverged, "x_runs": x.runs, "y": y.diverged, "y_runs": y.runs,
            "x_wilson": wilson_json(x.diverged, x.runs),
            "y_wilson": wilson_json(y.diverged, y.runs),
        })
    });
    json!({
        "claim": c.claim_text(),
        "claim_kind": claim,
        "margin": margin,
        "x": c.x.label, "x_config": c.x.config,
        "y": c.y.label, "y_config": c.y.config,
        "result": c.result_text(),
        "outcome": c.outcome.name(),
        "decides": c.decides,
        "family": c.family,
        "level": c.level,
        "note": c.note,
        "iqm_difference": interval(c.delta),
        "probability_of_improvement": interval(c.poi),
        "diverged": diverged,
        "welch_means": welch,
        "means_disagree": c.disagreement(),
    })
}

/// A Wilson 95 % interval as JSON, `{point, lo, hi}`.
fn wilson_json(k: usize, n: usize) -> Value {
    super::stats::wilson(k, n).map_or(
        Value::Null,
        |(p, lo, hi)| json!({"point": p, "lo": lo, "hi": hi}),
    )
}

/// The decision rule of a finding, as `findings.json` records it.
fn decision(f: &Finding, seed: u32, runs: u32) -> Value {
    let m = f.family();
    json!({
        "rule": f.rule.name(),
        "statistic": "IQM(first) - IQM(second) of the runs' scores (scipy.stats.trim_mean(x, 0.25))",
        "interval": format!(
            "two-sided percentile interval of a paired bootstrap ({} resamples of run numbers)",
            super::bootstrap::RESAMPLES
        ),
        "level": super::findings::level(m),
        "family": m,
        "alpha": super::findings::ALPHA,
        "multiple_comparisons": "Bonferroni within the finding",
        "seed": seed,
        "runs": runs,
    })
}

fn finding(f: &Finding, seed: u32, runs: u32) -> Value {
    json!({
        "number": f.number,
        "claim": f.claim,
        "rule": f.rule_text,
        "decision": decision(f, seed, runs),
        "verdict": f.verdict.name(),
        "summary": f.summary(),
        "what_would_change": f.what_would_change(),
        "paper_criterion": f.paper_criterion.as_ref().map(|p| json!({
            "verdict": p.verdict.name(), "text": p.text,
        })),
        "comparisons": f.comparisons.iter().map(comparison).collect::<Vec<_>>(),
    })
}

/// `findings.json`.
pub fn findings_json(report: &Report) -> String {
    let configs = &report.results.configs;
    let best: Vec<Value> = report
        .best
        .iter()
        .filter_map(|b| {
            let c = b.config?;
            let st = &report.stats[c];
            let conf = report.confirmation.as_ref().and_then(|k| {
                let s = k.stats.get(&c)?;
                Some(json!({
                    "mean": s.perf.mean, "se": s.perf.se, "runs": s.perf.n,
                    "diverged_runs": s.diverged,
                    "iqm": interval(report.iqm_confirm.get(&c).copied()),
                }))
            });
            Some(json!({
                "algorithm": b.algorithm.name(),
                "config": c,
                "tau": configs[c].tau,
                "alpha_v_factor": configs[c].alpha_v,
                "alpha_u_factor": configs[c].alpha_u,
                "alpha_r_factor": configs[c].alpha_r,
                "alpha_w_factor": configs[c].alpha_w,
                "in_sample": {
                    "mean": st.perf.mean, "se": st.perf.se, "runs": st.perf.n,
                    "diverged_runs": st.diverged,
                    "iqm": interval(report.iqm.get(&c).copied()),
                },
                "confirmation": conf,
            }))
        })
        .collect();
    let edges: Vec<Value> = report
        .edges
        .iter()
        .map(|e| {
            json!({
                "algorithm": e.algorithm.name(), "config": e.config, "axis": e.axis.name(),
                "value": e.value, "edge": e.edge.name(), "tried": e.tried, "text": e.text(),
            })
        })
        .collect();
    // Per axis and algorithm: the best configuration at each value
    // (in-sample), as report.md's sensitivity tables.
    let sensitivity: Vec<Value> = report
        .sensitivity
        .iter()
        .flat_map(|(axis, per)| {
            per.iter().map(move |(alg, points)| {
                json!({
                    "axis": axis.name(),
                    "algorithm": alg.name(),
                    "points": points.iter().map(|p| json!({
                        "value": p.value, "config": p.config, "mean": p.perf.mean,
                        "se": p.perf.se, "runs": p.perf.n, "diverged_runs": p.diverged,
                    })).collect::<Vec<_>>(),
                })
            })
        })
        .collect();
    let confirmation = report.confirmation.as_ref().map(|k| {
        json!({
            "runs_per_config": k.n,
            "seed": k.seed,
            "runs": format!("0..{}", k.n),
            "configs": k.configs,
            "length": k.length.map(super::pool::length_text),
            "findings": k.findings.iter().map(|f| finding(f, k.seed, k.n)).collect::<Vec<_>>(),
        })
    });
    let doc = json!({
        "task": report.scoring.task.name(),
        "score": report.scoring.score_name(),
        "alpha": super::findings::ALPHA,
        "protocol": "docs/reproduction/protocol.md",
        "margin_finding_4": super::findings::margin(report.scoring.task, report.scoring.worst),
        "selection_seed": report.results.spec.seed,
        "bootstrap": {
            "statistic": "interquartile mean (scipy.stats.trim_mean(x, 0.25))",
            "resamples": super::bootstrap::RESAMPLES,
            "level": super::bootstrap::LEVEL,
            "seed": super::bootstrap::BOOTSTRAP_SEED,
        },
        "spec_fingerprint": report.results.summary.spec_fingerprint,
        "runs_per_config": report.results.spec.runs,
        "best": best,
        "grid_edges": edges,
        "sensitivity": sensitivity,
        "in_sample": {
            "note": "configurations chosen and tested on the same runs: optimistic",
            "seed": report.results.spec.seed,
            "findings": report
                .findings
                .iter()
                .map(|f| finding(f, report.results.spec.seed, report.results.spec.runs))
                .collect::<Vec<_>>(),
        },
        "confirmation": confirmation,
        "sources": super::pool::sources_json(report),
        "provenance": report.provenance.as_ref().map(super::provenance::Provenance::json),
    });
    format!("{doc:#}\n")
}
