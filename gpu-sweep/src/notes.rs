//! The notes long commands print on stderr (`resuming: …`, `note: …`), and a
//! way to silence them for a call: the Python package's `quiet=True`. The
//! `acrl` command never silences them. Errors are never notes: they are
//! returned.

use std::sync::atomic::{AtomicUsize, Ordering};

/// Calls in flight that asked for silence (process-wide: the work of a call
/// may run on other threads).
static QUIET: AtomicUsize = AtomicUsize::new(0);

/// Whether notes are silenced now.
pub fn silenced() -> bool {
    QUIET.load(Ordering::Relaxed) > 0
}

/// Runs `f` with notes silenced (when `quiet`), restoring them after.
pub fn quiet_if<T>(quiet: bool, f: impl FnOnce() -> T) -> T {
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            if self.0 {
                QUIET.fetch_sub(1, Ordering::SeqCst);
            }
        }
    }
    if quiet {
        QUIET.fetch_add(1, Ordering::SeqCst);
    }
    let _restore = Restore(quiet);
    f()
}

/// `eprintln!`, unless notes are silenced ([`quiet_if`]).
#[macro_export]
macro_rules! note {
    ($($arg:tt)*) => {
        if !$crate::notes::silenced() {
            eprintln!($($arg)*);
        }
    };
}
