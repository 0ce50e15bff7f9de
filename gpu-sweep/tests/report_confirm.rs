//! `acrl report --confirm N` on a tiny real sweep: the confirmation runs
//! are fresh (runs 0..N of a confirmation seed that is not the sweep's, never
//! one of its runs, each equal to an independent run of its configuration
//! on that seed), the findings are
//! tested on them only (a verdict can come out contradicted there while it
//! holds in-sample), an interrupted confirmation resumes to the same bytes,
//! and bad input is refused with a message naming it.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;

use acrl_gpu_sweep::experiment;
use acrl_gpu_sweep::report::confirm::{self, CONFIRM_DIR, CONFIRM_SUMMARY};
use acrl_gpu_sweep::report::findings::{Verdict, compared_configs};
use acrl_gpu_sweep::report::score::{RunScore, pad_and_score};
use acrl_gpu_sweep::report::{self, Report};
use acrl_gpu_sweep::sweep::configs;

mod sweep_support;

use sweep_support::{FIVE_ALGORITHMS, acrl, acrl_ok, journal_line};

/// All five algorithms; α_u = 5 diverges.
const SPEC: &str = FIVE_ALGORITHMS;

/// A finished tiny sweep in `tmp/results`.
fn swept(tmp: &Path) -> PathBuf {
    let spec = tmp.join("tiny.toml");
    fs::write(&spec, SPEC).unwrap();
    let results = tmp.join("results");
    acrl_ok(&[
        "sweep",
        spec.to_str().unwrap(),
        "--backend",
        "cpu",
        "--threads",
        "1",
        "--out",
        results.to_str().unwrap(),
        "--no-progress",
    ]);
    results
}

fn report_confirm(results: &Path, out: &Path, n: &str) -> Output {
    report_confirm_with(results, out, n, &[])
}

fn report_confirm_with(results: &Path, out: &Path, n: &str, more: &[&str]) -> Output {
    let mut args = vec![
        "report",
        results.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--confirm",
        n,
        "--threads",
        "1",
        "--no-progress",
    ];
    args.extend_from_slice(more);
    acrl(&args)
}

/// `(config, run, score)` of each row of a `scores.csv`.
fn rows(path: &Path) -> Vec<(usize, u32, f64)> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (c, run, score) = (col("config"), col("run"), col("score"));
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            (
                rec[c].parse().unwrap(),
                rec[run].parse().unwrap(),
                rec[score].parse().unwrap(),
            )
        })
        .collect()
}

/// Every `(config, fingerprint)` of the sweep's `instances.csv`.
fn sweep_fingerprints(results: &Path) -> BTreeSet<(usize, String)> {
    let mut r = csv::Reader::from_path(results.join("instances.csv")).unwrap();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            (rec[1].parse().unwrap(), rec[11].to_string())
        })
        .collect()
}

fn analysed(results: &Path) -> Report {
    report::analyse(report::read::read(results).unwrap()).unwrap()
}

