//! Where a report's results came from: the acrl commit that made each part
//! of the sweep, as its results directory records it, and the commit of the
//! acrl that made the report ([`crate::build_info`]).
//!
//! What is read, and nothing else (what no file records is said to be
//! unrecorded, never guessed):
//! - compact results: `timings.tsv` beside the files, if there is one (as
//!   `scripts/fig1-full.sh` writes it: tab-separated, a header naming a
//!   `shard` column, `K/N`, and a `commit` column), one line per shard run;
//! - a sweep or shard directory: its `timing.json`'s `made_by` (each
//!   commit and the instances it ran, over the invocations that finished;
//!   instances of an invocation that was killed are unrecorded);
//! - a merged directory: the same of each `shard-K-of-N/` inside it that
//!   holds this spec's shard.
//!
//! A `timings.tsv` that cannot be read as such (no `shard` or `commit`
//! column, a shard that is not one of this split's, a commit that is not a
//! commit) is refused, naming the file and line: a damaged record is not
//! passed off as none.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde_json::{Value, json};

use crate::build_info::BuildCommit;
use crate::cli_error::CliError;
use crate::sweep::results::{SUMMARY_JSON, Summary, TIMING_JSON};
use crate::sweep::shard::Shard;

/// The file of compact results that records each shard's run.
pub const TIMINGS_TSV: &str = "timings.tsv";

/// A part of the results and the commit that made it.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// The shard (`None`: the whole sweep, or the part of it `instances`
    /// counts).
    pub shard: Option<Shard>,
    /// Its instances.
    pub instances: u64,
    /// The commit that made it; `None`: not recorded (a recorded commit may
    /// itself be unknown: a binary not built from a git checkout).
    pub commit: Option<BuildCommit>,
    /// The file it is recorded in, relative to the results directory.
    pub recorded_in: Option<String>,
}

/// A report's provenance.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// The acrl that made the report.
    pub report: BuildCommit,
    /// The parts of the results, each with its commit.
    pub parts: Vec<Part>,
}

impl Provenance {
    /// The provenance of results made of `parts`, reported by this binary.
    pub fn new(parts: Vec<Part>) -> Self {
        Self {
            report: BuildCommit::this_build(),
            parts,
        }
    }

    /// The parts grouped by commit (unrecorded last), in shard order.
    fn groups(&self) -> Vec<(Option<&BuildCommit>, Vec<&Part>)> {
        let mut by: BTreeMap<(bool, Option<&BuildCommit>), Vec<&Part>> = BTreeMap::new();
        for p in &self.parts {
            by.entry((p.commit.is_none(), p.commit.as_ref()))
                .or_default()
                .push(p);
        }
        by.into_iter().map(|((_, c), ps)| (c, ps)).collect()
    }

    /// The section of report.md.
    pub fn markdown(&self) -> String {
        let mut s = String::from("## Provenance\n\n");
        let _ = write!(
            s,
            "This report was made by acrl {}. The results were made by ",
            self.report.describe()
        );
        let groups = self.groups();
        let mut items = Vec::new();
        for (commit, parts) in &groups {
            let what = describe_parts(parts);
            let files: Vec<String> = {
                let mut f: Vec<String> =
                    parts.iter().filter_map(|p| p.recorded_in.clone()).collect();
                f.sort();
                f.dedup();
                f
            };
            let source = match files.as_slice() {
                [] => String::new(),
                [one] => format!(", as the results' `{one}` records"),
                _ => format!(", as the shards' `{TIMING_JSON}` record"),
            };
            items.push(match commit {
                Some(c) => format!("acrl {} ({what}{source})", c.describe()),
                None => format!("an acrl whose commit is not recorded ({what})"),
            });
        }
        if items.is_empty() {
            items.push("nothing recorded".into());
        }
        let _ = writeln!(s, "{}.\n", items.join("; "));
        s
    }

