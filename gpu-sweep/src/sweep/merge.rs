//! `acrl merge`: join the shards of one sweep into the files an unsharded
//! sweep writes (and its journal, in canonical order, so the merged
//! directory is a complete sweep directory that `acrl sweep` recognises).

use std::fs;
use std::path::{Path, PathBuf};

use super::admit::Rules;
use super::args::MergeArgs;
use super::configs;
use super::dir_lock::DirLock;
use super::fingerprint::needs_migration;
use super::fingerprint::{legacy_fingerprint, spec_fingerprint};
use super::journal::{self, JOURNAL};
use super::limits;
use super::record::InstanceRecord;
use super::results::{self, Finished, SPEC_TOML, SUMMARY_JSON, Summary};
use super::shard::Shard;
use super::spec;
use super::sweep_dir::SweepDir;
use crate::cli_error::CliError;

/// One shard's directory, read (and locked against writers while merging).
struct ShardDir {
    path: PathBuf,
    shard: Shard,
    spec_text: String,
    spec: spec::SweepSpec,
    fingerprint: String,
    records: Vec<(usize, InstanceRecord)>,
    _lock: DirLock,
}

/// Runs `acrl merge` with `args`.
pub fn main(args: &MergeArgs) -> Result<(), CliError> {
    let (dirs, out) = locate(args)?;
    let shards = dirs
        .iter()
        .map(|d| read_shard(d))
        .collect::<Result<Vec<_>, _>>()?;
    let (first_path, first_shard, first_spec) = {
        let f = &shards[0];
        (f.path.clone(), f.shard, f.spec_text.clone())
    };
    for s in &shards[1..] {
        if s.fingerprint != shards[0].fingerprint {
            return Err(CliError::Usage(format!(
                "`{}` and `{}` are shards of different specs (their spec.toml differ in a value, \
                 {})",
                first_path.display(),
                s.path.display(),
                super::sweep_dir::first_difference(&shards[0].spec, &s.spec)
            )));
        }
        if s.shard.count != first_shard.count {
            return Err(CliError::Usage(format!(
                "`{}` is shard {} but `{}` is shard {}: shards of different splits",
                first_path.display(),
                first_shard,
                s.path.display(),
                s.shard
            )));
        }
    }
    let n = first_shard.count;
    let mut seen = vec![None::<&Path>; n as usize];
    for s in &shards {
        if let Some(other) = seen[s.shard.index as usize] {
            return Err(CliError::Usage(format!(
                "shard {} is given twice: `{}` and `{}`",
                s.shard,
                other.display(),
                s.path.display()
            )));
        }
        seen[s.shard.index as usize] = Some(&s.path);
    }
    let missing: Vec<String> = (0..n)
        .filter(|&k| seen[k as usize].is_none())
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(CliError::Usage(format!(
            "missing shards: {} (`acrl status DIR` says where each shard stands, and \
             `--array` which to run again)",
            missing.join(", ")
        )));
    }

    let spec = shards[0].spec.clone();
    limits::check(&spec)?;
    let configs = configs::enumerate(&spec)?;
    let total = configs.len() as u64 * u64::from(spec.runs);
    let dir = SweepDir::lock(&out, &spec, &first_spec)?;
    let mut records: Vec<InstanceRecord> = Vec::new();
    for s in shards {
        let rules = Rules::new(&spec, &s.spec_text, total, Some(s.shard));
        let admitted = rules.admit(&s.path.join(JOURNAL), s.records)?;
        if admitted.len() as u64 != s.shard.size(total) {
            return Err(CliError::Usage(format!(
                "`{}`: the journal holds {} of the {} instances of shard {}; run the shard again",
                s.path.display(),
                admitted.len(),
                s.shard.size(total),
                s.shard
            )));
        }
        records.extend(admitted.into_values());
    }
    records.sort_by_key(|r| r.index);

    dir.begin()?;
    let journal_text: String = records.iter().map(journal::line).collect();
    dir.output().stage(JOURNAL, journal_text.as_bytes())?;
    dir.output().commit(JOURNAL)?;
    let summary = results::write_final(
        dir.output(),
        &Finished {
            spec: &spec,
            spec_text: &first_spec,
            configs: &configs,
            records: &records,
            shard: None,
        },
    )?;
    println!(
        "acrl merge: {n} shards, {} instances ({} diverged); wrote {} in {}",
        summary.instances,
        summary.diverged,
        summary.files.join(", "),
        out.display()
    );
    Ok(())
}

/// The shard directories and the output directory the arguments name.
fn locate(args: &MergeArgs) -> Result<(Vec<PathBuf>, PathBuf), CliError> {
    if let [dir] = args.dirs.as_slice() {
        let is_shard = |p: &Path| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("shard-") && n.contains("-of-"))
        };
        if !is_shard(dir) {
            let entries = fs::read_dir(dir).map_err(|e| CliError::io("cannot list", dir, e))?;
            let mut shards = Vec::new();
            for entry in entries {
                let path = entry
                    .map_err(|e| CliError::io("cannot list", dir, e))?
                    .path();
                if path.is_dir() && is_shard(&path) {
                    shards.push(path);
                }
            }
            if shards.is_empty() {
                return Err(CliError::Usage(format!(
                    "`{}` holds no shard-K-of-N directories",
                    dir.display()
                )));
            }
            shards.sort();
            return Ok((shards, args.out.clone().unwrap_or_else(|| dir.clone())));
        }
    }
    let out = args.out.clone().ok_or_else(|| {
        CliError::flag(
            "--out",
            "required when the shard directories are given one by one",
        )
    })?;
    Ok((args.dirs.clone(), out))
}

fn read_shard(dir: &Path) -> Result<ShardDir, CliError> {
    let lock = DirLock::shared(dir)?;
    let spec_path = dir.join(SPEC_TOML);
    let spec_text = crate::regular_file::read_to_string(&spec_path)
        .map_err(|e| CliError::io("cannot read", &spec_path, e))?;
    let summary_path = dir.join(SUMMARY_JSON);
    let summary_text = match crate::regular_file::read_to_string(&summary_path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(CliError::Usage(format!(
                "`{}` is not complete (no summary.json): run its shard again to finish it",
                dir.display()
            )));
        }
        Err(e) => return Err(CliError::io("cannot read", &summary_path, e)),
    };
    let summary: Summary = serde_json::from_str(&summary_text)
        .map_err(|e| CliError::Io(format!("`{}`: {e}", summary_path.display())))?;
    let shard = summary.shard.ok_or_else(|| {
        CliError::Usage(format!("`{}` is a whole sweep, not a shard", dir.display()))
    })?;
    let spec = spec::parse(&spec_path.display().to_string(), &spec_text)?;
    let fingerprint = spec_fingerprint(&spec);
    if summary.spec_fingerprint != fingerprint {
        if summary.spec_fingerprint == legacy_fingerprint(&spec_text) {
            return Err(needs_migration(
                dir,
                &summary_path.display().to_string(),
                &summary.spec_fingerprint,
                &fingerprint,
            ));
        }
        return Err(CliError::Usage(format!(
            "`{}`: summary.json belongs to another spec.toml",
            dir.display()
        )));
    }
    let recovered = journal::read(&dir.join(JOURNAL))?;
    if recovered.dropped_torn_line {
        return Err(CliError::Usage(format!(
            "`{}`: the journal ends in a torn line: run its shard again",
            dir.display()
        )));
    }
    Ok(ShardDir {
        path: dir.to_path_buf(),
        shard,
        spec_text,
        spec,
        fingerprint,
        records: recovered.records,
        _lock: lock,
    })
}
