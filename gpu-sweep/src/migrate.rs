//! `acrl migrate`: carries results made before the fingerprint of the
//! parsed spec ([`crate::sweep::fingerprint`]) over to it.
//!
//! Results of that time carry the old form of their spec's fingerprint,
//! FNV-1a 64 of `spec.toml`'s bytes ([`legacy_fingerprint`]): in every
//! journal line and `summary.json` of a sweep directory, and on every row
//! of compact results. Since the directory keeps that `spec.toml` byte for
//! byte, the old form is recomputed from it, and every record or row that
//! carries it is given the spec's fingerprint instead; nothing else
//! changes, and nothing is rerun. A record or row that carries neither is
//! not this spec's and is refused, as is everything the readers refuse
//! (each record admitted against the spec, `summary.json` held to the
//! journal, each compact file's digest checked before and written after).
//!
//! Each file is rewritten under a staging name and renamed into place,
//! under the directory's lock, so a kill leaves every file whole, old or
//! new, and running the command again finishes the job. A directory
//! already carried over is left as it is.

use std::fs;
use std::path::{Path, PathBuf};

use clap::Args;

use crate::cli_error::CliError;
use crate::output_dir::OutputDir;
use crate::report::compact;
use crate::report::read;
use crate::sweep::admit::Rules;
use crate::sweep::configs;
use crate::sweep::dir_lock::DirLock;
use crate::sweep::fingerprint::{legacy_fingerprint, spec_fingerprint};
use crate::sweep::journal::{self, JOURNAL};
use crate::sweep::record::InstanceRecord;
use crate::sweep::results::{self, Finished, SPEC_TOML, SUMMARY_JSON, Summary};
use crate::sweep::shard::Shard;
use crate::sweep::spec::{self, SweepSpec};

/// `acrl migrate`.
#[derive(Args, Debug)]
#[command(
    about = "Carry sweep directories and compact results made before the fingerprint of the \
             parsed spec over to it",
    long_about = "Results made by an acrl from before the spec's fingerprint was taken of the \
        parsed spec (of its values, so that comments and layout do not change it) carry the old \
        form, of spec.toml's bytes: `acrl sweep`, `merge`, `compact` and `report` refuse them, \
        naming this command. It gives every journal line, summary.json and compact row that \
        carries the old form of its directory's spec.toml the fingerprint of that spec instead, \
        checks the directory as its readers do, and changes nothing else: no result is rerun \
        or altered. A directory already carried over is left as it is; a killed run is \
        finished by running it again."
)]
pub struct MigrateArgs {
    /// Sweep or shard directories, directories holding shard-K-of-N
    /// directories, or compact results directories (`acrl compact --into`).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
}

/// What one directory's migration did.
#[derive(Debug, PartialEq)]
pub struct Migrated {
    /// The directory.
    pub dir: PathBuf,
    /// `"sweep directory"` or `"compact results"`.
    pub kind: &'static str,
    /// The old form of the fingerprint (of `spec.toml`'s bytes).
    pub legacy: String,
    /// The spec's fingerprint.
    pub fingerprint: String,
    /// Journal lines or compact rows given the new fingerprint.
    pub carried: u64,
    /// Those that had it already.
    pub current: u64,
    /// The files rewritten.
    pub files: Vec<String>,
    /// Anything else worth saying (a torn journal line dropped, shards not
    /// there yet).
    pub notes: Vec<String>,
}

impl std::fmt::Display for Migrated {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let unit = if self.kind == "compact results" {
            "rows"
        } else {
            "journal lines"
        };
        if self.files.is_empty() {
            write!(
                f,
                "{}: {}, {} {unit}, already carry the spec's fingerprint {}; nothing to do",
                self.dir.display(),
                self.kind,
                self.current,
                self.fingerprint
            )?;
        } else {
            write!(
                f,
                "{}: {}: {} {unit} carried over from {} (of spec.toml's bytes) to {} (of the \
                 parsed spec){}; rewrote {}",
                self.dir.display(),
                self.kind,
                self.carried,
                self.legacy,
                self.fingerprint,
                if self.current > 0 {
                    format!(", {} had it already", self.current)
                } else {
                    String::new()
                },
                match self.files.as_slice() {
                    [first, .., last] if self.files.len() > 3 =>
                        format!("{} files ({first} … {last})", self.files.len()),
                    all => all.join(", "),
                }
            )?;
        }
        for n in &self.notes {
            write!(f, "; {n}")?;
        }
        Ok(())
    }
}

/// Runs `acrl migrate` with `args`.
pub fn main(args: &MigrateArgs) -> Result<(), CliError> {
    for dir in &args.dirs {
        for m in migrate(dir)? {
            println!("{m}");
        }
    }
    Ok(())
}

fn is_shard_dir(p: &Path) -> bool {
    p.is_dir()
        && p.file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| Shard::from_name(n, "").is_some())
}

