//! One process at a time per results directory: an OS advisory lock on
//! `DIR/.acrl.lock`, held for the whole run.
//!
//! A writer (`acrl sweep`, `acrl merge`'s output) takes it exclusively and
//! writes its process id into the file; a reader (`acrl merge`'s shards,
//! `acrl report`) takes it shared, so that it never reads a directory a
//! sweep is writing. A second process is refused at once, naming the
//! holder's pid. The lock is the kernel's (`flock` on Unix): it dies with
//! its process, so a killed sweep never blocks the next one. The lock file
//! itself is never removed (removing it would let two processes lock two
//! different files). It is opened without following a symbolic link
//! ([`regular_file::open_lock`]): the pid is written into it, and a link
//! would have acrl overwrite the file it points to.

use std::fs::{self, File, TryLockError};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::cli_error::CliError;
use crate::regular_file;

/// The lock file's name in a results directory.
pub const LOCK_FILE: &str = ".acrl.lock";

/// How a refusal of a held lock reads.
const BUSY: &str = "is in use by another acrl process";

/// A held lock; released when dropped (or when the process ends).
#[derive(Debug)]
pub struct DirLock {
    _file: Option<File>,
}

fn busy(dir: &Path, path: &Path) -> CliError {
    let mut holder = String::new();
    if let Ok(mut f) = regular_file::open_lock_shared(path) {
        let _ = f.read_to_string(&mut holder);
    }
    let holder: String = holder.trim().chars().take(20).collect();
    let who = if holder.is_empty() {
        String::new()
    } else {
        format!(" (pid {holder})")
    };
    CliError::Io(format!(
        "`{}` {BUSY}{who}: one process at a time per results directory; wait for it to \
         finish, or stop it (a killed sweep resumes)",
        dir.display()
    ))
}

impl DirLock {
    /// Creates `dir` if needed and locks it for writing, or refuses at once
    /// if another process holds it.
    pub fn exclusive(dir: &Path) -> Result<Self, CliError> {
        Self::try_exclusive(dir)?.ok_or_else(|| busy(dir, &dir.join(LOCK_FILE)))
    }

    /// [`DirLock::exclusive`], with `None` when another process holds it.
    fn try_exclusive(dir: &Path) -> Result<Option<Self>, CliError> {
        fs::create_dir_all(dir).map_err(|e| CliError::io("cannot create directory", dir, e))?;
        let path = dir.join(LOCK_FILE);
        let mut file =
            regular_file::open_lock(&path).map_err(|e| CliError::io("cannot open", &path, e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Ok(None),
            Err(TryLockError::Error(e)) => return Err(CliError::io("cannot lock", &path, e)),
        }
        let pid = format!("{}\n", std::process::id());
        file.set_len(0)
            .and_then(|()| file.write_all(pid.as_bytes()))
            .map_err(|e| CliError::io("cannot write", &path, e))?;
        Ok(Some(Self { _file: Some(file) }))
    }

    /// Creates `dir` if needed and locks it for writing, waiting up to
    /// `wait` for another process that holds it (saying so once on
    /// stderr), then refusing as [`DirLock::exclusive`] does. For writers
    /// that hold the lock only for a moment, such as `acrl compact`'s many
    /// shards finishing together into one directory.
    pub fn exclusive_within(dir: &Path, wait: std::time::Duration) -> Result<Self, CliError> {
        let start = std::time::Instant::now();
        let mut said = false;
        loop {
            if let Some(lock) = Self::try_exclusive(dir)? {
                return Ok(lock);
            }
            if start.elapsed() >= wait {
                let e = busy(dir, &dir.join(LOCK_FILE));
                return Err(CliError::Io(format!(
                    "{e} (waited {:.0} s)",
                    start.elapsed().as_secs_f64()
                )));
            }
            if !said {
                eprintln!(
                    "acrl: `{}` {BUSY}; waiting up to {:.0} s",
                    dir.display(),
                    wait.as_secs_f64()
                );
                said = true;
            }
            std::thread::sleep(std::time::Duration::from_millis(25));
        }
    }

    /// Locks `dir` for reading, or refuses at once if a writer holds it. A
    /// directory without a lock file was never opened by a writer of this
    /// version, so no lock is needed (and none is made: `dir` may be
    /// read-only).
    pub fn shared(dir: &Path) -> Result<Self, CliError> {
        let path: PathBuf = dir.join(LOCK_FILE);
        let file = match regular_file::open_lock_shared(&path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Self { _file: None }),
            Err(e) => return Err(CliError::io("cannot open", &path, e)),
        };
        match file.try_lock_shared() {
            Ok(()) => Ok(Self { _file: Some(file) }),
            Err(TryLockError::WouldBlock) => Err(busy(dir, &path)),
            Err(TryLockError::Error(e)) => Err(CliError::io("cannot lock", &path, e)),
        }
    }
}
