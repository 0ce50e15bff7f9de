//! `acrl sweep --plan`: the counts, a pilot that measures what the instances
//! really do, the journal's finished instances left out, nothing written.

mod sweep_support;

use sweep_support::*;

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn a_plan_counts_the_sweep_runs_a_pilot_and_writes_nothing() {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(1000));
    let out_dir = dir.path().join("out");
    let out = acrl_ok(&sweep_args(
        spec.to_str().unwrap(),
        out_dir.to_str().unwrap(),
        &["--plan", "--pilot-seconds", "1"],
    ));
    let text = stdout(&out);
    // small_spec: A 1·2·1·2 = 4 configs, AC and INAC 2·2·1·2 = 8 each, 3 runs.
    assert!(
        text.contains("20 configs (A 4, AC 8, INAC 8) × 3 runs = 60 instances"),
        "{text}"
    );
    assert!(
        text.contains("to run: 60 instances of the whole sweep"),
        "{text}"
    );
    assert!(text.contains("at most 6.000e4 instance-steps"), "{text}");
    assert!(!out_dir.exists(), "--plan created {}", out_dir.display());

    // The pilot fits every instance of so small a sweep in its budget, so
    // its count of steps is the sweep's own: what the runs did (a quarter
    // or more diverge), not what the spec allows.
    assert!(text.contains("pilot: 60 instances"), "{text}");
    acrl_ok(&sweep_args(
        spec.to_str().unwrap(),
        out_dir.to_str().unwrap(),
        &[],
    ));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    let steps = summary["instance_steps"].as_u64().unwrap();
    let diverged = summary["diverged"].as_u64().unwrap();
    assert!(steps < 60_000 && diverged > 0, "{summary}");
    let want = format!(
        "mean {:.0} steps per instance (± 0.0 %), {:.0} % diverged",
        steps as f64 / 60.0,
        100.0 * diverged as f64 / 60.0
    );
    assert!(text.contains(&want), "no `{want}` in {text}");
    let want = format!("estimate: {:.3e} instance-steps", steps as f64);
    assert!(text.contains(&want), "no `{want}` in {text}");
}

#[test]
fn a_plan_leaves_out_what_the_journal_holds_and_plans_shards() {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(1000));
    let spec = spec.to_str().unwrap();
    let out_dir = dir.path().join("out");
    let out = out_dir.to_str().unwrap();
    acrl_ok(&sweep_args(spec, out, &[]));
    // An interrupted sweep: 25 of its 60 instances in the journal, no final
    // files.
    let journal = out_dir.join("journal.jsonl");
    let records = journal_records(&journal);
    write_journal(&journal, &records[..25]);
    for f in ["summary.json", "instances.csv", "curves.csv", "configs.csv"] {
        let _ = std::fs::remove_file(out_dir.join(f));
    }
    let before = std::fs::read(&journal).unwrap();
    let text = stdout(&acrl_ok(&sweep_args(
        spec,
        out,
        &["--plan", "--pilot-seconds", "0.5"],
    )));
    assert!(
        text.contains("to run: 35 instances of the whole sweep (25 already done in"),
        "{text}"
    );
    assert!(text.contains("at most 3.500e4 instance-steps"), "{text}");
    assert_eq!(
        std::fs::read(&journal).unwrap(),
        before,
        "--plan touched the journal"
    );

    // A shard: 60 instances round robin over 4 shards, 15 each.
    let text = stdout(&acrl_ok(&sweep_args(
        spec,
        out,
        &["--plan", "--shard", "1/4", "--pilot-seconds", "0.5"],
    )));
    assert!(
        text.contains("to run: 15 instances of shard 1/4 (0 already done"),
        "{text}"
    );
    assert!(!out_dir.join("shard-1-of-4").exists());

    // A finished shard leaves nothing to run.
    acrl_ok(&sweep_args(spec, out, &["--shard", "1/4"]));
    let text = stdout(&acrl_ok(&sweep_args(
        spec,
        out,
        &["--plan", "--shard", "1/4"],
    )));
    assert!(
        text.contains("to run: 0 instances") && text.contains("nothing to run"),
        "{text}"
    );
}

