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

/// What [`Journal::open`] found.
#[derive(Debug)]
pub struct Recovered {
    /// The whole lines' records, in file order.
    pub records: Vec<InstanceRecord>,
    /// Whether a torn last line was dropped.
    pub dropped_torn_line: bool,
}

/// One line of the journal for `record`, newline included.
pub fn line(record: &InstanceRecord) -> String {
    let json = serde_json::to_string(record).expect("records serialise");
    format!("{:016x} {json}\n", fnv1a64(json.as_bytes()))
}

fn parse_line(line: &str) -> Option<InstanceRecord> {
    let (sum, json) = line.split_once(' ')?;
    let sum = u64::from_str_radix(sum, 16).ok()?;
    if sum != fnv1a64(json.as_bytes()) {
        return None;
    }
    serde_json::from_str(json).ok()
}

/// Reads the journal at `path` (an absent file is empty), without changing it.
/// Returns the records and the length of the whole lines.
pub fn read(path: &Path) -> Result<(Recovered, u64), CliError> {
    let mut text = String::new();
    match File::open(path) {
        Ok(mut f) => {
            f.read_to_string(&mut text)
                .map_err(|e| CliError::io("cannot read", path, e))?;
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(CliError::io("cannot open", path, e)),
    }
    let mut records = Vec::new();
    let mut good_len = 0usize;
    let mut dropped_torn_line = false;
    let mut rest = text.as_str();
    let mut number = 0;
    while !rest.is_empty() {
        number += 1;
        let (current, complete, next) = match rest.find('\n') {
            Some(i) => (&rest[..i], true, &rest[i + 1..]),
            None => (rest, false, ""),
        };
        let is_last = next.is_empty();
        match parse_line(current).filter(|_| complete) {
            Some(r) => {
                records.push(r);
                good_len += current.len() + 1;
            }
            None if is_last => dropped_torn_line = true,
            None => {
                return Err(CliError::Io(format!(
                    "`{}`: line {number} is corrupt (only a torn last line can be repaired); \
                     remove the directory to start the sweep again",
                    path.display()
                )));
            }
        }
        rest = next;
    }
    Ok((
        Recovered {
            records,
            dropped_torn_line,
        },
        good_len as u64,
    ))
}

impl Journal {
    /// Opens (or creates) the journal at `path`, dropping a torn last line.
    pub fn open(path: &Path) -> Result<(Self, Recovered), CliError> {
        let (recovered, good_len) = read(path)?;
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| CliError::io("cannot open", path, e))?;
        if recovered.dropped_torn_line {
            file.set_len(good_len)
                .map_err(|e| CliError::io("cannot truncate", path, e))?;
        }
        Ok((
            Self {
                path: path.to_path_buf(),
                file,
            },
            recovered,
        ))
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
