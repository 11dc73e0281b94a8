//! The exit codes all the binaries share: the one table, named once.
//!
//! | code | meaning |
//! |---:|---|
//! | 0 | done: formula written, plan found, plan valid, picture drawn |
//! | 1 | a definite no: the plan is invalid, or the instance provably has no plan; `mapf-batch`: a plan was invalid; `mapf-batch merge`: rows contradict each other or are missing |
//! | 2 | usage error, bad input file, I/O error |
//! | 3 | the SAT solver failed: crashed, was killed, printed garbage or a wrong model |
//! | 4 | a limit was reached (time, iterations, formula size) before an answer |
//! | 5 | `--certify`: the plan is written, but its lower bound is not certified |
//! | 129 / 130 / 143 | interrupted by SIGHUP / SIGINT / SIGTERM |
//!
//! A broken pipe on stdout is not an error: the reader has all it wanted, exit 0.
//!
//! Which error gets which code is decided in one place at the top, `Error::exit_code`
//! (module `error`); this module is below everything, so `mapf-batch` can read its
//! children's codes without depending on the errors above it.

/// Done.
pub const OK: u8 = 0;
/// A definite no: invalid plan, or no plan exists.
pub const NO: u8 = 1;
/// Usage, input or I/O error.
pub const ERROR: u8 = 2;
/// The SAT solver failed.
pub const SOLVER: u8 = 3;
/// A limit was reached before an answer.
pub const LIMIT: u8 = 4;
/// A certified bound was asked for and not every refutation checked.
pub const NOT_CERTIFIED: u8 = 5;
/// Interrupted by SIGINT.
pub const SIGINT: u8 = 130;
/// Interrupted by SIGTERM.
pub const SIGTERM: u8 = 143;
/// Interrupted by SIGHUP.
pub const SIGHUP: u8 = 129;

/// Returns the code of a run stopped by `signal`: 128 + its number.
#[must_use]
pub fn signal(signal: i32) -> u8 {
    u8::try_from(128 + signal).unwrap_or(ERROR)
}
