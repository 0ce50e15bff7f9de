//! `acrl status`: which shards of a sharded sweep are finished, partial or
//! missing (and, given the compact results directory, compacted), the
//! totals, the time the rest should take at the finished shards' rate, and
//! the job-array list that runs exactly the unfinished ones.
//!
//! Everything is read, nothing written or locked: a shard a task is running
//! shows as partial, with the instances its journal holds so far.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use clap::Args;

use super::journal::{self, JOURNAL};
use super::results::{SPEC_TOML, SUMMARY_JSON, TIMING_JSON};
use super::shard::Shard;
use super::{configs, spec};
use crate::cli_error::CliError;

/// The exit status when some shard is not done (0: all are).
pub const NOT_DONE: u8 = 3;

/// `acrl status`.
#[derive(Args, Debug)]
#[command(
    about = "Say which shards of a sharded sweep are finished, partial or missing",
    long_about = "Reads SWEEP_DIR (the --out of `acrl sweep --shard K/N`) and lists, per shard, \
        whether it is finished (summary.json), partial (with the instances its journal holds) \
        or missing, and, with --into, whether its compact file is there; then the totals and \
        the time the rest should take at the finished shards' rate. --array prints only the \
        job-array list of the shards not done (e.g. `--array=3,7-9`), to resubmit exactly those.\n\n\
        Exit status: 0 when every shard is done (finished; with --into, compacted), 3 when some \
        are not, 2 for a directory it cannot read as a sharded sweep."
)]
pub struct StatusArgs {
    /// The directory holding the shard-K-of-N directories.
    #[arg(value_name = "SWEEP_DIR")]
    pub dir: PathBuf,
    /// The split, when no shard has started yet (else read from the shards' names).
    #[arg(long, value_name = "N")]
    pub shards: Option<u64>,
    /// The spec, when no shard has started yet (else read from a shard's spec.toml).
    #[arg(long, value_name = "SPEC")]
    pub spec: Option<PathBuf>,
    /// The compact results directory: a shard is done once its compact file is there.
    #[arg(long, value_name = "DIR")]
    pub into: Option<PathBuf>,
    /// Print only the `--array=` list of the shards not done.
    #[arg(long)]
    pub array: bool,
}

/// Where one shard stands.
#[derive(Clone, Debug, PartialEq)]
pub enum State {
    /// No directory yet.
    Missing,
    /// A directory whose journal holds this many instances.
    Partial(u64),
    /// Finished (`summary.json`).
    Finished,
}

/// One shard's line of the status.
#[derive(Clone, Debug, PartialEq)]
pub struct ShardStatus {
    /// The shard.
    pub shard: Shard,
    /// Its state.
    pub state: State,
    /// Whether its compact file is in `--into`.
    pub compacted: bool,
    /// Its instances.
    pub size: Option<u64>,
    /// Wall seconds per instance run, from a finished shard's `timing.json`.
    pub seconds_per_instance: Option<f64>,
}

impl ShardStatus {
    /// Whether the shard needs no more work (with `into`: its compact file).
    pub fn done(&self, into: bool) -> bool {
        if into {
            self.compacted
        } else {
            self.compacted || self.state == State::Finished
        }
    }
}

/// The shards `dir` names with `suffix` (`""`: directories).
fn listed(dir: &Path, suffix: &str) -> Result<Vec<Shard>, CliError> {
    let entries = match fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(CliError::io("cannot list", dir, e)),
    };
    let mut out = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| CliError::io("cannot list", dir, e))?;
        if let Some(s) = entry
            .file_name()
            .to_str()
            .and_then(|n| Shard::from_name(n, suffix))
        {
            out.push(s);
        }
    }
    Ok(out)
}

/// The instances of the sweep whose spec (file name, text) is given.
fn total_instances(spec_text: Option<(String, String)>) -> Result<Option<u64>, CliError> {
    let Some((name, text)) = spec_text else {
        return Ok(None);
    };
    let spec = spec::parse(&name, &text)?;
    super::limits::check(&spec)?;
    Ok(Some(
        configs::count(&spec).saturating_mul(u64::from(spec.runs)),
    ))
}

