//! Compact results: what a report needs of a sweep, small enough to commit.
//!
//! A sweep's directory holds every run's whole curve (`curves.csv`, and the
//! journal): for the paper's full Fig. 1 grid that is millions of rows. The
//! report needs of most runs only the score, so `acrl compact` keeps, per
//! instance, one row of a gzipped CSV:
//!
//! `spec,instance,config,run,steps,diverged,divergence_step,completed_points,score,curve_final`
//!
//! - `spec`: the spec's fingerprint
//!   ([`crate::sweep::fingerprint::spec_fingerprint`], of the parsed spec),
//!   on every row, so a row can never be read against another spec;
//! - `score`: the run's score with the divergence rule applied
//!   ([`score::pad_and_score`]), exactly (shortest round-trip form), the
//!   number every choice and test of the report starts from;
//! - `completed_points`: curve points before it diverged (all of them if it
//!   did not); `curve_final` and `steps` as in `instances.csv`.
//!
//! Each shard `shard-K-of-N/` of a sweep becomes `shard-K-of-N.csv.gz` in a
//! results directory beside a copy of `spec.toml` (a whole sweep becomes
//! `shard-0-of-1.csv.gz`), its rows made from the shard's journal
//! ([`read::read_verified`]: the checksummed, admitted records, with the
//! CSVs held to them), never from its CSVs. The files are byte for byte the
//! same whoever makes them (no time stamp in the gzip header), and the
//! header's comment is the SHA-256 of the text ([`digest`]): a file edited,
//! or recompressed by another tool, is refused.
//!
//! **Reading.** `acrl report DIR` on such a directory checks each file's
//! digest, that it is one whole gzip member of no more bytes than its rows
//! can take, that shards `0..N` of one split are all there, that every row
//! names this spec and an instance of its shard (`instance = config × runs
//! + run`, `instance mod N = K`), that every instance appears exactly once,
//! and that every column of each row is one a run of this spec can have
//! (the steps its length allows, a divergence at the steps run, completed
//! points within the plan, a score within the task's range), summing with
//! checked arithmetic. The learning curves are not kept: the report reruns
//! each algorithm's best configuration on the sweep's own run numbers (CPU
//! backend, bit for bit the reference) and draws them from those runs,
//! after checking that every rerun's row equals the file's bit for bit. A
//! score edited so that its configuration wins is caught there; an edit
//! elsewhere with its digest recomputed is caught only by rerunning that
//! row: `acrl verify` ([`super::verify`]) reruns a sample, or all of them.

use std::collections::BTreeMap;
use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::Args;
use flate2::{Compression, GzBuilder};

use super::read::{self, ConfigRow, SweepResults};
use super::score::{self, RunScore, Scoring};
use super::select;
use crate::cli_error::CliError;
use crate::experiment::{Length, Task};
use crate::output_dir::OutputDir;
use crate::sweep::CpuBackend;
use crate::sweep::configs;
use crate::sweep::dir_lock::DirLock;
use crate::sweep::fingerprint;
use crate::sweep::progress::Progress;
use crate::sweep::results::{CURVES_CSV, SPEC_TOML, SUMMARY_JSON, Summary, num};
use crate::sweep::shard::Shard;
use crate::sweep::spec;

/// The header of a compact results file.
pub const HEADER: &str = "spec,instance,config,run,steps,diverged,divergence_step,\
     completed_points,score,curve_final";

/// The compact results file of `shard` (`None`: a whole sweep, shard 0 of 1).
pub fn file_name(shard: Option<Shard>) -> String {
    format!(
        "{}.csv.gz",
        shard.unwrap_or(Shard { index: 0, count: 1 }).dir_name()
    )
}

/// The shard a compact results file's name names, if it is one.
fn parse_file_name(name: &str) -> Option<Shard> {
    Shard::from_name(name, ".csv.gz")
}

/// `acrl compact`.
#[derive(Args, Debug)]
#[command(
    about = "Keep the scores of finished sweeps or shards in compact files to commit",
    long_about = "Writes, for each finished shard directory (or whole sweep) given, \
        INTO/shard-K-of-N.csv.gz: one gzipped CSV row per instance (spec,instance,config,run,\
        steps,diverged,divergence_step,completed_points,score,curve_final; score with the \
        report's divergence rule applied), and INTO/spec.toml. `acrl report INTO` reports from \
        them once every shard is there, rerunning the best configurations for the learning \
        curves and checking those runs against the files bit for bit.\n\n\
        A directory holding shard-K-of-N directories stands for all of them; unfinished ones \
        are listed and skipped."
)]
pub struct CompactArgs {
    /// Finished shard or sweep directories, or a directory holding shard-K-of-N directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The compact results directory to write into.
    #[arg(long, value_name = "DIR")]
    pub into: PathBuf,
    /// How long to wait for another acrl process writing into DIR (shards
    /// finishing together) before giving up, seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = 600)]
    pub wait: u64,
}