/// Migrates `dir`: compact results, a sweep (or shard) directory, or a
/// directory holding shard-K-of-N directories (each migrated).
pub fn migrate(dir: &Path) -> Result<Vec<Migrated>, CliError> {
    if !dir.is_dir() {
        return Err(CliError::Usage(format!(
            "`{}` is not a directory",
            dir.display()
        )));
    }
    if compact::is_compact(dir) {
        return Ok(vec![migrate_compact(dir)?]);
    }
    if dir.join(SPEC_TOML).is_file() {
        return Ok(vec![migrate_sweep(dir)?]);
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
            "`{}` is neither a sweep directory (no spec.toml), nor compact results \
             (no shard-K-of-N.csv.gz), nor holds shard-K-of-N directories",
            dir.display()
        )));
    }
    shards.sort();
    shards.iter().map(|s| migrate_sweep(s)).collect()
}

/// A directory's spec: its `spec.toml`'s text, parsed, and both forms of
/// its fingerprint.
struct DirSpec {
    text: String,
    spec: SweepSpec,
    legacy: String,
    fingerprint: String,
}

fn dir_spec(dir: &Path) -> Result<DirSpec, CliError> {
    let path = dir.join(SPEC_TOML);
    let text = crate::regular_file::read_to_string(&path).map_err(|e| match e.kind() {
        std::io::ErrorKind::InvalidInput | std::io::ErrorKind::InvalidData => {
            CliError::Usage(format!("`{}`: {e}", path.display()))
        }
        std::io::ErrorKind::NotFound => CliError::Usage(format!(
            "`{}` has no spec.toml: the results cannot be carried over without the spec they \
             were made with",
            dir.display()
        )),
        _ => CliError::io("cannot read", &path, e),
    })?;
    let spec = spec::parse(&path.display().to_string(), &text)?;
    crate::sweep::limits::check(&spec)?;
    Ok(DirSpec {
        legacy: legacy_fingerprint(&text),
        fingerprint: spec_fingerprint(&spec),
        text,
        spec,
    })
}

/// Gives `fp` the new fingerprint if it is the old one; `Err` with the
/// reason if it is neither.
fn carry(fp: &mut String, s: &DirSpec) -> Result<bool, String> {
    if *fp == s.fingerprint {
        Ok(false)
    } else if *fp == s.legacy {
        fp.clone_from(&s.fingerprint);
        Ok(true)
    } else {
        Err(format!(
            "carries the fingerprint {}, neither this directory's spec.toml's ({}) nor its old \
             form ({}, of the file's bytes): not this spec's results; nothing was changed",
            crate::sweep::location::quoted(fp, '`'),
            s.fingerprint,
            s.legacy
        ))
    }
}

/// Migrates the sweep or shard directory `dir`.
fn migrate_sweep(dir: &Path) -> Result<Migrated, CliError> {
    let finished;
    let mut out = {
        let _lock = DirLock::exclusive(dir)?;
        let s = dir_spec(dir)?;
        let journal_path = dir.join(JOURNAL);
        let recovered = journal::read(&journal_path)?;
        let mut records: Vec<(usize, InstanceRecord)> = recovered.records;
        let (mut carried, mut current) = (0, 0);
        for (line, r) in &mut records {
            match carry(&mut r.sweep, &s) {
                Ok(true) => carried += 1,
                Ok(false) => current += 1,
                Err(why) => {
                    return Err(CliError::Usage(format!(
                        "{}:{line}: {why}",
                        journal_path.display()
                    )));
                }
            }
        }
        let summary_path = dir.join(SUMMARY_JSON);
        let summary: Option<Summary> = match crate::regular_file::read_to_string(&summary_path) {
            Ok(t) => Some(
                serde_json::from_str(&t)
                    .map_err(|e| CliError::Usage(format!("`{}`: {e}", summary_path.display())))?,
            ),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(CliError::io("cannot read", &summary_path, e)),
        };
        finished = summary.is_some();
        // A finished directory's shard is the one its summary names; an
        // unfinished one's, its name (`acrl sweep --shard` names it so).
        let shard = match &summary {
            Some(sum) => sum.shard,
            None => dir
                .file_name()
                .and_then(|n| n.to_str())
                .and_then(|n| Shard::from_name(n, "")),
        };
        let configs = configs::enumerate(&s.spec)?;
        let total = configs.len() as u64 * u64::from(s.spec.runs);
        // Every record checked as a resumed sweep would check it.
        let admitted =
            Rules::new(&s.spec, &s.text, total, shard).admit(&journal_path, records.clone())?;
        let output = OutputDir::existing(dir);
        let mut files = Vec::new();
        let mut notes = Vec::new();
        let mut new_summary = None;
        if let Some(mut old) = summary {
            let mut fp = std::mem::take(&mut old.spec_fingerprint);
            let summary_carried =
                carry(&mut fp, &s).map_err(|why| usage_at(&summary_path, &why))?;
            old.spec_fingerprint = fp;
            if summary_carried {
                let records: Vec<InstanceRecord> = admitted.into_values().collect();
                let made = results::summary(&Finished {
                    spec: &s.spec,
                    spec_text: &s.text,
                    configs: &configs,
                    records: &records,
                    shard,
                });
                if made != old {
                    return Err(usage_at(
                        &summary_path,
                        "differs from what the journal gives in more than the fingerprint: \
                         the directory is damaged; nothing was changed",
                    ));
                }
                new_summary = Some(made);
            }
        }
        if carried > 0 {
            if recovered.dropped_torn_line {
                notes.push("dropped the journal's torn last line (as a resumed sweep does)".into());
            }
            let text: String = records.iter().map(|(_, r)| journal::line(r)).collect();
            output.stage(JOURNAL, text.as_bytes())?;
            output.commit(JOURNAL)?;
            files.push(JOURNAL.to_owned());
        }
        if let Some(made) = new_summary {
            output.stage(SUMMARY_JSON, results::summary_text(&made).as_bytes())?;
            output.commit(SUMMARY_JSON)?;
            files.push(SUMMARY_JSON.to_owned());
        }
        Migrated {
            dir: dir.to_path_buf(),
            kind: "sweep directory",
            legacy: s.legacy,
            fingerprint: s.fingerprint,
            carried,
            current,
            files,
            notes,
        }
    };
    // The lock released: read back as `acrl report` reads it.
    if finished {
        read::read_verified(dir)?;
        out.notes
            .push("checked: read back as `acrl report` reads it".into());
    } else {
        out.notes
            .push("unfinished: `acrl sweep` resumes it as it was".into());
    }
    Ok(out)
}

