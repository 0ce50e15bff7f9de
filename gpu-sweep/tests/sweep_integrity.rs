//! A results directory can never pass off wrong results as complete: a
//! journal under an edited spec, a line from another sweep, conflicting or
//! impossible records, and two processes on one directory are refused, and
//! every record a real sweep writes is admitted again on resume.

mod sweep_support;

use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;
use sweep_support::*;

/// Runs `spec_text` as a whole sweep into `dir/name` and returns its path.
fn finished(dir: &Path, name: &str, spec_text: &str) -> std::path::PathBuf {
    let spec = write_spec(dir, &format!("{name}.toml"), spec_text);
    let out = dir.join(name);
    acrl_ok(&sweep_args(
        spec.to_str().unwrap(),
        out.to_str().unwrap(),
        &[],
    ));
    out
}

#[test]
fn a_journal_under_an_edited_spec_is_refused() {
    let dir = temp();
    let original = finished(dir.path(), "orig", &small_spec(2000));
    // The issue's case: another α_u and twice the steps, written into the
    // copy's spec.toml so that the directory check alone cannot tell.
    let edited_text = small_spec(4000).replace("alpha_u = [0.005, 0.5]", "alpha_u = [0.005, 0.7]");
    let edited = write_spec(dir.path(), "edited.toml", &edited_text);
    let copy = dir.path().join("copy");
    copy_dir(&original, &copy);
    std::fs::write(copy.join("spec.toml"), &edited_text).unwrap();
    let out = acrl(&sweep_args(
        edited.to_str().unwrap(),
        copy.to_str().unwrap(),
        &[],
    ));
    let stderr = assert_refused(&out, "line 1 belongs to another sweep");
    assert!(stderr.contains("journal.jsonl"), "{stderr}");
    // Nothing was rewritten under the new spec's name.
    let instances = std::fs::read(copy.join("instances.csv")).unwrap();
    assert_eq!(
        instances,
        std::fs::read(original.join("instances.csv")).unwrap()
    );
}

/// Replaces the last line of `victim`'s journal with the record of the same
/// instance from `donor`'s journal, checksum intact.
fn splice_foreign_line(victim: &Path, donor: &Path) {
    let mut mine = journal_records(&victim.join("journal.jsonl"));
    let theirs = journal_records(&donor.join("journal.jsonl"));
    let last = mine.pop().unwrap();
    let foreign = theirs
        .iter()
        .find(|r| r["index"] == last["index"])
        .expect("the donor has the instance")
        .clone();
    assert_ne!(foreign, last, "the donor's record must differ");
    mine.push(foreign);
    write_journal(&victim.join("journal.jsonl"), &mine);
}

#[test]
fn a_line_from_another_sweep_is_refused() {
    let dir = temp();
    let base = small_spec(1000);
    let spec = write_spec(dir.path(), "base.toml", &base);
    let donors = [
        ("seed", base.replace("seed = 7", "seed = 8")),
        ("length", small_spec(2000)),
        (
            "task",
            base.replace("task = \"pendulum\"", "task = \"mountain-car\"")
                .replace("steps = 1000", "episodes = 2")
                .replace("alpha_r = [0.001]\n", "")
                .replace("[record]\nbin_steps = 500\n", ""),
        ),
    ];
    let original = finished(dir.path(), "orig", &base);
    for (what, text) in donors {
        let donor = finished(dir.path(), &format!("donor-{what}"), &text);
        let victim = dir.path().join(format!("victim-{what}"));
        copy_dir(&original, &victim);
        splice_foreign_line(&victim, &donor);
        let out = acrl(&sweep_args(
            spec.to_str().unwrap(),
            victim.to_str().unwrap(),
            &[],
        ));
        let stderr = assert_refused(&out, "belongs to another sweep");
        assert!(stderr.contains("line 60"), "{what}: {stderr}");
    }
}