#[test]
fn confirmation_runs_are_fresh_runs_after_the_sweeps_and_equal_independent_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let results = swept(tmp.path());
    let out = tmp.path().join("report");
    let o = report_confirm(&results, &out, "3");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = analysed(&results);
    let spec = &r.results.spec;
    let wanted = compared_configs(&r.results.configs, &r.stats);
    assert!(wanted.len() >= 5, "{wanted:?}");

    // The sweep's scores.csv: runs 0..4 of every configuration only.
    let in_sample = rows(&out.join("scores.csv"));
    assert_eq!(in_sample.len(), r.results.configs.len() * 4);
    assert!(in_sample.iter().all(|&(_, run, _)| run < spec.runs));

    // The confirmation seed: recorded, derived from the spec, not the sweep's.
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("findings.json")).unwrap()).unwrap();
    let seed = json["confirmation"]["seed"].as_u64().unwrap() as u32;
    assert_eq!(seed, confirm::default_seed(&r));
    assert_ne!(seed, spec.seed);
    for f in json["confirmation"]["findings"].as_array().unwrap() {
        assert_eq!(f["decision"]["seed"], u64::from(seed), "{f}");
    }
    assert_eq!(json["in_sample"]["seed"], u64::from(spec.seed));

    // The confirmation: exactly runs 0, 1, 2 of each compared configuration.
    let conf = rows(&out.join(CONFIRM_DIR).join("scores.csv"));
    let got: BTreeSet<(usize, u32)> = conf.iter().map(|&(c, run, _)| (c, run)).collect();
    let want: BTreeSet<(usize, u32)> = wanted
        .iter()
        .flat_map(|&c| (0..3).map(move |run| (c, run)))
        .collect();
    assert_eq!(got, want);
    assert_eq!(conf.len(), want.len(), "no run twice");

    // Each equals an independent run of its configuration with that run
    // number on the confirmation seed, scored by the divergence rule.
    let all = configs::enumerate(spec).unwrap();
    let mut on_seed = spec.clone();
    on_seed.seed = seed;
    for &(c, run, score) in &conf {
        let result = experiment::run(&all[c].run_spec::<f32>(&on_seed, run)).unwrap();
        let (_, want) = pad_and_score(&result.reward_bins, r.scoring.planned, r.scoring.worst);
        assert_eq!(score, want, "config {c} run {run}");
    }

    // The journal's runs are none of the sweep's: their final weights'
    // fingerprints differ from every sweep run of the same configuration
    // (a diverged run aside, which may stop with the same weights).
    let text = fs::read_to_string(out.join(CONFIRM_DIR).join("journal.jsonl")).unwrap();
    let sweep = sweep_fingerprints(&results);
    let mut compared = 0;
    for line in text.lines() {
        let json: serde_json::Value =
            serde_json::from_str(line.split_once(' ').unwrap().1).unwrap();
        let (c, run) = confirm::config_and_run(json["index"].as_u64().unwrap());
        assert!(
            json["sweep"]
                .as_str()
                .unwrap()
                .ends_with(&format!("-confirm-seed-{seed}")),
            "{json}"
        );
        if json["diverged"].is_null() {
            let fp = format!("{:016x}", json["fingerprint"].as_u64().unwrap());
            assert!(
                !sweep.contains(&(c, fp)),
                "config {c} run {run} repeats a sweep run"
            );
            compared += 1;
        }
    }
    assert!(compared > 0);

    // report.md and findings.json carry both samples, labelled.
    let md = fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("confirmation (3 fresh runs)"), "{md}");
    assert!(md.contains("**In-sample**"), "{md}");
    assert_eq!(json["confirmation"]["runs_per_config"], 3);
    assert_eq!(
        json["confirmation"]["findings"].as_array().unwrap().len(),
        4
    );
}

/// Runs of `config` scoring `score` each (with a little spread).
fn fake_runs(report: &Report, n: u32, score: f64) -> Vec<RunScore> {
    (0..n)
        .map(|run| {
            let s = score + 0.001 * f64::from(run % 3);
            RunScore {
                run,
                diverged: false,
                completed: report.scoring.planned,
                curve: vec![s; report.scoring.planned],
                score: s,
            }
        })
        .collect()
}

