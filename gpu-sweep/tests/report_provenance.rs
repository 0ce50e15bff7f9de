//! A report names the acrl commits that made its results and itself
//! (report.md's "Provenance", findings.json's `"provenance"`): from compact
//! results' `timings.tsv`, a sweep directory's `timing.json` (kept across a
//! rerun, and honest about instances of a killed invocation), a merged
//! directory's shards; and a damaged `timings.tsv` is refused.

use std::fs;
use std::path::Path;

mod sweep_support;

use serde_json::Value;
use sweep_support::{acrl, acrl_ok, assert_refused, small_spec, sweep_args, temp, write_spec};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// This binary's commit token, as `acrl --version` prints it: `acrl 0.1.0
/// (commit HASH)`, `(commit HASH+changes: …)` or `(commit unknown: …)`.
fn version_token() -> String {
    let out = acrl_ok(&["--version"]);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let rest = text.split("(commit ").nth(1).expect("(commit …)");
    let token: String = rest
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '+')
        .collect();
    assert!(!token.is_empty(), "{text}");
    token
}

fn findings(out: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(out.join("findings.json")).unwrap()).unwrap()
}

fn report_md(out: &Path) -> String {
    fs::read_to_string(out.join("report.md")).unwrap()
}

/// The provenance section of report.md.
fn section(md: &str) -> &str {
    md.split("## Provenance\n\n")
        .nth(1)
        .expect("a provenance section")
}

/// `{"acrl_commit": HASH, "uncommitted_changes": …}` of `token`, by hand.
fn commit_json(token: &str) -> Value {
    match token.split_once('+') {
        _ if token == "unknown" => {
            serde_json::json!({"acrl_commit": null, "uncommitted_changes": null})
        }
        None => serde_json::json!({"acrl_commit": token, "uncommitted_changes": false}),
        Some((h, "changes")) => serde_json::json!({"acrl_commit": h, "uncommitted_changes": true}),
        Some((h, _)) => serde_json::json!({"acrl_commit": h, "uncommitted_changes": null}),
    }
}

#[test]
fn the_binary_names_the_commit_git_gives() {
    let token = version_token();
    // Where git can say, the hash is HEAD's.
    let git = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output();
    if let Ok(g) = git
        && g.status.success()
    {
        let head = String::from_utf8_lossy(&g.stdout).trim().to_owned();
        assert_eq!(token.split('+').next(), Some(head.as_str()), "{token}");
    }
}

