//! A finished directory's files checked against the journal they were
//! written from.
//!
//! `configs.csv`, `instances.csv`, `curves.csv` and `summary.json` are a
//! function of the spec and the journal's records ([`super::results`]),
//! written in canonical order. So a reader that needs the results takes
//! them from the journal, line by line checksummed and each record
//! admitted against the spec ([`super::admit`]), and holds every other file
//! to what the journal gives, byte for byte: a CSV edited or damaged after
//! the sweep wrote it is refused, naming its first line that differs,
//! instead of being read as a result or silently ignored.

use std::fs::File;
use std::io::{self, BufReader, Read, Write};
use std::path::Path;

use super::admit::Rules;
use super::configs::{self, SweepConfig};
use super::journal::{self, JOURNAL};
use super::record::InstanceRecord;
use super::results::{self, CONFIGS_CSV, CURVES_CSV, Finished, INSTANCES_CSV, SUMMARY_JSON};
use super::shard::Shard;
use super::spec::SweepSpec;
use crate::cli_error::CliError;

/// The configurations of `spec` and the records of the finished directory
/// `dir` (the slice `shard`, or the whole sweep), in instance order: every
/// journal line admitted, and every instance of the directory there.
pub fn records(
    dir: &Path,
    spec: &SweepSpec,
    spec_text: &str,
    shard: Option<Shard>,
) -> Result<(Vec<SweepConfig>, Vec<InstanceRecord>), CliError> {
    let configs = configs::enumerate(spec)?;
    let total = configs.len() as u64 * u64::from(spec.runs);
    let path = dir.join(JOURNAL);
    let recovered = journal::read(&path)?;
    let rerun = "run the same `acrl sweep` command again to finish it";
    if recovered.dropped_torn_line {
        return Err(CliError::Usage(format!(
            "`{}` ends in a torn line, yet summary.json says the directory is finished: {rerun}",
            path.display()
        )));
    }
    let admitted = Rules::new(spec, spec_text, total, shard).admit(&path, recovered.records)?;
    let expected = shard.map_or(total, |s| s.size(total));
    if admitted.len() as u64 != expected {
        return Err(CliError::Usage(format!(
            "`{}` holds {} of the directory's {expected} instances, yet summary.json says it \
             is finished: {rerun}",
            path.display(),
            admitted.len()
        )));
    }
    Ok((configs, admitted.into_values().collect()))
}

/// A writer that compares what is written with the bytes of a file, and
/// stops at the first difference.
struct Compare {
    file: BufReader<File>,
    /// The line being compared, from 1.
    line: u64,
    /// Where they first differ (a line of the file), once they do.
    differs: Option<u64>,
}

impl Write for Compare {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let mut got = vec![0; buf.len()];
        let mut n = 0;
        while n < buf.len() {
            match self.file.read(&mut got[n..])? {
                0 => break,
                k => n += k,
            }
        }
        if let Some(i) = (0..buf.len()).find(|&i| i >= n || got[i] != buf[i]) {
            let newlines = buf[..i].iter().filter(|&&b| b == b'\n').count() as u64;
            self.differs = Some(self.line + newlines);
            return Err(io::Error::other("differs"));
        }
        self.line += buf.iter().filter(|&&b| b == b'\n').count() as u64;
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Checks that the file `name` of `dir` holds exactly what `write` writes.
fn same_as(
    dir: &Path,
    name: &str,
    write: &dyn Fn(&mut dyn Write) -> io::Result<()>,
) -> Result<(), CliError> {
    let path = dir.join(name);
    let file = crate::regular_file::open(&path).map_err(|e| match e.kind() {
        io::ErrorKind::NotFound | io::ErrorKind::InvalidInput => CliError::Usage(format!(
            "`{}`: {e}; the directory is incomplete or damaged",
            path.display()
        )),
        _ => CliError::io("cannot open", &path, e),
    })?;
    let mut cmp = Compare {
        file: BufReader::with_capacity(1 << 16, file),
        line: 1,
        differs: None,
    };
    let result = write(&mut cmp);
    let differs = match (result, cmp.differs) {
        (_, Some(line)) => Some(line),
        (Err(e), None) => return Err(CliError::io("cannot read", &path, e)),
        (Ok(()), None) => {
            let mut extra = [0u8; 1];
            match cmp.file.read(&mut extra) {
                Ok(0) => None,
                Ok(_) => Some(cmp.line),
                Err(e) => return Err(CliError::io("cannot read", &path, e)),
            }
        }
    };
    match differs {
        None => Ok(()),
        Some(line) => Err(CliError::Usage(format!(
            "{}:{line}: differs from what the journal gives (the file was edited or damaged \
             after it was written; the journal, checksummed line by line, is the record of the \
             results): write the files afresh by removing summary.json and running the same \
             `acrl sweep` command again (`acrl merge` again for a merged directory)",
            path.display()
        ))),
    }
}

/// Checks `configs.csv`, `instances.csv`, `curves.csv` (if the spec records
/// curves) and `summary.json` of `dir` against what `f`, read from its
/// journal, gives, byte for byte.
pub fn check_files(dir: &Path, f: &Finished<'_>) -> Result<(), CliError> {
    same_as(dir, CONFIGS_CSV, &|w| results::write_configs(w, f.configs))?;
    same_as(dir, INSTANCES_CSV, &|w| results::write_instances(w, f))?;
    if f.spec.write_curves {
        same_as(dir, CURVES_CSV, &|w| results::write_curves(w, f))?;
    }
    let summary = results::summary_text(&results::summary(f));
    same_as(dir, SUMMARY_JSON, &|w| w.write_all(summary.as_bytes()))
}