fn usage_at(path: &Path, why: &str) -> CliError {
    CliError::Usage(format!("`{}`: {why}", path.display()))
}

/// Migrates the compact results directory `dir`.
fn migrate_compact(dir: &Path) -> Result<Migrated, CliError> {
    let (mut out, split) = {
        let _lock = DirLock::exclusive(dir)?;
        let s = dir_spec(dir)?;
        let total = configs::count(&s.spec).saturating_mul(u64::from(s.spec.runs));
        let mut names: Vec<(Shard, String)> = Vec::new();
        for entry in fs::read_dir(dir).map_err(|e| CliError::io("cannot list", dir, e))? {
            let entry = entry.map_err(|e| CliError::io("cannot list", dir, e))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if !name.ends_with(".csv.gz") {
                continue;
            }
            let shard = Shard::from_name(&name, ".csv.gz").ok_or_else(|| {
                CliError::Usage(format!(
                    "`{}`: not a compact results name (shard-K-of-N.csv.gz, K in 0..N)",
                    entry.path().display()
                ))
            })?;
            names.push((shard, name));
        }
        names.sort_by_key(|(k, _)| k.index);
        let (mut carried, mut current) = (0, 0);
        let mut staged = Vec::new();
        for (shard, name) in &names {
            let path = dir.join(name);
            let text = compact::read_text(&path, shard.size(total))?;
            let mut lines = text.lines();
            if lines.next() != Some(compact::HEADER) {
                return Err(CliError::Usage(format!(
                    "{}:1: the header should be `{}`",
                    path.display(),
                    compact::HEADER
                )));
            }
            let mut new_text = format!("{}\n", compact::HEADER);
            let mut changed = false;
            for (i, line) in lines.enumerate() {
                let (fp, rest) = line.split_once(',').unwrap_or((line, ""));
                let mut fp = fp.to_owned();
                match carry(&mut fp, &s) {
                    Ok(c) => {
                        changed |= c;
                        if c {
                            carried += 1;
                        } else {
                            current += 1;
                        }
                    }
                    Err(why) => {
                        return Err(CliError::Usage(format!(
                            "{}:{}: {why}",
                            path.display(),
                            i + 2
                        )));
                    }
                }
                new_text.push_str(&fp);
                new_text.push(',');
                new_text.push_str(rest);
                new_text.push('\n');
            }
            if changed {
                OutputDir::existing(dir).stage(name, &compact::gzip(&new_text))?;
                staged.push(name.clone());
            }
        }
        let output = OutputDir::existing(dir);
        for name in &staged {
            output.commit(name)?;
        }
        let split = names.first().map(|(k, _)| (k.count, names.len() as u64));
        (
            Migrated {
                dir: dir.to_path_buf(),
                kind: "compact results",
                legacy: s.legacy,
                fingerprint: s.fingerprint,
                carried,
                current,
                files: staged,
                notes: Vec::new(),
            },
            split,
        )
    };
    match split {
        Some((n, have)) if have < n => out.notes.push(format!(
            "{have} of {n} shards are here: `acrl report` checks them all once the rest are"
        )),
        _ => {
            compact::read(dir)?;
            out.notes
                .push("checked: read back as `acrl report` reads it".into());
        }
    }
    Ok(out)
}
