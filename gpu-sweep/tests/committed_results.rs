//! The committed Fig. 1 compact results (`docs/reproduction/results/`) read
//! back whole — every file's digest, every row's checks — and audited by
//! `acrl verify`: every run of the configurations the findings compare, and
//! a seeded sample of the other instances, rerun and equal to their rows
//! bit for bit.

use std::path::Path;

mod sweep_support;

use sweep_support::acrl_ok;

fn verify(task: &str) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../docs/reproduction/results")
        .join(format!("fig1-{task}"));
    let out = acrl_ok(&[
        "verify",
        dir.to_str().unwrap(),
        "--sample",
        "20",
        "--seed",
        "20261224",
        "--no-progress",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains(", 0 differ"), "{stdout}");
    assert!(
        stdout.contains("320 of "),
        "300 compared runs and 20 sampled: {stdout}"
    );
}

#[test]
fn the_committed_pendulum_results_hold_under_audit() {
    verify("pendulum");
}

#[test]
fn the_committed_mountain_car_results_hold_under_audit() {
    verify("mountain-car");
}

/// The results' `spec.toml` is byte for byte the spec in `specs/`, as
/// docs/reproduction/README.md says (a comment corrected in one is
/// corrected in both; the fingerprint, of the parsed spec, would not tell).
#[test]
fn the_committed_results_spec_is_the_spec_byte_for_byte() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for task in ["pendulum", "mountain-car"] {
        let spec = root.join(format!("specs/fig1-{task}.toml"));
        let copy = root.join(format!("docs/reproduction/results/fig1-{task}/spec.toml"));
        assert!(
            std::fs::read(&spec).unwrap() == std::fs::read(&copy).unwrap(),
            "{} differs from {}",
            copy.display(),
            spec.display()
        );
    }
}
