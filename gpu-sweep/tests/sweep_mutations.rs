//! A property over damaged and mixed-up results directories: whatever is
//! done to a finished sweep's journal, its `spec.toml` or its set of shards,
//! `acrl sweep` and `acrl merge` never panic, and never exit 0 with files
//! that differ from a clean run's.
//!
//! The mutations are the accidents a long sharded run meets: bytes flipped
//! or cut off (a torn write, a bad disk), lines lost, repeated or reordered,
//! lines from another sweep's journal or another shard's, an edited
//! `spec.toml`, a shard's files removed or a shard copied over another.
//! (A line forged with a recomputed checksum and a plausible result is out
//! of reach of any check short of rerunning it; see `admit.rs`.)

mod sweep_support;

use std::path::{Path, PathBuf};
use std::process::Output;

use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::TestRunner;
use sweep_support::*;

/// Clean runs, made once per test: the sweep whole, in three shards, and
/// another sweep (another seed) whose journal lines are spliced in. It is
/// owned by the test, not a static, so that its directory is removed when
/// the test ends (a static is never dropped).
struct Fixture {
    _dir: tempfile::TempDir,
    spec: PathBuf,
    clean: PathBuf,
    shards: PathBuf,
    foreign: Vec<String>,
}

const SHARDS: usize = 3;

fn fixture() -> Fixture {
    let dir = temp();
    let text = small_spec(1000);
    let spec = write_spec(dir.path(), "s.toml", &text);
    let other = write_spec(dir.path(), "o.toml", &text.replace("seed = 7", "seed = 8"));
    let run = |spec: &Path, out: &Path, extra: &[&str]| {
        acrl_ok(&sweep_args(
            spec.to_str().unwrap(),
            out.to_str().unwrap(),
            extra,
        ));
    };
    let clean = dir.path().join("clean");
    run(&spec, &clean, &[]);
    let shards = dir.path().join("shards");
    for k in 0..SHARDS {
        run(&spec, &shards, &["--shard", &format!("{k}/{SHARDS}")]);
    }
    let foreign_dir = dir.path().join("foreign");
    run(&other, &foreign_dir, &[]);
    let foreign = lines(&foreign_dir.join("journal.jsonl"));
    Fixture {
        _dir: dir,
        spec,
        clean,
        shards,
        foreign,
    }
}

/// The lines of `path`, newlines kept (empty if absent).
fn lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .split_inclusive('\n')
        .map(str::to_owned)
        .collect()
}

/// The instance of a journal line, if it parses.
fn index_of(line: &str) -> Option<u64> {
    let (_, json) = line.split_once(' ')?;
    serde_json::from_str::<serde_json::Value>(json).ok()?["index"].as_u64()
}

/// One thing done to a results directory.
#[derive(Clone, Debug)]
enum Mutation {
    FlipBit(Index, Index, u8),
    Truncate(Index, Index),
    DeleteLine(Index, Index),
    DuplicateLine(Index, Index),
    SwapLines(Index, Index, Index),
    SpliceForeign(Index, Index, Index),
    SpliceOtherShard(Index, Index, Index),
    EditSpec(Index),
    RemoveSummary(Index),
    RemoveShard(Index),
    CopyShardOver(Index, Index),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    use Mutation::*;
    let i = any::<Index>;
    prop_oneof![
        (i(), i(), 0u8..8).prop_map(|(f, p, b)| FlipBit(f, p, b)),
        (i(), i()).prop_map(|(f, p)| Truncate(f, p)),
        (i(), i()).prop_map(|(f, l)| DeleteLine(f, l)),
        (i(), i()).prop_map(|(f, l)| DuplicateLine(f, l)),
        (i(), i(), i()).prop_map(|(f, a, b)| SwapLines(f, a, b)),
        (i(), i(), i()).prop_map(|(f, l, o)| SpliceForeign(f, l, o)),
        (i(), i(), i()).prop_map(|(f, l, o)| SpliceOtherShard(f, l, o)),
        i().prop_map(EditSpec),
        i().prop_map(RemoveSummary),
        i().prop_map(RemoveShard),
        (i(), i()).prop_map(|(a, b)| CopyShardOver(a, b)),
    ]
}

/// The directories a mutation may touch: the sweep directory itself, or
/// its shards.
fn targets(root: &Path, sharded: bool) -> Vec<PathBuf> {
    if sharded {
        (0..SHARDS)
            .map(|k| root.join(format!("shard-{k}-of-{SHARDS}")))
            .collect()
    } else {
        vec![root.to_path_buf()]
    }
}

fn edit_lines(path: &Path, f: impl FnOnce(&mut Vec<String>)) {
    let mut l = lines(path);
    if l.is_empty() {
        return;
    }
    f(&mut l);
    std::fs::write(path, l.concat()).unwrap();
}