#[test]
fn a_record_that_the_spec_cannot_produce_is_refused() {
    // Records carrying this sweep's fingerprint but the wrong shape: the
    // length, bin and divergence checks, not the fingerprint, refuse them.
    let dir = temp();
    let text = small_spec(1000);
    let spec = write_spec(dir.path(), "s.toml", &text);
    let original = finished(dir.path(), "orig", &text);
    let records = journal_records(&original.join("journal.jsonl"));
    let whole = records
        .iter()
        .position(|r| r["diverged"].is_null())
        .unwrap();
    type Edit = fn(&mut Value);
    let cases: [(&str, Edit, &str); 5] = [
        (
            "steps",
            |r| r["steps"] = Value::from(500),
            "500 steps in a run of 1000",
        ),
        (
            "bins",
            |r| {
                r["bins"].as_array_mut().unwrap().pop();
            },
            "1 reward bins for 1000 steps in bins of 500",
        ),
        (
            "divergence after the end",
            |r| r["diverged"] = serde_json::json!([1000, "delta"]),
            "diverged at step 1000 of a run of 1000",
        ),
        (
            "episodes on the pendulum",
            |r| r["episodes"] = serde_json::json!([[-1.0, 5, true]]),
            "1 episodes of a continuing task",
        ),
        (
            "index",
            |r| r["index"] = Value::from(60),
            "instance 60, which is not in this sweep (60 instances)",
        ),
    ];
    for (what, edit, needle) in cases {
        let victim = dir
            .path()
            .join(format!("victim-{}", what.replace(' ', "-")));
        copy_dir(&original, &victim);
        let mut forged = records.clone();
        edit(&mut forged[whole]);
        write_journal(&victim.join("journal.jsonl"), &forged);
        let out = acrl(&sweep_args(
            spec.to_str().unwrap(),
            victim.to_str().unwrap(),
            &[],
        ));
        assert_refused(&out, needle);
    }
}

/// A shard sweep of `small_spec(1000)` in three shards under `dir/name`.
fn sharded(dir: &Path, name: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    let spec = write_spec(dir, "sharded.toml", &small_spec(1000));
    let out = dir.join(name);
    for k in 0..3 {
        let shard = format!("{k}/3");
        acrl_ok(&sweep_args(
            spec.to_str().unwrap(),
            out.to_str().unwrap(),
            &["--shard", &shard],
        ));
    }
    (spec, out)
}

#[test]
fn merge_refuses_two_different_records_of_one_instance() {
    let dir = temp();
    let (_, out) = sharded(dir.path(), "out");
    let journal = out.join("shard-1-of-3/journal.jsonl");
    let mut records = journal_records(&journal);
    let mut other = records[3].clone();
    other["fingerprint"] = Value::from(other["fingerprint"].as_u64().unwrap() ^ 1);
    records.push(other);
    write_journal(&journal, &records);
    let merged = acrl(&["merge", out.to_str().unwrap()]);
    assert_refused(&merged, "differs from line 4's");
    assert!(!out.join("summary.json").exists());

    // The same record twice is one result, as for `acrl sweep`.
    records.pop();
    let again = records[3].clone();
    records.push(again);
    write_journal(&journal, &records);
    acrl_ok(&["merge", out.to_str().unwrap()]);
}

#[test]
fn merge_refuses_an_unknown_divergence_cause_without_panicking() {
    let dir = temp();
    let (_, out) = sharded(dir.path(), "out");
    let journal = out.join("shard-2-of-3/journal.jsonl");
    let mut records = journal_records(&journal);
    let k = records
        .iter()
        .position(|r| !r["diverged"].is_null())
        .expect("small_spec has diverging runs in every shard");
    records[k]["diverged"][1] = Value::from("bogus");
    write_journal(&journal, &records);
    let merged = acrl(&["merge", out.to_str().unwrap()]);
    assert_refused(&merged, "unknown divergence cause `bogus`");
}

#[test]
fn merge_refuses_a_shard_a_sweep_is_writing() {
    let dir = temp();
    let (_, out) = sharded(dir.path(), "out");
    // Hold shard 0's lock the way a running sweep does.
    let lock = std::fs::File::open(out.join("shard-0-of-3/.acrl.lock")).unwrap();
    lock.try_lock().expect("nobody else holds it");
    let merged = acrl(&["merge", out.to_str().unwrap()]);
    assert_refused(&merged, "is in use by another acrl process");
    drop(lock);
    acrl_ok(&["merge", out.to_str().unwrap()]);

    // `acrl report` never reads a directory a sweep is writing either.
    let lock = std::fs::File::open(out.join(".acrl.lock")).unwrap();
    lock.try_lock().expect("merge released it");
    let report = dir.path().join("report");
    let reported = acrl(&[
        "report",
        out.to_str().unwrap(),
        "--out",
        report.to_str().unwrap(),
    ]);
    assert_refused(&reported, "is in use by another acrl process");
    assert!(!report.exists());
}