    /// The `"provenance"` value of findings.json.
    pub fn json(&self) -> Value {
        let results: Vec<Value> = self
            .groups()
            .into_iter()
            .map(|(commit, parts)| {
                let mut v = commit.map_or_else(
                    || json!({ "acrl_commit": null, "uncommitted_changes": null }),
                    BuildCommit::json,
                );
                let shards: Vec<String> = parts
                    .iter()
                    .filter_map(|p| p.shard.map(|s| format!("{}/{}", s.index, s.count)))
                    .collect();
                let mut files: Vec<String> =
                    parts.iter().filter_map(|p| p.recorded_in.clone()).collect();
                files.sort();
                files.dedup();
                v["recorded"] = Value::from(commit.is_some());
                v["instances"] = Value::from(parts.iter().map(|p| p.instances).sum::<u64>());
                v["shards"] = json!(shards);
                v["recorded_in"] = json!(files);
                v
            })
            .collect();
        json!({ "report": self.report.json(), "results": results })
    }
}

/// `shards 0–26, 30 of 50 (287,000 instances)`, `the sweep (60 instances)`.
fn describe_parts(parts: &[&Part]) -> String {
    let n: u64 = parts.iter().map(|p| p.instances).sum();
    let mut shards: Vec<Shard> = parts.iter().filter_map(|p| p.shard).collect();
    if shards.is_empty() {
        return format!("{} instances of the sweep", group_digits(n));
    }
    shards.sort_by_key(|s| s.index);
    shards.dedup();
    let mut runs: Vec<String> = Vec::new();
    let mut i = 0;
    while i < shards.len() {
        let mut j = i;
        while j + 1 < shards.len() && shards[j + 1].index == shards[j].index + 1 {
            j += 1;
        }
        runs.push(if j > i + 1 {
            format!("{}–{}", shards[i].index, shards[j].index)
        } else if j == i + 1 {
            format!("{}, {}", shards[i].index, shards[j].index)
        } else {
            shards[i].index.to_string()
        });
        i = j + 1;
    }
    let word = if shards.len() == 1 { "shard" } else { "shards" };
    format!(
        "{word} {} of {}, {} instances",
        runs.join(", "),
        shards[0].count,
        group_digits(n)
    )
}

