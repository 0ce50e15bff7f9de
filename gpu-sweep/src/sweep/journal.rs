//! The journal: one line per finished instance, appended as instances finish,
//! so that a sweep killed at any moment resumes where it stopped.
//!
//! A line is `<checksum> <json>\n`: the FNV-1a 64 of the JSON text in 16 hex
//! digits, a space, an [`InstanceRecord`] as JSON. A line is written with a
//! single `write` call on a file opened for appending. A process killed while
//! writing leaves at most a torn last line (no newline, or a checksum that
//! does not match): reading drops it and truncates the file back to the last
//! whole line. A bad line anywhere else is corruption and is refused.

use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use super::checksum::fnv1a64;
use super::record::InstanceRecord;
use crate::cli_error::CliError;

/// The journal's file name in a sweep directory.
pub const JOURNAL: &str = "journal.jsonl";

/// An open journal, ready to append.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: File,
}

/// What [`read`] found.
#[derive(Debug)]
pub struct Recovered {
    /// The whole lines' records, in file order, with their line numbers (from 1).
    pub records: Vec<(usize, InstanceRecord)>,
    /// Whether a torn last line was dropped.
    pub dropped_torn_line: bool,
    /// The length of the whole lines, in bytes.
    pub good_len: u64,
}

/// One line of the journal for `record`, newline included.
pub fn line(record: &InstanceRecord) -> String {
    let json = serde_json::to_string(record).expect("records serialise");
    format!("{:016x} {json}\n", fnv1a64(json.as_bytes()))
}

/// What one line of the journal holds.
enum Parsed {
    /// A record.
    Record(InstanceRecord),
    /// Bytes whose checksum does not match (damage, or a torn write).
    Damaged,
    /// A whole, checksummed line that is not a record of this version.
    NotARecord(String),
}

fn parse_line(line: &[u8]) -> Parsed {
    let Ok(line) = std::str::from_utf8(line) else {
        return Parsed::Damaged;
    };
    let Some((sum, json)) = line.split_once(' ') else {
        return Parsed::Damaged;
    };
    match u64::from_str_radix(sum, 16) {
        Ok(sum) if sum == fnv1a64(json.as_bytes()) => {}
        _ => return Parsed::Damaged,
    }
    match serde_json::from_str(json) {
        Ok(r) => Parsed::Record(r),
        Err(e) => Parsed::NotARecord(e.to_string()),
    }
}

/// Reads the journal at `path` (an absent file is empty), without changing it.
///
/// Only the last line may be torn (no newline, or a checksum that does not
/// match): it is reported, not returned. A damaged line anywhere else, or a
/// checksummed line that is not a record (another version's, or not a
/// journal at all), is refused.
pub fn read(path: &Path) -> Result<Recovered, CliError> {
    let mut bytes = Vec::new();
    match crate::regular_file::open(path) {
        Ok(mut f) => {
            f.read_to_end(&mut bytes)
                .map_err(|e| CliError::io("cannot read", path, e))?;
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(CliError::io("cannot open", path, e)),
    }
    let refuse = |number: usize, why: &str| {
        CliError::Io(format!(
            "`{}`: line {number} {why}; remove the directory to start the sweep again",
            path.display()
        ))
    };
    let mut records = Vec::new();
    let mut good_len = 0usize;
    let mut dropped_torn_line = false;
    let mut rest = bytes.as_slice();
    let mut number = 0;
    while !rest.is_empty() {
        number += 1;
        let (current, complete, next) = match rest.iter().position(|&b| b == b'\n') {
            Some(i) => (&rest[..i], true, &rest[i + 1..]),
            None => (rest, false, &[][..]),
        };
        let is_last = next.is_empty();
        match parse_line(current) {
            Parsed::Record(r) if complete => {
                records.push((number, r));
                good_len += current.len() + 1;
            }
            Parsed::Record(_) | Parsed::Damaged if is_last => dropped_torn_line = true,
            Parsed::Record(_) | Parsed::Damaged => {
                return Err(refuse(
                    number,
                    "is corrupt (only a torn last line can be repaired)",
                ));
            }
            Parsed::NotARecord(e) => {
                let e: String = e.chars().take(120).collect();
                return Err(refuse(
                    number,
                    &format!(
                        "is not a journal record of this version of acrl ({e}); \
                         a journal written by an older acrl cannot be resumed"
                    ),
                ));
            }
        }
        rest = next;
    }
    Ok(Recovered {
        records,
        dropped_torn_line,
        good_len: good_len as u64,
    })
}

impl Journal {
    /// Opens (or creates) the journal at `path` for appending, after
    /// [`read`] found `recovered` there: drops its torn last line.
    pub fn open(path: &Path, recovered: &Recovered) -> Result<Self, CliError> {
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| CliError::io("cannot open", path, e))?;
        if recovered.dropped_torn_line {
            file.set_len(recovered.good_len)
                .map_err(|e| CliError::io("cannot truncate", path, e))?;
        }
        Ok(Self {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Appends `record` in one write.
    pub fn append(&mut self, record: &InstanceRecord) -> Result<(), CliError> {
        self.file
            .write_all(line(record).as_bytes())
            .map_err(|e| CliError::io("cannot append to", &self.path, e))
    }

    /// Flushes the file to the disk (for power loss; `kill -9` needs only
    /// the writes).
    pub fn sync(&self) -> Result<(), CliError> {
        self.file
            .sync_data()
            .map_err(|e| CliError::io("cannot sync", &self.path, e))
    }
}
