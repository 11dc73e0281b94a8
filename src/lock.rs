//! Advisory exclusive locks on files and folders (`flock(2)`), for the files that several
//! runs may write at once: a `mapf-batch` results file and a `mapf-drive --export`
//! folder's manifest.
//!
//! A lock belongs to an open file; it is released when the [`Lock`] is dropped or the
//! process dies, SIGKILL included, so a killed run never leaves a stale lock behind.
//! Waiting polls every 50 ms and gives up when SIGINT or SIGTERM arrives
//! ([`crate::interrupt`]). What it does not do: protect against writers that take no
//! lock, or work on file systems where `flock` is not shared between machines (some
//! NFS setups); docs/batch.md says so.

use std::fs::File;
use std::io;
use std::os::unix::io::AsRawFd;
use std::path::Path;
use std::time::Duration;

/// Why a lock could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// `flock` failed (not because another file holds the lock).
    #[error("{path}: {source}")]
    Io {
        /// The locked file or folder.
        path: String,
        /// The cause.
        source: io::Error,
    },
    /// SIGINT, SIGTERM or SIGHUP arrived while waiting (the signal number).
    #[error("interrupted by {}", crate::interrupt::name(*.0))]
    Interrupted(i32),
}

/// The lock module's result type.
pub type Result<T, E = LockError> = std::result::Result<T, E>;

/// How often a waiting [`Lock::wait`] tries again.
const POLL: Duration = Duration::from_millis(50);

/// An exclusive lock on an open file, held until dropped.
#[derive(Debug)]
pub struct Lock {
    file: File,
}

impl Lock {
    /// Returns the lock on `file`, or `None` if another open file holds it.
    ///
    /// # Errors
    /// [`LockError::Io`] naming `path` if `flock` fails otherwise.
    pub fn try_exclusive(file: File, path: &Path) -> Result<Option<Lock>> {
        Ok(try_flock(&file, path)?.then_some(Lock { file }))
    }

    /// Returns the lock on `file`, waiting for whoever holds it; `on_wait` is called
    /// once if the lock is not free at once.
    ///
    /// # Errors
    /// [`LockError::Io`] if `flock` fails, [`LockError::Interrupted`] if SIGINT or SIGTERM
    /// arrives while waiting.
    pub fn wait(file: File, path: &Path, on_wait: impl FnOnce()) -> Result<Lock> {
        if try_flock(&file, path)? {
            return Ok(Lock { file });
        }
        on_wait();
        loop {
            if let Some(signal) = crate::interrupt::pending() {
                return Err(LockError::Interrupted(signal));
            }
            std::thread::sleep(POLL);
            if try_flock(&file, path)? {
                return Ok(Lock { file });
            }
        }
    }

    /// Returns the locked file.
    #[must_use]
    pub fn file(&self) -> &File {
        &self.file
    }
}

/// Takes the exclusive lock on `file` if it is free; returns whether it did.
fn try_flock(file: &File, path: &Path) -> Result<bool> {
    // SAFETY: flock(2) on a descriptor we own; no memory is shared.
    let r = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    if r == 0 {
        return Ok(true);
    }
    let e = io::Error::last_os_error();
    match e.raw_os_error() {
        Some(libc::EWOULDBLOCK) => Ok(false),
        _ => Err(LockError::Io { path: path.display().to_string(), source: e }),
    }
}
