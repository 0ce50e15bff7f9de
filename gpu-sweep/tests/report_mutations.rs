//! A property over damaged results read by `acrl report` and `acrl
//! compact`: whatever accident befalls a finished sweep directory (its
//! CSVs, `summary.json`, `spec.toml`, journal) or a compact results
//! directory (its gzipped shards, `spec.toml`), the commands never panic or
//! abort, and never exit 0 with a report, or compact rows, other than the
//! clean directory's (but for report.md quoting a spec.toml laid out
//! otherwise, when it is still the same spec: a spec's fingerprint is of
//! its parsed values).
//!
//! The accidents are bytes flipped or cut off, lines lost, repeated or
//! reordered, one cell changed, a file removed, `spec.toml` edited (alone,
//! or with `summary.json`'s fingerprint made to match it), and a compact
//! shard edited and recompressed by another tool. (A row rewritten with its
//! digest recomputed is a deliberate edit, out of reach of anything short
//! of rerunning it: `acrl verify`, report_verify.rs.)

mod sweep_support;

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Output;

use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::TestRunner;
use sweep_support::*;

/// The files a report is judged by.
const REPORT_FILES: [&str; 3] = ["report.md", "scores.csv", "findings.json"];

/// The clean directories, and what the commands make of them.
struct Fixture {
    _dir: tempfile::TempDir,
    sweep: PathBuf,
    sweep_report: PathBuf,
    sweep_compact: Vec<u8>,
    compact: PathBuf,
    compact_report: PathBuf,
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn report(dir: &Path, out: &Path, compact: bool) -> Output {
    let mut args = vec![
        "report",
        s(dir),
        "--out",
        s(out),
        "--source-label",
        "results",
        "--no-progress",
    ];
    if compact {
        args.extend(["--threads", "2"]);
    }
    acrl(&args)
}

fn fixture() -> Fixture {
    let dir = temp();
    let spec = write_spec(dir.path(), "s.toml", &small_spec(1000));
    let sweep = dir.path().join("sweep");
    acrl_ok(&sweep_args(s(&spec), s(&sweep), &["--threads", "2"]));
    let shards = dir.path().join("shards");
    for k in 0..3 {
        let shard = format!("{k}/3");
        acrl_ok(&sweep_args(s(&spec), s(&shards), &["--shard", &shard]));
    }
    let compact = dir.path().join("compact");
    acrl_ok(&["compact", s(&shards), "--into", s(&compact)]);
    let whole = dir.path().join("whole");
    acrl_ok(&["compact", s(&sweep), "--into", s(&whole)]);
    let sweep_compact = std::fs::read(whole.join("shard-0-of-1.csv.gz")).unwrap();
    let sweep_report = dir.path().join("sweep-report");
    assert!(report(&sweep, &sweep_report, false).status.success());
    let compact_report = dir.path().join("compact-report");
    assert!(report(&compact, &compact_report, true).status.success());
    Fixture {
        _dir: dir,
        sweep,
        sweep_report,
        sweep_compact,
        compact,
        compact_report,
    }
}

/// One accident.
#[derive(Clone, Debug)]
enum Mutation {
    FlipBit(Index, Index, u8),
    Truncate(Index, Index),
    DeleteLine(Index, Index),
    DuplicateLine(Index, Index),
    SwapLines(Index, Index, Index),
    EditCell(Index, Index, Index, u8),
    Remove(Index),
    EditSpec(bool),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    use Mutation::*;
    let i = any::<Index>;
    prop_oneof![
        1 => (i(), i(), 0u8..8).prop_map(|(f, p, b)| FlipBit(f, p, b)),
        1 => (i(), i()).prop_map(|(f, p)| Truncate(f, p)),
        1 => (i(), i()).prop_map(|(f, l)| DeleteLine(f, l)),
        1 => (i(), i()).prop_map(|(f, l)| DuplicateLine(f, l)),
        1 => (i(), i(), i()).prop_map(|(f, a, b)| SwapLines(f, a, b)),
        6 => (i(), i(), i(), any::<u8>()).prop_map(|(f, l, c, d)| EditCell(f, l, c, d)),
        1 => i().prop_map(Remove),
        1 => any::<bool>().prop_map(EditSpec),
    ]
}

/// The files of `dir` an accident may touch.
fn files(dir: &Path, compact: bool) -> Vec<PathBuf> {
    let names: Vec<String> = if compact {
        (0..3)
            .map(|k| format!("shard-{k}-of-3.csv.gz"))
            .chain(["spec.toml".into()])
            .collect()
    } else {
        [
            "configs.csv",
            "instances.csv",
            "curves.csv",
            "summary.json",
            "journal.jsonl",
            "spec.toml",
        ]
        .map(String::from)
        .to_vec()
    };
    names.iter().map(|n| dir.join(n)).collect()
}

fn gunzip(bytes: &[u8]) -> Option<String> {
    let mut t = String::new();
    flate2::read::GzDecoder::new(bytes)
        .read_to_string(&mut t)
        .ok()?;
    Some(t)
}

/// `text` gzipped by another tool (no digest in the header).
fn plain_gzip(text: &str) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    e.write_all(text.as_bytes()).unwrap();
    e.finish().unwrap()
}

