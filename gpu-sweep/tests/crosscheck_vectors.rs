//! The shipped golden vectors (`vectors/` at the repository top) and
//! RLPark's sample traces, cross-checked against the reference.
//!
//! - every shipped trace replays with zero error in every reported field;
//! - the shipped bytes are what `acrl vectors` writes today (a change in the
//!   reference's arithmetic or in the writer shows up here first: the failure
//!   message says how to re-mint, which is right only when the change is
//!   intended);
//! - RLPark's own traces (`proofs-tests/data/rlpark/`, already acrl-trace)
//!   hold at the default f64 tolerance;
//! - `acrl vectors DIR` then `acrl crosscheck DIR/*.jsonl` exits 0.

use std::path::{Path, PathBuf};
use std::process::Command;

use acrl_crosscheck::{self, Options};
use acrl_gpu_sweep::crosscheck::vectors;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn traces_in(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "jsonl"))
        .collect();
    files.sort();
    files
}

#[test]
fn shipped_vectors_replay_with_zero_error_in_every_field() {
    let files = traces_in(&repo().join("vectors"));
    assert!(
        files.len() >= 30,
        "expected the whole set, found {} traces",
        files.len()
    );
    let (mut agent, mut env, mut tiles) = (0, 0, 0);
    for path in &files {
        // Zero error is zero under any rule; the fixed one compares every
        // step (the envelope may leave the end of a run unjudged where a
        // replay diverges: agent-mountain-car-AC-f32's f32 run does, rounded
        // down, from t = 25).
        let fixed = Options {
            fixed: true,
            ..Options::default()
        };
        let r = acrl_crosscheck::check_path(path, &fixed).unwrap_or_else(|e| panic!("{e}"));
        assert!(r.holds(), "{}", acrl_crosscheck::report::render(&r));
        assert!(r.steps > 0, "{}: no steps", path.display());
        for f in &r.fields {
            assert_eq!(
                (f.max_abs, f.failures),
                (0.0, 0),
                "{} field `{}`",
                path.display(),
                f.name
            );
            // Every reported value is filled in: each field is compared at every step.
            assert_eq!(
                f.compared,
                r.steps,
                "{} field `{}` not reported at every step",
                path.display(),
                f.name
            );
        }
        match r.kind.as_str() {
            "agent" => agent += 1,
            "env" => env += 1,
            _ => tiles += 1,
        }
    }
    // 5 algorithms × 2 tasks × 2 precisions, plus the variants.
    assert!(
        agent >= 20 && env == 4 && tiles >= 4,
        "agent {agent}, env {env}, tiles {tiles}"
    );
}

#[test]
fn shipped_vectors_are_what_the_reference_writes_today() {
    let dir = repo().join("vectors");
    let fresh = vectors::generate(vectors::DEFAULT_AGENT_STEPS).expect("generate");
    let mut total = 0;
    for (name, bytes) in &fresh {
        let path = dir.join(name);
        let shipped = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            shipped == *bytes,
            "{name}: the shipped vector (fnv1a64 {:016x}, {} bytes) differs from what the reference \
             writes now ({:016x}, {} bytes). If the change to the reference or the writer is \
             intended, re-mint with `{}` and commit vectors/",
            vectors::fnv1a64(&shipped),
            shipped.len(),
            vectors::fnv1a64(bytes),
            bytes.len(),
            vectors::REMINT
        );
        total += shipped.len();
    }
    assert_eq!(
        traces_in(&dir).len() + 2,
        fresh.len(),
        "vectors/ holds files the set does not write"
    );
    // Kept small: the repository ships them.
    assert!(total < 512 << 10, "the set is {} KB", total >> 10);
}

#[test]
fn rlpark_sample_traces_hold_at_the_default_tolerance() {
    let files = traces_in(&repo().join("proofs-tests/data/rlpark"));
    assert_eq!(files.len(), 3);
    for path in &files {
        let r = acrl_crosscheck::check_path(path, &Options::default())
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(r.holds(), "{}", acrl_crosscheck::report::render(&r));
        assert!(r.steps >= 1000, "{}", path.display());
        // v, δ and r̄ agree bit for bit with RLPark (the rest at rounding level).
        for f in r
            .fields
            .iter()
            .filter(|f| ["v", "delta", "r_bar", "r", "x"].contains(&f.name.as_str()))
        {
            assert_eq!(f.max_abs, 0.0, "{} `{}`", path.display(), f.name);
        }
    }
}

#[test]
fn the_command_writes_a_set_that_the_command_accepts() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("v");
    let bin = env!("CARGO_BIN_EXE_acrl");
    let out = Command::new(bin)
        .arg("vectors")
        .arg(&dir)
        .args(["--agent-steps", "20"])
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let files = traces_in(&dir);
    let out = Command::new(bin)
        .arg("crosscheck")
        .args(&files)
        .output()
        .expect("run");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(
        text.contains(&format!(
            "{} traces: {} hold, 0 mismatch, 0 malformed",
            files.len(),
            files.len()
        )),
        "{text}"
    );
    // A directory that is not a vector set is refused, and left alone.
    let other = tmp.path().join("other");
    std::fs::create_dir(&other).expect("mkdir");
    std::fs::write(other.join("keep.txt"), "x").expect("write");
    let out = Command::new(bin)
        .arg("vectors")
        .arg(&other)
        .output()
        .expect("run");
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(other.join("keep.txt").is_file());
}
