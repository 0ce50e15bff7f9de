//! The command line's errors and their exit statuses.

use std::fmt;

/// What went wrong, and so which exit status the command returns.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CliError {
    /// A flag's value cannot run (exit status 2, like clap's own usage errors).
    /// The message starts with the flag's name: `--alpha-v: must be …`.
    Usage(String),
    /// Reading or writing a file failed (exit status 1); the message names the path.
    Io(String),
}

impl CliError {
    /// A usage error about `flag` (spelled with its dashes, e.g. `--alpha-v`).
    pub fn flag(flag: &str, reason: impl fmt::Display) -> Self {
        Self::Usage(format!("{flag}: {reason}"))
    }

    /// An I/O error while working on `path`.
    pub fn io(what: &str, path: &std::path::Path, err: impl fmt::Display) -> Self {
        Self::Io(format!("{what} `{}`: {err}", path.display()))
    }

    /// The process exit status: 2 for usage errors, 1 for I/O errors.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Usage(_) => 2,
            Self::Io(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Usage(m) | Self::Io(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for CliError {}
