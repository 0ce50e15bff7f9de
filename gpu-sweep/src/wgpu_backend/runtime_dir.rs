//! A private `XDG_RUNTIME_DIR`, so that the Vulkan loader's layers print
//! nothing of their own.
//!
//! Mesa's implicit layer `VK_LAYER_MESA_device_select` (installed with every
//! Mesa Vulkan driver, lavapipe included) asks the Wayland compositor for the
//! default GPU while the adapters are enumerated, whenever the instance
//! enables `VK_KHR_wayland_surface` — which wgpu always does. Without a valid
//! `XDG_RUNTIME_DIR`, libwayland then prints `error: XDG_RUNTIME_DIR is invalid
//! or not set in the environment.` on every enumeration (twice per sweep,
//! four times for `acrl devices`), which in a batch log reads as a failure.
//!
//! The fix needs the variable set before the first Vulkan call. Setting it
//! in-process is `unsafe` in edition 2024 (the project allows `unsafe` only in
//! its SPIR-V passthrough), so [`reexec_with_private_runtime_dir`] replaces
//! the process with itself (same pid, arguments and descriptors: signals
//! and advisory locks are unaffected) with the variable pointing at a
//! private directory, `$TMPDIR/acrl-runtime-UID` (mode 0700). Nothing is
//! written there; libwayland finds no compositor in it and stays quiet.

/// Whether libwayland would call `dir` (the value of `XDG_RUNTIME_DIR`)
/// invalid: unset, or not an absolute path.
fn invalid(dir: Option<&std::ffi::OsStr>) -> bool {
    dir.is_none_or(|d| !std::path::Path::new(d).is_absolute())
}

/// When `XDG_RUNTIME_DIR` is unset or invalid (Linux only), re-executes this
/// program with it set to a private directory, before any Vulkan call. Returns
/// only when nothing was done or the directory or the exec failed (the
/// message is then printed, as before; nothing else changes).
pub fn reexec_with_private_runtime_dir() {
    #[cfg(target_os = "linux")]
    {
        if !invalid(std::env::var_os("XDG_RUNTIME_DIR").as_deref()) {
            return;
        }
        let (Some(dir), Ok(exe)) = (linux::private_dir(), std::env::current_exe()) else {
            return;
        };
        linux::exec_with(&exe, &dir);
    }
}

#[cfg(target_os = "linux")]
mod linux {
    use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
    use std::os::unix::process::CommandExt;
    use std::path::{Path, PathBuf};

    /// `$TMPDIR/acrl-runtime-UID`, created with mode 0700 if missing; `None`
    /// unless it is a directory (not a link) of ours that only we can enter.
    pub fn private_dir() -> Option<PathBuf> {
        // The process's uid, without libc: /proc/self belongs to it.
        let uid = std::fs::metadata("/proc/self").ok()?.uid();
        let dir = std::env::temp_dir().join(format!("acrl-runtime-{uid}"));
        let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
        let meta = std::fs::symlink_metadata(&dir).ok()?;
        let private = meta.is_dir() && meta.uid() == uid && meta.permissions().mode() & 0o077 == 0;
        private.then_some(dir)
    }

    /// Replaces the process by `exe` with the same arguments and
    /// `XDG_RUNTIME_DIR=dir`; returns only if the exec failed.
    pub fn exec_with(exe: &Path, dir: &Path) {
        let mut args = std::env::args_os();
        let mut command = std::process::Command::new(exe);
        if let Some(arg0) = args.next() {
            command.arg0(arg0);
        }
        let _failed = command.args(args).env("XDG_RUNTIME_DIR", dir).exec();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_an_absolute_path_is_a_valid_runtime_dir() {
        assert!(invalid(None));
        assert!(invalid(Some("".as_ref())));
        assert!(invalid(Some("run/user/0".as_ref())));
        assert!(!invalid(Some("/run/user/0".as_ref())));
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn the_private_dir_is_ours_alone() {
        use std::os::unix::fs::PermissionsExt;
        let dir = linux::private_dir().expect("a private runtime directory");
        let mode = std::fs::metadata(&dir).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o700, "{}", dir.display());
    }
}
