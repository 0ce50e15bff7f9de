//! `acrl figure1`: the paper's whole Fig. 1 — both tasks (mountain car
//! left, the pendulum right), learning curves on top and each algorithm's
//! best parameters and score beneath — drawn from the fresh runs of two
//! reports made with `--confirm`, from two tiny real sweeps; and what it
//! refuses. Also what `acrl report` itself draws from fresh runs: its
//! learning curves and the performance profiles.

use std::fs;
use std::path::{Path, PathBuf};

use serde_json::Value;

mod sweep_support;

use sweep_support::acrl;

const PENDULUM: &str = r#"task = "pendulum"
algorithms = ["A", "AC", "AC-S", "INAC", "INAC-S"]
runs = 2
seed = 1
precision = "f32"

[length]
steps = 20000

[grid]
alpha_v = [0.1]
alpha_u = [0.005]
alpha_r = [0.001]
tau = [1, 4]

[record]
bin_steps = 5000
"#;

const MOUNTAIN_CAR: &str = r#"task = "mountain-car"
algorithms = ["A", "AC", "AC-S", "INAC", "INAC-S"]
runs = 2
seed = 1
precision = "f32"

[length]
episodes = 3

[grid]
alpha_v = [0.5]
alpha_u = [0.005]
tau = [1, 4]
"#;

/// Fresh runs per configuration in these tests.
const FRESH: &str = "4";

/// Student's t, 97.5 % quantile, 3 degrees of freedom (n = 4 fresh runs),
/// from a table (e.g. NIST/SEMATECH e-Handbook, 1.3.6.7.2): 3.182.
const T_975_3: &str = "3.182";