#[test]
fn compact_results_name_each_shards_commit_from_timings_tsv() {
    let tmp = temp();
    let spec = write_spec(tmp.path(), "s.toml", &small_spec(1000));
    let sweep = tmp.path().join("sweep");
    for k in 0..3 {
        let shard = format!("{k}/3");
        acrl_ok(&sweep_args(s(&spec), s(&sweep), &["--shard", &shard]));
    }
    let compact = tmp.path().join("compact");
    acrl_ok(&["compact", s(&sweep), "--into", s(&compact)]);
    let report = |out: &Path| {
        acrl(&[
            "report",
            s(&compact),
            "--out",
            s(out),
            "--threads",
            "2",
            "--no-progress",
        ])
    };
    // No timings.tsv: every shard unrecorded.
    let out = tmp.path().join("r0");
    assert!(report(&out).status.success());
    let this = version_token();
    let md = report_md(&out);
    let sec = section(&md);
    assert!(
        sec.contains("an acrl whose commit is not recorded (shards 0–2 of 3, 60 instances)"),
        "{sec}"
    );
    // Shard 0 by one commit, shard 1 by it with changes, shard 2 twice (a
    // rerun) by another, in fig1-full.sh's columns.
    let tsv = "date\tshard\twall_s\tinstances\tinstance_steps\tload_before\tload_after\tthreads\tcommit\tmachine\n\
        2026-12-18T16:29Z\t0/3\t1.0\t20\t100\t-\t-\t2\tabc1234\tm\n\
        2026-12-18T16:30Z\t1/3\t1.0\t20\t100\t-\t-\t2\tabc1234+changes\tm\n\
        2026-12-18T16:31Z\t2/3\t1.0\t20\t100\t-\t-\t2\tdef5678\tm\n\
        2026-12-18T16:32Z\t2/3\t1.0 (resumed 5)\t20\t100\t-\t-\t2\tdef5678\tm\n";
    fs::write(compact.join("timings.tsv"), tsv).unwrap();
    let out = tmp.path().join("r1");
    assert!(report(&out).status.success());
    let md = report_md(&out);
    assert_eq!(
        section(&md),
        format!(
            "This report was made by acrl {}. The results were made by acrl commit `abc1234` \
             (shard 0 of 3, 20 instances, as the results' `timings.tsv` records); acrl commit \
             `abc1234` with uncommitted changes to its sources (shard 1 of 3, 20 instances, as \
             the results' `timings.tsv` records); acrl commit `def5678` (shard 2 of 3, 20 \
             instances, as the results' `timings.tsv` records).\n\n",
            match this.split_once('+') {
                None if this != "unknown" => format!("commit `{this}`"),
                Some((h, "changes")) =>
                    format!("commit `{h}` with uncommitted changes to its sources"),
                _ => panic!("a build with git for this test: {this}"),
            }
        )
    );
    let p = &findings(&out)["provenance"];
    assert_eq!(p["report"], commit_json(&this));
    let results = p["results"].as_array().unwrap();
    let got: Vec<(Value, Value, u64)> = results
        .iter()
        .map(|r| {
            let mut c = serde_json::Map::new();
            c.insert("acrl_commit".into(), r["acrl_commit"].clone());
            c.insert(
                "uncommitted_changes".into(),
                r["uncommitted_changes"].clone(),
            );
            (
                Value::Object(c),
                r["shards"].clone(),
                r["instances"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        got,
        vec![
            (commit_json("abc1234"), serde_json::json!(["0/3"]), 20),
            (
                commit_json("abc1234+changes"),
                serde_json::json!(["1/3"]),
                20
            ),
            (commit_json("def5678"), serde_json::json!(["2/3"]), 20),
        ]
    );

    // A damaged record is refused, naming file and line.
    for (text, needle) in [
        (
            tsv.replace("\t2/3\t1.0\t", "\t3/3\t1.0\t"),
            "timings.tsv:4: shard `3/3` is not one of this split's",
        ),
        (
            tsv.replace("abc1234+changes", "abc1234+dirty"),
            "timings.tsv:3: commit `abc1234+dirty` is not a commit",
        ),
        (
            tsv.replace("\tcommit\t", "\tbuild\t"),
            "timings.tsv:1: the header names no `commit` column",
        ),
        (
            tsv.replace("\tm\n2026-12-18T16:30Z", "\n2026-12-18T16:30Z"),
            "timings.tsv:2: 9 fields where the header has 10",
        ),
    ] {
        fs::write(compact.join("timings.tsv"), &text).unwrap();
        let out = tmp.path().join("bad");
        let o = report(&out);
        let err = assert_refused(&o, needle);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(!out.join("report.md").exists());
    }
}

#[test]
fn a_sweep_directory_names_the_commits_its_timing_json_records() {
    let tmp = temp();
    let spec = write_spec(tmp.path(), "s.toml", &small_spec(1000));
    let dir = tmp.path().join("sweep");
    acrl_ok(&sweep_args(s(&spec), s(&dir), &[]));
    let this = version_token();
    let timing: Value =
        serde_json::from_str(&fs::read_to_string(dir.join("timing.json")).unwrap()).unwrap();
    assert_eq!(timing["acrl_commit"], Value::from(this.clone()));
    assert_eq!(
        timing["made_by"],
        serde_json::json!([{"acrl_commit": this, "instances": 60}])
    );
    // Run again on the finished directory: nothing runs, the record stays.
    acrl_ok(&sweep_args(s(&spec), s(&dir), &[]));
    let out = tmp.path().join("r");
    acrl_ok(&["report", s(&dir), "--out", s(&out)]);
    let p = &findings(&out)["provenance"]["results"];
    assert_eq!(p.as_array().unwrap().len(), 1, "{p}");
    assert_eq!(p[0]["acrl_commit"], commit_json(&this)["acrl_commit"]);
    assert_eq!(p[0]["instances"], 60);
    assert_eq!(p[0]["recorded_in"], serde_json::json!(["timing.json"]));

    // Killed after 25 instances (no timing.json then), resumed: the 35 this
    // binary ran are its, the 25 of the killed run unrecorded.
    let journal = fs::read_to_string(dir.join("journal.jsonl")).unwrap();
    let kept: String = journal.lines().take(25).map(|l| format!("{l}\n")).collect();
    fs::write(dir.join("journal.jsonl"), kept).unwrap();
    fs::remove_file(dir.join("summary.json")).unwrap();
    fs::remove_file(dir.join("timing.json")).unwrap();
    acrl_ok(&sweep_args(s(&spec), s(&dir), &[]));
    let out = tmp.path().join("r2");
    acrl_ok(&["report", s(&dir), "--out", s(&out)]);
    let p = &findings(&out)["provenance"]["results"];
    let counts: Vec<(bool, u64)> = p
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["recorded"].as_bool().unwrap(),
                r["instances"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(counts, vec![(true, 35), (false, 25)], "{p}");
    let md = report_md(&out);
    assert!(
        section(&md).contains("an acrl whose commit is not recorded (25 instances of the sweep)"),
        "{md}"
    );
}

#[test]
fn a_merged_directory_names_its_shards_commits() {
    let tmp = temp();
    let spec = write_spec(tmp.path(), "s.toml", &small_spec(1000));
    let dir = tmp.path().join("sweep");
    for k in 0..2 {
        let shard = format!("{k}/2");
        acrl_ok(&sweep_args(s(&spec), s(&dir), &["--shard", &shard]));
    }
    acrl_ok(&["merge", s(&dir)]);
    let out = tmp.path().join("r");
    acrl_ok(&["report", s(&dir), "--out", s(&out)]);
    let this = version_token();
    let p = &findings(&out)["provenance"]["results"];
    assert_eq!(p.as_array().unwrap().len(), 1, "{p}");
    assert_eq!(p[0]["acrl_commit"], commit_json(&this)["acrl_commit"]);
    assert_eq!(p[0]["shards"], serde_json::json!(["0/2", "1/2"]));
    assert_eq!(p[0]["instances"], 60);
    assert_eq!(
        p[0]["recorded_in"],
        serde_json::json!(["shard-0-of-2/timing.json", "shard-1-of-2/timing.json"])
    );
}
