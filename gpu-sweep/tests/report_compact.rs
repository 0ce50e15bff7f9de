//! `acrl compact` and `acrl report` on compact results: a sharded sweep kept
//! as one small file per shard reports exactly what the merged sweep
//! reports (the best configurations' curves rerun and checked bit for bit),
//! the files are the same bytes whoever makes them, and damaged, forged,
//! missing or foreign results are refused with a message naming them.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use flate2::Compression;
use flate2::read::GzDecoder;
use flate2::write::GzEncoder;

mod sweep_support;

use sweep_support::{FIVE_ALGORITHMS, acrl, acrl_ok, assert_refused, temp};

/// All five algorithms; α_u = 5 diverges.
const PENDULUM: &str = FIVE_ALGORITHMS;

/// Mountain car, episodes cut short by divergence at α_u = 5.
const MOUNTAIN_CAR: &str = r#"task = "mountain-car"
algorithms = ["AC", "INAC"]
runs = 3
seed = 3
precision = "f32"

[length]
episodes = 2

[grid]
alpha_v = [0.5]
alpha_u = [0.01, 5.0]
tau = [1, 4]
"#;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Sweeps `spec` in `shards` shards under `tmp/sweep`; returns that directory.
fn sharded(tmp: &Path, spec: &str, shards: u64) -> PathBuf {
    let spec_path = tmp.join("spec.toml");
    fs::write(&spec_path, spec).unwrap();
    let dir = tmp.join("sweep");
    for k in 0..shards {
        acrl_ok(&[
            "sweep",
            s(&spec_path),
            "--backend",
            "cpu",
            "--threads",
            "2",
            "--out",
            s(&dir),
            "--shard",
            &format!("{k}/{shards}"),
            "--no-progress",
        ]);
    }
    dir
}

/// `acrl report DIR --out OUT`; `--threads 2` for compact results (the
/// reruns), refused on a sweep directory without `--confirm`.
fn report(dir: &Path, out: &Path) {
    let mut args = vec![
        "report",
        s(dir),
        "--out",
        s(out),
        "--source-label",
        "the sweep",
    ];
    if !dir.join("summary.json").exists() {
        args.extend(["--threads", "2", "--no-progress"]);
    }
    acrl_ok(&args);
}

fn gunzip(path: &Path) -> String {
    let mut t = String::new();
    GzDecoder::new(fs::File::open(path).unwrap())
        .read_to_string(&mut t)
        .unwrap();
    t
}

/// Writes `text` as a compact file whose digest is recomputed: a
/// deliberate edit, which only the row checks and reruns can catch.
fn gzip_to(path: &Path, text: &str) {
    fs::write(path, acrl_gpu_sweep::report::compact::gzip(text)).unwrap();
}

/// Writes `text` gzipped by another tool: no digest in the header.
fn plain_gzip_to(path: &Path, text: &str) {
    let mut e = GzEncoder::new(Vec::new(), Compression::default());
    e.write_all(text.as_bytes()).unwrap();
    fs::write(path, e.finish().unwrap()).unwrap();
}

