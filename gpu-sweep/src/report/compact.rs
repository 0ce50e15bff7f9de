//! Compact results: what a report needs of a sweep, small enough to commit.
//!
//! A sweep's directory holds every run's whole curve (`curves.csv`, and the
//! journal): for the paper's full Fig. 1 grid that is millions of rows. The
//! report needs of most runs only the score, so `acrl compact` keeps, per
//! instance, one row of a gzipped CSV:
//!
//! `spec,instance,config,run,steps,diverged,divergence_step,completed_points,score,curve_final`
//!
//! - `spec`: the spec's fingerprint ([`results::spec_fingerprint`]), on
//!   every row, so a row can never be read against another spec;
//! - `score`: the run's score with the divergence rule applied
//!   ([`score::pad_and_score`]), exactly (shortest round-trip form), the
//!   number every choice and test of the report starts from;
//! - `completed_points`: curve points before it diverged (all of them if it
//!   did not); `curve_final` and `steps` as in `instances.csv`.
//!
//! Each shard `shard-K-of-N/` of a sweep becomes `shard-K-of-N.csv.gz` in a
//! results directory beside a copy of `spec.toml` (a whole sweep becomes
//! `shard-0-of-1.csv.gz`); the files are byte for byte the same whoever
//! makes them (no time stamp in the gzip header).
//!
//! **Reading.** `acrl report DIR` on such a directory checks that shards
//! `0..N` of one split are all there, that every row names this spec and an
//! instance of its shard (`instance = config × runs + run`, `instance mod N
//! = K`), that every instance appears exactly once, and that each row is a
//! possible run (a run that did not diverge completed every point; a score
//! no lower than the task's worst). The learning curves are not kept: the
//! report reruns each algorithm's best configuration on the sweep's own run
//! numbers (CPU backend, bit for bit the reference) and draws them from
//! those runs, after checking that every rerun's score, divergence and
//! completed points equal the committed row's bit for bit. A score edited
//! upwards so that its configuration wins is caught there; one edited
//! elsewhere is not (the file records work done, it does not prove it).

use std::collections::BTreeMap;
use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use clap::Args;
use flate2::Compression;
use flate2::read::GzDecoder;
use flate2::write::GzEncoder;

use super::read::{self, ConfigRow, SweepResults};
use super::score::{self, RunScore, Scoring};
use super::select;
use crate::cli_error::CliError;
use crate::output_dir::OutputDir;
use crate::sweep::CpuBackend;
use crate::sweep::configs;
use crate::sweep::dir_lock::DirLock;
use crate::sweep::progress::Progress;
use crate::sweep::results::{self, CURVES_CSV, SPEC_TOML, SUMMARY_JSON, Summary, num};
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
    let (k, n) = name
        .strip_prefix("shard-")?
        .strip_suffix(".csv.gz")?
        .split_once("-of-")?;
    let shard = Shard {
        index: k.parse().ok()?,
        count: n.parse().ok()?,
    };
    (shard.index < shard.count && file_name(Some(shard)) == name).then_some(shard)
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
        s.push_str(&format!(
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
        ));
    }
    Ok(s)
}

