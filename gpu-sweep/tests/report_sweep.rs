//! `acrl report` on real sweeps: tiny pendulum and mountain-car sweeps run
//! by `acrl sweep` (CPU backend), reported, and the report's per-run scores
//! recomputed independently from `instances.csv` alone (`curve_mean` ×
//! `curve_points`, padded by the divergence rule), not from `curves.csv`.

use std::fs;
use std::path::Path;
use std::process::Command;

use acrl_gpu_sweep::report;

fn acrl(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_acrl"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "acrl {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Sweeps `spec` into `dir/results` and reports into `dir/report`.
fn sweep_and_report(dir: &Path, spec: &str) -> report::Report {
    let spec_path = dir.join("tiny.toml");
    fs::write(&spec_path, spec).unwrap();
    let results = dir.join("results");
    let (s, r) = (spec_path.to_str().unwrap(), results.to_str().unwrap());
    acrl(&[
        "sweep",
        s,
        "--backend",
        "cpu",
        "--threads",
        "1",
        "--out",
        r,
        "--no-progress",
    ]);
    let out_dir = dir.join("report");
    let out = acrl(&["report", r, "--out", out_dir.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("finding 4"), "{stdout}");
    for f in ["report.md", "learning-curves.png", "learning-curves.svg"] {
        assert!(out_dir.join(f).is_file(), "{f} not written");
    }
    report::analyse(report::read::read(&results).unwrap()).unwrap()
}

/// Each instance's score from `instances.csv` alone: `(config, run, score, diverged)`.
fn scores_from_instances(dir: &Path, planned: f64, worst: f64) -> Vec<(usize, usize, f64, bool)> {
    let mut r = csv::Reader::from_path(dir.join("instances.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (c, run, pts, mean, div) = (
        col("config"),
        col("run"),
        col("curve_points"),
        col("curve_mean"),
        col("diverged"),
    );
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            let points: f64 = rec[pts].parse().unwrap();
            let m: f64 = if rec[mean].is_empty() {
                0.0
            } else {
                rec[mean].parse().unwrap()
            };
            let diverged = &rec[div] == "true";
            let score = (m * points + worst * (planned - points)) / planned;
            (
                rec[c].parse().unwrap(),
                rec[run].parse().unwrap(),
                score,
                diverged,
            )
        })
        .collect()
}

fn check_against_instances(rep: &report::Report, dir: &Path, mean_is_return: bool) {
    let planned = rep.scoring.planned as f64;
    // instances.csv's curve_mean is steps per episode on mountain car: the
    // return is its negative (reward −1 per step).
    let worst = if mean_is_return {
        rep.scoring.worst
    } else {
        -rep.scoring.worst
    };
    let sign = if mean_is_return { 1.0 } else { -1.0 };
    let mut diverged = 0;
    for (config, run, score, div) in scores_from_instances(&dir.join("results"), planned, worst) {
        let got = rep.runs[config][run].score;
        assert!(
            (got - sign * score).abs() <= 1e-9 * score.abs().max(1.0),
            "config {config} run {run}: report {got}, instances.csv {}",
            sign * score
        );
        assert_eq!(rep.runs[config][run].diverged, div);
        diverged += usize::from(div);
    }
    assert_eq!(diverged as u64, rep.results.summary.diverged);
    let counted: usize = rep.best.iter().map(|b| b.diverged_runs).sum();
    assert_eq!(counted, diverged, "every diverged run is counted");
    // The best configuration has the largest mean score of its algorithm.
    for b in &rep.best {
        let c = b.config.unwrap();
        for s in &rep.stats {
            if rep.results.configs[s.config].algorithm == b.algorithm {
                assert!(s.perf.mean <= rep.stats[c].perf.mean, "{:?}", b.algorithm);
            }
        }
    }
}

#[test]
fn a_tiny_pendulum_sweep_is_reported_with_scores_that_match_instances_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let rep = sweep_and_report(
        tmp.path(),
        r#"task = "pendulum"
algorithms = ["A", "AC", "AC-S", "INAC", "INAC-S"]
runs = 3
seed = 3
[length]
steps = 2000
[grid]
alpha_v = [0.5]
alpha_u = [0.005, 1.0]
alpha_r = [0.001]
tau = [1, 4]
[record]
bin_steps = 500
"#,
    );
    assert!(
        rep.results.summary.diverged > 0,
        "α_u = 1 should diverge somewhere"
    );
    check_against_instances(&rep, tmp.path(), true);
}

#[test]
fn a_tiny_mountain_car_sweep_is_reported_with_scores_that_match_instances_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let rep = sweep_and_report(
        tmp.path(),
        r#"task = "mountain-car"
algorithms = ["A", "AC"]
runs = 2
seed = 3
[length]
episodes = 2
[grid]
alpha_v = [0.5]
alpha_u = [0.001, 1.0]
tau = [1, 4]
"#,
    );
    check_against_instances(&rep, tmp.path(), false);
}
