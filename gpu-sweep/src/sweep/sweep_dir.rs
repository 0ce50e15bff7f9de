//! A sweep's results directory: it belongs to one spec, checked by its
//! `spec.toml` (the spec as run, verbatim), so that a rerun resumes only the
//! same sweep.

use std::fs;
use std::path::{Path, PathBuf};

use super::journal::JOURNAL;
use super::results::{SPEC_TOML, SUMMARY_JSON};
use crate::cli_error::CliError;
use crate::output_dir::OutputDir;

/// An open results directory.
#[derive(Debug)]
pub struct SweepDir {
    out: OutputDir,
}

impl SweepDir {
    /// Opens `dir` for the spec whose text is `spec_text`: creates it and
    /// writes `spec.toml` if new; refuses if it holds another spec's results.
    /// Removes `summary.json`, the completion marker, until the sweep is
    /// complete again.
    pub fn open(dir: &Path, spec_text: &str) -> Result<Self, CliError> {
        let spec_path = dir.join(SPEC_TOML);
        match fs::read(&spec_path) {
            Ok(existing) if existing == spec_text.as_bytes() => {}
            Ok(_) => {
                return Err(CliError::Usage(format!(
                    "`{}` holds the results of a different spec (its spec.toml differs from the one given): \
                     use another --out, or remove the directory to start over",
                    dir.display()
                )));
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                if dir.join(JOURNAL).exists() {
                    return Err(CliError::Usage(format!(
                        "`{}` has a journal but no spec.toml: cannot tell which sweep it belongs to; \
                         use another --out",
                        dir.display()
                    )));
                }
            }
            Err(e) => return Err(CliError::io("cannot read", &spec_path, e)),
        }
        let out = OutputDir::create(dir, SUMMARY_JSON)?;
        if !spec_path.exists() {
            out.stage(SPEC_TOML, spec_text.as_bytes())?;
            out.commit(SPEC_TOML)?;
        }
        Ok(Self { out })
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
