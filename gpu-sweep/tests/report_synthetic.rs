//! The report of hand-made results whose answers are known: the best
//! configuration by the criterion, a standard error computed by hand, a
//! diverged run counted by the divergence rule, the findings' verdicts, and
//! the files written. (The results are built in memory, as `report::read`
//! returns them: a hand-made grid is no spec's enumeration, so no journal
//! could hold it. What reading a directory checks is tested on real sweeps,
//! in report_sweep.rs.)

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use acrl_gpu_sweep::report::figures::FigureSize;
use acrl_gpu_sweep::report::read::{ConfigRow, InstanceRow, SweepResults};
use acrl_gpu_sweep::report::{self, findings::Verdict};
use acrl_gpu_sweep::sweep::fingerprint::spec_fingerprint;
use acrl_gpu_sweep::sweep::results::Summary;
use acrl_gpu_sweep::sweep::spec;
use acrl_reference::algorithm::Algorithm;

const SPEC: &str = r#"task = "pendulum"
algorithms = ["A", "AC", "AC-S", "INAC", "INAC-S"]
runs = 4
seed = 1
precision = "f32"

[length]
steps = 30

[grid]
alpha_v = [0.1]
alpha_u = [0.01, 0.05]
alpha_r = [0.001]
tau = [1, 4]

[record]
bin_steps = 10
"#;

/// One configuration: algorithm, τ, and each run's bins with whether it
/// diverged (a diverged run lists only the bins it completed).
struct Config {
    algorithm: &'static str,
    tau: f64,
    alpha_u: f64,
    runs: Vec<(Vec<f64>, bool)>,
}

/// A run that scores `s` (three bins of `s`).
fn run(s: f64) -> (Vec<f64>, bool) {
    (vec![s; 3], false)
}

fn config(algorithm: &'static str, tau: f64, scores: [f64; 4]) -> Config {
    Config {
        algorithm,
        tau,
        alpha_u: 0.01,
        runs: scores.iter().map(|&s| run(s)).collect(),
    }
}

/// The known data set. Config 3 (AC, α_u 0.05) would be AC's best at 0.4 if
/// its diverged run were dropped; counted by the divergence rule its mean is
/// (3 × 0.4 + (0.4 − 1 − 1) / 3) / 4 = 0.1667, and config 2 (0.3) wins.
fn known() -> Vec<Config> {
    vec![
        config("A", 1.0, [-0.5, -0.6, -0.4, -0.5]),
        config("AC", 1.0, [0.1, 0.12, 0.08, 0.1]),
        config("AC", 4.0, [0.3, 0.32, 0.28, 0.3]),
        Config {
            algorithm: "AC",
            tau: 4.0,
            alpha_u: 0.05,
            runs: vec![run(0.4), run(0.4), run(0.4), (vec![0.4], true)],
        },
        config("AC-S", 4.0, [0.5, 0.52, 0.48, 0.5]),
        config("AC-S", 1.0, [0.2, 0.2, 0.22, 0.18]),
        config("INAC", 4.0, [0.0, 0.02, -0.02, 0.0]),
        config("INAC", 1.0, [-0.2, -0.22, -0.18, -0.2]),
        config("INAC-S", 4.0, [0.1, 0.12, 0.08, 0.1]),
        config("INAC-S", 1.0, [-0.1, -0.12, -0.08, -0.1]),
    ]
}

