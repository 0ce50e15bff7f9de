//! `acrl verify`: a deliberate edit that passes every other check — a
//! compact row rewritten with its digest recomputed, a journal line forged
//! with its checksum and the sweep's files rewritten from it — is found by
//! rerunning; `--all` always finds it, and `--sample` finds it exactly when
//! the seeded sample holds it, as often as the stated probability says.

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

use acrl_gpu_sweep::report::compact;
use acrl_gpu_sweep::report::verify;

mod sweep_support;

use sweep_support::{
    FIVE_ALGORITHMS, acrl, acrl_ok, assert_refused, journal_records, sweep_args, sweep_whole, temp,
    write_journal,
};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The sweep of `FIVE_ALGORITHMS` (144 instances) in `tmp/sweep`.
fn swept(tmp: &Path) -> PathBuf {
    sweep_whole(tmp, "sweep", FIVE_ALGORITHMS).1
}

fn gunzip(path: &Path) -> String {
    let mut t = String::new();
    flate2::read::GzDecoder::new(fs::File::open(path).unwrap())
        .read_to_string(&mut t)
        .unwrap();
    t
}

fn verify_args<'a>(dir: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["verify", s(dir), "--threads", "2", "--no-progress"];
    v.extend_from_slice(extra);
    v
}

/// An instance that no finding compares (not in the always-rerun set).
fn uncompared(dir: &Path) -> u64 {
    let c = compact::read(dir).unwrap();
    let (always, _) = verify::choose(&c, Some(0), 0);
    (0..c.instances())
        .rev()
        .find(|i| !always.contains(i))
        .unwrap()
}

/// Rewrites instance `i`'s row of the compact results in `dir` with a
/// `curve_final` no run gave, recomputing the digest: a deliberate edit.
fn alter_row(dir: &Path, i: u64) {
    let file = dir.join("shard-0-of-1.csv.gz");
    let text = gunzip(&file);
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            let mut cells: Vec<String> = l.split(',').map(String::from).collect();
            if cells.get(1).map(String::as_str) == Some(&i.to_string()) {
                cells[9] = "0.123".into();
            }
            cells.join(",")
        })
        .collect();
    let altered = lines.join("\n") + "\n";
    assert_ne!(altered, text, "instance {i} not found");
    fs::write(&file, compact::gzip(&altered)).unwrap();
}

#[test]
fn an_altered_row_passes_the_report_and_is_found_by_verify_all() {
    let tmp = temp();
    let sweep = swept(tmp.path());
    let results = tmp.path().join("results");
    acrl_ok(&["compact", s(&sweep), "--into", s(&results)]);
    let out = acrl_ok(&verify_args(&results, &["--all"]));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("144 of 144 instances rerun") && stdout.contains("144 agree bit for bit"),
        "{stdout}"
    );

    let i = uncompared(&results);
    alter_row(&results, i);
    // Not a row the report reruns: the report cannot see the edit.
    acrl_ok(&[
        "report",
        s(&results),
        "--out",
        s(&tmp.path().join("r")),
        "--threads",
        "2",
        "--no-progress",
    ]);
    let out = acrl(&verify_args(&results, &["--all"]));
    let e = assert_refused(&out, "1 of 144 rerun instances differ from their rows");
    assert_eq!(out.status.code(), Some(2));
    assert!(
        e.contains(&format!("instance {i} (")) && e.contains(",0.123\n"),
        "{e}"
    );
}

#[test]
fn a_sample_finds_an_altered_row_exactly_when_it_holds_it() {
    let tmp = temp();
    let sweep = swept(tmp.path());
    let results = tmp.path().join("results");
    acrl_ok(&["compact", s(&sweep), "--into", s(&results)]);
    let i = uncompared(&results);
    alter_row(&results, i);
    let c = compact::read(&results).unwrap();
    let n = 21;
    let (always, _) = verify::choose(&c, Some(n), 0);
    let others = c.instances() - always.len() as u64;
    let seeds = 40;
    let mut found = 0;
    let mut times = std::collections::BTreeMap::<u64, u64>::new();
    for seed in 0..seeds {
        let seed_text = seed.to_string();
        let n_text = n.to_string();
        let out = acrl(&verify_args(
            &results,
            &["--sample", &n_text, "--seed", &seed_text],
        ));
        let (_, picked) = verify::choose(&c, Some(n), seed);
        let holds = picked.contains(&i);
        assert_eq!(
            out.status.code(),
            Some(if holds { 2 } else { 0 }),
            "seed {seed}: the sample {} instance {i}: {}",
            if holds { "holds" } else { "does not hold" },
            String::from_utf8_lossy(&out.stderr)
        );
        found += u64::from(holds);
        // The sample is uniform over the others, n of them.
        assert_eq!(picked.len() as u64, n);
        assert!(picked.iter().all(|p| !always.contains(p)));
        for &p in &picked {
            *times.entry(p).or_default() += 1;
        }
    }
    // Each of the others is drawn about seeds × n / others = 10 times: every
    // one of them at least once, none more than three times that.
    assert_eq!(
        times.len() as u64,
        others,
        "not every instance was ever drawn"
    );
    let expected = seeds * n / others;
    assert!(times.values().all(|&t| t <= 3 * expected), "{times:?}");
    // One altered row in `others` is seen with probability n / others per
    // seed: 40 seeds find it about 40 n / others times; a binomial count
    // this far out (beyond ±4.5 standard deviations) would mean the sample
    // is not uniform.
    let p = n as f64 / others as f64;
    let mean = seeds as f64 * p;
    let sd = (seeds as f64 * p * (1.0 - p)).sqrt();
    assert!(
        (found as f64 - mean).abs() <= 4.5 * sd,
        "found {found} times in {seeds}, expected about {mean:.1} (p = {p:.3})"
    );
    assert!(
        (verify::miss_probability(others, 1, n) - (1.0 - p)).abs() < 1e-12,
        "the stated probability is the sample's"
    );
}

#[test]
fn a_forged_journal_line_is_found_in_a_sweep_directory() {
    let tmp = temp();
    let sweep = swept(tmp.path());
    acrl_ok(&verify_args(&sweep, &["--all"]));
    // A line forged with its checksum, and the sweep's files written
    // afresh from it: everything but a rerun agrees with the forgery.
    let journal = sweep.join("journal.jsonl");
    let mut records = journal_records(&journal);
    let forged = records
        .iter_mut()
        .find(|r| r["diverged"].is_null() && r["index"].as_u64().unwrap() > 100)
        .unwrap();
    let index = forged["index"].as_u64().unwrap();
    forged["bins"][0] = serde_json::json!(0.5);
    write_journal(&journal, &records);
    fs::remove_file(sweep.join("summary.json")).unwrap();
    let spec = tmp.path().join("sweep.toml");
    acrl_ok(&sweep_args(s(&spec), s(&sweep), &[]));
    acrl_ok(&["report", s(&sweep), "--out", s(&tmp.path().join("r"))]);
    let out = acrl(&verify_args(&sweep, &["--all"]));
    let e = assert_refused(&out, "journal.jsonl: instance");
    assert!(e.contains(&format!("instance {index} (")), "{e}");
}

#[test]
fn verify_refuses_what_it_cannot_check() {
    let tmp = temp();
    let out = acrl(&verify_args(tmp.path(), &[]));
    assert_refused(&out, "holds neither compact results");
    let out = acrl(&verify_args(tmp.path(), &["--all", "--sample", "3"]));
    assert_eq!(out.status.code(), Some(2));
    let out = acrl(&verify_args(tmp.path(), &["--threads", "0"]));
    assert_refused(&out, "--threads");
}