/// The status of every shard of `args.dir`.
pub fn status(args: &StatusArgs) -> Result<Vec<ShardStatus>, CliError> {
    if !args.dir.is_dir() && args.shards.is_none() {
        return Err(CliError::Usage(format!(
            "`{}` does not exist: give --shards N (and --spec) to list a split none of whose \
             shards has started",
            args.dir.display()
        )));
    }
    let mut found = listed(&args.dir, "")?;
    if let Some(into) = &args.into {
        found.extend(listed(into, ".csv.gz")?);
    }
    let mut counts: Vec<u64> = found.iter().map(|s| s.count).collect();
    counts.extend(args.shards);
    counts.sort_unstable();
    counts.dedup();
    let count = match counts.as_slice() {
        [n] => *n,
        [] => {
            return Err(CliError::Usage(format!(
                "`{}` holds no shard-K-of-N directories: give --shards N to name the split",
                args.dir.display()
            )));
        }
        many => {
            let shown: Vec<String> = many.iter().map(u64::to_string).collect();
            return Err(CliError::Usage(format!(
                "`{}` mixes shards of splits into {} (or --shards names another): one split at a time",
                args.dir.display(),
                shown.join(", ")
            )));
        }
    };
    // The spec: --spec, or a shard's, or the compact results'.
    let mut spec_text = None;
    if let Some(p) = &args.spec {
        let t = crate::regular_file::read_to_string(p)
            .map_err(|e| CliError::io("cannot read", p, e))?;
        spec_text = Some((p.display().to_string(), t));
    } else {
        let candidates = found
            .iter()
            .map(|s| args.dir.join(s.dir_name()).join(SPEC_TOML))
            .chain(args.into.iter().map(|d| d.join(SPEC_TOML)));
        for p in candidates {
            if let Ok(t) = crate::regular_file::read_to_string(&p) {
                spec_text = Some((p.display().to_string(), t));
                break;
            }
        }
    }
    let total = total_instances(spec_text)?;
    let mut out = Vec::new();
    for index in 0..count {
        let shard = Shard { index, count };
        let dir = args.dir.join(shard.dir_name());
        let state = if dir.join(SUMMARY_JSON).is_file() {
            State::Finished
        } else if dir.is_dir() {
            State::Partial(journal::read(&dir.join(JOURNAL))?.records.len() as u64)
        } else {
            State::Missing
        };
        let seconds_per_instance = (state == State::Finished)
            .then(|| timing(&dir.join(TIMING_JSON)))
            .flatten();
        let compacted = args
            .into
            .as_ref()
            .is_some_and(|d| d.join(format!("{}.csv.gz", shard.dir_name())).is_file());
        out.push(ShardStatus {
            shard,
            state,
            compacted,
            size: total.map(|t| shard.size(t)),
            seconds_per_instance,
        });
    }
    Ok(out)
}

/// Wall seconds per instance run, from a `timing.json`.
fn timing(path: &Path) -> Option<f64> {
    let text = crate::regular_file::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let run = v["instances_run"].as_f64()?;
    (run > 0.0).then(|| v["wall_seconds"].as_f64().map(|w| w / run))?
}

/// `3,7-9`: the indices as runs of consecutive numbers.
pub fn array_list(indices: &[u64]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let start = indices[i];
        let mut end = start;
        while i + 1 < indices.len() && indices[i + 1] == end + 1 {
            i += 1;
            end = indices[i];
        }
        parts.push(if start == end {
            start.to_string()
        } else {
            format!("{start}-{end}")
        });
        i += 1;
    }
    parts.join(",")
}

/// Seconds as `1 h 02 min` or `42 s`.
fn duration(s: f64) -> String {
    let s = s.round() as u64;
    match s {
        0..60 => format!("{s} s"),
        60..3600 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, s % 3600 / 60),
    }
}