fn apply(m: &Mutation, root: &Path, sharded: bool, foreign: &[String]) {
    use Mutation::*;
    let dirs = targets(root, sharded);
    let pick = |i: &Index| &dirs[i.index(dirs.len())];
    let journal = |i: &Index| pick(i).join("journal.jsonl");
    match m {
        FlipBit(f, p, bit) => flip_bit(&journal(f), |n| p.index(n), *bit),
        Truncate(f, p) => truncate(&journal(f), |n| p.index(n)),
        DeleteLine(f, l) => edit_lines(&journal(f), |v| {
            v.remove(l.index(v.len()));
        }),
        DuplicateLine(f, l) => edit_lines(&journal(f), |v| {
            let line = v[l.index(v.len())].clone();
            v.push(line);
        }),
        SwapLines(f, a, b) => edit_lines(&journal(f), |v| {
            let (a, b) = (a.index(v.len()), b.index(v.len()));
            v.swap(a, b);
        }),
        SpliceForeign(f, l, o) => edit_lines(&journal(f), |v| {
            // The other sweep's record of the same instance, if the line is
            // whole, else any of its lines.
            let at = l.index(v.len());
            let same = index_of(&v[at])
                .and_then(|i| foreign.iter().find(|line| index_of(line) == Some(i)));
            v[at] = same.unwrap_or(&foreign[o.index(foreign.len())]).clone();
        }),
        SpliceOtherShard(f, l, o) => {
            let donor = lines(&journal(o));
            if !donor.is_empty() {
                let line = donor[l.index(donor.len())].clone();
                edit_lines(&journal(f), |v| v.push(line));
            }
        }
        EditSpec(f) => {
            let path = pick(f).join("spec.toml");
            if let Ok(text) = std::fs::read_to_string(&path) {
                std::fs::write(&path, text.replace("steps = 1000", "steps = 2000")).unwrap();
            }
        }
        RemoveSummary(f) => {
            let _ = std::fs::remove_file(pick(f).join("summary.json"));
        }
        RemoveShard(f) if sharded => {
            let _ = std::fs::remove_dir_all(pick(f));
        }
        CopyShardOver(a, b) if sharded => {
            let (from, to) = (pick(a).clone(), pick(b).clone());
            if from != to && from.exists() {
                let _ = std::fs::remove_dir_all(&to);
                copy_dir(&from, &to);
            }
        }
        RemoveShard(_) | CopyShardOver(..) => {}
    }
}

/// Checks that `out` did not panic; returns whether it succeeded.
fn no_panic(what: &str, out: &Output) -> bool {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.code().is_some()
            && out.status.code() != Some(101)
            && !stderr.contains("panicked"),
        "{what}: {}: {stderr}",
        out.status
    );
    if !out.status.success() {
        assert!(!stderr.trim().is_empty(), "{what} failed without a message");
    }
    out.status.success()
}

/// Whether `dir`'s result files are byte for byte the clean run's.
fn same_as_clean(dir: &Path, clean: &Path) -> Result<(), String> {
    for name in RESULT_FILES {
        let a = std::fs::read(dir.join(name)).map_err(|e| format!("{name}: {e}"))?;
        let b = std::fs::read(clean.join(name)).unwrap();
        if a != b {
            return Err(format!("{name} differs from the clean run's"));
        }
    }
    Ok(())
}

#[test]
fn damaged_directories_never_pass_for_complete() {
    let fx = fixture();
    let mut runner = TestRunner::new(ProptestConfig {
        cases: 96,
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    let cases = (
        any::<bool>(),
        any::<bool>(),
        prop::collection::vec(mutation(), 1..=3),
    );
    let result = runner.run(&cases, |(sharded, resume_shards, mutations)| {
        let work = temp();
        let root = work.path().join("sweep");
        copy_dir(if sharded { &fx.shards } else { &fx.clean }, &root);
        for m in &mutations {
            apply(m, &root, sharded, &fx.foreign);
        }
        let spec = fx.spec.to_str().unwrap();
        let out = root.to_str().unwrap();
        if sharded {
            if resume_shards {
                for k in 0..SHARDS {
                    let shard = format!("{k}/{SHARDS}");
                    no_panic(
                        "acrl sweep --shard",
                        &acrl(&sweep_args(spec, out, &["--shard", &shard])),
                    );
                }
            }
            if no_panic("acrl merge", &acrl(&["merge", out])) {
                prop_assert_eq!(
                    same_as_clean(&root, &fx.clean),
                    Ok(()),
                    "merge exited 0 after {:?}",
                    mutations
                );
            }
        } else if no_panic("acrl sweep", &acrl(&sweep_args(spec, out, &[]))) {
            prop_assert_eq!(
                same_as_clean(&root, &fx.clean),
                Ok(()),
                "sweep exited 0 after {:?}",
                mutations
            );
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}