#[test]
fn a_journal_of_an_older_acrl_is_refused_as_such() {
    // Whole, checksummed lines without this version's `sweep` field.
    let dir = temp();
    let text = small_spec(1000);
    let spec = write_spec(dir.path(), "s.toml", &text);
    let out = finished(dir.path(), "old", &text);
    let mut records = journal_records(&out.join("journal.jsonl"));
    for r in &mut records {
        r.as_object_mut().unwrap().remove("sweep");
    }
    write_journal(&out.join("journal.jsonl"), &records);
    let resumed = acrl(&sweep_args(
        spec.to_str().unwrap(),
        out.to_str().unwrap(),
        &[],
    ));
    let stderr = assert_refused(
        &resumed,
        "line 1 is not a journal record of this version of acrl",
    );
    assert!(stderr.contains("missing field `sweep`"), "{stderr}");
}

/// Starts `acrl sweep` with `args`, its output captured.
fn start(args: &[&str]) -> Child {
    acrl_command(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the sweep starts")
}

#[test]
fn two_processes_on_one_directory_never_mix_their_work() {
    let dir = temp();
    let text = small_spec(20000);
    let spec = write_spec(dir.path(), "s.toml", &text);
    let spec = spec.to_str().unwrap();
    let clean = dir.path().join("clean");
    acrl_ok(&sweep_args(
        spec,
        clean.to_str().unwrap(),
        &["--threads", "1"],
    ));
    for round in 0..8u64 {
        let out = dir.path().join(format!("race-{round}"));
        let args = sweep_args(spec, out.to_str().unwrap(), &["--threads", "1"]);
        let (mut a, mut b) = (start(&args), start(&args));
        // One of the two is refused at once; the other runs.
        let start_time = Instant::now();
        let (loser, mut winner) = loop {
            if a.try_wait().unwrap().is_some() {
                break (a, b);
            }
            if b.try_wait().unwrap().is_some() {
                break (b, a);
            }
            assert!(
                start_time.elapsed() < Duration::from_secs(60),
                "neither refused"
            );
            std::thread::sleep(Duration::from_millis(1));
        };
        let refused = loser.wait_with_output().unwrap();
        assert_refused(&refused, "is in use by another acrl process");
        // Kill the runner mid-run (after a varying number of instances),
        // or, in the last round, let it finish.
        if round < 7 {
            let journal = out.join("journal.jsonl");
            while line_count(&journal) < 1 + 4 * round as usize {
                if winner.try_wait().unwrap().is_some() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            winner.kill().ok();
        }
        winner.wait().unwrap();
        // A killed sweep never blocks the next: rerun to completion.
        acrl_ok(&args);
        assert_same_results(&clean, &out);
        assert_eq!(line_count(&out.join("journal.jsonl")), 60, "round {round}");
    }
}

#[test]
fn every_record_a_real_sweep_writes_is_admitted_on_resume() {
    // The shape checks must fit what each task and length really produce:
    // pendulum bins, mountain-car episodes (by count and by steps, cut at
    // 5,000 and reaching the goal), the robot's cut episodes, divergences.
    let dir = temp();
    let mountain_car = |length: &str| {
        format!(
            r#"task = "mountain-car"
algorithms = ["AC", "INAC"]
runs = 2
seed = 3

[length]
{length}

[grid]
alpha_v = [0.1, 2.0]
alpha_u = [0.01, 1.0]
tau = [2]
"#
        )
    };
    let robot = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/robot-transition.toml"
    ))
    .unwrap()
    .replace("runs = 20", "runs = 2");
    let cases = [
        ("pendulum", small_spec(2000)),
        ("mc-episodes", mountain_car("episodes = 3")),
        ("mc-steps", mountain_car("steps = 12000")),
        ("robot", robot),
    ];
    for (name, text) in cases {
        let out = finished(dir.path(), name, &text);
        let spec = dir.path().join(format!("{name}.toml"));
        let before = std::fs::read_to_string(out.join("instances.csv")).unwrap();
        let again = acrl_ok(&sweep_args(
            spec.to_str().unwrap(),
            out.to_str().unwrap(),
            &[],
        ));
        assert!(
            String::from_utf8_lossy(&again.stdout).contains("ran 0 instances"),
            "{name}: {}",
            String::from_utf8_lossy(&again.stderr)
        );
        assert_eq!(
            before,
            std::fs::read_to_string(out.join("instances.csv")).unwrap()
        );
    }
}
