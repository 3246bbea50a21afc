//! A usable `XDG_RUNTIME_DIR`, so that Mesa's Vulkan drivers (lavapipe among them) do not
//! print "XDG_RUNTIME_DIR is invalid or not set in the environment" on every GPU command
//! where the variable is unset, as in containers, CI jobs and `sudo` shells.
//!
//! Where the variable names a directory that the XDG Base Directory specification allows
//! (an absolute path to a directory owned by this user, which only this user may read or
//! write), it is left alone. Otherwise the tool makes its own: `sdf-runtime-UID` in the
//! temporary directory, mode 0700, reused by later runs if it is still this user's and
//! private; if another user holds that name, `sdf-runtime-UID-PID` instead. If neither can
//! be made, the variable is left as it was (the message is a nuisance, not an error).

/// Sets `XDG_RUNTIME_DIR` to a private directory of this user's when it is unset or not
/// usable. Call it first in `main`, while the process has one thread.
pub fn ensure_runtime_dir() {
    #[cfg(unix)]
    unix::ensure_runtime_dir();
}

#[cfg(unix)]
mod unix {
    use std::ffi::OsString;
    use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
    use std::path::{Path, PathBuf};

    unsafe extern "C" {
        /// POSIX `geteuid`: it cannot fail and touches no memory of ours.
        safe fn geteuid() -> u32;
    }

    const VAR: &str = "XDG_RUNTIME_DIR";

    pub fn ensure_runtime_dir() {
        let uid = geteuid();
        if std::env::var_os(VAR).is_some_and(|dir| usable(Path::new(&dir), uid)) {
            return;
        }
        let Some(dir) = private_dir(uid) else { return };
        // SAFETY: this runs first in `main`, before any thread is spawned (no wgpu instance,
        // no rayon pool, no progress bar exists yet), so nothing can read the environment
        // while it is written.
        unsafe { std::env::set_var(VAR, OsString::from(dir)) };
    }

    /// What the specification asks of the directory: an absolute path, a directory (through
    /// a symbolic link is fine: `/run/user/UID` may be one), owned by this user, with no
    /// access for the group or others.
    fn usable(dir: &Path, uid: u32) -> bool {
        dir.is_absolute() && std::fs::metadata(dir).is_ok_and(|m| m.is_dir() && private(&m, uid))
    }

    fn private(m: &std::fs::Metadata, uid: u32) -> bool {
        m.uid() == uid && m.mode() & 0o777 == 0o700
    }

    /// This user's directory in the temporary directory, made or checked; not a symbolic
    /// link (another user could have planted one), owned by this user, mode 0700.
    fn private_dir(uid: u32) -> Option<PathBuf> {
        let base = std::env::temp_dir();
        if !base.is_absolute() {
            return None;
        }
        let shared = base.join(format!("sdf-runtime-{uid}"));
        if claim(&shared, uid) {
            return Some(shared);
        }
        let own = base.join(format!("sdf-runtime-{uid}-{}", std::process::id()));
        claim(&own, uid).then_some(own)
    }

    /// Makes `dir` with mode 0700, or accepts it if it exists as this user's own directory
    /// (restoring mode 0700 if it was changed).
    fn claim(dir: &Path, uid: u32) -> bool {
        let made = std::fs::DirBuilder::new().mode(0o700).create(dir);
        if let Err(e) = made
            && e.kind() != std::io::ErrorKind::AlreadyExists
        {
            return false;
        }
        let Ok(m) = std::fs::symlink_metadata(dir) else {
            return false;
        };
        if !m.is_dir() || m.uid() != uid {
            return false;
        }
        if private(&m, uid) {
            return true;
        }
        // Ours, but the umask or someone's chmod left other bits: make it private again.
        std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o700)).is_ok()
            && std::fs::symlink_metadata(dir).is_ok_and(|m| private(&m, uid))
    }
}
