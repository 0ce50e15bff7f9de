//! What `acrl report`, `acrl compact` and `acrl verify` make of a finished
//! directory that was altered after the engine wrote it: an edited CSV, an
//! edited `spec.toml`, rows of configurations the spec does not have, a
//! spec beyond the limits, a FIFO or a symbolic link where a file should
//! be. Each is refused at once (exit status 2, or 1 for a failed write),
//! naming the file, and never reported as a result.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod sweep_support;

use sweep_support::{acrl, acrl_ok, assert_refused, small_spec, sweep_args, sweep_whole, temp};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A finished sweep of `small_spec(1000)` in `tmp/sweep`, and its spec's path.
fn swept(tmp: &Path) -> (PathBuf, PathBuf) {
    sweep_whole(tmp, "sweep", &small_spec(1000))
}

/// The compact results of the sweep `dir`, in `tmp/compact`.
fn compacted(tmp: &Path, dir: &Path) -> PathBuf {
    let compact = tmp.join("compact");
    acrl_ok(&["compact", s(dir), "--into", s(&compact)]);
    compact
}

/// `acrl report DIR --out DIR/r`, refused with `needle`, writing no report.
fn report_refused(dir: &Path, needle: &str) -> String {
    let out_dir = dir.join("r");
    let out = acrl(&["report", s(dir), "--out", s(&out_dir), "--no-progress"]);
    let e = assert_refused(&out, needle);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(
        !out_dir.join("report.md").exists(),
        "a refused report wrote report.md"
    );
    e
}

/// `acrl compact DIR --into INTO`, refused with `needle`, writing no rows.
fn compact_refused(dir: &Path, into: &Path, needle: &str) {
    let out = acrl(&["compact", s(dir), "--into", s(into)]);
    let e = assert_refused(&out, needle);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(!into.join("shard-0-of-1.csv.gz").exists(), "{e}");
}

fn edit(path: &Path, f: impl FnOnce(String) -> String) {
    let text = fs::read_to_string(path).unwrap();
    let edited = f(text.clone());
    assert_ne!(
        edited,
        text,
        "the edit changed nothing in {}",
        path.display()
    );
    fs::write(path, edited).unwrap();
}

#[test]
fn an_edited_csv_is_refused_by_report_and_compact() {
    let tmp = temp();
    let (_, dir) = swept(tmp.path());
    let clean = tmp.path().join("clean");
    sweep_support::copy_dir(&dir, &clean);
    acrl_ok(&["report", s(&dir), "--out", s(&tmp.path().join("ok"))]);

    // The issue's edit: one instance's steps in instances.csv.
    edit(&dir.join("instances.csv"), |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        lines[1] = lines[1].replacen(",1000,", ",999,", 1);
        lines.join("\n") + "\n"
    });
    report_refused(&dir, "instances.csv:2: differs from what the journal gives");
    compact_refused(&dir, &tmp.path().join("c1"), "instances.csv:2: differs");

    // One digit of one curve point.
    sweep_support::copy_dir(&clean, &dir);
    edit(&dir.join("curves.csv"), |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        let last = lines[3].pop().unwrap();
        lines[3].push(if last == '1' { '2' } else { '1' });
        lines.join("\n") + "\n"
    });
    report_refused(&dir, "curves.csv:4: differs");
    compact_refused(&dir, &tmp.path().join("c2"), "curves.csv:4: differs");

    // summary.json's counts.
    sweep_support::copy_dir(&clean, &dir);
    edit(&dir.join("summary.json"), |t| {
        t.replacen("\"diverged\": ", "\"diverged\": 1", 1)
    });
    report_refused(&dir, "summary.json:");

    // A file missing.
    sweep_support::copy_dir(&clean, &dir);
    fs::remove_file(dir.join("configs.csv")).unwrap();
    report_refused(&dir, "configs.csv");
}

#[test]
fn rows_of_configurations_the_spec_does_not_have_are_refused() {
    let tmp = temp();
    let (_, dir) = swept(tmp.path());
    let n = fs::read_to_string(dir.join("curves.csv"))
        .unwrap()
        .lines()
        .count();
    let mut text = fs::read_to_string(dir.join("curves.csv")).unwrap();
    for b in 1..=2000 {
        text.push_str(&format!("999,0,{b},{},0.5\n", b * 500));
    }
    fs::write(dir.join("curves.csv"), text).unwrap();
    report_refused(&dir, &format!("curves.csv:{}: differs", n + 1));
}