fn is_shard_dir(p: &Path) -> bool {
    p.is_dir()
        && p.file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with("shard-") && n.contains("-of-"))
}

/// The directories `args` name: a directory without `spec.toml` stands for
/// its shard directories; the unfinished ones are returned apart.
fn expand(args: &CompactArgs) -> Result<(Vec<PathBuf>, Vec<PathBuf>), CliError> {
    let mut finished = Vec::new();
    let mut unfinished = Vec::new();
    for dir in &args.dirs {
        if !dir.is_dir() {
            return Err(CliError::Usage(format!(
                "`{}` is not a directory",
                dir.display()
            )));
        }
        if dir.join(SPEC_TOML).is_file() {
            finished.push(dir.clone());
            continue;
        }
        let mut shards: Vec<PathBuf> = fs::read_dir(dir)
            .map_err(|e| CliError::io("cannot list", dir, e))?
            .map(|e| e.map(|e| e.path()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| CliError::io("cannot list", dir, e))?
            .into_iter()
            .filter(|p| is_shard_dir(p))
            .collect();
        if shards.is_empty() {
            return Err(CliError::Usage(format!(
                "`{}` is neither a sweep directory (no spec.toml) nor holds shard-K-of-N directories",
                dir.display()
            )));
        }
        shards.sort();
        for s in shards {
            if s.join(SUMMARY_JSON).is_file() {
                finished.push(s);
            } else {
                unfinished.push(s);
            }
        }
    }
    Ok((finished, unfinished))
}

/// The compact rows of a finished sweep or shard, `HEADER` first.
pub fn rows(results: &SweepResults) -> Result<String, CliError> {
    let scoring = score::scoring(results)?;
    let curves_path = results.dir.join(CURVES_CSV);
    let fp = &results.summary.spec_fingerprint;
    let mut s = String::with_capacity(64 * results.instances.len() + 128);
    s.push_str(HEADER);
    s.push('\n');
    let mut instances: Vec<&read::InstanceRow> = results.instances.iter().collect();
    instances.sort_by_key(|i| i.instance);
    for inst in instances {
        let points = results
            .curves
            .get(&(inst.config, inst.run))
            .map_or(&[][..], Vec::as_slice);
        let r = score::score_instance(inst, points, &scoring, &curves_path)?;
        s.push_str(&row(fp, inst, &r));
    }
    Ok(s)
}

/// The compact row of instance `inst`, scored `r`, newline included: the
/// one function that makes rows, for `acrl compact` and for `acrl verify`'s
/// reruns alike.
pub fn row(fp: &str, inst: &read::InstanceRow, r: &RunScore) -> String {
    format!(
        "{fp},{},{},{},{},{},{},{},{},{}\n",
        inst.instance,
        inst.config,
        inst.run,
        inst.steps,
        inst.diverged,
        inst.divergence_step
            .map_or(String::new(), |d| d.to_string()),
        r.completed,
        num(r.score),
        inst.curve_final.map_or(String::new(), num),
    )
}

/// The digest of a compact file's text (header and rows) as its gzip
/// header's comment carries it: `sha256:` and 64 hex digits.
pub fn digest(text: &str) -> String {
    use sha2::Digest;
    let hash = sha2::Sha256::digest(text.as_bytes());
    let hex: String = hash.iter().map(|b| format!("{b:02x}")).collect();
    format!("{DIGEST_PREFIX}{hex}")
}

/// What a digest starts with.
const DIGEST_PREFIX: &str = "sha256:";

/// `text` gzipped, with no time stamp or name in the header, and the
/// digest of `text` as the header's comment.
pub fn gzip(text: &str) -> Vec<u8> {
    let mut e = GzBuilder::new()
        .comment(digest(text))
        .write(Vec::new(), Compression::best());
    e.write_all(text.as_bytes()).expect("writing to memory");
    e.finish().expect("writing to memory")
}

/// The most bytes a compact row can take: the spec's fingerprint, five
/// integers, a flag and two floats, with room to spare.
const MAX_ROW_BYTES: u64 = 256;

/// The text of the compact file `path`, which must hold `rows` rows:
/// decompressed within the size those rows can have, the whole file one
/// gzip member, and its digest checked.
pub(crate) fn read_text(path: &Path, rows: u64) -> Result<String, CliError> {
    let bad = |why: String| CliError::Usage(format!("`{}`: {why}", path.display()));
    let limit = (rows + 1).saturating_mul(MAX_ROW_BYTES);
    let file = crate::regular_file::open(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::InvalidInput => bad(e.to_string()),
        _ => CliError::io("cannot open", path, e),
    })?;
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| CliError::io("cannot read", path, e))?;
    if bytes.len() as u64 > limit {
        return Err(bad(format!(
            "{} bytes or more, more than a shard of {rows} rows can take: not a compact \
             results file",
            bytes.len()
        )));
    }
    let mut decoder = flate2::bufread::GzDecoder::new(bytes.as_slice());
    let mut text = Vec::new();
    (&mut decoder)
        .take(limit.saturating_add(1))
        .read_to_end(&mut text)
        .map_err(|e| bad(format!("not a whole gzip file ({e}): damaged or cut short")))?;
    if text.len() as u64 > limit {
        return Err(bad(format!(
            "decompresses to more than {limit} bytes, more than a shard of {rows} rows can take"
        )));
    }
    let comment = decoder
        .header()
        .and_then(|h| h.comment())
        .map(|c| String::from_utf8_lossy(c).into_owned());
    if !decoder.into_inner().is_empty() {
        return Err(bad(
            "holds bytes after its gzip data: damaged, or more than one file joined".into(),
        ));
    }
    let text = String::from_utf8(text).map_err(|_| bad("not UTF-8 text".into()))?;
    let want = digest(&text);
    match comment {
        Some(c) if c == want => Ok(text),
        Some(c) if c.starts_with(DIGEST_PREFIX) => Err(bad(format!(
            "its rows do not match its digest (the header says {}, the rows give {want}): \
             edited or damaged after `acrl compact` wrote it",
            crate::sweep::location::quoted(&c, '`')
        ))),
        _ => Err(bad(
            "no digest of its rows in its gzip header: not written by `acrl compact` (or \
             recompressed by another tool after an edit)"
                .into(),
        )),
    }
}