/// The sweep results of `configs`, as `report::read` would give them for a
/// directory holding them (config `i` is `configs[i]`; a journal could not
/// hold this hand-made grid, which is no spec's enumeration).
fn results(configs: &[Config]) -> SweepResults {
    let spec = spec::parse("synthetic.toml", SPEC).unwrap();
    let mut rows = Vec::new();
    let mut instances = Vec::new();
    let mut curves = HashMap::new();
    let mut diverged = 0;
    for (id, cfg) in configs.iter().enumerate() {
        let algorithm = Algorithm::from_name(cfg.algorithm).unwrap();
        rows.push(ConfigRow {
            id: id as u64,
            algorithm,
            tau: cfg.tau,
            alpha_v: algorithm.has_critic().then_some(0.1),
            alpha_u: cfg.alpha_u,
            alpha_r: Some(0.001),
            alpha_w: algorithm.is_natural().then_some(0.1),
        });
        for (r, (bins, div)) in cfg.runs.iter().enumerate() {
            let mean = bins.iter().sum::<f64>() / bins.len() as f64;
            instances.push(InstanceRow {
                instance: instances.len() as u64,
                config: id as u64,
                run: r as u32,
                steps: bins.len() as u64 * 10,
                curve_points: bins.len() as u64,
                curve_mean: Some(mean),
                curve_final: bins.last().copied(),
                diverged: *div,
                divergence_step: div.then_some(15),
            });
            curves.insert((id as u64, r as u32), bins.clone());
            diverged += u64::from(*div);
        }
    }
    let summary = Summary {
        format: 1,
        spec_fingerprint: spec_fingerprint(&spec),
        task: "pendulum".into(),
        precision: "f32".into(),
        shard: None,
        configs: rows.len() as u64,
        runs: 4,
        instances_in_sweep: instances.len() as u64,
        instances: instances.len() as u64,
        diverged,
        instance_steps: instances.iter().map(|i| i.steps).sum(),
        bit_exact: true,
        curve: "mean reward per step".into(),
        files: vec![],
    };
    SweepResults {
        dir: PathBuf::from("synthetic"),
        spec,
        spec_text: SPEC.into(),
        summary,
        configs: rows,
        instances,
        curves,
    }
}

fn analysed(configs: &[Config]) -> report::Report {
    report::analyse(results(configs)).unwrap()
}

/// The report of `configs` written into `out` as `acrl report` writes it.
fn written(configs: &[Config], out: &Path, size: &FigureSize) -> report::Report {
    let r = analysed(configs);
    report::write(&r, out, "the sweep", size).unwrap();
    r
}

fn best(r: &report::Report, alg: Algorithm) -> usize {
    r.best
        .iter()
        .find(|b| b.algorithm == alg)
        .unwrap()
        .config
        .unwrap()
}

#[test]
fn the_best_configuration_is_the_one_with_the_largest_mean_score() {
    let r = analysed(&known());
    assert_eq!(best(&r, Algorithm::A), 0);
    // Config 3 would win (0.4) if its diverged run were left out.
    assert_eq!(best(&r, Algorithm::AC), 2);
    assert_eq!(best(&r, Algorithm::ACS), 4);
    assert_eq!(best(&r, Algorithm::INAC), 6);
    assert_eq!(best(&r, Algorithm::INACS), 8);
}

#[test]
fn the_standard_error_matches_a_hand_computation() {
    let r = analysed(&known());
    // Config 2's runs: 0.3, 0.32, 0.28, 0.3: mean 0.3, s² = 0.0008 / 3,
    // SE = √(s² / 4) = √(0.0008 / 12) = 0.00816496580927726.
    let p = r.stats[2].perf;
    assert!((p.mean - 0.3).abs() < 1e-12, "mean {}", p.mean);
    assert!(
        (p.se - 0.008_164_965_809_277_26).abs() < 1e-12,
        "se {}",
        p.se
    );
    assert_eq!(p.n, 4);
}

#[test]
fn a_diverged_run_is_counted_with_the_worst_value_after_it_diverged() {
    let r = analysed(&known());
    let c3 = &r.stats[3];
    assert_eq!(c3.diverged, 1);
    assert_eq!(c3.scores.len(), 4, "the diverged run is counted");
    let padded = (0.4 - 1.0 - 1.0) / 3.0;
    assert!((c3.scores[3] - padded).abs() < 1e-12, "{:?}", c3.scores);
    assert!((c3.perf.mean - (1.2 + padded) / 4.0).abs() < 1e-12);
    assert_eq!(r.runs[3][3].curve, vec![0.4, -1.0, -1.0]);
    let ac = r
        .best
        .iter()
        .find(|b| b.algorithm == Algorithm::AC)
        .unwrap();
    assert_eq!((ac.diverged_runs, ac.runs), (1, 12));
    assert!(
        r.stats
            .iter()
            .all(|s| s.perf.mean.is_finite() && s.perf.se.is_finite())
    );
}

