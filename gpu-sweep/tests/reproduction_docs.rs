//! The reproduction README quotes the reports' verdicts and numbers in one
//! place each: sections written by `scripts/reproduction-tables.py` from the
//! committed reports' `findings.json`. These tests hold the README to them,
//! so that a regenerated report with other verdicts cannot leave the README
//! saying the old ones, and check that the check itself sees a drift.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// `python3 scripts/reproduction-tables.py ARGS` (standard library only).
fn tables(args: &[&str]) -> std::process::Output {
    let python = std::env::var("ACRL_PYTHON").unwrap_or_else(|_| "python3".into());
    Command::new(python)
        .arg(root().join("scripts/reproduction-tables.py"))
        .args(args)
        .output()
        .expect("python3 runs")
}

#[test]
fn the_readmes_quoted_verdicts_and_numbers_are_the_reports() {
    let o = tables(&["--check"]);
    assert!(
        o.status.success(),
        "docs/reproduction/README.md differs from the reports' findings.json: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_quoted_verdict_that_drifts_from_the_report_is_caught() {
    let readme = std::fs::read_to_string(root().join("docs/reproduction/README.md")).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    // One verdict changed inside the generated full-grid table.
    let start = readme.find("<!-- generated: verdicts-full -->").unwrap();
    let end = readme.find("<!-- end: verdicts-full -->").unwrap();
    let section = &readme[start..end];
    let word = ["**holds**", "**inconclusive**", "**contradicted**"]
        .into_iter()
        .find(|w| section.contains(w))
        .expect("the table has a verdict");
    let other = if word == "**holds**" {
        "**contradicted**"
    } else {
        "**holds**"
    };
    let drifted = format!(
        "{}{}{}",
        &readme[..start],
        section.replacen(word, other, 1),
        &readme[end..]
    );
    let path = tmp.path().join("README.md");
    std::fs::write(&path, drifted).unwrap();
    let o = tables(&["--check", "--readme", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("verdicts-full"), "{e}");
    // A README without the sections is refused, naming the one missing.
    std::fs::write(&path, "# nothing generated here\n").unwrap();
    let o = tables(&["--check", "--readme", path.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no section"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
