//! `--shard K/N` slices and `acrl merge` joins them into exactly the files of
//! an unsharded sweep.

mod sweep_support;

use sweep_support::*;

#[test]
fn three_shards_merged_equal_the_unsharded_sweep() {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(1000));
    let spec = spec.to_str().unwrap();
    let whole = dir.path().join("whole");
    let sharded = dir.path().join("sharded");
    acrl_ok(&sweep_args(spec, whole.to_str().unwrap(), &[]));
    for k in 0..3 {
        let shard = format!("{k}/3");
        acrl_ok(&sweep_args(
            spec,
            sharded.to_str().unwrap(),
            &["--shard", &shard],
        ));
        assert_eq!(
            line_count(&sharded.join(format!("shard-{k}-of-3/journal.jsonl"))),
            20
        );
    }
    acrl_ok(&["merge", sharded.to_str().unwrap()]);
    assert_same_results(&whole, &sharded);

    // The merged directory is a complete sweep: rerunning it runs nothing.
    let out = acrl_ok(&sweep_args(spec, sharded.to_str().unwrap(), &[]));
    assert!(String::from_utf8_lossy(&out.stdout).contains("ran 0 instances"));
    assert_same_results(&whole, &sharded);

    // Shard directories given one by one, with --out.
    let again = dir.path().join("again");
    let shard_dirs: Vec<String> = (0..3)
        .map(|k| {
            sharded
                .join(format!("shard-{k}-of-3"))
                .to_str()
                .unwrap()
                .to_owned()
        })
        .collect();
    let mut args = vec!["merge", "--out", again.to_str().unwrap()];
    args.extend(shard_dirs.iter().map(String::as_str));
    acrl_ok(&args);
    assert_same_results(&whole, &again);
}

#[test]
fn merge_refuses_missing_and_unfinished_shards() {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(500));
    let spec = spec.to_str().unwrap();
    let out_dir = dir.path().join("out");
    for k in [0, 2] {
        let shard = format!("{k}/3");
        acrl_ok(&sweep_args(
            spec,
            out_dir.to_str().unwrap(),
            &["--shard", &shard],
        ));
    }
    let out = acrl(&["merge", out_dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing shards: 1/3"));
    assert!(!out_dir.join("summary.json").exists());

    acrl_ok(&sweep_args(
        spec,
        out_dir.to_str().unwrap(),
        &["--shard", "1/3"],
    ));
    std::fs::remove_file(out_dir.join("shard-1-of-3/summary.json")).unwrap();
    let out = acrl(&["merge", out_dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not complete"));
    assert!(!out_dir.join("summary.json").exists());
}

/// A shard's journal holds only that shard's instances: a record of another
/// shard's instance is named as such, one past the sweep's last instance as
/// not in the sweep at all (whichever shard reads it).
#[test]
fn a_shard_journal_holding_an_instance_not_its_own_is_refused() {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(1000));
    let spec = spec.to_str().unwrap();
    let sharded = dir.path().join("sharded");
    let out = sharded.to_str().unwrap();
    acrl_ok(&sweep_args(spec, out, &["--shard", "0/3"]));
    let journal = sharded.join("shard-0-of-3").join("journal.jsonl");
    let records = journal_records(&journal);
    let held: Vec<u64> = records
        .iter()
        .map(|r| r["index"].as_u64().unwrap())
        .collect();
    let other = (0..60).find(|i| !held.contains(i)).unwrap();
    for (index, needle) in [
        (
            other,
            format!("instance {other}, which is not in shard 0/3"),
        ),
        (
            60,
            "instance 60, which is not in this sweep (60 instances)".into(),
        ),
    ] {
        let mut forged = records.clone();
        forged[0]["index"] = serde_json::Value::from(index);
        write_journal(&journal, &forged);
        assert_refused(&acrl(&sweep_args(spec, out, &["--shard", "0/3"])), &needle);
    }
}
