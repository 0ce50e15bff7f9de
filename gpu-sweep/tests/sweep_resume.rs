//! A sweep killed at any moment (`kill -9`) resumes on rerun and ends with
//! exactly the files of an uninterrupted sweep; a torn journal line is
//! dropped and redone; a directory of another spec is refused.

mod sweep_support;

use std::process::Stdio;
use std::time::{Duration, Instant};

use sweep_support::*;

#[test]
fn killed_sweep_resumes_to_identical_files() {
    let dir = temp();
    // Long enough that a single thread is still busy when we kill it.
    let spec = write_spec(dir.path(), "s.toml", &small_spec(20000));
    let spec = spec.to_str().unwrap();
    let whole = dir.path().join("whole");
    let killed = dir.path().join("killed");
    acrl_ok(&sweep_args(
        spec,
        whole.to_str().unwrap(),
        &["--threads", "1"],
    ));
    let total = line_count(&whole.join("journal.jsonl"));
    assert_eq!(total, 60);

    // Two threads here: instances finish out of order, and the uninterrupted
    // sweep ran on one.
    let args = sweep_args(spec, killed.to_str().unwrap(), &["--threads", "2"]);
    let mut child = acrl_command(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the sweep starts");
    let journal = killed.join("journal.jsonl");
    let start = Instant::now();
    while line_count(&journal) < 5 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no journal lines after 2 minutes"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().expect("SIGKILL"); // std sends SIGKILL on Unix
    child.wait().unwrap();
    let done_at_kill = line_count(&journal);
    assert!(
        done_at_kill < total && !killed.join("summary.json").exists(),
        "the sweep finished before it was killed ({done_at_kill} of {total}): make it longer"
    );

    let out = acrl_ok(&args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("resuming: "), "{stderr}");
    assert_same_results(&whole, &killed);
}

#[test]
fn torn_journal_line_is_dropped_and_redone() {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(1000));
    let spec = spec.to_str().unwrap();
    let whole = dir.path().join("whole");
    let torn = dir.path().join("torn");
    acrl_ok(&sweep_args(spec, whole.to_str().unwrap(), &[]));
    acrl_ok(&sweep_args(spec, torn.to_str().unwrap(), &[]));

    // Cut the journal in the middle of its third-last line, as a kill while
    // writing would; also drop the completion marker.
    let journal = torn.join("journal.jsonl");
    let text = std::fs::read_to_string(&journal).unwrap();
    let starts: Vec<usize> = text.match_indices('\n').map(|(i, _)| i + 1).collect();
    let third_last = starts[starts.len() - 4];
    let cut = third_last + (starts[starts.len() - 3] - third_last) / 2;
    std::fs::write(&journal, &text[..cut]).unwrap();
    std::fs::remove_file(torn.join("summary.json")).unwrap();

    let out = acrl_ok(&sweep_args(spec, torn.to_str().unwrap(), &[]));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("resuming: 57 of 60"), "{stderr}");
    assert!(stderr.contains("torn"), "{stderr}");
    assert_same_results(&whole, &torn);
    assert_eq!(line_count(&journal), 60);
    // The torn fragment is gone: the journal reads back whole.
    let out = acrl_ok(&sweep_args(spec, torn.to_str().unwrap(), &[]));
    assert!(String::from_utf8_lossy(&out.stderr).contains("resuming: 60 of 60"));
    assert_same_results(&whole, &torn);
}

#[test]
fn corrupt_line_inside_the_journal_is_refused() {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(500));
    let spec = spec.to_str().unwrap();
    let out_dir = dir.path().join("out");
    acrl_ok(&sweep_args(spec, out_dir.to_str().unwrap(), &[]));
    let journal = out_dir.join("journal.jsonl");
    let text = std::fs::read_to_string(&journal).unwrap();
    // Flip one digit of the first line's JSON: its checksum no longer matches.
    let at = text.find("\"steps\":").unwrap() + 8;
    let mut bytes = text.into_bytes();
    bytes[at] = if bytes[at] == b'1' { b'2' } else { b'1' };
    std::fs::write(&journal, bytes).unwrap();
    let out = acrl(&sweep_args(spec, out_dir.to_str().unwrap(), &[]));
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("line 1 is corrupt"));
}

#[test]
fn rerunning_a_finished_sweep_changes_nothing() {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(500));
    let spec = spec.to_str().unwrap();
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    acrl_ok(&sweep_args(spec, a.to_str().unwrap(), &[]));
    acrl_ok(&sweep_args(spec, b.to_str().unwrap(), &[]));
    let out = acrl_ok(&sweep_args(spec, b.to_str().unwrap(), &[]));
    assert!(String::from_utf8_lossy(&out.stderr).contains("resuming: 60 of 60"));
    assert!(String::from_utf8_lossy(&out.stdout).contains("ran 0 instances"));
    assert_same_results(&a, &b);
}

#[test]
fn a_directory_of_another_spec_is_refused() {
    let dir = temp();
    let first = write_spec(dir.path(), "a.toml", &small_spec(500));
    let other = write_spec(
        dir.path(),
        "b.toml",
        &small_spec(500).replace("seed = 7", "seed = 8"),
    );
    let out_dir = dir.path().join("out");
    acrl_ok(&sweep_args(
        first.to_str().unwrap(),
        out_dir.to_str().unwrap(),
        &[],
    ));
    let before = std::fs::read(out_dir.join("instances.csv")).unwrap();
    let out = acrl(&sweep_args(
        other.to_str().unwrap(),
        out_dir.to_str().unwrap(),
        &[],
    ));
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("different spec"));
    assert_eq!(
        std::fs::read(out_dir.join("instances.csv")).unwrap(),
        before
    );
    assert!(
        out_dir.join("summary.json").exists(),
        "the refused run left the old sweep complete"
    );
}