#[test]
fn an_edited_spec_is_refused_by_every_reader() {
    let tmp = temp();
    let (_, dir) = swept(tmp.path());
    let compact = compacted(tmp.path(), &dir);
    edit(&dir.join("spec.toml"), |t| {
        t.replacen("seed = 7", "seed = 1", 1)
    });
    let needle = "is not the spec these results were made with";
    report_refused(&dir, needle);
    compact_refused(&dir, &tmp.path().join("c"), needle);
    let out = acrl(&["verify", s(&dir), "--all", "--no-progress"]);
    assert_refused(&out, needle);
    // In compact results every row carries the fingerprint.
    edit(&compact.join("spec.toml"), |t| {
        t.replacen("seed = 7", "seed = 1", 1)
    });
    report_refused(&compact, "the row belongs to the spec");
}

#[test]
fn a_spec_beyond_the_limits_is_refused_when_read() {
    let tmp = temp();
    let (_, dir) = swept(tmp.path());
    let compact = compacted(tmp.path(), &dir);
    let huge = |t: String| t.replacen("runs = 3", "runs = 4294967295", 1);
    // With summary.json's fingerprint made to match, so only the limits stand.
    edit(&dir.join("spec.toml"), huge);
    let text = fs::read_to_string(dir.join("spec.toml")).unwrap();
    let fp = sweep_support::spec_fingerprint(&text);
    edit(&dir.join("summary.json"), |t| {
        let v: serde_json::Value = serde_json::from_str(&t).unwrap();
        let old = v["spec_fingerprint"].as_str().unwrap().to_owned();
        t.replace(&old, &fp)
    });
    report_refused(&dir, "whose results need about");
    edit(&compact.join("spec.toml"), huge);
    report_refused(&compact, "whose results need about");
}

#[test]
fn compact_results_without_their_spec_say_so() {
    let tmp = temp();
    let (_, dir) = swept(tmp.path());
    let compact = compacted(tmp.path(), &dir);
    fs::remove_file(compact.join("spec.toml")).unwrap();
    report_refused(
        &compact,
        "holds compact results (shard-K-of-N.csv.gz) but no spec.toml",
    );
}

fn mkfifo(path: &Path) {
    let _ = fs::remove_file(path);
    assert!(Command::new("mkfifo").arg(path).status().unwrap().success());
}

/// Runs `acrl ARGS`, failing the test if it has not ended within 30 s (a
/// FIFO opened for reading would block it for ever).
fn acrl_within(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_acrl"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(30) {
            child.kill().unwrap();
            panic!("acrl {args:?} blocked for 30 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

#[test]
fn a_fifo_in_place_of_a_file_is_refused_at_once() {
    let tmp = temp();
    let (spec, dir) = swept(tmp.path());
    let compact = compacted(tmp.path(), &dir);

    mkfifo(&dir.join("journal.jsonl"));
    let out = acrl_within(&["report", s(&dir), "--out", s(&tmp.path().join("r"))]);
    assert_refused(&out, "not a regular file (a FIFO)");
    for extra in [&[][..], &["--plan", "--pilot-instances", "2"][..]] {
        let out = acrl_within(&sweep_args(s(&spec), s(&dir), extra));
        assert_refused(&out, "not a regular file (a FIFO)");
    }

    let file = compact.join("shard-0-of-1.csv.gz");
    let held = tmp.path().join("held.csv.gz");
    fs::rename(&file, &held).unwrap();
    mkfifo(&file);
    let out = acrl_within(&["report", s(&compact), "--out", s(&tmp.path().join("r2"))]);
    assert_refused(&out, "not a regular file (a FIFO)");
    assert_eq!(out.status.code(), Some(2));
    // A symbolic link to a FIFO, too.
    fs::remove_file(&file).unwrap();
    let fifo = tmp.path().join("fifo");
    mkfifo(&fifo);
    std::os::unix::fs::symlink(&fifo, &file).unwrap();
    let out = acrl_within(&["report", s(&compact), "--out", s(&tmp.path().join("r3"))]);
    assert_refused(&out, "not a regular file (a FIFO)");
}

#[test]
fn the_lock_is_never_written_through_a_symbolic_link() {
    let tmp = temp();
    let (spec, dir) = swept(tmp.path());
    let notes = tmp.path().join("notes.txt");
    fs::write(&notes, "my notes\n").unwrap();
    let into = tmp.path().join("compact");
    fs::create_dir_all(&into).unwrap();
    std::os::unix::fs::symlink(&notes, into.join(".acrl.lock")).unwrap();
    let out = acrl(&["compact", s(&dir), "--into", s(&into)]);
    assert_refused(&out, "not a regular file (a symbolic link)");
    assert!(!into.join("shard-0-of-1.csv.gz").exists());
    let fresh = tmp.path().join("fresh");
    fs::create_dir_all(&fresh).unwrap();
    std::os::unix::fs::symlink(&notes, fresh.join(".acrl.lock")).unwrap();
    let out = acrl(&sweep_args(s(&spec), s(&fresh), &[]));
    assert_refused(&out, "not a regular file (a symbolic link)");
    assert_eq!(fs::read_to_string(&notes).unwrap(), "my notes\n");
}