#[test]
fn a_verdict_is_decided_by_the_confirmation_runs_alone_and_can_come_out_contradicted() {
    let tmp = tempfile::tempdir().unwrap();
    let results = swept(tmp.path());
    let r = analysed(&results);
    let best = |name: &str| {
        r.best
            .iter()
            .find(|b| b.algorithm.name() == name)
            .unwrap()
            .config
            .unwrap()
    };
    let (a, ac) = (best("A"), best("AC"));
    let in_sample = r.findings[0].verdict;
    let with = |ac_score: f64, a_score: f64| {
        let mut runs: BTreeMap<usize, Vec<RunScore>> = BTreeMap::new();
        for c in compared_configs(&r.results.configs, &r.stats) {
            runs.insert(c, fake_runs(&r, 5, 0.0));
        }
        runs.insert(ac, fake_runs(&r, 5, ac_score));
        runs.insert(a, fake_runs(&r, 5, a_score));
        confirm::apply(&r, 5, 99, runs).unwrap()
    };
    // AC far below A on the fresh runs: finding 1 is contradicted there,
    // whatever the sweep's runs said.
    let c = with(-0.9, 0.5);
    let f1 = &c.findings[0];
    assert_eq!(f1.verdict, Verdict::Contradicted, "{f1:#?}");
    assert_eq!(f1.comparisons[0].result_text(), "AC is worse than A");
    assert_eq!(
        r.findings[0].verdict, in_sample,
        "the in-sample verdict is kept"
    );
    // AC far above A: it holds; equal: inconclusive.
    assert_eq!(with(0.5, -0.9).findings[0].verdict, Verdict::Holds);
    assert_eq!(with(0.0, 0.0).findings[0].verdict, Verdict::Inconclusive);
    // Finding 4: INAC far above AC on the fresh runs contradicts it.
    let mut runs: BTreeMap<usize, Vec<RunScore>> = BTreeMap::new();
    for c in compared_configs(&r.results.configs, &r.stats) {
        runs.insert(c, fake_runs(&r, 5, 0.0));
    }
    runs.insert(best("INAC"), fake_runs(&r, 5, 0.8));
    let f4 = &confirm::apply(&r, 5, 99, runs).unwrap().findings[3];
    assert_eq!(f4.verdict, Verdict::Contradicted, "{f4:#?}");
    assert_eq!(f4.comparisons[0].result_text(), "INAC is better than AC");
}

#[test]
fn confirmation_runs_must_be_the_fresh_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let results = swept(tmp.path());
    let r = analysed(&results);
    let wanted = compared_configs(&r.results.configs, &r.stats);
    let mut runs: BTreeMap<usize, Vec<RunScore>> = BTreeMap::new();
    for &c in &wanted {
        runs.insert(c, fake_runs(&r, 3, 0.0));
    }
    // The sweep's own seed is refused, whatever the runs.
    let e = confirm::apply(&r, 3, r.results.spec.seed, runs.clone())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("--confirm-seed") && e.contains("sweep's own seed"),
        "{e}"
    );
    // One configuration's runs renumbered 1..4.
    for s in runs.get_mut(&wanted[0]).unwrap().iter_mut() {
        s.run += 1;
    }
    let e = confirm::apply(&r, 3, 99, runs).unwrap_err().to_string();
    assert!(e.contains("expected 0..3 of seed 99"), "{e}");
}