#[test]
fn a_plan_refuses_bad_flags_and_damaged_journals() {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(500));
    let spec = spec.to_str().unwrap();
    let out_dir = dir.path().join("out");
    let out = out_dir.to_str().unwrap();
    for bad in ["0", "-1", "inf", "NaN", "soon"] {
        assert_refused(
            &acrl(&sweep_args(spec, out, &["--plan", "--pilot-seconds", bad])),
            "--pilot-seconds",
        );
    }
    assert_refused(
        &acrl(&sweep_args(spec, out, &["--pilot-seconds", "5"])),
        "--plan",
    );
    acrl_ok(&sweep_args(spec, out, &[]));
    let journal = out_dir.join("journal.jsonl");
    let mut text = std::fs::read_to_string(&journal).unwrap();
    text.insert_str(0, "0000000000000000 {\"not\": \"a record\"}\n");
    std::fs::write(&journal, text).unwrap();
    assert_refused(&acrl(&sweep_args(spec, out, &["--plan"])), "journal.jsonl");
}

/// `--pilot-instances N` runs the same N instances at every call, evenly
/// spaced (the middle of each of N equal stretches of the instances to
/// run, moved on by one): two plans give the same steps, and those are the
/// steps the sweep's own run of those instances took.
#[test]
fn a_pilot_of_a_fixed_size_runs_the_same_instances_every_time() {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(1000));
    let spec = spec.to_str().unwrap();
    let out_dir = dir.path().join("out");
    let out = out_dir.to_str().unwrap();
    let plan = || {
        stdout(&acrl_ok(&sweep_args(
            spec,
            out,
            &["--plan", "--pilot-instances", "7"],
        )))
    };
    let steps_line = |text: &str| {
        let at = text
            .find("mean ")
            .unwrap_or_else(|| panic!("no mean in {text}"));
        text[at..]
            .split(" steps per instance")
            .next()
            .unwrap()
            .to_string()
    };
    let (first, second) = (plan(), plan());
    assert!(first.contains("pilot: 7 instances"), "{first}");
    assert_eq!(steps_line(&first), steps_line(&second), "{first}\n{second}");

    acrl_ok(&sweep_args(spec, out, &[]));
    let steps_of: std::collections::BTreeMap<u64, u64> =
        journal_records(&out_dir.join("journal.jsonl"))
            .iter()
            .map(|r| (r["index"].as_u64().unwrap(), r["steps"].as_u64().unwrap()))
            .collect();
    assert_eq!(steps_of.len(), 60);
    let stride = 60.0 / 7.0;
    let sample: Vec<u64> = (0..7)
        .map(|j| ((j as f64 + 0.5) * stride) as u64 + 1)
        .collect();
    let mean = sample.iter().map(|i| steps_of[i] as f64).sum::<f64>() / 7.0;
    assert_eq!(steps_line(&first), format!("mean {mean:.0}"), "{first}");
    // Not every instance takes the same steps here, so a different sample
    // would show.
    let all: Vec<u64> = steps_of.values().copied().collect();
    assert!(all.iter().any(|&s| s != all[0]));
}

#[test]
fn a_pilot_size_is_a_count_of_two_or_more_and_not_a_budget_too() {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(500));
    let spec = spec.to_str().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    for bad in ["0", "1", "-3", "2.5", "many"] {
        assert_refused(
            &acrl(&sweep_args(
                spec,
                out,
                &["--plan", "--pilot-instances", bad],
            )),
            "--pilot-instances",
        );
    }
    assert_refused(
        &acrl(&sweep_args(
            spec,
            out,
            &["--plan", "--pilot-instances", "5", "--pilot-seconds", "1"],
        )),
        "--pilot-seconds",
    );
    assert_refused(
        &acrl(&sweep_args(spec, out, &["--pilot-instances", "5"])),
        "--plan",
    );
}