/// Edits the lines of `path` (decompressed and recompressed by another tool
/// if it is gzipped).
fn edit_lines(path: &Path, f: impl FnOnce(&mut Vec<String>)) {
    let Ok(bytes) = std::fs::read(path) else {
        return;
    };
    let gz = path.extension().is_some_and(|e| e == "gz");
    let Some(text) = (if gz {
        gunzip(&bytes)
    } else {
        String::from_utf8(bytes).ok()
    }) else {
        return;
    };
    let mut l: Vec<String> = text.split_inclusive('\n').map(str::to_owned).collect();
    if l.is_empty() {
        return;
    }
    f(&mut l);
    let text = l.concat();
    if gz {
        std::fs::write(path, plain_gzip(&text)).unwrap();
    } else {
        std::fs::write(path, text).unwrap();
    }
}

fn apply(m: &Mutation, dir: &Path, compact: bool) {
    use Mutation::*;
    let files = files(dir, compact);
    let pick = |i: &Index| files[i.index(files.len())].clone();
    match m {
        FlipBit(f, p, bit) => flip_bit(&pick(f), |n| p.index(n), *bit),
        Truncate(f, p) => truncate(&pick(f), |n| p.index(n)),
        DeleteLine(f, l) => edit_lines(&pick(f), |v| {
            v.remove(l.index(v.len()));
        }),
        DuplicateLine(f, l) => edit_lines(&pick(f), |v| {
            let line = v[l.index(v.len())].clone();
            v.push(line);
        }),
        SwapLines(f, a, b) => edit_lines(&pick(f), |v| {
            let (a, b) = (a.index(v.len()), b.index(v.len()));
            v.swap(a, b);
        }),
        EditCell(f, l, c, digit) => edit_lines(&pick(f), |v| {
            // One digit of one cell (of any column alike): the kind of edit
            // a hand or a script makes.
            let at = l.index(v.len());
            let mut cells: Vec<String> = v[at].split(',').map(str::to_owned).collect();
            let k = c.index(cells.len());
            let digits: Vec<usize> = cells[k]
                .char_indices()
                .filter(|(_, ch)| ch.is_ascii_digit())
                .map(|(i, _)| i)
                .collect();
            if let Some(&d) = digits.get(usize::from(*digit) % digits.len().max(1)) {
                let old = cells[k].as_bytes()[d] - b'0';
                let new = (old + 1 + digit % 9) % 10;
                cells[k].replace_range(d..d + 1, &new.to_string());
                v[at] = cells.join(",");
            }
        }),
        Remove(f) => {
            let _ = std::fs::remove_file(pick(f));
        }
        EditSpec(with_summary) => {
            let path = dir.join("spec.toml");
            let Ok(text) = std::fs::read_to_string(&path) else {
                return;
            };
            let edited = text.replace("seed = 7", "seed = 8");
            std::fs::write(&path, &edited).unwrap();
            let summary = dir.join("summary.json");
            // (A spec an earlier accident broke has no fingerprint to match.)
            if *with_summary
                && let Ok(t) = std::fs::read_to_string(&summary)
                && let (Some(old), Some(new)) =
                    (spec_fingerprint_of(&text), spec_fingerprint_of(&edited))
            {
                std::fs::write(&summary, t.replace(&old, &new)).unwrap();
            }
        }
    }
}

