//! Opening the files of a results directory as what they claim to be.
//!
//! A results directory is input like any other: a FIFO named
//! `journal.jsonl` would block a plain `open` for ever, and a symbolic link
//! named `.acrl.lock` would have acrl truncate and write whatever file it
//! points to. So every file acrl reads there is opened without blocking and
//! checked to be a regular file before a byte is read ([`open`]; a symbolic
//! link to a regular file is read, as `cp -s` or a checkout may make them),
//! and the one file it writes in place, the lock, is opened without
//! following a symbolic link at all ([`open_lock`]). Staged output files are
//! created afresh ([`crate::output_dir::OutputDir::stage`]), never written
//! through an existing name.

use std::fs::{File, OpenOptions};
use std::io::{self, Read};
use std::path::Path;

#[cfg(unix)]
use std::os::unix::fs::OpenOptionsExt;

/// The error for a path that exists but is not a regular file.
fn not_regular(what: &str) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("not a regular file (a {what}); acrl reads and writes only plain files here"),
    )
}

/// What kind of file `meta` describes, in words.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "FIFO";
        }
        if t.is_socket() {
            return "socket";
        }
        if t.is_block_device() || t.is_char_device() {
            return "device";
        }
    }
    if meta.is_dir() {
        "directory"
    } else if meta.file_type().is_symlink() {
        "symbolic link"
    } else {
        "special file"
    }
}

/// Fails unless the open `file` is a regular file.
fn check(file: File) -> io::Result<File> {
    let meta = file.metadata()?;
    if meta.is_file() {
        Ok(file)
    } else {
        Err(not_regular(kind(&meta)))
    }
}

/// Opens `path` for reading if it is a regular file (or a symbolic link to
/// one); a FIFO, device, socket or directory is refused at once with an
/// [`io::ErrorKind::InvalidInput`] error, never waited on.
pub fn open(path: &Path) -> io::Result<File> {
    let mut options = OpenOptions::new();
    options.read(true);
    // O_NONBLOCK: opening a FIFO for reading returns at once instead of
    // waiting for a writer; on a regular file the flag changes nothing.
    #[cfg(unix)]
    options.custom_flags(libc::O_NONBLOCK);
    check(options.open(path)?)
}

/// The whole of the regular file `path` ([`open`]).
pub fn read(path: &Path) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    open(path)?.read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// The whole of the regular file `path` as UTF-8 text ([`open`]).
pub fn read_to_string(path: &Path) -> io::Result<String> {
    let mut text = String::new();
    open(path)?.read_to_string(&mut text)?;
    Ok(text)
}

/// Opens (creating it if needed) the lock file `path` for reading and
/// writing, without following a symbolic link in its last component, and
/// only if it is a regular file.
pub fn open_lock(path: &Path) -> io::Result<File> {
    let mut options = OpenOptions::new();
    options.read(true).write(true).create(true).truncate(false);
    open_no_follow(&mut options, path)
}

/// Opens the existing lock file `path` for reading (a shared lock), on the
/// same terms as [`open_lock`]; `NotFound` if there is none.
pub fn open_lock_shared(path: &Path) -> io::Result<File> {
    open_no_follow(OpenOptions::new().read(true), path)
}

/// Opens `path` with `options`, refusing a symbolic link as its last
/// component and anything but a regular file.
fn open_no_follow(options: &mut OpenOptions, path: &Path) -> io::Result<File> {
    #[cfg(unix)]
    options.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
    match options.open(path) {
        Ok(f) => check(f),
        #[cfg(unix)]
        Err(e) if e.raw_os_error() == Some(libc::ELOOP) => Err(not_regular("symbolic link")),
        Err(e) => Err(e),
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    fn fifo(path: &Path) {
        let made = std::process::Command::new("mkfifo").arg(path).status();
        assert!(made.unwrap().success());
    }

    #[test]
    fn a_fifo_is_refused_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("journal.jsonl");
        fifo(&p);
        let e = open(&p).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(e.to_string().contains("FIFO"), "{e}");
        let link = dir.path().join("link");
        std::os::unix::fs::symlink(&p, &link).unwrap();
        assert!(open(&link).unwrap_err().to_string().contains("FIFO"));
        assert!(open_lock(&p).is_err());
    }

    #[test]
    fn a_directory_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let e = read(dir.path()).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
    }

    #[test]
    fn the_lock_never_follows_a_link() {
        let dir = tempfile::tempdir().unwrap();
        let notes = dir.path().join("notes.txt");
        std::fs::write(&notes, "mine").unwrap();
        let lock = dir.path().join(".acrl.lock");
        std::os::unix::fs::symlink(&notes, &lock).unwrap();
        let e = open_lock(&lock).unwrap_err();
        assert!(e.to_string().contains("symbolic link"), "{e}");
        assert!(open_lock_shared(&lock).is_err());
        assert_eq!(std::fs::read_to_string(&notes).unwrap(), "mine");
    }

    #[test]
    fn regular_files_and_links_to_them_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a");
        std::fs::write(&p, "text").unwrap();
        let link = dir.path().join("b");
        std::os::unix::fs::symlink(&p, &link).unwrap();
        assert_eq!(read_to_string(&link).unwrap(), "text");
        assert!(open_lock(&dir.path().join("new.lock")).is_ok());
    }
}
