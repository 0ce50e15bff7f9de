//! `acrl status` on a sharded sweep caught part way: finished, partial and
//! missing shards said as they are, the totals, the `--array=` list of the
//! shards to resubmit, and the exit status (0 all done, 3 not).

mod sweep_support;

use std::fs;
use std::path::Path;

use sweep_support::{acrl, acrl_ok, assert_refused, small_spec, sweep_args, temp, write_spec};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn status_says_where_each_shard_stands() {
    let tmp = temp();
    // 60 instances in 5 shards of 12.
    let spec = write_spec(tmp.path(), "s.toml", &small_spec(1000));
    let sweep = tmp.path().join("sweep");
    for k in [0, 2, 3] {
        let shard = format!("{k}/5");
        acrl_ok(&sweep_args(s(&spec), s(&sweep), &["--shard", &shard]));
    }
    // Shard 3 killed part way: its journal holds 5 of its 12 instances.
    let s3 = sweep.join("shard-3-of-5");
    fs::remove_file(s3.join("summary.json")).unwrap();
    let journal = fs::read_to_string(s3.join("journal.jsonl")).unwrap();
    let kept: String = journal.split_inclusive('\n').take(5).collect();
    fs::write(s3.join("journal.jsonl"), kept).unwrap();

    let out = acrl(&["status", s(&sweep)]);
    assert_eq!(out.status.code(), Some(3), "{}", stdout(&out));
    let text = stdout(&out);
    for line in [
        "shard-0-of-5: finished: 12 instances\n",
        "shard-1-of-5: missing\n",
        "shard-2-of-5: finished: 12 instances\n",
        "shard-3-of-5: partial: 5 of 12 instances\n",
        "shard-4-of-5: missing\n",
        "shards: 2 finished, 1 partial, 2 missing of 5\n",
        "instances: 29 of 60 done\n",
        "not done: 3 shard(s); resubmit them with --array=1,3-4\n",
    ] {
        assert!(text.contains(line), "no `{line}` in:\n{text}");
    }
    assert!(text.contains("remaining: 31 instances, about"), "{text}");
    let out = acrl(&["status", s(&sweep), "--array"]);
    assert_eq!(stdout(&out), "--array=1,3-4\n");

    // With the compact results: done means compacted.
    let compact = tmp.path().join("compact");
    acrl_ok(&["compact", s(&sweep), "--into", s(&compact)]);
    let out = acrl(&["status", s(&sweep), "--into", s(&compact), "--array"]);
    assert_eq!(stdout(&out), "--array=1,3-4\n");
    for k in [1, 3, 4] {
        let shard = format!("{k}/5");
        acrl_ok(&sweep_args(s(&spec), s(&sweep), &["--shard", &shard]));
    }
    let out = acrl(&["status", s(&sweep), "--into", s(&compact)]);
    assert_eq!(out.status.code(), Some(3));
    assert!(stdout(&out).contains("shard-1-of-5: finished: 12 instances, not compacted"));
    acrl_ok(&["compact", s(&sweep), "--into", s(&compact)]);
    let out = acrl_ok(&["status", s(&sweep), "--into", s(&compact)]);
    assert!(
        stdout(&out).contains("all 5 shards done"),
        "{}",
        stdout(&out)
    );
    let out = acrl_ok(&["status", s(&sweep), "--array"]);
    assert_eq!(stdout(&out), "");
    // A report of unfinished compact results points here.
    fs::remove_file(compact.join("shard-4-of-5.csv.gz")).unwrap();
    let out = acrl(&["report", s(&compact), "--threads", "1", "--no-progress"]);
    assert_refused(&out, "acrl status");
}

#[test]
fn status_before_any_shard_has_started_needs_the_split() {
    let tmp = temp();
    let spec = write_spec(tmp.path(), "s.toml", &small_spec(1000));
    let sweep = tmp.path().join("sweep");
    let out = acrl(&["status", s(&sweep)]);
    assert_refused(&out, "--shards N");
    assert_eq!(out.status.code(), Some(2));
    let out = acrl(&["status", s(&sweep), "--shards", "4", "--spec", s(&spec)]);
    assert_eq!(out.status.code(), Some(3));
    let text = stdout(&out);
    assert!(
        text.contains("shards: 0 finished, 0 partial, 4 missing of 4"),
        "{text}"
    );
    assert!(text.contains("instances: 0 of 60 done"), "{text}");
    assert!(text.contains("--array=0-3"), "{text}");
    // A split other than the shards' own is refused.
    acrl_ok(&sweep_args(s(&spec), s(&sweep), &["--shard", "0/3"]));
    let out = acrl(&["status", s(&sweep), "--shards", "4"]);
    assert_refused(&out, "one split at a time");
}

/// In a batch job's log (stderr not a terminal) a sweep writes a line at
/// the start (with what it resumed), one every ACRL_LOG_SECONDS, and one at
/// the end, each naming the shard.
#[test]
fn a_log_says_how_far_a_task_got() {
    let tmp = temp();
    // About a second of work on one thread: many lines at 0.02 s apart.
    let spec = write_spec(tmp.path(), "s.toml", &small_spec(500000));
    let sweep = tmp.path().join("sweep");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "sweep",
            s(&spec),
            "--backend",
            "cpu",
            "--threads",
            "1",
            "--out",
            s(&sweep),
            "--shard",
            "1/2",
        ];
        args.extend_from_slice(extra);
        let out = sweep_support::acrl_command(&args)
            .env("ACRL_LOG_SECONDS", "0.02")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let log = run(&[]);
    let lines: Vec<&str> = log
        .lines()
        .filter(|l| l.starts_with("acrl shard-1-of-2: "))
        .collect();
    assert_eq!(
        lines.first(),
        Some(&"acrl shard-1-of-2: start: 0/30 instances done"),
        "{log}"
    );
    assert!(
        lines.last().unwrap().contains("end: [")
            && lines.last().unwrap().contains(" 30/30 instances"),
        "{log}"
    );
    assert!(
        lines.iter().any(|l| l.contains(" instances, ")
            && l.contains("ETA")
            && !l.contains("/30 instances done")),
        "no line between the start and the end: {log}"
    );
    // Killed part way: the next run says what it resumed.
    let dir = sweep.join("shard-1-of-2");
    fs::remove_file(dir.join("summary.json")).unwrap();
    let journal = fs::read_to_string(dir.join("journal.jsonl")).unwrap();
    let kept: String = journal.split_inclusive('\n').take(7).collect();
    fs::write(dir.join("journal.jsonl"), kept).unwrap();
    let log = run(&[]);
    assert!(
        log.contains("acrl shard-1-of-2: start: 7/30 instances done (7 resumed from the journal)"),
        "{log}"
    );
    // --no-progress: no lines at all.
    fs::remove_file(dir.join("summary.json")).unwrap();
    let log = run(&["--no-progress"]);
    assert!(!log.contains("acrl shard-1-of-2:"), "{log}");
}