/// A directory holding another spec's results is refused by `--plan` as by
/// the sweep itself, in the same words and with exit status 2: a directory
/// whose `spec.toml` is another spec's had its journal counted as this
/// spec's work done ("60 already done") while the sweep refused it. So is a
/// journal with no `spec.toml`. Nothing is written.
#[test]
fn a_plan_refuses_a_directory_of_another_spec_as_the_sweep_does() {
    let dir = temp();
    let ran_text = small_spec(1000);
    let other_text = ran_text.replace("seed = 7", "seed = 8");
    let ran = write_spec(dir.path(), "ran.toml", &ran_text);
    let other = write_spec(dir.path(), "other.toml", &other_text);
    let (ran, other) = (ran.to_str().unwrap(), other.to_str().unwrap());
    let out_dir = dir.path().join("out");
    let out = out_dir.to_str().unwrap();
    acrl_ok(&sweep_args(ran, out, &[]));
    let journal = out_dir.join("journal.jsonl");
    let before = std::fs::read(&journal).unwrap();

    let needle = "holds the results of a different spec";
    let refused_alike = |spec: &str| {
        let plan = acrl(&sweep_args(
            spec,
            out,
            &["--plan", "--pilot-seconds", "0.5"],
        ));
        let plan_err = assert_refused(&plan, needle);
        assert_eq!(plan.status.code(), Some(2), "{plan_err}");
        let sweep = acrl(&sweep_args(spec, out, &[]));
        let sweep_err = assert_refused(&sweep, needle);
        assert_eq!(plan_err, sweep_err);
        assert_eq!(std::fs::read(&journal).unwrap(), before);
    };
    // Another spec given for this directory…
    refused_alike(other);
    // …and this directory's spec.toml replaced by another's, the journal's
    // records still this spec's.
    std::fs::write(out_dir.join("spec.toml"), &other_text).unwrap();
    refused_alike(ran);

    // With its own spec.toml back, the spec that ran plans: nothing to run.
    std::fs::write(out_dir.join("spec.toml"), &ran_text).unwrap();
    let text = stdout(&acrl_ok(&sweep_args(ran, out, &["--plan"])));
    assert!(text.contains("(60 already done in"), "{text}");

    std::fs::remove_file(out_dir.join("spec.toml")).unwrap();
    let plan = acrl(&sweep_args(ran, out, &["--plan"]));
    let err = assert_refused(&plan, "has a journal but no spec.toml");
    assert_eq!(plan.status.code(), Some(2), "{err}");
}

/// `--pilot-seconds` bounds the pilot even when one instance alone takes
/// longer: of 5·10⁶-step instances the pilot ran 64 whole ones (a minute
/// or more for a budget of 1 s); now it runs a prefix of each, says so, and
/// estimates the whole from it. Checked by what the plan says it sampled,
/// not by the clock.
#[test]
fn a_pilot_of_long_instances_runs_a_prefix_of_each_within_its_budget() {
    let dir = temp();
    let text = small_spec(5_000_000)
        .replace(
            r#"algorithms = ["A", "AC", "INAC"]"#,
            r#"algorithms = ["AC-S"]"#,
        )
        .replace("runs = 3", "runs = 60")
        .replace("alpha_v = [0.1, 0.5]", "alpha_v = [0.1]")
        .replace("alpha_u = [0.005, 0.5]", "alpha_u = [0.005]")
        .replace("tau = [1, 4]", "tau = [4]")
        .replace("bin_steps = 500", "bin_steps = 10000");
    let spec = write_spec(dir.path(), "long.toml", &text);
    let out_dir = dir.path().join("out");
    let out = acrl_ok(&sweep_args(
        spec.to_str().unwrap(),
        out_dir.to_str().unwrap(),
        &["--plan", "--pilot-seconds", "1"],
    ));
    let text = stdout(&out);
    assert!(
        text.contains("1 configs (AC-S 1) × 60 runs = 60 instances"),
        "{text}"
    );
    let pilot = text
        .lines()
        .find(|l| l.starts_with("pilot: "))
        .unwrap_or_else(|| panic!("no pilot line in {text}"));
    let prefix: u64 = pilot
        .strip_prefix("pilot: the first ")
        .and_then(|rest| rest.split(" steps of 48 instances on ").next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no prefix of 48 instances in `{pilot}`"));
    assert!((10_000..5_000_000).contains(&prefix), "{pilot}");
    let sampled: u64 = pilot
        .split("): ")
        .nth(1)
        .and_then(|rest| rest.split(" instance-steps sampled").next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no count of steps sampled in `{pilot}`"));
    assert!(sampled <= 48 * prefix && sampled > 0, "{pilot}");
    assert!(pilot.contains("counted as running to the end"), "{pilot}");
    // The estimate is of whole instances: more steps than the prefixes ran.
    let estimate: f64 = text
        .split("estimate: ")
        .nth(1)
        .and_then(|rest| rest.split(" instance-steps").next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no estimate in {text}"));
    assert!(estimate > 60.0 * prefix as f64 && estimate <= 3e8, "{text}");
    assert!(!out_dir.exists());
}