fn sweep(dir: &Path, name: &str, spec: &str) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    fs::write(&path, spec).unwrap();
    let out = dir.join(name);
    let o = acrl(&[
        "sweep",
        path.to_str().unwrap(),
        "--backend",
        "cpu",
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--no-progress",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// `acrl report SWEEP --out OUT` (with `--confirm 4` when `confirm`).
fn report(sweep: &Path, out: &Path, confirm: bool) {
    let mut args = vec![
        "report",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-progress",
    ];
    if confirm {
        args.extend(["--confirm", FRESH, "--threads", "1"]);
    }
    let o = acrl(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The two tasks' sweeps, reported with fresh runs.
struct Reports {
    tmp: tempfile::TempDir,
    mc: PathBuf,
    p: PathBuf,
    p_sweep: PathBuf,
}

fn reports() -> Reports {
    let tmp = tempfile::tempdir().unwrap();
    let p_sweep = sweep(tmp.path(), "pendulum", PENDULUM);
    let mc_sweep = sweep(tmp.path(), "mountain-car", MOUNTAIN_CAR);
    let (p, mc) = (tmp.path().join("p-report"), tmp.path().join("mc-report"));
    report(&p_sweep, &p, true);
    report(&mc_sweep, &mc, true);
    Reports {
        tmp,
        mc,
        p,
        p_sweep,
    }
}

fn figure1(mc: &Path, p: &Path, out: &Path) -> std::process::Output {
    acrl(&[
        "figure1",
        "--mountain-car",
        mc.to_str().unwrap(),
        "--pendulum",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

/// One `<text>` of an SVG.
#[derive(Clone, Debug)]
struct Text {
    x: f64,
    y: f64,
    anchor: String,
    text: String,
}

/// Every `<text>` of an SVG plotters wrote (`<text x=".." y=".." ...>\nTEXT\n</text>`).
fn texts(svg: &str) -> Vec<Text> {
    svg.split("<text ")
        .skip(1)
        .map(|t| {
            let head = &t[..t.find('>').unwrap()];
            let attr = |name: &str| -> String {
                let key = format!("{name}=\"");
                let at = head
                    .split(' ')
                    .find_map(|a| a.strip_prefix(key.as_str()))
                    .unwrap_or_else(|| panic!("no {name} in {head}"));
                at[..at.find('"').unwrap()].to_string()
            };
            let body = &t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()];
            Text {
                x: attr("x").parse().unwrap(),
                y: attr("y").parse().unwrap(),
                anchor: attr("text-anchor"),
                text: body.trim().to_string(),
            }
        })
        .collect()
}

fn find<'a>(texts: &'a [Text], s: &str) -> &'a Text {
    texts
        .iter()
        .find(|t| t.text == s)
        .unwrap_or_else(|| panic!("no text `{s}` in {texts:?}"))
}

/// The middle of figure1's 7 in width, in points: the two columns' border.
const MIDDLE: f64 = 7.0 * 72.0 / 2.0;

fn findings(dir: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(dir.join("findings.json")).unwrap()).unwrap()
}

/// The bottom row's numbers of each best configuration, computed here from
/// findings.json: the IQM and its interval, in steps (−return) for
/// mountain car, 3 decimals of reward per step for the pendulum.
fn expected_numbers(doc: &Value, steps: bool) -> Vec<(String, String)> {
    doc["best"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| {
            let c = &b["confirmation"];
            let (p, lo, hi) = (
                c["iqm"]["point"].as_f64().unwrap(),
                c["iqm"]["lo"].as_f64().unwrap(),
                c["iqm"]["hi"].as_f64().unwrap(),
            );
            let numbers = if steps {
                format!("{:.0} [{:.0}, {:.0}]", -p, -hi, -lo)
            } else {
                format!("{p:.3} [{lo:.3}, {hi:.3}]")
            };
            let diverged = format!(
                "{}/{} diverged",
                c["diverged_runs"].as_u64().unwrap(),
                c["runs"].as_u64().unwrap()
            );
            (numbers, diverged)
        })
        .collect()
}

#[test]
fn figure1_draws_both_tasks_both_rows_from_the_fresh_runs() {
    let r = reports();
    let out = r.tmp.path().join("fig1");
    let o = figure1(&r.mc, &r.p, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = fs::read_to_string(out.join("figure1.svg")).unwrap();
    assert!(
        svg.starts_with(r#"<svg width="7in" height="6.8in""#),
        "{}",
        &svg[..80]
    );
    let png = fs::read(out.join("figure1.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let t = texts(&svg);
    // Top row: mountain car left, the pendulum right, on the fresh runs.
    let (mc_top, p_top) = (
        find(&t, "mountain car: 4 fresh runs"),
        find(&t, "pendulum: 4 fresh runs"),
    );
    assert!(
        mc_top.x < MIDDLE && p_top.x > MIDDLE,
        "{mc_top:?} {p_top:?}"
    );
    // The bottom row beneath it, in the same columns.
    let (mc_bottom, p_bottom) = (
        find(&t, "mountain car: best parameters and score"),
        find(&t, "pendulum: best parameters and score"),
    );
    assert!(mc_bottom.y > mc_top.y + 100.0 && p_bottom.y > p_top.y + 100.0);
    assert!(mc_bottom.x < MIDDLE && p_bottom.x > MIDDLE);
    // Every algorithm in the legend, and the band and bars said what they are.
    for alg in ["A", "AC", "AC-S", "INAC", "INAC-S"] {
        assert!(t.iter().any(|x| x.text == alg), "legend entry {alg}");
    }
    find(&t, "95 % CI of the mean");
    find(&t, "IQM, bar: its 95 % bootstrap CI");
    // The caption, its lines joined (where it wraps depends on its length).
    let caption = t
        .iter()
        .map(|x| x.text.as_str())
        .collect::<Vec<_>>()
        .join(" ");
    assert!(
        caption.contains(&format!("t = {T_975_3}, the 97.5 % quantile"))
            && caption.contains("with 3 degrees of freedom"),
        "the caption gives the band's t: {caption}"
    );
    // Mountain car in steps per episode on a log axis: its tick labels
    // (right-aligned, left of the top-left plot) are 1, 2 or 5 times a
    // power of ten.
    find(&t, "steps per episode (log scale)");
    find(&t, "mean steps per episode (log scale)");
    let log_ticks: Vec<f64> = t
        .iter()
        .filter(|x| x.anchor == "end" && x.x < MIDDLE && x.y > mc_top.y && x.y < mc_bottom.y)
        .map(|x| x.text.parse::<f64>().unwrap())
        .collect();
    assert!(log_ticks.len() >= 2, "{log_ticks:?}");
    for v in &log_ticks {
        let m = v / 10f64.powf(v.log10().floor());
        assert!(
            [1.0, 2.0, 5.0].iter().any(|k| (m - k).abs() < 1e-9),
            "{v} is no log tick"
        );
    }
    // The bottom row: each best configuration's IQM interval and diverged
    // runs as findings.json gives them, in each task's unit and column.
    let md = fs::read_to_string(out.join("figure1.md")).unwrap();
    for (dir, steps, column) in [(&r.mc, true, mc_bottom), (&r.p, false, p_bottom)] {
        let left = column.x < MIDDLE;
        let here = |x: &Text| x.y > column.y && (x.x < MIDDLE) == left;
        let doc = findings(dir);
        for (numbers, diverged) in expected_numbers(&doc, steps) {
            assert!(here(find(&t, &numbers)), "{numbers} in its place");
            assert!(
                t.iter().any(|x| x.text.ends_with(&diverged) && here(x)),
                "{diverged}"
            );
            assert!(md.contains(&numbers), "{numbers} in figure1.md: {md}");
        }
        for b in doc["best"].as_array().unwrap() {
            let tau = format!("τ {}, ", b["tau"].as_f64().unwrap());
            assert!(
                t.iter().any(|x| x.text.starts_with(&tau) && here(x)),
                "{tau} labelled"
            );
        }
    }
    assert!(md.contains("![Fig. 1](figure1.png)"), "{md}");
}

#[test]
fn figure1_refuses_what_is_not_two_confirmed_reports() {
    let r = reports();
    let out = r.tmp.path().join("fig1");
    let refused = |o: std::process::Output, words: &[&str]| {
        let e = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(o.status.code(), Some(2), "{e}");
        for w in words {
            assert!(e.contains(w), "`{w}` not in: {e}");
        }
        assert!(!out.join("figure1.md").exists(), "{e}");
        assert!(!out.join("figure1.png").exists(), "{e}");
    };
    // The tasks swapped.
    refused(
        figure1(&r.p, &r.mc, &out),
        &["--mountain-car", "is a pendulum report"],
    );
    // A sweep directory, not a report.
    refused(
        figure1(&r.mc, &r.p_sweep, &out),
        &["--pendulum", "no report.md"],
    );
    // A report without fresh runs.
    let plain = r.tmp.path().join("p-plain");
    report(&r.p_sweep, &plain, false);
    refused(
        figure1(&r.mc, &plain, &out),
        &["--pendulum", "without fresh runs", "--confirm"],
    );
    // Curves that are not the report's: one fresh value changed.
    let csv = r.p.join("confirm").join("padded_curves.csv");
    let text = fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let doc = findings(&r.p);
    let best0 = doc["best"][0]["config"].as_u64().unwrap();
    let i = lines
        .iter()
        .position(|l| l.starts_with(&format!("{best0},")))
        .unwrap();
    let mut f: Vec<String> = lines[i].split(',').map(String::from).collect();
    f[4] = format!("{}", f[4].parse::<f64>().unwrap() + 0.25);
    lines[i] = f.join(",");
    fs::write(&csv, lines.join("\n") + "\n").unwrap();
    refused(
        figure1(&r.mc, &r.p, &out),
        &["padded_curves.csv", "does not match findings.json"],
    );
    fs::remove_file(&csv).unwrap();
    refused(
        figure1(&r.mc, &r.p, &out),
        &["--pendulum", "padded_curves.csv", "--confirm"],
    );
    // The old flag says where Fig. 1 went.
    let o = acrl(&[
        "report",
        r.p_sweep.to_str().unwrap(),
        "--out",
        r.tmp.path().join("old").to_str().unwrap(),
        "--figure1-with",
        r.mc.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("--figure1-with") && e.contains("acrl figure1"),
        "{e}"
    );
    assert!(!r.tmp.path().join("old").exists());
}

#[test]
fn the_report_draws_its_curves_and_profiles_from_the_fresh_runs() {
    let r = reports();
    let svg = fs::read_to_string(r.p.join("learning-curves.svg")).unwrap();
    let t = texts(&svg);
    find(
        &t,
        "pendulum: best configuration of each algorithm, 4 fresh runs",
    );
    find(&t, "95 % CI of the mean");
    let svg = fs::read_to_string(r.mc.join("performance-profiles.svg")).unwrap();
    let t = texts(&svg);
    find(&t, "fraction of runs under x steps");
    find(&t, "x: mean steps per episode over the run (log scale)");
    find(&t, "95 % bootstrap CI");
    let md = fs::read_to_string(r.mc.join("report.md")).unwrap();
    assert!(
        md.contains("![performance profiles](performance-profiles.png)")
            && md.contains("Read it as"),
        "{md}"
    );
    // Without fresh runs: in-sample curves, said so, and no profiles.
    let plain = r.tmp.path().join("p-plain");
    report(&r.p_sweep, &plain, false);
    let t = texts(&fs::read_to_string(plain.join("learning-curves.svg")).unwrap());
    find(
        &t,
        "pendulum: best configuration of each algorithm, 2 runs (in-sample)",
    );
    assert!(!plain.join("performance-profiles.svg").exists());
    let md = fs::read_to_string(plain.join("report.md")).unwrap();
    assert!(!md.contains("performance-profiles"), "{md}");
}