/// `text` gzipped, with no time stamp or name in the header.
fn gzip(text: &str) -> Vec<u8> {
    let mut e = GzEncoder::new(Vec::new(), Compression::best());
    e.write_all(text.as_bytes()).expect("writing to memory");
    e.finish().expect("writing to memory")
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
    let _lock = DirLock::exclusive(&args.into)?;
    let out = OutputDir::existing(&args.into);
    let mut written = 0;
    for dir in &dirs {
        let results = read::read_finished(dir, true)?;
        if !results.summary.bit_exact {
            return Err(CliError::Usage(format!(
                "`{}`: not every instance is bit-exact (a hardware adapter without the \
                 promise): compact results are checked by bit-exact reruns on the CPU, so \
                 they must come from a bit-exact backend",
                dir.display()
            )));
        }
        let spec_path = args.into.join(SPEC_TOML);
        match fs::read_to_string(&spec_path) {
            Ok(t) if t == results.spec_text => {}
            Ok(_) => {
                return Err(CliError::Usage(format!(
                    "`{}` holds compact results of another spec (its spec.toml differs from `{}`'s)",
                    args.into.display(),
                    dir.display()
                )));
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                out.stage(SPEC_TOML, results.spec_text.as_bytes())?;
                out.commit(SPEC_TOML)?;
            }
            Err(e) => return Err(CliError::io("cannot read", &spec_path, e)),
        }
        let name = file_name(results.summary.shard);
        out.stage(&name, &gzip(&rows(&results)?))?;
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
        eprintln!(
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

/// Whether `dir` holds compact results (a `spec.toml` and no
/// `summary.json`, and at least one `shard-K-of-N.csv.gz`).
pub fn is_compact(dir: &Path) -> bool {
    dir.join(SPEC_TOML).is_file()
        && !dir.join(SUMMARY_JSON).exists()
        && fs::read_dir(dir).is_ok_and(|entries| {
            entries.filter_map(Result::ok).any(|e| {
                e.file_name()
                    .to_str()
                    .is_some_and(|n| parse_file_name(n).is_some())
            })
        })
}

/// The configurations of `spec` as `configs.csv` would give them.
fn config_rows(spec: &spec::SweepSpec) -> Result<Vec<ConfigRow>, CliError> {
    Ok(configs::enumerate(spec)?
        .into_iter()
        .map(|c| ConfigRow {
            id: c.id,
            algorithm: c.algorithm,
            tau: c.decay.tau,
            alpha_v: c.alpha_v.map(|s| s.factor),
            alpha_u: c.alpha_u.factor,
            alpha_r: c.alpha_r.map(|s| s.factor),
            alpha_w: c.alpha_w.map(|s| s.factor),
        })
        .collect())
}

/// One compact row, read and checked.
struct Row {
    instance: u64,
    steps: u64,
    diverged: bool,
    completed: usize,
    score: f64,
}

fn parse_row(
    at: &str,
    line: &str,
    fp: &str,
    runs: u32,
    scoring: &Scoring,
) -> Result<(usize, u32, Row), CliError> {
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
            "the row belongs to the spec `{}`, this directory's spec.toml is `{fp}`",
            cells[0]
        )));
    }
    fn parse<T: std::str::FromStr>(
        bad: &dyn Fn(String) -> CliError,
        cell: &str,
        name: &str,
    ) -> Result<T, CliError> {
        cell.parse()
            .map_err(|_| bad(format!("column `{name}`: cannot parse `{cell}`")))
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
    if diverged {
        let _: u64 = parse(&bad, cells[6], "divergence_step")?;
    }
    let completed: usize = parse(&bad, cells[7], "completed_points")?;
    let score: f64 = parse(&bad, cells[8], "score")?;
    if !cells[9].is_empty() {
        let _: f64 = parse(&bad, cells[9], "curve_final")?;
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
    if !score.is_finite() || score < scoring.worst {
        return Err(bad(format!(
            "score {} is below the task's worst value {}",
            cells[8],
            num(scoring.worst)
        )));
    }
    Ok((
        config as usize,
        run,
        Row {
            instance,
            steps,
            diverged,
            completed,
            score,
        },
    ))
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
    /// The files, shard `K` at index `K`.
    files: Vec<PathBuf>,
}

/// Reads the compact results directory `dir`.
pub fn read(dir: &Path) -> Result<Compact, CliError> {
    let _lock = DirLock::shared(dir)?;
    let spec_path = dir.join(SPEC_TOML);
    let spec_text =
        fs::read_to_string(&spec_path).map_err(|e| CliError::io("cannot read", &spec_path, e))?;
    let spec = spec::parse(&spec_path.display().to_string(), &spec_text)?;
    let fp = results::spec_fingerprint(&spec_text);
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
            "`{}`: {} of {n} shards missing: {}{}",
            dir.display(),
            missing.len(),
            shown.join(", "),
            if missing.len() > 10 { ", …" } else { "" }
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
    for (shard, path) in files.values() {
        let mut text = String::new();
        GzDecoder::new(fs::File::open(path).map_err(|e| CliError::io("cannot open", path, e))?)
            .read_to_string(&mut text)
            .map_err(|e| CliError::io("cannot read (gzip)", path, e))?;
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
            let (config, run, row) = parse_row(&at, line, &fp, runs, &scoring)?;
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
            results.summary.instances += 1;
            results.summary.diverged += u64::from(row.diverged);
            results.summary.instance_steps += row.steps;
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
        files: files.into_values().map(|(_, p)| p).collect(),
    })
}

impl Compact {
    /// The number of shards the results came in.
    pub fn shards(&self) -> usize {
        self.files.len()
    }

    /// Reruns each algorithm's best configuration on the sweep's own run
    /// numbers (CPU backend, `threads` or every core) to give it its curves,
    /// after checking every rerun against its row bit for bit.
    pub fn rerun_best(
        &mut self,
        threads: Option<usize>,
        progress: bool,
    ) -> Result<Vec<usize>, CliError> {
        let stats = select::config_stats(&self.runs);
        let best: Vec<usize> = self
            .results
            .spec
            .algorithms
            .iter()
            .filter_map(|&a| select::best_of(&self.results.configs, &stats, a))
            .collect();
        let spec = &self.results.spec;
        let all = configs::enumerate(spec)?;
        let runs = spec.runs;
        let items: Vec<(u64, usize, u32)> = best
            .iter()
            .flat_map(|&c| {
                (0..runs).map(move |r| (c as u64 * u64::from(runs) + u64::from(r), c, r))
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
        .map_err(|e| CliError::Io(format!("rerunning the best configurations: {e}")))?;
        bar.finish();
        let binned = spec.bin_steps.is_some();
        for &(i, c, r) in &items {
            let result = got
                .get(&i)
                .ok_or_else(|| CliError::Io(format!("the rerun of instance {i} did not finish")))?;
            let file = self.files[(i % self.files.len() as u64) as usize].display();
            let points = score::result_points(result, binned);
            let diverged = result.diverged.is_some();
            let rerun = score::score_points(r, diverged, &points, &self.scoring).map_err(|e| {
                CliError::Usage(format!(
                    "{file}: instance {i} (config {c}, run {r}): its rerun {e}"
                ))
            })?;
            let row = &mut self.runs[c][r as usize];
            if rerun.score.to_bits() != row.score.to_bits()
                || diverged != row.diverged
                || points.len() != row.completed
            {
                return Err(CliError::Usage(format!(
                    "{}: instance {i} (config {c}, run {r}): the file says score {}, diverged \
                     {}, {} points, but rerunning it gives score {}, diverged {diverged}, {} \
                     points: these results are not this spec's (edited, or made by an acrl \
                     whose results differ from this one's)",
                    file,
                    num(row.score),
                    row.diverged,
                    row.completed,
                    num(rerun.score),
                    points.len()
                )));
            }
            row.curve = rerun.curve;
        }
        Ok(best)
    }
}