/// Runs `acrl compact` with `args`.
pub fn main(args: &CompactArgs) -> Result<(), CliError> {
    let (dirs, unfinished) = expand(args)?;
    for name in [SUMMARY_JSON, crate::sweep::journal::JOURNAL] {
        if args.into.join(name).exists() {
            return Err(CliError::flag(
                "--into",
                format!(
                    "`{}` is a sweep directory (it holds {name}): compact results go into a \
                     directory of their own",
                    args.into.display()
                ),
            ));
        }
    }
    // Every file is made before the lock is taken: many shards finishing
    // together hold the directory for a moment each, one after another.
    let mut made = Vec::with_capacity(dirs.len());
    for dir in &dirs {
        let results = read::read_verified(dir)?;
        if !results.summary.bit_exact {
            return Err(CliError::Usage(format!(
                "`{}`: not every instance is bit-exact (a hardware adapter without the \
                 promise): compact results are checked by bit-exact reruns on the CPU, so \
                 they must come from a bit-exact backend",
                dir.display()
            )));
        }
        let name = file_name(results.summary.shard);
        let bytes = gzip(&rows(&results)?);
        made.push((dir, results, name, bytes));
    }
    let _lock = DirLock::exclusive_within(&args.into, Duration::from_secs(args.wait))?;
    let out = OutputDir::existing(&args.into);
    let spec_path = args.into.join(SPEC_TOML);
    let mut written = 0;
    for (dir, results, name, bytes) in made {
        match crate::regular_file::read_to_string(&spec_path) {
            Ok(t) => {
                // The same spec, whatever its comments or layout.
                let there = spec::parse(&spec_path.display().to_string(), &t)?;
                if fingerprint::spec_fingerprint(&there) != results.summary.spec_fingerprint {
                    return Err(CliError::Usage(format!(
                        "`{}` holds compact results of another spec (its spec.toml differs from \
                         `{}`'s in a value, {})",
                        args.into.display(),
                        dir.display(),
                        crate::sweep::sweep_dir::first_difference(&there, &results.spec)
                    )));
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                out.stage(SPEC_TOML, results.spec_text.as_bytes())?;
                out.commit(SPEC_TOML)?;
            }
            Err(e) => return Err(CliError::io("cannot read", &spec_path, e)),
        }
        out.stage(&name, &bytes)?;
        out.commit(&name)?;
        written += 1;
        println!(
            "{}: {} instances ({} diverged) -> {}",
            dir.display(),
            results.summary.instances,
            results.summary.diverged,
            args.into.join(&name).display()
        );
    }
    if !unfinished.is_empty() {
        let names: Vec<String> = unfinished.iter().map(|p| p.display().to_string()).collect();
        crate::note!(
            "acrl compact: skipped {} unfinished shard(s) (no summary.json): {}",
            unfinished.len(),
            names.join(", ")
        );
    }
    println!(
        "acrl compact: wrote {written} file(s) into {}",
        args.into.display()
    );
    Ok(())
}

/// Whether `dir` holds compact results (no `summary.json`, and at least
/// one `shard-K-of-N.csv.gz`; [`read()`] then requires `spec.toml`).
pub fn is_compact(dir: &Path) -> bool {
    !dir.join(SUMMARY_JSON).exists() && has_compact_files(dir)
}

/// Whether `dir` holds at least one file named `shard-K-of-N.csv.gz`.
pub fn has_compact_files(dir: &Path) -> bool {
    fs::read_dir(dir).is_ok_and(|entries| {
        entries.filter_map(Result::ok).any(|e| {
            e.file_name()
                .to_str()
                .is_some_and(|n| parse_file_name(n).is_some())
        })
    })
}

/// The configurations of `spec` as `configs.csv` would give them.
fn config_rows(spec: &spec::SweepSpec) -> Result<Vec<ConfigRow>, CliError> {
    Ok(read::config_rows(&configs::enumerate(spec)?))
}

/// One compact row, read and checked.
struct Row {
    instance: u64,
    steps: u64,
    diverged: bool,
    completed: usize,
    score: f64,
}

/// The best score a run of `task` can have: every bin's mean reward cos θ
/// at most 1 on the pendulum; episode returns are sums of negative rewards
/// on mountain car and the robot.
fn best_score(task: Task) -> f64 {
    match task {
        Task::Pendulum => 1.0,
        Task::MountainCar | Task::Robot(_) => 0.0,
    }
}

/// Why the row's steps, divergence and completed points cannot come from a
/// run of `spec`, if they cannot (the rules of [`crate::sweep::admit`] for
/// the journal, as far as a row records them).
fn shape(
    spec: &spec::SweepSpec,
    scoring: &Scoring,
    r: &Row,
    divergence: Option<u64>,
) -> Option<String> {
    if let Some(d) = divergence
        && d != r.steps
    {
        return Some(format!("diverged at step {d} after {} steps", r.steps));
    }
    let longest = spec.task.longest_episode();
    match (spec.length, r.diverged) {
        (Length::Steps(n), false) if r.steps != n => {
            Some(format!("{} steps in a run of {n}", r.steps))
        }
        (Length::Steps(n), true) if r.steps >= n => {
            Some(format!("diverged at step {} of a run of {n}", r.steps))
        }
        (Length::Steps(_), _)
            if scoring
                .bin_steps
                .is_some_and(|b| r.completed as u64 > r.steps / b) =>
        {
            Some(format!(
                "{} completed bins in {} steps",
                r.completed, r.steps
            ))
        }
        (Length::Episodes(n), _) => {
            let most = longest.map_or(u64::MAX, |l| n.saturating_mul(l));
            (r.steps > most || (r.completed as u64) > r.steps).then(|| {
                format!(
                    "{} steps for {} completed episodes, in a run of {n} episodes of at most {} steps",
                    r.steps,
                    r.completed,
                    longest.map_or("any number of".into(), |l| l.to_string())
                )
            })
        }
        _ => None,
    }
}

fn parse_row(
    at: &str,
    line: &str,
    fp: &str,
    spec: &spec::SweepSpec,
    scoring: &Scoring,
) -> Result<(usize, u32, Row), CliError> {
    let runs = spec.runs;
    let bad = |why: String| CliError::Usage(format!("{at}: {why}"));
    let cells: Vec<&str> = line.split(',').collect();
    if cells.len() != 10 {
        return Err(bad(format!(
            "{} fields where the header has 10",
            cells.len()
        )));
    }
    if cells[0] != fp {
        return Err(bad(format!(
            "the row belongs to the spec {}, this directory's spec.toml is `{fp}`",
            crate::sweep::location::quoted(cells[0], '`')
        )));
    }
    fn parse<T: std::str::FromStr>(
        bad: &dyn Fn(String) -> CliError,
        cell: &str,
        name: &str,
    ) -> Result<T, CliError> {
        cell.parse().map_err(|_| {
            bad(format!(
                "column `{name}`: cannot parse {}",
                crate::sweep::location::quoted(cell, '`')
            ))
        })
    }
    let instance: u64 = parse(&bad, cells[1], "instance")?;
    let config: u64 = parse(&bad, cells[2], "config")?;
    let run: u32 = parse(&bad, cells[3], "run")?;
    let steps: u64 = parse(&bad, cells[4], "steps")?;
    let diverged: bool = parse(&bad, cells[5], "diverged")?;
    if diverged == cells[6].is_empty() {
        return Err(bad(format!(
            "`diverged` is {diverged} but `divergence_step` is {}",
            if cells[6].is_empty() { "empty" } else { "set" }
        )));
    }
    let divergence: Option<u64> = if diverged {
        Some(parse(&bad, cells[6], "divergence_step")?)
    } else {
        None
    };
    let completed: usize = parse(&bad, cells[7], "completed_points")?;
    let score: f64 = parse(&bad, cells[8], "score")?;
    if !cells[9].is_empty() {
        let last: f64 = parse(&bad, cells[9], "curve_final")?;
        if !last.is_finite() {
            return Err(bad(format!("curve_final {} is not finite", cells[9])));
        }
    }
    if run >= runs
        || config
            .checked_mul(u64::from(runs))
            .and_then(|c| c.checked_add(u64::from(run)))
            != Some(instance)
    {
        return Err(bad(format!(
            "instance {instance} is not config {config} × {runs} runs + run {run}"
        )));
    }
    if completed > scoring.planned || (!diverged && completed != scoring.planned) {
        return Err(bad(format!(
            "{completed} completed points; the spec plans {}{}",
            scoring.planned,
            if diverged {
                " at most"
            } else {
                " for a run that did not diverge"
            }
        )));
    }
    let best = best_score(scoring.task);
    if !score.is_finite() || score < scoring.worst || score > best {
        return Err(bad(format!(
            "score {} is outside the task's range [{}, {}]",
            cells[8],
            num(scoring.worst),
            num(best)
        )));
    }
    let row = Row {
        instance,
        steps,
        diverged,
        completed,
        score,
    };
    if let Some(why) = shape(spec, scoring, &row, divergence) {
        return Err(bad(format!("{why}, which this spec cannot produce")));
    }
    Ok((config as usize, run, row))
}

/// A row that its instance's rerun does not give.
#[derive(Clone, Debug, PartialEq)]
pub struct Differs {
    /// The file that holds the row.
    pub file: PathBuf,
    /// The instance.
    pub instance: u64,
    /// Its configuration.
    pub config: usize,
    /// Its run number.
    pub run: u32,
    /// The row as the file holds it.
    pub stored: String,
    /// The row its rerun gives.
    pub rerun: String,
}

impl std::fmt::Display for Differs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: instance {} (config {}, run {}): the file's row is\n  {}\nbut rerunning the \
             instance gives\n  {}\nthese results are not this spec's (edited, or made by an \
             acrl whose results differ from this one's)",
            self.file.display(),
            self.instance,
            self.config,
            self.run,
            self.stored,
            self.rerun
        )
    }
}