#[test]
fn the_four_findings_hold_on_data_built_to_satisfy_them() {
    let r = analysed(&known());
    let verdicts: Vec<Verdict> = r.findings.iter().map(|f| f.verdict).collect();
    assert_eq!(verdicts, vec![Verdict::Holds; 4], "{:#?}", r.findings);
}

#[test]
fn the_findings_fail_on_data_built_to_contradict_them() {
    let mut data = known();
    // σ² scaling hurts: AC-S and INAC-S far below AC and INAC.
    data[4] = config("AC-S", 4.0, [-0.5, -0.52, -0.48, -0.5]);
    data[5] = config("AC-S", 1.0, [-0.6, -0.6, -0.62, -0.58]);
    data[8] = config("INAC-S", 4.0, [-0.7, -0.72, -0.68, -0.7]);
    // The natural gradient helps: INAC far above AC; traces hurt INAC.
    data[6] = config("INAC", 4.0, [0.6, 0.62, 0.58, 0.6]);
    data[7] = config("INAC", 1.0, [0.8, 0.82, 0.78, 0.8]);
    let r = analysed(&data);
    let v: Vec<Verdict> = r.findings.iter().map(|f| f.verdict).collect();
    assert_eq!(
        v[1],
        Verdict::Contradicted,
        "finding 2: INAC's τ = 1 is better"
    );
    assert_eq!(v[2], Verdict::Contradicted, "finding 3: scaling hurts");
    assert_eq!(v[3], Verdict::Contradicted, "finding 4: INAC beats AC");
}

#[test]
fn noise_alone_leaves_a_finding_inconclusive() {
    let mut data = known();
    // AC-S and AC (and INAC-S and INAC) indistinguishable: finding 3 is undecided.
    data[4] = config("AC-S", 4.0, [0.31, 0.29, 0.3, 0.3]);
    data[8] = config("INAC-S", 4.0, [0.01, -0.01, 0.0, 0.0]);
    let r = analysed(&data);
    assert_eq!(
        r.findings[2].verdict,
        Verdict::Inconclusive,
        "{:#?}",
        r.findings[2]
    );
}

