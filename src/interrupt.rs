//! SIGINT, SIGTERM and SIGHUP: noted by a handler, acted on by the code that is running.
//!
//! The binaries' signal handlers only set a flag ([`raise`]). The solver process runner
//! polls it while it waits (and then kills the solver's process group), the embedded
//! solver's stop callback checks it, the search checks it between iterations, and output
//! writers check it between blocks; each unwinds with an error, so temp files are
//! removed by their guards and no partial output is renamed into place. The binaries
//! exit with 128 + the signal number (130 for SIGINT, 143 for SIGTERM, 129 for SIGHUP:
//! a closed terminal or a logged-out ssh session stops a run as cleanly as Ctrl-C).
//!
//! A host that owns the process's signals (the Python package, where Python's handler
//! takes SIGINT) [`raise`]s the flag when its own handler has run, and [`clear`]s it
//! once the stopped work has unwound, so the next call runs.

use std::sync::atomic::{AtomicI32, Ordering};
use std::sync::Arc;

static SIGNAL: AtomicI32 = AtomicI32::new(0);

/// The flag's value when [`watch_memory`] stopped the run: no signal, a limit (the
/// binaries report it as one, exit 4).
pub const MEMORY: i32 = -1;

/// Returns the signal received (the flag raised), if any.
#[must_use]
pub fn pending() -> Option<i32> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// Sets the flag as if `signal` had arrived: running work stops as it would on the
/// signal. Called from signal handlers (an atomic store, async-signal-safe) and by
/// hosts whose own handler took the signal (see the module docs).
pub fn raise(signal: i32) {
    SIGNAL.store(signal, Ordering::SeqCst);
}

/// Clears the flag, so that work started afterwards runs: for a process that goes on
/// after an interrupted call, once that call has returned (see the module docs).
pub fn clear() {
    SIGNAL.store(0, Ordering::SeqCst);
}

/// One run's own stop flag beside the process's: what a host that runs several searches
/// at once (Python threads) raises to stop one of them and no other. A run polls
/// [`Interrupt::pending`], which is the process's signal if there is one, else its own.
/// Clones share the flag.
#[derive(Debug, Clone, Default)]
pub struct Interrupt(Arc<AtomicI32>);

impl Interrupt {
    /// Stops the runs that hold this flag (or a clone of it) as `signal` would.
    pub fn raise(&self, signal: i32) {
        self.0.store(signal, Ordering::SeqCst);
    }

    /// Returns the signal that stops this run: the process's, or this flag's own.
    #[must_use]
    pub fn pending(&self) -> Option<i32> {
        pending().or(match self.0.load(Ordering::SeqCst) {
            0 => None,
            s => Some(s),
        })
    }
}

impl PartialEq for Interrupt {
    fn eq(&self, other: &Interrupt) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Eq for Interrupt {}

/// Raises the flag with [`MEMORY`] once this process's resident memory exceeds
/// `limit` bytes, checked every 10 ms by a thread of its own (Linux: /proc/self/statm;
/// elsewhere no check). Running work then stops as on a signal and writes what it has.
pub fn watch_memory(limit: u64) {
    // SAFETY: sysconf only reads a configuration value.
    let page = u64::try_from(unsafe { libc::sysconf(libc::_SC_PAGESIZE) }).unwrap_or(4096);
    let resident = move || -> Option<u64> {
        let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
        Some(statm.split_whitespace().nth(1)?.parse::<u64>().ok()? * page)
    };
    if resident().is_none() {
        return;
    }
    // Without a thread to spare (a memory cap of the process itself) there is no watch.
    let _ = std::thread::Builder::new().name("memory".into()).spawn(move || loop {
        if resident().is_some_and(|r| r > limit) {
            raise(MEMORY);
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    });
}

/// Returns the name of a signal number, for messages.
#[must_use]
pub fn name(signal: i32) -> &'static str {
    match signal {
        MEMORY => "the memory limit",
        libc::SIGINT => "SIGINT",
        libc::SIGTERM => "SIGTERM",
        libc::SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}

/// A writer that fails with [`std::io::ErrorKind::Interrupted`]-free error once a
/// signal is pending, so a long write stops and its temp file is dropped.
pub struct Guarded<W>(pub W);

impl<W: std::io::Write> std::io::Write for Guarded<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match pending() {
            Some(s) => Err(std::io::Error::other(format!("interrupted by {}", name(s)))),
            None => self.0.write(buf),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}