/// A compact results directory, read: the sweep (with no instance rows or
/// curves of its own), its scoring, and every run scored (curves empty),
/// `runs[config]` in run order.
pub struct Compact {
    /// The sweep as a report sees it.
    pub results: SweepResults,
    /// Its scoring.
    pub scoring: Scoring,
    /// Every run, scored; no curve yet.
    pub runs: Vec<Vec<RunScore>>,
    /// Every instance's row as the files hold it, newline included.
    rows: Vec<String>,
    /// The files, shard `K` at index `K`.
    files: Vec<PathBuf>,
}

/// Reads the compact results directory `dir`.
pub fn read(dir: &Path) -> Result<Compact, CliError> {
    let _lock = DirLock::shared(dir)?;
    let spec_path = dir.join(SPEC_TOML);
    let spec_text =
        crate::regular_file::read_to_string(&spec_path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => CliError::Usage(format!(
                "`{}` holds compact results (shard-K-of-N.csv.gz) but no spec.toml: it is written \
             beside them by `acrl compact`, and the rows cannot be read without it; copy it back",
                dir.display()
            )),
            std::io::ErrorKind::InvalidInput | std::io::ErrorKind::InvalidData => {
                CliError::Usage(format!("`{}`: {e}", spec_path.display()))
            }
            _ => CliError::io("cannot read", &spec_path, e),
        })?;
    let spec = spec::parse(&spec_path.display().to_string(), &spec_text)?;
    crate::sweep::limits::check(&spec)?;
    let fp = fingerprint::spec_fingerprint(&spec);
    let legacy = fingerprint::legacy_fingerprint(&spec_text);
    let configs = config_rows(&spec)?;
    let runs = spec.runs;
    let total = configs.len() as u64 * u64::from(runs);

    let mut files: BTreeMap<u64, (Shard, PathBuf)> = BTreeMap::new();
    let mut split: Option<(u64, PathBuf)> = None;
    let entries = fs::read_dir(dir).map_err(|e| CliError::io("cannot list", dir, e))?;
    for entry in entries {
        let path = entry
            .map_err(|e| CliError::io("cannot list", dir, e))?
            .path();
        let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        if !name.ends_with(".csv.gz") {
            continue;
        }
        let shard = parse_file_name(name).ok_or_else(|| {
            CliError::Usage(format!(
                "`{}`: not a compact results name (shard-K-of-N.csv.gz, K in 0..N)",
                path.display()
            ))
        })?;
        if let Some((n, other)) = &split
            && *n != shard.count
        {
            return Err(CliError::Usage(format!(
                "`{}` and `{}` are shards of different splits",
                other.display(),
                path.display()
            )));
        }
        split = Some((shard.count, path.clone()));
        files.insert(shard.index, (shard, path));
    }
    let n = split.map(|(n, _)| n).unwrap_or(1);
    let missing: Vec<String> = (0..n)
        .filter(|k| !files.contains_key(k))
        .map(|k| file_name(Some(Shard { index: k, count: n })))
        .collect();
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(10).map(String::as_str).collect();
        return Err(CliError::Usage(format!(
            "`{}`: {} of {n} shards missing: {}{} (`acrl status SWEEP_DIR --into {}` says \
             where each shard stands, and `--array` which to run again)",
            dir.display(),
            missing.len(),
            shown.join(", "),
            if missing.len() > 10 { ", …" } else { "" },
            dir.display()
        )));
    }

    let summary_stub = Summary {
        format: 1,
        spec_fingerprint: fp.clone(),
        task: spec.task.name().into(),
        precision: spec.precision.name().into(),
        shard: None,
        configs: configs.len() as u64,
        runs,
        instances_in_sweep: total,
        instances: 0,
        diverged: 0,
        instance_steps: 0,
        bit_exact: true,
        curve: match spec.bin_steps {
            Some(_) => "mean reward per step".into(),
            None => "steps per episode".into(),
        },
        files: vec![SPEC_TOML.into()],
    };
    let mut results = SweepResults {
        dir: dir.to_path_buf(),
        spec,
        spec_text,
        summary: summary_stub,
        configs,
        instances: Vec::new(),
        curves: Default::default(),
    };
    let scoring = score::scoring(&results)?;

    let mut grid: Vec<Vec<Option<RunScore>>> =
        vec![vec![None; runs as usize]; results.configs.len()];
    let mut rows: Vec<String> = vec![String::new(); total as usize];
    for (shard, path) in files.values() {
        let text = read_text(path, shard.size(total))?;
        let mut lines = text.lines();
        if lines.next() != Some(HEADER) {
            return Err(CliError::Usage(format!(
                "{}:1: the header should be `{HEADER}`",
                path.display()
            )));
        }
        let mut count = 0u64;
        for (i, line) in lines.enumerate() {
            let at = format!("{}:{}", path.display(), i + 2);
            if line.split(',').next() == Some(legacy.as_str()) && legacy != fp {
                return Err(crate::sweep::fingerprint::needs_migration(
                    dir, &at, &legacy, &fp,
                ));
            }
            let (config, run, row) = parse_row(&at, line, &fp, &results.spec, &scoring)?;
            if row.instance >= total {
                return Err(CliError::Usage(format!(
                    "{at}: instance {} is not in the sweep ({total} instances)",
                    row.instance
                )));
            }
            if !shard.contains(row.instance) {
                return Err(CliError::Usage(format!(
                    "{at}: instance {} is not in shard {shard}",
                    row.instance
                )));
            }
            let slot = &mut grid[config][run as usize];
            if slot.is_some() {
                return Err(CliError::Usage(format!(
                    "{at}: instance {} is listed twice",
                    row.instance
                )));
            }
            let sum = &mut results.summary;
            sum.instances += 1;
            sum.diverged += u64::from(row.diverged);
            sum.instance_steps = sum.instance_steps.checked_add(row.steps).ok_or_else(|| {
                CliError::Usage(format!(
                    "{at}: the steps of the rows so far add up to more than 2^64"
                ))
            })?;
            rows[row.instance as usize] = format!("{line}\n");
            *slot = Some(RunScore {
                run,
                diverged: row.diverged,
                completed: row.completed,
                curve: Vec::new(),
                score: row.score,
            });
            count += 1;
        }
        if count != shard.size(total) {
            return Err(CliError::Usage(format!(
                "`{}`: {count} instances, shard {shard} of this spec has {}",
                path.display(),
                shard.size(total)
            )));
        }
        results
            .summary
            .files
            .push(path.file_name().unwrap().to_string_lossy().into_owned());
    }
    // Every shard held exactly its instances, each once: none is missing.
    let runs: Vec<Vec<RunScore>> = grid
        .into_iter()
        .map(|rs| {
            rs.into_iter()
                .map(|r| r.expect("every shard holds all of its instances"))
                .collect()
        })
        .collect();
    Ok(Compact {
        results,
        scoring,
        runs,
        rows,
        files: files.into_values().map(|(_, p)| p).collect(),
    })
}

