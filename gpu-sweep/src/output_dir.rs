//! An output directory whose files appear complete or not at all.
//!
//! Each file is written as `<stem>.partial.<ext>` and renamed to `<stem>.<ext>`
//! once written; the caller commits `run.json` last, so a directory holding
//! `run.json` holds a complete run.

use std::fs;
use std::path::{Path, PathBuf};

use crate::cli_error::CliError;

/// The directory of one run.
#[derive(Debug)]
pub struct OutputDir {
    dir: PathBuf,
}

impl OutputDir {
    /// Creates `dir` (and its parents) and removes a `marker` file left by an
    /// earlier run there, so that old and new files are never mixed under a
    /// complete-looking directory.
    pub fn create(dir: &Path, marker: &str) -> Result<Self, CliError> {
        fs::create_dir_all(dir).map_err(|e| CliError::io("cannot create directory", dir, e))?;
        let out = Self::existing(dir);
        out.remove(marker)?;
        Ok(out)
    }

    /// The directory `dir`, which exists, as it is.
    pub fn existing(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
        }
    }

    /// Removes `name` from the directory, if it is there.
    pub fn remove(&self, name: &str) -> Result<(), CliError> {
        let old = self.dir.join(name);
        match fs::remove_file(&old) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
            Err(e) => Err(CliError::io("cannot remove", &old, e)),
        }
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Where `name` is staged before [`OutputDir::commit`]: `curve.csv` →
    /// `curve.partial.csv` (keeping the extension, which some writers need).
    pub fn staging_path(&self, name: &str) -> PathBuf {
        let staged = match name.rsplit_once('.') {
            Some((stem, ext)) => format!("{stem}.partial.{ext}"),
            None => format!("{name}.partial"),
        };
        self.dir.join(staged)
    }

    /// Writes `contents` to `name`'s staging path, as a new file: whatever
    /// had that name (a left-over stage, or a symbolic link planted there)
    /// is removed first, never written through.
    pub fn stage(&self, name: &str, contents: &[u8]) -> Result<(), CliError> {
        use std::io::Write;
        let path = self.staging_path(name);
        match fs::remove_file(&path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(CliError::io("cannot remove", &path, e)),
        }
        fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .and_then(|mut f| f.write_all(contents))
            .map_err(|e| CliError::io("cannot write", &path, e))
    }

    /// Renames `name`'s staged file into place.
    pub fn commit(&self, name: &str) -> Result<(), CliError> {
        let from = self.staging_path(name);
        let to = self.dir.join(name);
        fs::rename(&from, &to).map_err(|e| CliError::io("cannot rename into", &to, e))
    }
}