#[test]
fn the_sweeps_own_seed_is_refused_and_another_seed_gives_other_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let results = swept(tmp.path());
    let out = tmp.path().join("report");
    // Seed 7 is the sweep's: refused before anything is written.
    let o = report_confirm_with(&results, &out, "2", &["--confirm-seed", "7"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("--confirm-seed") && e.contains("sweep's own seed"),
        "{e}"
    );
    assert!(!out.exists(), "a refused report wrote {}", out.display());
    // --confirm-seed without --confirm is refused too.
    let o = acrl(&[
        "report",
        results.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--confirm-seed",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(2));
    // Two seeds: two sets of runs, each recorded.
    let scores = |seed: &str| {
        let dir = tmp.path().join(format!("report-{seed}"));
        let o = report_confirm_with(&results, &dir, "2", &["--confirm-seed", seed]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let json: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(dir.join("findings.json")).unwrap()).unwrap();
        assert_eq!(json["confirmation"]["seed"], seed.parse::<u64>().unwrap());
        rows(&dir.join(CONFIRM_DIR).join("scores.csv"))
    };
    let (a, b) = (scores("3"), scores("4"));
    assert_eq!(a.len(), b.len());
    assert_ne!(a, b, "another seed, other runs");
    // A confirmation directory of one seed refuses to resume as another's.
    let dir3 = tmp.path().join("report-3");
    let o = report_confirm_with(&results, &dir3, "2", &["--confirm-seed", "4"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("another sweep or confirmation seed"), "{e}");
}

#[test]
fn an_interrupted_confirmation_resumes_to_the_same_files() {
    let tmp = tempfile::tempdir().unwrap();
    let results = swept(tmp.path());
    let out = tmp.path().join("report");
    assert!(report_confirm(&results, &out, "3").status.success());
    let cdir = out.join(CONFIRM_DIR);
    let scores = fs::read(cdir.join("scores.csv")).unwrap();
    let findings = fs::read(out.join("findings.json")).unwrap();
    // As if killed mid-write: half the journal and a torn last line, no
    // summary, no report.md.
    let journal = fs::read_to_string(cdir.join("journal.jsonl")).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    let mut cut: String = lines[..lines.len() / 2]
        .iter()
        .map(|l| format!("{l}\n"))
        .collect();
    cut.push_str(&lines[lines.len() / 2][..20]);
    fs::write(cdir.join("journal.jsonl"), cut).unwrap();
    fs::remove_file(cdir.join(CONFIRM_SUMMARY)).unwrap();
    fs::remove_file(out.join("report.md")).unwrap();
    let o = report_confirm(&results, &out, "3");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("resuming"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(fs::read(cdir.join("scores.csv")).unwrap(), scores);
    assert_eq!(fs::read(out.join("findings.json")).unwrap(), findings);
    assert!(cdir.join(CONFIRM_SUMMARY).is_file());
}

#[test]
fn a_journal_line_with_a_second_result_or_of_another_sweep_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let results = swept(tmp.path());
    let out = tmp.path().join("report");
    assert!(report_confirm(&results, &out, "2").status.success());
    let path = out.join(CONFIRM_DIR).join("journal.jsonl");
    let journal = fs::read_to_string(&path).unwrap();
    let first: serde_json::Value =
        serde_json::from_str(journal.lines().next().unwrap().split_once(' ').unwrap().1).unwrap();
    let (c, _) = confirm::config_and_run(first["index"].as_u64().unwrap());

    // Run 0 of config c, recorded with another result.
    let mut forged = first.clone();
    forged["index"] = confirm::index(c, 0).into();
    forged["steps"] = (first["steps"].as_u64().unwrap() + 1).into();
    let line0 = journal
        .lines()
        .find(|l| {
            let j: serde_json::Value = serde_json::from_str(l.split_once(' ').unwrap().1).unwrap();
            j["index"].as_u64() == Some(confirm::index(c, 0))
        })
        .is_some();
    assert!(line0, "run 0 of config {c} is in the journal");
    fs::write(&path, format!("{journal}{}", journal_line(&forged))).unwrap();
    let o = report_confirm(&results, &out, "2");
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("journal.jsonl:") && e.contains("recorded twice with different results"),
        "{e}"
    );
    assert!(!out.join("report.md").exists(), "a stale report.md is left");
    assert!(!out.join(CONFIRM_DIR).join(CONFIRM_SUMMARY).exists());

    // A line of another sweep (the old key, without a seed, among them).
    let mut other = first.clone();
    other["sweep"] = "0123456789abcdef-confirm".into();
    fs::write(&path, format!("{journal}{}", journal_line(&other))).unwrap();
    let o = report_confirm(&results, &out, "2");
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("another sweep or confirmation seed"), "{e}");
}

#[test]
fn too_few_confirmation_runs_are_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let results = swept(tmp.path());
    let out = tmp.path().join("report");
    for n in ["0", "1"] {
        let o = report_confirm(&results, &out, n);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains("--confirm") && e.contains("at least 2"), "{e}");
        assert!(!out.exists(), "a refused report wrote {}", out.display());
    }
    let o = report_confirm(&results, &out, "x");
    assert_eq!(o.status.code(), Some(2));
    let (r, o_dir) = (results.to_str().unwrap(), out.to_str().unwrap());
    let o = acrl(&[
        "report",
        r,
        "--out",
        o_dir,
        "--confirm",
        "3",
        "--threads",
        "0",
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("--threads"), "{e}");
    // --threads is for the confirmation runs only.
    let o = acrl(&["report", r, "--out", o_dir, "--threads", "1"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("--confirm"), "{e}");
    assert!(!out.exists(), "a refused report wrote {}", out.display());
}