impl Compact {
    /// The finished sweep directory `dir` (a whole sweep, or a merged one)
    /// as compact results: read from its journal ([`read::read_verified`]),
    /// each instance's row made as `acrl compact` would make it. A
    /// directory's journal can be checked by reruns this way as compact
    /// files are.
    pub fn from_sweep(dir: &Path) -> Result<Self, CliError> {
        let results = read::read_verified(dir)?;
        if let Some(shard) = results.summary.shard {
            return Err(CliError::Usage(format!(
                "`{}` holds only shard {} of a sweep: verify the merged sweep (`acrl merge`) \
                 or its compact results",
                dir.display(),
                shard.dir_name()
            )));
        }
        let text = rows(&results)?;
        let scoring = score::scoring(&results)?;
        let runs = score::score_runs(&results, &scoring)?;
        let rows: Vec<String> = text.lines().skip(1).map(|l| format!("{l}\n")).collect();
        Ok(Compact {
            results,
            scoring,
            runs,
            rows,
            files: vec![dir.join(crate::sweep::journal::JOURNAL)],
        })
    }

    /// The number of shards the results came in.
    pub fn shards(&self) -> usize {
        self.files.len()
    }

    /// Instance `i`'s row as the files hold it, newline included.
    pub fn row(&self, i: u64) -> &str {
        &self.rows[i as usize]
    }

