//! The committed robustness sub-grids' compact results
//! (`docs/reproduction/results/robustness/NAME/`, made by
//! `scripts/robustness-sweeps.sh` from `specs/robustness/NAME.toml`) read
//! back whole and audited by `acrl verify` as the full grids' are: every
//! run of the configurations their own findings compare, and a seeded
//! sample of the others, rerun and equal to their rows bit for bit. Each
//! spec there has its results, each with the spec as run.

use std::fs;
use std::path::{Path, PathBuf};

mod sweep_support;

use sweep_support::acrl_ok;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn every_robustness_sub_grid_has_its_results_and_they_hold_under_audit() {
    let specs = root().join("specs/robustness");
    let mut names: Vec<String> = fs::read_dir(&specs)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter_map(|n| n.strip_suffix(".toml").map(String::from))
        .collect();
    names.sort();
    assert!(names.len() >= 7, "{names:?}");
    for name in names {
        let dir = root()
            .join("docs/reproduction/results/robustness")
            .join(&name);
        assert_eq!(
            fs::read_to_string(dir.join("spec.toml")).unwrap(),
            fs::read_to_string(specs.join(format!("{name}.toml"))).unwrap(),
            "{name}: the results' spec.toml is specs/robustness/{name}.toml byte for byte"
        );
        let out = acrl_ok(&[
            "verify",
            dir.to_str().unwrap(),
            "--sample",
            "20",
            "--seed",
            "20261224",
            "--threads",
            "2",
            "--no-progress",
        ]);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains(", 0 differ"), "{name}: {stdout}");
    }
}
