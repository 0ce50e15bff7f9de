//! An independent implementation cross-checks: `examples/numpy_ac.py`
//! (NumPy, written from the paper and the trace spec, no code shared with
//! the reference) writes agent traces of AC, AC-S and INAC on both tasks,
//! plus env and tiles traces, and each holds at the default f64 tolerance
//! (relative 1e-9 of the value's scale; `acrl_crosscheck::compare`); its float32
//! traces hold at the f32 default (1e-4).
//!
//! Needs `python3` with NumPy (`scripts/test.sh` installs Debian's
//! `python3-numpy` when no python3 on PATH has it, and points `ACRL_PYTHON`
//! at the interpreter that does); `ACRL_PYTHON` names another interpreter. Without them
//! the test FAILS, unless `ACRL_ALLOW_NO_NUMPY=1`, which makes it pass with a
//! message instead.

use std::path::{Path, PathBuf};
use std::process::Command;

use acrl_crosscheck::{self, FileReport, Options};

fn python() -> Option<String> {
    let py = std::env::var("ACRL_PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&py)
        .args(["-c", "import numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if ok {
        return Some(py);
    }
    let why =
        format!("`{py} -c \"import numpy\"` failed: install NumPy (`{py} -m pip install numpy`)");
    if std::env::var("ACRL_ALLOW_NO_NUMPY").as_deref() == Ok("1") {
        eprintln!("not run: {why} (ACRL_ALLOW_NO_NUMPY=1)");
        None
    } else {
        panic!("{why}, or set ACRL_ALLOW_NO_NUMPY=1 to let this test pass without running");
    }
}

fn produce(py: &str, dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/numpy_ac.py");
    let out = dir.join(name);
    let o = Command::new(py)
        .arg(&script)
        .args(args)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run python");
    assert!(
        o.status.success(),
        "{} {args:?}: {}",
        script.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn holds(path: &Path) -> FileReport {
    let r =
        acrl_crosscheck::check_path(path, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.producer.split(' ').next(), Some("examples/numpy_ac.py"));
    assert!(r.holds(), "{}", acrl_crosscheck::report::render(&r));
    r
}

#[test]
fn numpy_traces_of_ac_ac_s_and_inac_hold_on_both_tasks() {
    let Some(py) = python() else { return };
    let tmp = tempfile::tempdir().expect("tempdir");
    for alg in ["AC", "AC-S", "INAC"] {
        for task in ["pendulum", "mountain-car"] {
            // 2000 steps: two pendulum re-initialisations (every 800 steps),
            // four mountain-car episodes cut at 500 steps.
            let args = [
                "--algorithm",
                alg,
                "--task",
                task,
                "--steps",
                "2000",
                "--reset-period",
                "800",
                "--max-steps",
                "500",
            ];
            let r = holds(&produce(
                &py,
                tmp.path(),
                &format!("{alg}-{task}.jsonl"),
                &args,
            ));
            assert_eq!(r.steps, 2000);
            let must = [
                "v",
                "mu",
                "sigma",
                "delta",
                "r_bar",
                "sum_v",
                "sum_u_mu",
                "sum_u_sigma",
            ];
            for f in r
                .fields
                .iter()
                .filter(|f| must.contains(&f.name.as_str()) || (alg == "INAC" && f.name == "sum_w"))
            {
                assert_eq!(f.compared, 2000, "{alg} {task} `{}`", f.name);
            }
            // The learning moved the weights well away from 0, so the check is not vacuous.
            let path = tmp.path().join(format!("{alg}-{task}.jsonl"));
            let text = std::fs::read_to_string(&path).expect("read");
            let last: serde_json::Value =
                serde_json::from_str(text.lines().last().expect("a step")).expect("json");
            let moved =
                ["sum_v", "sum_u_mu", "sum_u_sigma"].map(|k| last[k].as_f64().expect(k).abs());
            assert!(
                moved.iter().all(|&m| m > 1e-3),
                "{alg} {task}: final sums {moved:?}"
            );
        }
    }
}

#[test]
fn numpy_traces_of_the_other_kinds_and_variants_hold() {
    let Some(py) = python() else { return };
    let tmp = tempfile::tempdir().expect("tempdir");
    for task in ["pendulum", "mountain-car"] {
        holds(&produce(
            &py,
            tmp.path(),
            &format!("env-{task}.jsonl"),
            &["--kind", "env", "--task", task, "--steps", "500"],
        ));
        holds(&produce(
            &py,
            tmp.path(),
            &format!("tiles-{task}.jsonl"),
            &["--kind", "tiles", "--task", task, "--steps", "500"],
        ));
        for alg in ["A", "INAC-S"] {
            holds(&produce(
                &py,
                tmp.path(),
                &format!("{alg}-{task}.jsonl"),
                &[
                    "--algorithm",
                    alg,
                    "--task",
                    task,
                    "--steps",
                    "600",
                    "--max-steps",
                    "250",
                ],
            ));
        }
    }
    // A time limit treated as terminal (x_next null), and RLPark's trace threshold.
    holds(&produce(
        &py,
        tmp.path(),
        "terminate.jsonl",
        &[
            "--algorithm",
            "AC-S",
            "--task",
            "mountain-car",
            "--steps",
            "600",
            "--max-steps",
            "250",
            "--time-limit",
            "terminate",
        ],
    ));
    holds(&produce(
        &py,
        tmp.path(),
        "theta.jsonl",
        &[
            "--algorithm",
            "AC",
            "--task",
            "pendulum",
            "--steps",
            "1500",
            "--trace-threshold",
            "1e-8",
        ],
    ));
}

#[test]
fn numpy_float32_traces_replay_in_f32_within_the_f32_tolerance() {
    // NumPy float32 arithmetic against the reference's f32 (detmath's exp):
    // different roundings, within 1e-4 of each value's scale (measured: at
    // most 0.19 of the allowance, INAC on mountain car).
    let Some(py) = python() else { return };
    let tmp = tempfile::tempdir().expect("tempdir");
    for alg in ["AC-S", "INAC"] {
        for task in ["pendulum", "mountain-car"] {
            let args = [
                "--precision",
                "f32",
                "--algorithm",
                alg,
                "--task",
                task,
                "--steps",
                "2000",
                "--max-steps",
                "500",
            ];
            let r = holds(&produce(
                &py,
                tmp.path(),
                &format!("{alg}-{task}-f32.jsonl"),
                &args,
            ));
            assert_eq!((r.precision.as_str(), r.tolerance.rtol), ("f32", 1e-4));
        }
    }
}