    /// The number of instances (rows).
    pub fn instances(&self) -> u64 {
        self.rows.len() as u64
    }

    /// The file that holds instance `i`.
    pub fn file_of(&self, i: u64) -> &Path {
        &self.files[(i % self.files.len() as u64) as usize]
    }

    /// Each algorithm's best configuration, by the report's rule.
    pub fn best(&self) -> Vec<usize> {
        let stats = select::config_stats(&self.runs);
        self.results
            .spec
            .algorithms
            .iter()
            .filter_map(|&a| select::best_of(&self.results.configs, &stats, a))
            .collect()
    }

    /// Every configuration the findings compare: each algorithm's best,
    /// its best with traces (τ > 1) and its best without (τ = 1).
    pub fn compared(&self) -> Vec<usize> {
        let stats = select::config_stats(&self.runs);
        super::findings::compared_configs(&self.results.configs, &stats)
    }

    /// Reruns `instances` (CPU backend, `threads` or every core) and checks
    /// each rerun's row against the file's, every column bit for bit;
    /// returns the reruns' scores (with their padded curves), in the order
    /// given, or the first instance whose row differs.
    pub fn rerun_and_check(
        &self,
        instances: &[u64],
        threads: Option<usize>,
        progress: bool,
    ) -> Result<Vec<RunScore>, CliError> {
        let (scores, differ) = self.rerun(instances, threads, progress)?;
        match differ.into_iter().next() {
            Some(d) => Err(CliError::Usage(d.to_string())),
            None => Ok(scores),
        }
    }