/// Checks that `out` did not panic or abort; returns whether it succeeded.
fn no_panic(what: &str, out: &Output) -> bool {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        matches!(out.status.code(), Some(0..=2)) && !stderr.contains("panicked"),
        "{what}: {}: {stderr}",
        out.status
    );
    if !out.status.success() {
        assert!(!stderr.trim().is_empty(), "{what} failed without a message");
    }
    out.status.success()
}

/// Checks the report in `out` against the clean one in `clean`, made from
/// the results whose spec.toml was `clean_spec`: the same bytes, except that
/// report.md quotes the spec.toml the results now have, `spec_now`, which
/// may be laid out otherwise (two keys swapped, a blank line more) if it is
/// the same spec: its fingerprint, of the parsed spec, unchanged.
fn same_report(out: &Path, clean: &Path, clean_spec: &str, spec_now: &str) -> Result<(), String> {
    for name in REPORT_FILES {
        let a = std::fs::read(out.join(name)).map_err(|e| format!("{name}: {e}"))?;
        let mut want = std::fs::read(clean.join(name)).unwrap();
        if name == "report.md" && spec_now != clean_spec {
            if spec_fingerprint_of(spec_now) != spec_fingerprint_of(clean_spec) {
                return Err(format!("reported on another spec:\n{spec_now}"));
            }
            let quote = |t: &str| format!("```toml\n{}\n```", t.trim_end());
            let text = String::from_utf8(want).unwrap();
            assert_eq!(text.matches(&quote(clean_spec)).count(), 1);
            want = text
                .replace(&quote(clean_spec), &quote(spec_now))
                .into_bytes();
        }
        if a != want {
            return Err(format!("{name} differs from the clean report's"));
        }
    }
    Ok(())
}

#[test]
fn damaged_results_never_report_as_anything_but_the_clean_results() {
    let fx = fixture();
    let mut runner = TestRunner::new(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    let cases = (any::<bool>(), prop::collection::vec(mutation(), 1..=2));
    let passed = std::cell::Cell::new(0);
    let result = runner.run(&cases, |(compact, mutations)| {
        let work = temp();
        let dir = work.path().join("results");
        copy_dir(if compact { &fx.compact } else { &fx.sweep }, &dir);
        for m in &mutations {
            apply(m, &dir, compact);
        }
        let out = work.path().join("report");
        if no_panic("acrl report", &report(&dir, &out, compact)) {
            let clean = if compact {
                &fx.compact_report
            } else {
                &fx.sweep_report
            };
            passed.set(passed.get() + 1);
            let spec_at = |d: &Path| std::fs::read_to_string(d.join("spec.toml")).unwrap();
            let clean_dir = if compact { &fx.compact } else { &fx.sweep };
            prop_assert_eq!(
                same_report(&out, clean, &spec_at(clean_dir), &spec_at(&dir)),
                Ok(()),
                "report exited 0 after {:?}",
                mutations
            );
        }
        if !compact {
            let into = work.path().join("compact");
            let out = acrl(&["compact", s(&dir), "--into", s(&into)]);
            if no_panic("acrl compact", &out) {
                prop_assert!(
                    std::fs::read(into.join("shard-0-of-1.csv.gz"))
                        .ok()
                        .as_ref()
                        == Some(&fx.sweep_compact),
                    "compact exited 0 with other rows after {:?}",
                    mutations
                );
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    eprintln!(
        "{} of 256 damaged directories reported (as the clean ones)",
        passed.get()
    );
}