fn acrl(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_acrl"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_report_writes_report_md_and_the_pictures() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("report");
    let r = written(&known(), &out_dir, &FigureSize::default());
    let stdout = report::markdown::text(&r);
    assert!(stdout.contains("finding 1"), "{stdout}");
    assert!(stdout.contains("best AC: config 2"), "{stdout}");
    for name in ["learning-curves", "sensitivity"] {
        let png = fs::read(out_dir.join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png");
        let svg = fs::read_to_string(out_dir.join(format!("{name}.svg"))).unwrap();
        assert!(svg.contains("<svg"), "{name}.svg");
    }
    // The pictures say what they draw: the in-sample runs (no --confirm),
    // the band, the error bars, and the step sizes as factors ÷ 11.
    let words = |name: &str| -> String {
        let svg = fs::read_to_string(out_dir.join(name)).unwrap();
        svg.split("</text>")
            .filter_map(|t| t.rsplit('>').next())
            .map(str::trim)
            .collect::<Vec<_>>()
            .join(" ")
    };
    let curves = words("learning-curves.svg");
    for want in [
        "best configuration of each algorithm, 4 runs (in-sample)",
        "95 % CI of the mean",
        "the runs the configurations were chosen on",
    ] {
        assert!(curves.contains(want), "`{want}` not in: {curves}");
    }
    let sensitivity = words("sensitivity.svg");
    for want in [
        "bars: ± 1 standard error of that mean",
        "α_u factor, ÷ 11 (log scale)",
        "the factor ÷ 11, the active features",
    ] {
        assert!(sensitivity.contains(want), "`{want}` not in: {sensitivity}");
    }
    assert!(
        !out_dir.join("performance-profiles.svg").exists(),
        "no profiles without fresh runs"
    );
    let md = fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(md.contains("![learning curves](learning-curves.png)"));
    assert!(
        md.contains("| AC | 2 | 4 ⚠ |"),
        "τ = 4 is the largest τ tried: {md}"
    );
    assert!(md.contains("0.3000 ± 0.0082"), "{md}");
    assert!(md.contains("1 / 12"), "AC's diverged run is shown: {md}");
    for n in 1..=4 {
        assert!(md.contains(&format!("### Finding {n}:")), "{md}");
    }
}

#[test]
fn each_result_is_said_in_words_with_its_direction() {
    let r = analysed(&known());
    // INAC (0.0) far below AC (0.3): finding 4 holds because INAC is worse,
    // and the report says so.
    let f4 = &r.findings[3];
    assert_eq!(f4.verdict, Verdict::Holds);
    assert_eq!(f4.comparisons[0].result_text(), "INAC is worse than AC");
    assert_eq!(f4.comparisons[1].result_text(), "INAC-S is worse than AC-S");
    assert_eq!(
        r.findings[0].comparisons[0].result_text(),
        "AC is better than A"
    );
    let md = report::markdown::render(&r, "x");
    let text = report::markdown::text(&r);
    for out in [&md, &text] {
        assert!(out.contains("INAC is worse than AC"), "{out}");
        assert!(!out.contains("≯"), "{out}");
        assert!(!out.contains("supported"), "{out}");
    }
    // Every verdict is one of the three words (or not testable).
    for f in &r.findings {
        assert!(
            ["holds", "contradicted", "inconclusive"].contains(&f.verdict.name()),
            "{}",
            f.verdict.name()
        );
        assert!(!f.what_would_change().is_empty());
    }
    // An interval that holds 0 says so.
    let mut data = known();
    data[4] = config("AC-S", 4.0, [0.32, 0.29, 0.3, 0.3]);
    let r = analysed(&data);
    let c = &r.findings[2].comparisons[0];
    assert_eq!(c.result_text(), "no clear difference between AC-S and AC");
    let d = c.delta.unwrap();
    assert!(d.lo <= 0.0 && d.hi >= 0.0, "{d:?}");
}

#[test]
fn every_best_value_on_a_grid_edge_is_flagged() {
    let r = analysed(&known());
    let ac: Vec<String> = r
        .edges
        .iter()
        .filter(|e| e.algorithm == Algorithm::AC)
        .map(|e| e.text())
        .collect();
    // AC's best (config 2): τ 4 of {1, 4}, α_u 0.01 of {0.01, 0.05}; α_v
    // and α_r have one value each, so no edge.
    assert_eq!(
        ac,
        vec![
            "AC: best τ = 4 is the largest value tried (1, 4)",
            "AC: best α_u = 0.01 is the smallest value tried (0.01, 0.05)",
        ]
    );
    // A has one configuration: one value per axis, no edge to be on.
    assert!(r.edges.iter().all(|e| e.algorithm != Algorithm::A));
    // INAC's best (config 6): τ 4 of {1, 4}; its α_u has one value.
    let inac: Vec<String> = r
        .edges
        .iter()
        .filter(|e| e.algorithm == Algorithm::INAC)
        .map(|e| e.text())
        .collect();
    assert_eq!(
        inac,
        vec!["INAC: best τ = 4 is the largest value tried (1, 4)"]
    );
    let md = report::markdown::render(&r, "x");
    assert!(
        md.contains("- AC: best α_u = 0.01 is the smallest value tried (0.01, 0.05)"),
        "{md}"
    );
    // τ = 1 is λ = 0, the end of the axis itself: a best there is no edge.
    let mut data = known();
    data[5] = config("AC-S", 1.0, [0.6, 0.6, 0.62, 0.58]);
    let r = analysed(&data);
    let acs = r
        .best
        .iter()
        .find(|b| b.algorithm == Algorithm::ACS)
        .unwrap();
    assert_eq!(r.results.configs[acs.config.unwrap()].tau, 1.0);
    assert!(
        !r.edges
            .iter()
            .any(|e| e.algorithm == Algorithm::ACS && e.axis == report::select::Axis::Tau),
        "{:#?}",
        r.edges
    );
}

#[test]
fn figures_have_the_size_asked_for_and_ticks_at_the_grid_values() {
    let tmp = tempfile::tempdir().unwrap();
    // The sizes are refused before the results are read.
    let dir = tmp.path().join("results");
    let out_dir = tmp.path().join("report");
    written(
        &known(),
        &out_dir,
        &FigureSize {
            inches: Some((3.4, 2.5)),
            dpi: 100,
        },
    );
    for name in ["learning-curves", "sensitivity"] {
        let png = fs::read(out_dir.join(format!("{name}.png"))).unwrap();
        // The IHDR chunk: width and height, big-endian, at bytes 16..24.
        let w = u32::from_be_bytes(png[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(png[20..24].try_into().unwrap());
        assert_eq!((w, h), (340, 250), "{name}.png");
        let svg = fs::read_to_string(out_dir.join(format!("{name}.svg"))).unwrap();
        assert!(
            svg.starts_with(r#"<svg width="3.4in" height="2.5in" viewBox="0 0 245 180""#),
            "{name}.svg: {}",
            &svg[..100]
        );
    }
    // The α_u panel is ticked at 0.01 and 0.05, the grid's values, and τ at 1 and 4.
    let svg = fs::read_to_string(out_dir.join("sensitivity.svg")).unwrap();
    let labels: Vec<&str> = svg
        .split("</text>")
        .filter_map(|t| t.rsplit('>').next())
        .map(str::trim)
        .collect();
    for want in ["0.01", "0.05", "1", "4"] {
        assert!(labels.contains(&want), "no tick label {want}: {labels:?}");
    }
    // A bad size is refused, naming the flag.
    let out = acrl(&[
        "report",
        dir.to_str().unwrap(),
        "--out",
        tmp.path().join("bad").to_str().unwrap(),
        "--figure-size",
        "40x40",
        "--dpi",
        "1200",
    ]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(e.contains("million pixels"), "{e}");
    assert!(!tmp.path().join("bad").exists());
    for bad in ["0x3", "7", "7xabc", "50x4"] {
        let out = acrl(&[
            "report",
            dir.to_str().unwrap(),
            "--out",
            tmp.path().join("bad").to_str().unwrap(),
            "--figure-size",
            bad,
        ]);
        let e = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {e}");
        assert!(e.contains("--figure-size"), "{bad}: {e}");
    }
}

#[test]
fn the_tidy_files_hold_every_run_padded_and_the_iqm_intervals() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("report");
    written(&known(), &out_dir, &FigureSize::default());
    let scores = fs::read_to_string(out_dir.join("scores.csv")).unwrap();
    let lines: Vec<&str> = scores.lines().collect();
    assert_eq!(lines.len(), 1 + 40, "one row per instance");
    // Config 3's diverged run 3: bins 0.4, then −1, −1.
    let padded = (0.4 - 1.0 - 1.0) / 3.0;
    assert!(
        lines.contains(&format!("3,AC,4,0.1,0.05,0.001,,3,true,1,3,{padded}").as_str()),
        "{scores}"
    );
    let curves = fs::read_to_string(out_dir.join("padded_curves.csv")).unwrap();
    assert!(curves.contains("3,3,1,10,0.4,false\n3,3,2,20,-1,true\n3,3,3,30,-1,true\n"));
    assert_eq!(curves.lines().count(), 1 + 40 * 3);
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out_dir.join("findings.json")).unwrap()).unwrap();
    let ac = json["best"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["algorithm"] == "AC")
        .unwrap();
    let iqm = &ac["in_sample"]["iqm"];
    let (p, lo, hi) = (
        iqm["point"].as_f64().unwrap(),
        iqm["lo"].as_f64().unwrap(),
        iqm["hi"].as_f64().unwrap(),
    );
    // Config 2: 0.3, 0.32, 0.28, 0.3 → IQM of the middle two = 0.3.
    assert!(
        (p - 0.3).abs() < 1e-12 && lo <= p && p <= hi && hi <= 0.32,
        "{iqm}"
    );
    assert_eq!(json["in_sample"]["findings"][3]["verdict"], "holds");
    assert_eq!(
        json["in_sample"]["findings"][3]["comparisons"][0]["result"],
        "INAC is worse than AC"
    );
    assert!(json["confirmation"].is_null());
    let md = fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(md.contains("IQM [95 % CI] (in-sample)"), "{md}");
}