    /// Reruns `instances` as [`Compact::rerun_and_check`] does, and returns
    /// the reruns' scores (of the instances whose rows agree, in the order
    /// given) and every row that differs from its rerun.
    pub fn rerun(
        &self,
        instances: &[u64],
        threads: Option<usize>,
        progress: bool,
    ) -> Result<(Vec<RunScore>, Vec<Differs>), CliError> {
        let spec = &self.results.spec;
        let all = configs::enumerate(spec)?;
        let items: Vec<(u64, usize, u32)> = instances
            .iter()
            .map(|&i| {
                let (c, r) = configs::config_and_run(spec, i);
                (i, c as usize, r)
            })
            .collect();
        let mut backend = match threads {
            Some(t) => CpuBackend::with_threads(t),
            None => CpuBackend::all_cores(),
        }
        .map_err(|e| CliError::Io(e.to_string()))?;
        let mut bar = Progress::new(items.len() as u64, 0, progress);
        let mut got: BTreeMap<u64, crate::experiment::RunResult> = BTreeMap::new();
        let bar_cell = std::cell::RefCell::new(&mut bar);
        crate::sweep::run_instances(
            &mut backend,
            spec,
            &all,
            &items,
            &mut |i, r| {
                got.insert(i, r);
                bar_cell.borrow_mut().instance_done();
            },
            &mut |n| bar_cell.borrow_mut().steps(n),
        )
        .map_err(|e| CliError::Io(format!("rerunning instances: {e}")))?;
        bar.finish();
        let fp = &self.results.summary.spec_fingerprint;
        let mut scores = Vec::with_capacity(items.len());
        let mut differ = Vec::new();
        for &(i, c, r) in &items {
            let result = got
                .get(&i)
                .ok_or_else(|| CliError::Io(format!("the rerun of instance {i} did not finish")))?;
            let file = self.file_of(i);
            let (inst, points) = read::instance_of(spec, i, result);
            let rerun = score::score_instance(&inst, &points, &self.scoring, file).map_err(|e| {
                CliError::Usage(format!(
                    "{}: instance {i} (config {c}, run {r}): its rerun does not fit the spec: {e}",
                    file.display()
                ))
            })?;
            let rerun_row = row(fp, &inst, &rerun);
            let stored = &self.rows[i as usize];
            if &rerun_row != stored {
                differ.push(Differs {
                    file: file.to_path_buf(),
                    instance: i,
                    config: c,
                    run: r,
                    stored: stored.trim_end().to_owned(),
                    rerun: rerun_row.trim_end().to_owned(),
                });
                continue;
            }
            scores.push(rerun);
        }
        Ok((scores, differ))
    }

