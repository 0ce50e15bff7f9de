//! Records the commit the `acrl` binary is built from, and whether its
//! sources had uncommitted changes, for `acrl --version`, each sweep's
//! `timing.json` and each report's provenance (so a batch job's log, a
//! results directory or a report can name it). Outside a git checkout (a
//! source package) it says so.
//!
//! `ACRL_COMMIT_ID` is the commit's 12-digit short hash, with `+changes`
//! appended when the sources the binary is built from differ from it
//! (`+unchecked` if git could not say), or `unknown`; `ACRL_COMMIT` is the
//! phrase `acrl --version` shows.

use std::process::Command;

/// The sources the binary is built from (relative to this package): a
/// change to any of them, committed or not, is a change to the binary.
const SOURCES: [&str; 12] = [
    "src",
    "build.rs",
    "Cargo.toml",
    "../reference/src",
    "../reference/Cargo.toml",
    "../envs/src",
    "../envs/Cargo.toml",
    "../crosscheck/src",
    "../crosscheck/Cargo.toml",
    "specs/default.toml",
    "../Cargo.toml",
    "../Cargo.lock",
];

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

fn main() {
    let commit = git(&["rev-parse", "--short=12", "HEAD"]).filter(|s| !s.is_empty());
    // Rebuild when HEAD moves (HEAD itself, the branch it names, packed
    // refs) and when a source changes, which are all the ways the answer
    // can change. Not on the index, which every `git status` rewrites.
    for path in ["HEAD", "packed-refs"] {
        if let Some(p) = git(&["rev-parse", "--git-path", path]) {
            println!("cargo:rerun-if-changed={p}");
        }
    }
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"])
        && let Some(p) = git(&["rev-parse", "--git-path", &branch])
    {
        println!("cargo:rerun-if-changed={p}");
    }
    for s in SOURCES {
        if std::path::Path::new(s).exists() {
            println!("cargo:rerun-if-changed={s}");
        }
    }
    // Tracked files changed, and files not yet tracked (but not ignored),
    // among the sources.
    let mut status = vec!["status", "--porcelain", "--"];
    status.extend(SOURCES);
    let dirty = commit
        .as_ref()
        .and_then(|_| git(&status))
        .map(|s| !s.is_empty());
    let id = match (&commit, dirty) {
        (Some(c), Some(true)) => format!("{c}+changes"),
        (Some(c), Some(false)) => c.clone(),
        (Some(c), None) => format!("{c}+unchecked"),
        (None, _) => "unknown".into(),
    };
    println!("cargo:rustc-env=ACRL_COMMIT_ID={id}");
    println!(
        "cargo:rustc-env=ACRL_COMMIT={}",
        match (&commit, dirty) {
            (Some(c), Some(true)) =>
                format!("commit {c}+changes: uncommitted changes to its sources"),
            (Some(c), Some(false)) => format!("commit {c}"),
            (Some(c), None) =>
                format!("commit {c}+unchecked: git could not say whether its sources had changes"),
            (None, _) => "commit unknown: not built from a git checkout".into(),
        }
    );
}