/// The status as text: a line per shard, then the totals.
pub fn describe(shards: &[ShardStatus], into: bool) -> String {
    let mut s = String::new();
    for st in shards {
        let size = st.size.map_or("?".into(), |n| n.to_string());
        let state = match st.state {
            State::Missing => "missing".to_string(),
            State::Partial(n) => format!("partial: {n} of {size} instances"),
            State::Finished => format!("finished: {size} instances"),
        };
        let compacted = if into {
            if st.compacted {
                ", compacted"
            } else {
                ", not compacted"
            }
        } else {
            ""
        };
        let _ = writeln!(s, "{}: {state}{compacted}", st.shard.dir_name());
    }
    let n = shards.len();
    let count = |f: &dyn Fn(&ShardStatus) -> bool| shards.iter().filter(|s| f(s)).count();
    let finished = count(&|s| s.state == State::Finished);
    let partial = count(&|s| matches!(s.state, State::Partial(_)));
    let missing = count(&|s| s.state == State::Missing);
    let _ = write!(
        s,
        "shards: {finished} finished, {partial} partial, {missing} missing of {n}"
    );
    if into {
        let _ = write!(s, "; {} compacted", count(&|s| s.compacted));
    }
    s.push('\n');
    let sizes: Option<Vec<u64>> = shards.iter().map(|s| s.size).collect();
    if let Some(sizes) = sizes {
        let total: u64 = sizes.iter().sum();
        let done: u64 = shards
            .iter()
            .zip(&sizes)
            .map(|(s, &size)| match s.state {
                State::Finished => size,
                State::Partial(k) => k.min(size),
                State::Missing if s.compacted => size,
                State::Missing => 0,
            })
            .sum();
        let _ = writeln!(s, "instances: {done} of {total} done");
        let rates: Vec<f64> = shards
            .iter()
            .filter_map(|s| s.seconds_per_instance)
            .collect();
        if !rates.is_empty() && done < total {
            let per = rates.iter().sum::<f64>() / rates.len() as f64;
            let _ = writeln!(
                s,
                "remaining: {} instances, about {} of one task's time at the {} finished \
                 shards' {per:.4} s per instance (divide by the tasks running at once)",
                total - done,
                duration(per * (total - done) as f64),
                rates.len()
            );
        }
    }
    let todo: Vec<u64> = shards
        .iter()
        .filter(|s| !s.done(into))
        .map(|s| s.shard.index)
        .collect();
    if todo.is_empty() {
        let _ = writeln!(s, "all {n} shards done");
    } else {
        let _ = writeln!(
            s,
            "not done: {} shard(s); resubmit them with --array={}",
            todo.len(),
            array_list(&todo)
        );
    }
    s
}

/// Runs `acrl status`; `Ok(true)` when every shard is done.
pub fn main(args: &StatusArgs) -> Result<bool, CliError> {
    let shards = status(args)?;
    let into = args.into.is_some();
    let todo: Vec<u64> = shards
        .iter()
        .filter(|s| !s.done(into))
        .map(|s| s.shard.index)
        .collect();
    if args.array {
        if !todo.is_empty() {
            println!("--array={}", array_list(&todo));
        }
    } else {
        print!("{}", describe(&shards, into));
    }
    Ok(todo.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_lists_join_consecutive_shards() {
        assert_eq!(array_list(&[]), "");
        assert_eq!(array_list(&[4]), "4");
        assert_eq!(array_list(&[0, 1, 2, 5, 7, 8]), "0-2,5,7-8");
        assert_eq!(array_list(&[3, 9]), "3,9");
    }

    #[test]
    fn shard_names_are_read_exactly() {
        let s = |index, count| Some(Shard { index, count });
        assert_eq!(Shard::from_name("shard-3-of-10", ""), s(3, 10));
        assert_eq!(
            Shard::from_name("shard-3-of-10.csv.gz", ".csv.gz"),
            s(3, 10)
        );
        for bad in [
            "shard-10-of-10",
            "shard-03-of-10",
            "shard-3-of-10x",
            "shard-3-of-",
        ] {
            assert_eq!(Shard::from_name(bad, ""), None, "{bad}");
        }
    }
}