/// `dir`'s `padded_curves.csv` rows of configuration `config`.
fn curve_rows(dir: &Path, config: &str) -> Vec<String> {
    fs::read_to_string(dir.join("padded_curves.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .filter(|l| l.split(',').next() == Some(config))
        .map(String::from)
        .collect()
}

/// `bytes` of the report file `name` without what tells where the results
/// came from (report.md's "Provenance" section, its last; findings.json's
/// `"provenance"`), which a merged directory and compact files record each
/// their own way.
fn without_provenance(name: &str, bytes: &[u8]) -> Vec<u8> {
    match name {
        "report.md" => {
            let text = String::from_utf8(bytes.to_vec()).unwrap();
            let (before, _) = text
                .split_once("\n## Provenance\n")
                .expect("a provenance section");
            before.as_bytes().to_vec()
        }
        "findings.json" => {
            let mut v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
            assert!(v["provenance"].is_object(), "{v}");
            v.as_object_mut().unwrap().remove("provenance");
            format!("{v:#}").into_bytes()
        }
        _ => bytes.to_vec(),
    }
}

/// The sharded sweep reported from its compact files equals the merged
/// sweep's report: scores, findings, the words and the pictures.
fn compact_equals_merged(spec: &str, shards: u64) {
    let tmp = temp();
    let sweep = sharded(tmp.path(), spec, shards);
    let merged = tmp.path().join("merged");
    acrl_ok(&["merge", s(&sweep), "--out", s(&merged)]);
    let full_report = tmp.path().join("full-report");
    report(&merged, &full_report);

    let compact = tmp.path().join("compact");
    acrl_ok(&["compact", s(&sweep), "--into", s(&compact)]);
    let compact_report = tmp.path().join("compact-report");
    report(&compact, &compact_report);

    for f in [
        "report.md",
        "scores.csv",
        "findings.json",
        "learning-curves.svg",
        "sensitivity.svg",
    ] {
        let (full, compacted) = (
            fs::read(full_report.join(f)).unwrap(),
            fs::read(compact_report.join(f)).unwrap(),
        );
        assert_eq!(
            without_provenance(f, &full),
            without_provenance(f, &compacted),
            "{f} differs between the merged sweep's report and the compact one's"
        );
    }
    // Each names where its results came from, as its directory records it:
    // nowhere here (no timings.tsv beside the compact files; the merged
    // directory holds no shard directories).
    let shards_named = match shards {
        1 => "shard 0 of 1".to_owned(),
        2 => "shards 0, 1 of 2".to_owned(),
        n => format!("shards 0–{} of {n}", n - 1),
    };
    for (dir, what) in [
        (&full_report, " instances of the sweep)".to_owned()),
        (&compact_report, format!("({shards_named}, ")),
    ] {
        let md = fs::read_to_string(dir.join("report.md")).unwrap();
        let sec = md
            .split("\n## Provenance\n")
            .nth(1)
            .expect("a provenance section");
        assert!(
            sec.contains("an acrl whose commit is not recorded ("),
            "{sec}"
        );
        assert!(sec.contains(&what), "{what} in {sec}");
    }
    // padded_curves.csv: the best configurations' runs, rerun, equal to the
    // sweep's own rows.
    let findings: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(compact_report.join("findings.json")).unwrap())
            .unwrap();
    let best = findings["best"].as_array().unwrap();
    assert!(!best.is_empty());
    for b in best {
        let c = b["config"].to_string();
        let rows = curve_rows(&compact_report, &c);
        assert!(!rows.is_empty(), "no curve of best config {c}");
        assert_eq!(rows, curve_rows(&full_report, &c), "config {c}");
    }

    // The same bytes when made again, from the shards one by one.
    let again = tmp.path().join("again");
    let mut args = vec!["compact".to_string()];
    for k in 0..shards {
        args.push(s(&sweep.join(format!("shard-{k}-of-{shards}"))).into());
    }
    args.extend(["--into".into(), s(&again).into()]);
    acrl_ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
    for k in 0..shards {
        let name = format!("shard-{k}-of-{shards}.csv.gz");
        assert_eq!(
            fs::read(compact.join(&name)).unwrap(),
            fs::read(again.join(&name)).unwrap(),
            "{name}"
        );
    }
}

#[test]
fn a_compact_pendulum_sweep_reports_as_the_merged_one() {
    compact_equals_merged(PENDULUM, 3);
}

#[test]
fn a_compact_mountain_car_sweep_reports_as_the_merged_one() {
    compact_equals_merged(MOUNTAIN_CAR, 2);
}

/// A mountain car return is a sum of rewards −1: a score above 0, the best
/// a run can have there, is refused (0.5 would be in range on the pendulum).
#[test]
fn a_mountain_car_score_above_zero_is_refused() {
    let tmp = temp();
    let (_, compact) = compacted_of(tmp.path(), MOUNTAIN_CAR, 1);
    let file = compact.join("shard-0-of-1.csv.gz");
    let mut rows: Vec<String> = gunzip(&file).lines().map(String::from).collect();
    let mut cells: Vec<String> = rows[1].split(',').map(String::from).collect();
    cells[8] = "0.5".into();
    rows[1] = cells.join(",");
    gzip_to(&file, &(rows.join("\n") + "\n"));
    let msg = report_fails(&compact, "score 0.5 is outside the task's range [");
    assert!(msg.contains(", 0]"), "{msg}");
}

/// A compact directory of the pendulum sweep in 3 shards, and the sweep.
fn compacted(tmp: &Path) -> (PathBuf, PathBuf) {
    compacted_of(tmp, PENDULUM, 3)
}

/// The sweep of `spec` in `shards` shards, and its compact directory.
fn compacted_of(tmp: &Path, spec: &str, shards: u64) -> (PathBuf, PathBuf) {
    let sweep = sharded(tmp, spec, shards);
    let compact = tmp.join("compact");
    acrl_ok(&["compact", s(&sweep), "--into", s(&compact)]);
    (sweep, compact)
}

fn report_fails(compact: &Path, needle: &str) -> String {
    let out = acrl(&[
        "report",
        s(compact),
        "--out",
        s(&compact.join("r")),
        "--threads",
        "2",
        "--no-progress",
    ]);
    let msg = assert_refused(&out, needle);
    // Damaged, incomplete or altered results are bad input: exit status 2.
    assert_eq!(out.status.code(), Some(2), "{msg}");
    assert!(
        !compact.join("r").join("report.md").exists(),
        "a refused report left report.md"
    );
    msg
}

#[test]
fn damaged_or_incomplete_compact_results_are_refused() {
    let tmp = temp();
    let (_, compact) = compacted(tmp.path());
    let file = compact.join("shard-1-of-3.csv.gz");
    let text = gunzip(&file);
    let rows: Vec<&str> = text.lines().collect();

    // A missing shard.
    let held = tmp.path().join("held");
    fs::rename(&file, &held).unwrap();
    report_fails(&compact, "1 of 3 shards missing: shard-1-of-3.csv.gz");
    fs::rename(&held, &file).unwrap();

    let with = |lines: &[String]| gzip_to(&file, &(lines.join("\n") + "\n"));
    let orig: Vec<String> = rows.iter().map(|r| r.to_string()).collect();

    // An edit recompressed by another tool (no digest), and one that keeps
    // the old digest: both caught before any row is read.
    let mut edited = orig.clone();
    edited[2].push('0');
    assert_ne!(edited, orig);
    plain_gzip_to(&file, &(edited.join("\n") + "\n"));
    report_fails(&compact, "no digest of its rows in its gzip header");
    let stale = flate2::GzBuilder::new()
        .comment(acrl_gpu_sweep::report::compact::digest(&text))
        .write(Vec::new(), Compression::default());
    let mut stale = stale;
    stale
        .write_all((edited.join("\n") + "\n").as_bytes())
        .unwrap();
    fs::write(&file, stale.finish().unwrap()).unwrap();
    report_fails(&compact, "its rows do not match its digest");
    // Cut short, and with bytes after the gzip data: malformed, exit 2.
    let whole = acrl_gpu_sweep::report::compact::gzip(&text);
    fs::write(&file, &whole[..whole.len() - 9]).unwrap();
    report_fails(&compact, "not a whole gzip file");
    fs::write(&file, [whole.as_slice(), b"x"].concat()).unwrap();
    report_fails(&compact, "holds bytes after its gzip data");

    // Every column is checked against what the spec can produce: steps of
    // a run that did not diverge, and a divergence step that is not the
    // steps run.
    let mut bad = orig.clone();
    let i = bad.iter().position(|r| r.contains(",false,,")).unwrap();
    let mut cells: Vec<String> = bad[i].split(',').map(String::from).collect();
    cells[4] = (cells[4].parse::<u64>().unwrap() - 1).to_string();
    bad[i] = cells.join(",");
    with(&bad);
    report_fails(&compact, "steps in a run of");
    let mut bad = orig.clone();
    let i = bad.iter().position(|r| r.contains(",true,")).unwrap();
    let mut cells: Vec<String> = bad[i].split(',').map(String::from).collect();
    cells[4] = "18446744073709551615".into();
    bad[i] = cells.join(",");
    with(&bad);
    report_fails(&compact, "after 18446744073709551615 steps");

    // A row of another spec.
    let mut bad = orig.clone();
    bad[3] = bad[3].replacen(&bad[3][..16], "0123456789abcdef", 1);
    with(&bad);
    report_fails(
        &compact,
        "shard-1-of-3.csv.gz:4: the row belongs to the spec `0123456789abcdef`",
    );

    // A row listed twice, and a row missing.
    let mut bad = orig.clone();
    bad[5] = bad[4].clone();
    with(&bad);
    report_fails(&compact, "shard-1-of-3.csv.gz:6: instance");
    let mut bad = orig.clone();
    bad.remove(7);
    with(&bad);
    report_fails(&compact, "shard-1-of-3.csv.gz`:");

    // An instance of another shard.
    let mut bad = orig.clone();
    let at = (1..bad.len())
        .find(|&i| bad[i].split(',').nth(3) != Some("0"))
        .unwrap();
    let cells: Vec<&str> = bad[at].split(',').collect();
    let (inst, run): (u64, u64) = (cells[1].parse().unwrap(), cells[3].parse().unwrap());
    let moved = format!(
        "{},{},{},{},{}",
        cells[0],
        inst - 1,
        cells[2],
        run - 1,
        cells[4..].join(",")
    );
    bad[at] = moved;
    with(&bad);
    report_fails(&compact, "is not in shard 1/3");

    // A run that did not diverge with points missing.
    let mut bad = orig.clone();
    let i = bad.iter().position(|r| r.contains(",false,,")).unwrap();
    bad[i] = bad[i].replacen(",false,,4,", ",false,,3,", 1);
    with(&bad);
    report_fails(
        &compact,
        "3 completed points; the spec plans 4 for a run that did not diverge",
    );
    // Below the worst, and above the best a pendulum run can score (1;
    // exactly 1 is in range: a_forged_winning_score_is_caught_by_the_rerun).
    for score in ["-1.5", "1.5"] {
        let mut bad = orig.clone();
        let mut cells: Vec<String> = bad[1].split(',').map(String::from).collect();
        cells[8] = score.into();
        bad[1] = cells.join(",");
        with(&bad);
        report_fails(
            &compact,
            &format!("score {score} is outside the task's range [-1, 1]"),
        );
    }

    // A run number past the spec's runs, even where config × runs + run
    // gives the row's instance.
    let mut bad = orig.clone();
    let i = (1..bad.len())
        .find(|&i| bad[i].split(',').nth(2) != Some("0"))
        .unwrap();
    let mut cells: Vec<String> = bad[i].split(',').map(String::from).collect();
    let (config, runs): (u64, u64) = (cells[2].parse().unwrap(), 4); // FIVE_ALGORITHMS: 4 runs
    cells[2] = (config - 1).to_string();
    cells[3] = (cells[3].parse::<u64>().unwrap() + runs).to_string();
    bad[i] = cells.join(",");
    with(&bad);
    report_fails(&compact, "is not config");

    // Not gzip at all.
    fs::write(&file, text.as_bytes()).unwrap();
    report_fails(&compact, "shard-1-of-3.csv.gz");

    // A stray file that looks like results but is not a shard's name.
    gzip_to(&file, &text);
    fs::write(compact.join("shard-3-of-3.csv.gz"), b"").unwrap();
    report_fails(&compact, "not a compact results name");
}

/// A score raised so that its configuration wins is caught by the rerun of
/// the best configurations: the report refuses, naming the file and run.
#[test]
fn a_forged_winning_score_is_caught_by_the_rerun() {
    let tmp = temp();
    let (_, compact) = compacted(tmp.path());
    // First, untouched, the report goes through.
    report(&compact, &tmp.path().join("ok"));
    let findings: serde_json::Value = serde_json::from_str(
        &fs::read_to_string(tmp.path().join("ok").join("findings.json")).unwrap(),
    )
    .unwrap();
    let best: Vec<u64> = findings["best"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["config"].as_u64().unwrap())
        .collect();
    // A's configurations come first; config 1 of A is not its best
    // (or config 0 is not): raise every run of one that is not to 1, the
    // best score a pendulum run can have (in range: only the rerun shows
    // the forgery).
    let loser = (0..4).find(|c| !best.contains(c)).unwrap();
    for k in 0..3 {
        let file = compact.join(format!("shard-{k}-of-3.csv.gz"));
        let text = gunzip(&file);
        let forged: Vec<String> = text
            .lines()
            .map(|l| {
                let mut cells: Vec<String> = l.split(',').map(String::from).collect();
                if cells[2] == loser.to_string() {
                    cells[5] = "false".into();
                    cells[6] = String::new();
                    cells[7] = "4".into();
                    cells[8] = "1".into();
                }
                cells.join(",")
            })
            .collect();
        gzip_to(&file, &(forged.join("\n") + "\n"));
    }
    let msg = report_fails(&compact, "but rerunning the instance gives");
    assert!(
        msg.contains(&format!("(config {loser}, run ")) && msg.contains(",false,,4,1,"),
        "{msg}"
    );
}

#[test]
fn compact_refuses_foreign_and_skips_unfinished_shards() {
    let tmp = temp();
    let (sweep, compact) = compacted(tmp.path());
    // Another spec's shard into the same directory.
    let other = tmp.path().join("other");
    fs::create_dir_all(&other).unwrap();
    let other_sweep = sharded(&other, &PENDULUM.replace("seed = 7", "seed = 8"), 1);
    let out = acrl(&[
        "compact",
        s(&other_sweep.join("shard-0-of-1")),
        "--into",
        s(&compact),
    ]);
    assert_refused(&out, "holds compact results of another spec");
    // Never into a sweep's own directory.
    let shard0 = sweep.join("shard-0-of-3");
    let out = acrl(&["compact", s(&shard0), "--into", s(&shard0)]);
    assert_refused(&out, "is a sweep directory (it holds summary.json)");
    assert!(!shard0.join("shard-0-of-3.csv.gz").exists());
    // An unfinished shard is named and skipped; the finished ones are written.
    // Beside the shards, what is not a shard-K-of-N directory is not one,
    // finished or not: a file of such a name, directories named half so.
    fs::remove_file(sweep.join("shard-2-of-3").join("summary.json")).unwrap();
    fs::write(sweep.join("shard-5-of-9"), b"a file").unwrap();
    fs::create_dir_all(sweep.join("notes-of-runs")).unwrap();
    fs::create_dir_all(sweep.join("shard-notes")).unwrap();
    let fresh = tmp.path().join("fresh");
    let out = acrl_ok(&["compact", s(&sweep), "--into", s(&fresh)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("skipped 1 unfinished shard(s)") && stderr.contains("shard-2-of-3"),
        "{stderr}"
    );
    for stray in ["shard-5-of-9", "notes-of-runs", "shard-notes"] {
        assert!(
            !stderr.contains(stray),
            "{stray} taken for a shard: {stderr}"
        );
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains(&format!("wrote 2 file(s) into {}", fresh.display())),
        "{stdout}"
    );
    assert!(fresh.join("shard-0-of-3.csv.gz").is_file());
    assert!(!fresh.join("shard-2-of-3.csv.gz").exists());
    report_fails(&fresh, "1 of 3 shards missing: shard-2-of-3.csv.gz");
    // The unfinished shard itself (no summary.json, no compact files) is
    // an unfinished sweep to `acrl report`, not compact results.
    let unfinished = sweep.join("shard-2-of-3");
    let out = acrl(&[
        "report",
        s(&unfinished),
        "--out",
        s(&tmp.path().join("r")),
        "--no-progress",
    ]);
    assert_refused(&out, "is not a finished sweep");
}

/// Shards that finish together compact into one directory at once: each
/// waits its turn for the directory's lock, and every file is written, the
/// same bytes as one after another.
#[test]
fn eight_compacts_at_once_into_one_directory_all_succeed() {
    let tmp = temp();
    let sweep = sharded(tmp.path(), PENDULUM, 8);
    let one_by_one = tmp.path().join("one-by-one");
    acrl_ok(&["compact", s(&sweep), "--into", s(&one_by_one)]);
    let together = tmp.path().join("together");
    let children: Vec<_> = (0..8)
        .map(|k| {
            std::process::Command::new(env!("CARGO_BIN_EXE_acrl"))
                .args([
                    "compact",
                    s(&sweep.join(format!("shard-{k}-of-8"))),
                    "--into",
                    s(&together),
                ])
                .output_async()
        })
        .collect();
    for (k, child) in children.into_iter().enumerate() {
        let out = child.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "compact of shard {k}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    for k in 0..8 {
        let name = format!("shard-{k}-of-8.csv.gz");
        assert_eq!(
            fs::read(together.join(&name)).unwrap(),
            fs::read(one_by_one.join(&name)).unwrap(),
            "{name}"
        );
    }
    assert_eq!(
        fs::read(together.join("spec.toml")).unwrap(),
        fs::read(one_by_one.join("spec.toml")).unwrap()
    );
}

/// A directory held by another process is waited for up to `--wait`
/// seconds, saying so, and then refused naming the holder.
#[test]
fn compact_waits_for_the_directory_within_its_bound() {
    let tmp = temp();
    let sweep = sharded(tmp.path(), PENDULUM, 1);
    let into = tmp.path().join("compact");
    fs::create_dir_all(&into).unwrap();
    let lock = fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(into.join(".acrl.lock"))
        .unwrap();
    lock.lock().unwrap();
    let out = acrl(&["compact", s(&sweep), "--into", s(&into), "--wait", "0"]);
    assert_refused(&out, "is in use by another acrl process");
    assert_eq!(out.status.code(), Some(1));
    assert!(!into.join("shard-0-of-1.csv.gz").exists());
    // Released once the compact says it waits: it then goes through.
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_acrl"))
        .args(["compact", s(&sweep), "--into", s(&into), "--wait", "30"])
        .output_async();
    let mut said = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(child.stderr.take().unwrap()),
        &mut said,
    )
    .unwrap();
    assert!(said.contains("waiting up to 30 s"), "{said}");
    lock.unlock().unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{said}");
    assert!(into.join("shard-0-of-1.csv.gz").is_file());
}

/// `Command::spawn` with both outputs piped.
trait OutputAsync {
    fn output_async(&mut self) -> std::process::Child;
}

impl OutputAsync for std::process::Command {
    fn output_async(&mut self) -> std::process::Child {
        self.stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    }
}

/// A sweep of a single instance compacts like any other: its file holds
/// the header and that one row.
#[test]
fn a_sweep_of_one_instance_compacts() {
    let tmp = temp();
    let one = FIVE_ALGORITHMS
        .replace(r#"["A", "AC", "AC-S", "INAC", "INAC-S"]"#, r#"["AC"]"#)
        .replace("runs = 4", "runs = 1")
        .replace("[0.1, 0.5]", "[0.1]")
        .replace("[0.005, 5.0]", "[0.005]")
        .replace("[1, 4]", "[4]");
    let (_, compact) = compacted_of(tmp.path(), &one, 1);
    let text = gunzip(&compact.join("shard-0-of-1.csv.gz"));
    assert_eq!(text.lines().count(), 2, "{text}");
    assert!(
        text.lines()
            .nth(1)
            .unwrap()
            .contains(",0,0,0,2000,false,,4,"),
        "{text}"
    );
}