    /// Reruns each algorithm's best configuration on the sweep's own run
    /// numbers (CPU backend, `threads` or every core) to give it its curves,
    /// after checking every rerun's row against the file's bit for bit.
    pub fn rerun_best(
        &mut self,
        threads: Option<usize>,
        progress: bool,
    ) -> Result<Vec<usize>, CliError> {
        let best = self.best();
        let runs = self.results.spec.runs;
        let instances: Vec<u64> = best
            .iter()
            .flat_map(|&c| (0..runs).map(move |r| c as u64 * u64::from(runs) + u64::from(r)))
            .collect();
        let reruns = self.rerun_and_check(&instances, threads, progress)?;
        for (&i, rerun) in instances.iter().zip(reruns) {
            let (c, r) = configs::config_and_run(&self.results.spec, i);
            self.runs[c as usize][r as usize].curve = rerun.curve;
        }
        Ok(best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(r: Result<String, CliError>) -> String {
        match r {
            Ok(_) => "ok".into(),
            Err(e) => e.to_string(),
        }
    }

    /// A shard of 2 rows may take (2 + 1)·256 = 768 bytes, compressed or
    /// not: exactly that much is read on, one byte more is refused.
    #[test]
    fn a_file_may_take_exactly_its_rows_bound_and_no_more() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("shard-0-of-1.csv.gz");
        let limit = 3 * MAX_ROW_BYTES as usize;
        // Compressed: junk of the bound's size goes on to the gzip check.
        std::fs::write(&path, vec![b'x'; limit]).unwrap();
        let m = message(read_text(&path, 2));
        assert!(m.contains("not a whole gzip file"), "{m}");
        std::fs::write(&path, vec![b'x'; limit + 1]).unwrap();
        let m = message(read_text(&path, 2));
        assert!(
            m.contains("769 bytes or more, more than a shard of 2 rows"),
            "{m}"
        );
        // Decompressed: text of the bound's size is read whole.
        let text = "a".repeat(limit);
        std::fs::write(&path, gzip(&text)).unwrap();
        assert_eq!(read_text(&path, 2).unwrap(), text);
        std::fs::write(&path, gzip(&(text + "a"))).unwrap();
        let m = message(read_text(&path, 2));
        assert!(m.contains("decompresses to more than 768 bytes"), "{m}");
    }
}
