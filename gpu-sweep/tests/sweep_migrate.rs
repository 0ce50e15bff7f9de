//! Results made before the fingerprint of the parsed spec, and `acrl
//! migrate`: every reader refuses them naming the command, the command
//! carries them over to exactly what this acrl writes (byte for byte), a
//! sweep stopped midway resumes after it, and a spec that differs only in
//! comments or layout is the same sweep.
//!
//! The old directories are made as the old acrl made them: by this acrl,
//! then every fingerprint replaced by the old form, FNV-1a 64 of
//! `spec.toml`'s bytes (computed here), journal checksums and compact
//! digests recomputed.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

mod sweep_support;

use sweep_support::{
    FIVE_ALGORITHMS, acrl, acrl_ok, assert_refused, copy_dir, fnv1a64, small_spec,
    spec_fingerprint, sweep_args, temp, write_spec,
};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The old form of the fingerprint of the spec file `text`.
fn legacy(text: &str) -> String {
    format!("{:016x}", fnv1a64(text.as_bytes()))
}

/// Every file of `dir` (not the lock), by name.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_type().unwrap().is_file() && e.file_name() != ".acrl.lock")
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Asserts that `a` and `b` hold the same files, byte for byte, but for
/// `timing.json` (the last invocation's times).
fn assert_same_files(a: &Path, b: &Path) {
    let keep = |v: Vec<(String, Vec<u8>)>| -> Vec<(String, Vec<u8>)> {
        v.into_iter().filter(|(n, _)| n != "timing.json").collect()
    };
    let (x, y) = (keep(files(a)), keep(files(b)));
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&x), names(&y), "{} and {}", a.display(), b.display());
    for ((n, p), (_, q)) in x.iter().zip(&y) {
        assert!(
            p == q,
            "{n} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// Turns the sweep directory `dir` (made by this acrl) into what the old
/// acrl made: each journal line's and summary.json's fingerprint replaced
/// by the old form, the journal's checksums recomputed.
fn make_old_sweep_dir(dir: &Path) {
    let text = fs::read_to_string(dir.join("spec.toml")).unwrap();
    let (new, old) = (spec_fingerprint(&text), legacy(&text));
    assert_ne!(new, old);
    let journal = dir.join("journal.jsonl");
    if let Ok(lines) = fs::read_to_string(&journal) {
        let mut out = String::new();
        for line in lines.lines() {
            let json = line.split_once(' ').unwrap().1;
            let needle = format!("\"sweep\":\"{new}\"");
            assert_eq!(json.matches(&needle).count(), 1, "{json}");
            let json = json.replace(&needle, &format!("\"sweep\":\"{old}\""));
            out.push_str(&format!("{:016x} {json}\n", fnv1a64(json.as_bytes())));
        }
        fs::write(&journal, out).unwrap();
    }
    let summary = dir.join("summary.json");
    if let Ok(t) = fs::read_to_string(&summary) {
        let needle = format!("\"spec_fingerprint\": \"{new}\"");
        assert_eq!(t.matches(&needle).count(), 1, "{t}");
        fs::write(
            &summary,
            t.replace(&needle, &format!("\"spec_fingerprint\": \"{old}\"")),
        )
        .unwrap();
    }
}

fn gunzip(path: &Path) -> String {
    let mut t = String::new();
    flate2::read::GzDecoder::new(fs::File::open(path).unwrap())
        .read_to_string(&mut t)
        .unwrap();
    t
}

/// `text` gzipped with its SHA-256 as the header's comment, as `acrl
/// compact` writes it (digest computed here).
fn gzip_with_digest(text: &str) -> Vec<u8> {
    use sha2::Digest;
    let hex: String = sha2::Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let mut e = flate2::GzBuilder::new()
        .comment(format!("sha256:{hex}"))
        .write(Vec::new(), flate2::Compression::default());
    e.write_all(text.as_bytes()).unwrap();
    e.finish().unwrap()
}

/// Turns the compact results `dir` into the old acrl's: every row's first
/// column the old form, each file's digest recomputed.
fn make_old_compact(dir: &Path) {
    let text = fs::read_to_string(dir.join("spec.toml")).unwrap();
    let (new, old) = (spec_fingerprint(&text), legacy(&text));
    for (name, _) in files(dir) {
        if !name.ends_with(".csv.gz") {
            continue;
        }
        let path = dir.join(&name);
        let rows = gunzip(&path);
        let mut lines = rows.lines();
        let mut out = format!("{}\n", lines.next().unwrap());
        for l in lines {
            let rest = l
                .strip_prefix(&format!("{new},"))
                .expect("a row of this spec");
            out.push_str(&format!("{old},{rest}\n"));
        }
        fs::write(&path, gzip_with_digest(&out)).unwrap();
    }
}

fn migrate_ok(dir: &Path) -> String {
    String::from_utf8_lossy(&acrl_ok(&["migrate", s(dir)]).stdout).into_owned()
}

#[test]
fn an_old_finished_sweep_is_refused_by_every_reader_and_migrated_exactly() {
    let tmp = temp();
    let spec = write_spec(tmp.path(), "s.toml", &small_spec(1000));
    let made = tmp.path().join("made");
    acrl_ok(&sweep_args(s(&spec), s(&made), &["--threads", "2"]));
    let old = tmp.path().join("old");
    copy_dir(&made, &old);
    make_old_sweep_dir(&old);
    let before = files(&old);
    let command = format!("run `acrl migrate {}`", old.display());
    // The sweep (resuming a finished directory), the report, the compaction.
    let out = acrl(&sweep_args(s(&spec), s(&old), &[]));
    let err = assert_refused(&out, &command);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("journal.jsonl:1: carries the spec's fingerprint in its old form"));
    let rep = tmp.path().join("rep");
    assert_refused(&acrl(&["report", s(&old), "--out", s(&rep)]), &command);
    let into = tmp.path().join("compact");
    assert_refused(&acrl(&["compact", s(&old), "--into", s(&into)]), &command);
    assert_eq!(files(&old), before, "a refusal changed nothing");

    let said = migrate_ok(&old);
    assert!(said.contains("60 journal lines carried over"), "{said}");
    assert!(
        said.contains("rewrote journal.jsonl, summary.json"),
        "{said}"
    );
    // Exactly the directory this acrl makes.
    assert_same_files(&old, &made);
    // Again: nothing to do, nothing touched.
    let again = migrate_ok(&old);
    assert!(again.contains("nothing to do"), "{again}");
    assert_same_files(&old, &made);
    // And every reader takes it.
    let out = acrl_ok(&sweep_args(s(&spec), s(&old), &[]));
    assert!(String::from_utf8_lossy(&out.stderr).contains("resuming: 60 of 60"));
    acrl_ok(&["report", s(&old), "--out", s(&rep), "--confirm", "2"]);
}

#[test]
fn an_old_sweep_stopped_midway_resumes_after_migration() {
    let tmp = temp();
    let spec = write_spec(tmp.path(), "s.toml", &small_spec(1000));
    let whole = tmp.path().join("whole");
    acrl_ok(&sweep_args(s(&spec), s(&whole), &["--threads", "2"]));
    // Stopped after 25 instances, the 26th's line torn: no final files.
    let midway = tmp.path().join("midway");
    fs::create_dir_all(&midway).unwrap();
    fs::copy(whole.join("spec.toml"), midway.join("spec.toml")).unwrap();
    let journal = fs::read_to_string(whole.join("journal.jsonl")).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    let kept: String = lines[..25].iter().map(|l| format!("{l}\n")).collect();
    fs::write(midway.join("journal.jsonl"), &kept).unwrap();
    make_old_sweep_dir(&midway);
    let torn = &lines[25][..40];
    let mut f = fs::OpenOptions::new()
        .append(true)
        .open(midway.join("journal.jsonl"))
        .unwrap();
    f.write_all(torn.as_bytes()).unwrap();
    drop(f);

    let out = acrl(&sweep_args(s(&spec), s(&midway), &[]));
    assert_refused(&out, &format!("run `acrl migrate {}`", midway.display()));
    assert_eq!(out.status.code(), Some(2));
    let said = migrate_ok(&midway);
    assert!(said.contains("25 journal lines carried over"), "{said}");
    assert!(
        said.contains("dropped the journal's torn last line"),
        "{said}"
    );
    assert!(said.contains("unfinished"), "{said}");
    assert_eq!(
        fs::read_to_string(midway.join("journal.jsonl")).unwrap(),
        kept
    );
    let out = acrl_ok(&sweep_args(s(&spec), s(&midway), &["--threads", "2"]));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("resuming: 25 of 60"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The journal holds the lines in the order they finished; the results
    // are the uninterrupted sweep's.
    sweep_support::assert_same_results(&midway, &whole);
}

#[test]
fn old_shards_are_refused_by_merge_and_migrated_together() {
    let tmp = temp();
    let spec = write_spec(tmp.path(), "s.toml", &small_spec(1000));
    let made = tmp.path().join("made");
    for k in 0..2 {
        let shard = format!("{k}/2");
        acrl_ok(&sweep_args(s(&spec), s(&made), &["--shard", &shard]));
    }
    let old = tmp.path().join("old");
    copy_dir(&made, &old);
    for k in 0..2 {
        make_old_sweep_dir(&old.join(format!("shard-{k}-of-2")));
    }
    let merged = tmp.path().join("merged");
    let out = acrl(&["merge", s(&old), "--out", s(&merged)]);
    let shard0 = old.join("shard-0-of-2");
    assert_refused(&out, &format!("run `acrl migrate {}`", shard0.display()));
    // The directory holding the shards stands for all of them.
    let said = migrate_ok(&old);
    assert_eq!(said.lines().count(), 2, "{said}");
    for k in 0..2 {
        let name = format!("shard-{k}-of-2");
        assert_same_files(&old.join(&name), &made.join(&name));
    }
    acrl_ok(&["merge", s(&old), "--out", s(&merged)]);
    let whole = tmp.path().join("whole");
    acrl_ok(&sweep_args(s(&spec), s(&whole), &[]));
    sweep_support::assert_same_results(&merged, &whole);
}

#[test]
fn old_compact_results_are_refused_and_migrated_exactly() {
    let tmp = temp();
    let spec = write_spec(tmp.path(), "s.toml", FIVE_ALGORITHMS);
    let sweep = tmp.path().join("sweep");
    for k in 0..3 {
        let shard = format!("{k}/3");
        acrl_ok(&sweep_args(s(&spec), s(&sweep), &["--shard", &shard]));
    }
    let made = tmp.path().join("made");
    acrl_ok(&["compact", s(&sweep), "--into", s(&made)]);
    let old = tmp.path().join("old");
    copy_dir(&made, &old);
    make_old_compact(&old);
    let before = files(&old);
    let rep = tmp.path().join("rep");
    let report = |dir: &Path| {
        acrl(&[
            "report",
            s(dir),
            "--out",
            s(&rep),
            "--threads",
            "2",
            "--no-progress",
        ])
    };
    let out = report(&old);
    let err = assert_refused(&out, &format!("run `acrl migrate {}`", old.display()));
    assert!(err.contains("shard-0-of-3.csv.gz:2: carries"), "{err}");
    assert_eq!(out.status.code(), Some(2));
    assert_refused(
        &acrl(&["verify", s(&old), "--sample", "3", "--no-progress"]),
        "acrl migrate",
    );
    assert_eq!(files(&old), before);

    let said = migrate_ok(&old);
    // 4 runs × (A: 2 τ × 2 α_u; each of four others: 2 τ × 2 α_v × 2 α_u).
    let total = 4 * (4 + 4 * 8);
    assert!(
        said.contains(&format!("{total} rows carried over")),
        "{said}"
    );
    assert_same_files(&old, &made);
    assert!(migrate_ok(&old).contains("nothing to do"));
    let out = report(&old);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn results_of_another_spec_are_not_migrated() {
    let tmp = temp();
    let spec = write_spec(tmp.path(), "s.toml", &small_spec(1000));
    let old = tmp.path().join("old");
    acrl_ok(&sweep_args(s(&spec), s(&old), &[]));
    make_old_sweep_dir(&old);
    // One line of the journal claims another spec.
    let path = old.join("journal.jsonl");
    let text = fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let spec_text = fs::read_to_string(old.join("spec.toml")).unwrap();
    let json = lines[6]
        .split_once(' ')
        .unwrap()
        .1
        .replace(&legacy(&spec_text), "0123456789abcdef");
    lines[6] = format!("{:016x} {json}", fnv1a64(json.as_bytes()));
    fs::write(&path, lines.join("\n") + "\n").unwrap();
    let before = files(&old);
    let out = acrl(&["migrate", s(&old)]);
    let err = assert_refused(
        &out,
        "journal.jsonl:7: carries the fingerprint `0123456789abcdef`",
    );
    assert!(
        err.contains("not this spec's results; nothing was changed"),
        "{err}"
    );
    assert_eq!(files(&old), before);
    // A directory that is none of the three kinds.
    let empty = tmp.path().join("empty");
    fs::create_dir_all(&empty).unwrap();
    assert_refused(
        &acrl(&["migrate", s(&empty)]),
        "is neither a sweep directory",
    );
}

/// The case: a comment corrected in the spec of a sweep under way
/// (or finished) leaves it the same sweep, which resumes; a value changed
/// does not, and the message names the first difference.
#[test]
fn a_spec_edited_in_comments_only_is_the_same_sweep() {
    let tmp = temp();
    let text = format!("# takes days\n{}", small_spec(1000));
    let spec = write_spec(tmp.path(), "s.toml", &text);
    let dir = tmp.path().join("out");
    acrl_ok(&sweep_args(s(&spec), s(&dir), &[]));
    let before = files(&dir);
    let edited = text
        .replace("# takes days\n", "# takes 2 s\n")
        .replace("runs = 3", "runs   =   3    # three runs");
    let spec2 = write_spec(tmp.path(), "s2.toml", &edited);
    let out = acrl_ok(&sweep_args(s(&spec2), s(&dir), &[]));
    assert!(String::from_utf8_lossy(&out.stderr).contains("resuming: 60 of 60"));
    // The directory keeps the spec it ran, and every result as it was.
    let keep = |v: Vec<(String, Vec<u8>)>| -> Vec<(String, Vec<u8>)> {
        v.into_iter().filter(|(n, _)| n != "timing.json").collect()
    };
    assert_eq!(keep(files(&dir)), keep(before));
    // The report takes the directory with its spec.toml's comment corrected.
    fs::write(dir.join("spec.toml"), &edited).unwrap();
    let rep = tmp.path().join("rep");
    acrl_ok(&["report", s(&dir), "--out", s(&rep), "--confirm", "2"]);
    // A value changed is another spec, named where it first differs.
    let other = write_spec(
        tmp.path(),
        "s3.toml",
        &edited.replace("seed = 7", "seed = 8"),
    );
    let out = acrl(&sweep_args(s(&other), s(&dir), &[]));
    let err = assert_refused(&out, "holds the results of a different spec");
    assert!(err.contains("`seed = 7` there, `seed = 8` given"), "{err}");
}

#[test]
fn migrate_names_what_it_was_given() {
    let tmp = temp();
    let missing: PathBuf = tmp.path().join("nowhere");
    assert_refused(&acrl(&["migrate", s(&missing)]), "is not a directory");
}
