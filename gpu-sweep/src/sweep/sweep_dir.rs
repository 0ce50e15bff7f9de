//! A sweep's results directory: it belongs to one spec, checked by its
//! `spec.toml` (the spec the sweep started with, verbatim) against the spec
//! given, by their fingerprints ([`super::fingerprint`]), so that a rerun
//! resumes only the same sweep (a spec differing in comments, layout or
//! spelling only is the same sweep), and takes one process at a time
//! ([`DirLock`]).

use std::path::{Path, PathBuf};

use super::dir_lock::DirLock;
use super::fingerprint::{canonical_form, spec_fingerprint};
use super::journal::JOURNAL;
use super::results::{SPEC_TOML, SUMMARY_JSON};
use super::spec::{self, SweepSpec};
use crate::cli_error::CliError;
use crate::output_dir::OutputDir;

/// A results directory, locked for this process ([`DirLock`]).
#[derive(Debug)]
pub struct SweepDir {
    out: OutputDir,
    spec_text: String,
    run_text: Option<String>,
    _lock: DirLock,
}

impl SweepDir {
    /// Locks `dir` (creating it if needed) for the spec `spec`, whose text
    /// is `spec_text`, and checks that it holds no other spec's results.
    /// Nothing else is written until [`SweepDir::begin`].
    pub fn lock(dir: &Path, spec: &SweepSpec, spec_text: &str) -> Result<Self, CliError> {
        let lock = DirLock::exclusive(dir)?;
        let run_text = check_spec(dir, spec)?;
        Ok(Self {
            out: OutputDir::existing(dir),
            spec_text: spec_text.to_owned(),
            run_text,
            _lock: lock,
        })
    }

    /// The text of the spec the directory's results were made with: its
    /// `spec.toml` if it has one, else the spec given (which
    /// [`SweepDir::begin`] writes there).
    pub fn run_text(&self) -> &str {
        self.run_text.as_deref().unwrap_or(&self.spec_text)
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
/// than those of `spec`: its `spec.toml`, when present, has `spec`'s
/// fingerprint (it may differ in comments, layout and spelling), and a
/// journal without a `spec.toml` is refused as belonging to no known
/// sweep. Returns that `spec.toml`'s text, if there is one. Reads only:
/// [`SweepDir::lock`] checks this under its lock, and `acrl sweep --plan`
/// without one, so that a plan counts as done only what the sweep itself
/// would resume.
pub fn check_spec(dir: &Path, spec: &SweepSpec) -> Result<Option<String>, CliError> {
    let spec_path = dir.join(SPEC_TOML);
    match crate::regular_file::read_to_string(&spec_path) {
        Ok(existing) => {
            let run = spec::parse(&spec_path.display().to_string(), &existing)?;
            if spec_fingerprint(&run) == spec_fingerprint(spec) {
                return Ok(Some(existing));
            }
            Err(CliError::Usage(format!(
                "`{}` holds the results of a different spec (its spec.toml differs from the one \
                 given in a value, {}): use another --out, or remove the directory to start over",
                dir.display(),
                first_difference(&run, spec)
            )))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if dir.join(JOURNAL).exists() {
                Err(CliError::Usage(format!(
                    "`{}` has a journal but no spec.toml: cannot tell which sweep it belongs to; \
                     use another --out",
                    dir.display()
                )))
            } else {
                Ok(None)
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
            Err(CliError::Usage(format!("`{}`: {e}", spec_path.display())))
        }
        Err(e) => Err(CliError::io("cannot read", &spec_path, e)),
    }
}

/// Where the canonical forms of `run` (the directory's) and `given` first
/// differ, for messages: `` `grid.alpha_v = [1e-4]` there, `grid.alpha_v =
/// [1e-3]` given ``.
pub fn first_difference(run: &SweepSpec, given: &SweepSpec) -> String {
    let (a, b) = (canonical_form(run), canonical_form(given));
    let mut lines = a.lines().map(Some).chain(std::iter::repeat(None));
    for g in b.lines().map(Some).chain(std::iter::once(None)) {
        let r = lines.next().flatten();
        if r != g {
            let show = |l: Option<&str>| {
                l.map_or("nothing".to_owned(), |l| super::location::quoted(l, '`'))
            };
            return format!("{} there, {} given", show(r), show(g));
        }
    }
    "in no line of their canonical forms".into()
}
