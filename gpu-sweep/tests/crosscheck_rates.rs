//! The cross-checker's two error rates, at CI size:
//! `scripts/crosscheck-rates.py --scale ci` generates correct NumPy traces
//! (`examples/numpy_ac.py`: six summation styles, the five algorithms, both
//! settings and tasks, γ < 1, λ up to 0.99, float32, the long
//! mountain-car case) and traces with each planted bug, checks each with
//! this `acrl crosscheck`, and exits 1 when a correct trace is rejected or a
//! bug goes unfound under the default rule (the envelope). The full sizes
//! (≥ 200 traces of ≥ 10,000 steps, one of 100,000) are the same script's
//! `--scale full`, whose tables docs/crosscheck.md quotes.
//!
//! Needs `python3` with NumPy, as `crosscheck/tests/numpy.rs` does
//! (`ACRL_PYTHON`, `ACRL_ALLOW_NO_NUMPY=1`).

use std::path::Path;
use std::process::Command;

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

#[test]
fn no_correct_trace_is_rejected_and_every_planted_bug_is_found() {
    let Some(py) = python() else { return };
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let tmp = tempfile::tempdir().expect("tempdir");
    let json = tmp.path().join("rates.json");
    let out = Command::new(&py)
        .arg(repo.join("scripts/crosscheck-rates.py"))
        .args([
            "--scale",
            "ci",
            "--acrl",
            env!("CARGO_BIN_EXE_acrl"),
            "--json",
        ])
        .arg(&json)
        .arg("--markdown")
        .arg(tmp.path().join("rates.md"))
        .output()
        .expect("run scripts/crosscheck-rates.py");
    let text = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{text}");
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&json).expect("rates.json")).expect("json");
    let default = &v["summary"]["modes"]["default"];
    assert_eq!(default["false_alarms"], 0, "{default}");
    assert_eq!(
        default["bugs_found"], v["summary"]["bugs_planted"],
        "{default}"
    );
    assert!(v["summary"]["correct_checked"].as_u64() >= Some(12), "{v}");
    assert_eq!(v["summary"]["not_generated"], 0, "{v}");
}
