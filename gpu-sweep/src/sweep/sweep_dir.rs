//! A sweep's results directory: it belongs to one spec, checked by its
//! `spec.toml` (the spec as run, verbatim), so that a rerun resumes only the
//! same sweep, and takes one process at a time ([`DirLock`]).

use std::path::{Path, PathBuf};

use super::dir_lock::DirLock;
use super::journal::JOURNAL;
use super::results::{SPEC_TOML, SUMMARY_JSON};
use crate::cli_error::CliError;
use crate::output_dir::OutputDir;

/// A results directory, locked for this process ([`DirLock`]).
#[derive(Debug)]
pub struct SweepDir {
    out: OutputDir,
    spec_text: String,
    _lock: DirLock,
}

impl SweepDir {
    /// Locks `dir` (creating it if needed) for the spec whose text is
    /// `spec_text`, and checks that it holds no other spec's results.
    /// Nothing else is written until [`SweepDir::begin`].
    pub fn lock(dir: &Path, spec_text: &str) -> Result<Self, CliError> {
        let lock = DirLock::exclusive(dir)?;
        check_spec(dir, spec_text)?;
        Ok(Self {
            out: OutputDir::existing(dir),
            spec_text: spec_text.to_owned(),
            _lock: lock,
        })
    }

    /// Starts writing: removes `summary.json`, the completion marker, until
    /// the sweep is complete again, and writes `spec.toml` if absent.
    pub fn begin(&self) -> Result<(), CliError> {
        self.out.remove(SUMMARY_JSON)?;
        if !self.out.path().join(SPEC_TOML).exists() {
            self.out.stage(SPEC_TOML, self.spec_text.as_bytes())?;
            self.out.commit(SPEC_TOML)?;
        }
        Ok(())
    }

    /// The directory, for staging and committing files.
    pub fn output(&self) -> &OutputDir {
        &self.out
    }

    /// The journal's path.
    pub fn journal_path(&self) -> PathBuf {
        self.out.path().join(JOURNAL)
    }
}

/// Checks that `dir` (which need not exist) holds no other spec's results
/// than those of the spec whose text is `spec_text`: its `spec.toml`, when
/// present, is that text byte for byte, and a journal without a
/// `spec.toml` is refused as belonging to no known sweep. Reads only:
/// [`SweepDir::lock`] checks this under its lock, and `acrl sweep --plan`
/// without one, so that a plan counts as done only what the sweep itself
/// would resume.
pub fn check_spec(dir: &Path, spec_text: &str) -> Result<(), CliError> {
    let spec_path = dir.join(SPEC_TOML);
    match crate::regular_file::read(&spec_path) {
        Ok(existing) if existing == spec_text.as_bytes() => Ok(()),
        Ok(_) => Err(CliError::Usage(format!(
            "`{}` holds the results of a different spec (its spec.toml differs from the one given): \
             use another --out, or remove the directory to start over",
            dir.display()
        ))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if dir.join(JOURNAL).exists() {
                Err(CliError::Usage(format!(
                    "`{}` has a journal but no spec.toml: cannot tell which sweep it belongs to; \
                     use another --out",
                    dir.display()
                )))
            } else {
                Ok(())
            }
        }
        Err(e) => Err(CliError::io("cannot read", &spec_path, e)),
    }
}
