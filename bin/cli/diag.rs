//! Diagnostics on stderr that never fail the run.
//!
//! `eprintln!` panics when stderr is closed or full (`2>&1 | head -1`, `2>/dev/full`),
//! which would lose the result the diagnostic was about. [`diag!`](macro@crate::diag) and
//! [`diag_inline!`](crate::diag_inline) write the same text and drop any error (EPIPE,
//! ENOSPC, EIO): a message nobody can read is no reason to stop, and the result file is
//! still written.

use std::io::Write;

/// Writes `args` to stderr, ignoring every error.
pub fn write(args: std::fmt::Arguments<'_>) {
    let _ = std::io::stderr().lock().write_fmt(args);
}

/// As `eprintln!`, but a stderr that cannot be written is ignored ([`crate::diag`](mod@crate::diag)).
#[macro_export]
macro_rules! diag {
    ($($arg:tt)*) => {
        $crate::diag::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// As `eprint!`, but a stderr that cannot be written is ignored ([`crate::diag`](mod@crate::diag)).
#[macro_export]
macro_rules! diag_inline {
    ($($arg:tt)*) => {
        $crate::diag::write(format_args!($($arg)*))
    };
}