/// `539460` → `539,460`.
fn group_digits(n: u64) -> String {
    let d = n.to_string();
    let mut out = String::new();
    for (i, c) in d.chars().enumerate() {
        if i > 0 && (d.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// The parts of the compact results in `dir`, split in `split` shards of a
/// sweep of `total` instances: each shard with the commit(s) `timings.tsv`
/// records for it, or unrecorded.
pub fn of_compact(dir: &Path, split: u64, total: u64) -> Result<Vec<Part>, CliError> {
    let path = dir.join(TIMINGS_TSV);
    let mut recorded: BTreeMap<u64, Vec<BuildCommit>> = BTreeMap::new();
    match crate::regular_file::read_to_string(&path) {
        Ok(text) => {
            let bad = |line: usize, why: String| {
                CliError::Usage(format!("{}:{line}: {why}", path.display()))
            };
            let mut lines = text.lines();
            let header: Vec<&str> = lines.next().unwrap_or("").split('\t').collect();
            let col = |name: &str| {
                header
                    .iter()
                    .position(|h| *h == name)
                    .ok_or_else(|| bad(1, format!("the header names no `{name}` column")))
            };
            let (shard_col, commit_col) = (col("shard")?, col("commit")?);
            for (i, line) in lines.enumerate() {
                let at = i + 2;
                let cells: Vec<&str> = line.split('\t').collect();
                if cells.len() != header.len() {
                    return Err(bad(
                        at,
                        format!(
                            "{} fields where the header has {}",
                            cells.len(),
                            header.len()
                        ),
                    ));
                }
                let shard = cells[shard_col]
                    .split_once('/')
                    .and_then(|(k, n)| Some((k.parse::<u64>().ok()?, n.parse::<u64>().ok()?)))
                    .filter(|&(k, n)| n == split && k < n)
                    .ok_or_else(|| {
                        bad(
                            at,
                            format!(
                                "shard {} is not one of this split's 0/{split}..{}/{split}",
                                crate::sweep::location::quoted(cells[shard_col], '`'),
                                split - 1
                            ),
                        )
                    })?;
                let commit = BuildCommit::parse(cells[commit_col]).ok_or_else(|| {
                    bad(
                        at,
                        format!(
                            "commit {} is not a commit (a short hash, with `+changes` if the \
                             tree had changes, or `unknown`)",
                            crate::sweep::location::quoted(cells[commit_col], '`')
                        ),
                    )
                })?;
                let list = recorded.entry(shard.0).or_default();
                if !list.contains(&commit) {
                    list.push(commit);
                }
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(CliError::io("cannot read", &path, e)),
    }
    let mut parts = Vec::new();
    for k in 0..split {
        let shard = Shard {
            index: k,
            count: split,
        };
        let instances = shard.size(total);
        match recorded.get(&k) {
            // A shard run twice by different commits: each named, its
            // instances counted once, with the first.
            Some(commits) => {
                for (j, c) in commits.iter().enumerate() {
                    parts.push(Part {
                        shard: Some(shard),
                        instances: if j == 0 { instances } else { 0 },
                        commit: Some(c.clone()),
                        recorded_in: Some(TIMINGS_TSV.into()),
                    });
                }
            }
            None => parts.push(Part {
                shard: Some(shard),
                instances,
                commit: None,
                recorded_in: None,
            }),
        }
    }
    Ok(parts)
}

/// The parts of the finished sweep or shard directory `dir`, whose summary
/// is `summary`: from its `timing.json`, or for a merged directory, from its
/// shard directories'.
pub fn of_sweep(dir: &Path, summary: &Summary) -> Result<Vec<Part>, CliError> {
    let own = made_by(dir, TIMING_JSON, summary.shard, summary.instances)?;
    if own.iter().any(|p| p.commit.is_some()) || summary.shard.is_some() {
        return Ok(own);
    }
    // A merged directory: the shards inside it, if they are this sweep's.
    let mut parts = Vec::new();
    let mut count = None;
    if let Ok(entries) = std::fs::read_dir(dir) {
        let mut names: Vec<(Shard, String)> = entries
            .filter_map(Result::ok)
            .filter_map(|e| {
                let name = e.file_name().to_str()?.to_owned();
                Some((Shard::from_name(&name, "")?, name))
            })
            .collect();
        names.sort_by_key(|(s, _)| s.index);
        for (shard, name) in names {
            let sub = dir.join(&name);
            let Ok(text) = crate::regular_file::read_to_string(&sub.join(SUMMARY_JSON)) else {
                continue;
            };
            let Ok(theirs) = serde_json::from_str::<Summary>(&text) else {
                continue;
            };
            if theirs.spec_fingerprint != summary.spec_fingerprint
                || theirs.shard != Some(shard)
                || count.is_some_and(|n| n != shard.count)
            {
                continue;
            }
            count = Some(shard.count);
            let rel = format!("{name}/{TIMING_JSON}");
            parts.extend(made_by(dir, &rel, Some(shard), theirs.instances)?);
        }
    }
    let covered: u64 = parts.iter().map(|p| p.instances).sum();
    if parts.is_empty() || covered != summary.instances {
        return Ok(own);
    }
    Ok(parts)
}

/// The parts `dir/rel` (a `timing.json`) records of a directory of
/// `instances` instances (the slice `shard`): each commit's, and the rest
/// unrecorded.
fn made_by(
    dir: &Path,
    rel: &str,
    shard: Option<Shard>,
    instances: u64,
) -> Result<Vec<Part>, CliError> {
    let path = dir.join(rel);
    let mut parts = Vec::new();
    let mut covered = 0u64;
    if let Ok(text) = crate::regular_file::read_to_string(&path)
        && let Ok(v) = serde_json::from_str::<Value>(&text)
        && let Some(list) = v.get("made_by").and_then(Value::as_array)
    {
        for e in list {
            let (Some(c), Some(n)) = (
                e["acrl_commit"].as_str().and_then(BuildCommit::parse),
                e["instances"].as_u64(),
            ) else {
                return Err(CliError::Usage(format!(
                    "`{}`: `made_by` holds {e}, not a commit and its instances",
                    path.display()
                )));
            };
            let n = n.min(instances - covered);
            covered += n;
            parts.push(Part {
                shard,
                instances: n,
                commit: Some(c),
                recorded_in: Some(rel.to_owned()),
            });
        }
    }
    if covered < instances {
        parts.push(Part {
            shard,
            instances: instances - covered,
            commit: None,
            recorded_in: None,
        });
    }
    Ok(parts)
}
