//! The top of the house: everything that can stop a mapf-sat command, the one place that
//! maps an error to its exit code ([`Error::exit_code`], the codes named in
//! [`mapf_sat::exit`]), and [`finish`], which prints it.
//!
//! The library's modules own their errors ([`search::Error`], [`BatchError`],
//! [`ExportError`], [`SolverError`], [`InputError`], ...) and know nothing of this one;
//! the `From` impls here sort each into its kind, keeping the module's message.

use mapf_sat::batch::BatchError;
use mapf_sat::exit;
use mapf_sat::export::ExportError;
use mapf_sat::instance::InputError;
use mapf_sat::lock::LockError;
use mapf_sat::search;
use mapf_sat::solver::SolverError;
use std::process::ExitCode;

/// Everything that can stop a mapf-sat command.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A malformed or inconsistent input file.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A plan that the asked-for format cannot hold (see [`mapf_sat::plan::write`]).
    #[error(transparent)]
    PlanWrite(#[from] mapf_sat::plan::format::WriteError),
    /// A picture that cannot be made (see [`mapf_sat::render`]).
    #[error(transparent)]
    Render(#[from] mapf_sat::render::RenderError),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file, or `<stdout>` / `<stdin>`.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Arguments that parse but do not fit together.
    #[error("{0}")]
    Usage(String),
    /// The instance provably has no plan (e.g. a goal unreachable from its start).
    #[error("no plan exists: {0}")]
    Unsolvable(String),
    /// A limit was reached before an answer.
    #[error("limit reached: {0}")]
    Limit(String),
    /// A search stopped at a limit; what it had proved and found by then.
    #[error("limit reached: {}; lower bound {} proven", .0.reason, .0.lower_bound)]
    Stopped(Box<search::Partial>),
    /// SIGINT or SIGTERM arrived; the work was stopped and cleaned up.
    #[error("interrupted by {}", mapf_sat::interrupt::name(*.0))]
    Interrupted(i32),
    /// A model that satisfies its formula but gives no plan (see [`mapf_sat::decode`]).
    #[error("model gives no plan: {0}")]
    Decode(#[from] mapf_sat::decode::DecodeError),
    /// A plan that breaks the rules of its instance (see [`mapf_sat::validate`]).
    #[error("invalid plan: {0}")]
    InvalidPlan(#[from] mapf_sat::validate::Violation),
    /// The SAT solver gave no trustworthy answer (or reached its time limit).
    #[error(transparent)]
    Solver(#[from] SolverError),
    /// The proof checker `--certify` needs cannot be used.
    #[error(transparent)]
    Checker(#[from] mapf_sat::certify::CheckError),
    /// A batch's list cannot be run, its results file is locked, or the files to merge
    /// contradict each other (the rest of [`BatchError`] is sorted into the kinds above).
    #[error(transparent)]
    Batch(Box<BatchError>),
}

impl From<mapf_sat::encode::EncodeError> for Error {
    fn from(e: mapf_sat::encode::EncodeError) -> Error {
        match e {
            too_large @ mapf_sat::encode::EncodeError::TooLarge { .. } => Error::Limit(too_large.to_string()),
            other => Error::Usage(other.to_string()),
        }
    }
}

impl From<mapf_sat::distances::Unreachable> for Error {
    fn from(e: mapf_sat::distances::Unreachable) -> Error {
        Error::Unsolvable(e.to_string())
    }
}

impl From<LockError> for Error {
    fn from(e: LockError) -> Error {
        match e {
            LockError::Io { path, source } => Error::Io { path, source },
            LockError::Interrupted(signal) => Error::Interrupted(signal),
        }
    }
}

impl From<mapf_sat::output::OutputError> for Error {
    fn from(e: mapf_sat::output::OutputError) -> Error {
        match e {
            mapf_sat::output::OutputError::Io { path, source } => Error::Io { path, source },
            refused @ mapf_sat::output::OutputError::Refused(_) => Error::Usage(refused.to_string()),
        }
    }
}

impl From<search::Error> for Error {
    fn from(e: search::Error) -> Error {
        match e {
            search::Error::Limit(reason) => Error::Limit(reason),
            search::Error::Stopped(partial) => Error::Stopped(partial),
            search::Error::Interrupted(signal) => Error::Interrupted(signal),
            search::Error::Unsolvable(reason) => Error::Unsolvable(reason),
            search::Error::Solver(e) => Error::Solver(e),
            search::Error::Decode(e) => Error::Decode(e),
            search::Error::Encode(e) => Error::from(e),
        }
    }
}

impl From<BatchError> for Error {
    fn from(e: BatchError) -> Error {
        match e {
            BatchError::Usage(message) => Error::Usage(message),
            BatchError::Input(e) => Error::Input(e),
            BatchError::Io { path, source } => Error::Io { path, source },
            BatchError::PlanWrite(e) => Error::PlanWrite(e),
            BatchError::Lock(e) => Error::from(e),
            BatchError::Output(e) => Error::from(e),
            BatchError::Interrupted(signal) => Error::Interrupted(signal),
            own @ (BatchError::Locked { .. } | BatchError::Contradictions(_) | BatchError::List(_)) => {
                Error::Batch(Box::new(own))
            }
        }
    }
}

impl From<mapf_sat::batch::ListError> for Error {
    fn from(e: mapf_sat::batch::ListError) -> Error {
        Error::Batch(Box::new(BatchError::List(e)))
    }
}

impl From<ExportError> for Error {
    fn from(e: ExportError) -> Error {
        match e {
            ExportError::Io { path, source } => Error::Io { path, source },
            ExportError::Options(message) => Error::Usage(message),
            ExportError::Manifest(e) => Error::Input(e),
            ExportError::Lock(e) => Error::from(e),
        }
    }
}

impl Error {
    /// Returns the exit code for this error (the table of [`mapf_sat::exit`]).
    #[must_use]
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Input(_)
            | Error::PlanWrite(_)
            | Error::Render(_)
            | Error::Io { .. }
            | Error::Usage(_)
            | Error::Checker(_) => exit::ERROR,
            Error::Batch(e) => match **e {
                BatchError::Contradictions(_) => exit::NO,
                BatchError::Interrupted(signal) | BatchError::Lock(LockError::Interrupted(signal)) => {
                    exit::signal(signal)
                }
                // A locked results file, a list that cannot be run (and the input, I/O
                // and usage errors, which `From` sorts into their own kinds).
                _ => exit::ERROR,
            },
            Error::Unsolvable(_) | Error::InvalidPlan(_) => exit::NO,
            Error::Stopped(partial) if partial.signal.is_some() => {
                exit::signal(partial.signal.unwrap_or_default())
            }
            Error::Limit(_) | Error::Stopped(_) => exit::LIMIT,
            Error::Interrupted(signal) => exit::signal(*signal),
            Error::Solver(SolverError::Interrupted { signal, .. }) => exit::signal(*signal),
            Error::Decode(_) => exit::SOLVER,
            Error::Solver(e) if e.is_limit() => exit::LIMIT,
            Error::Solver(_) => exit::SOLVER,
        }
    }

    /// Returns whether the error is a broken pipe on output, which callers treat as success.
    #[must_use]
    pub fn is_broken_pipe(&self) -> bool {
        matches!(self, Error::Io { source, .. } if source.kind() == std::io::ErrorKind::BrokenPipe)
    }

    /// Wraps an I/O error on `path`.
    pub fn io(path: impl Into<String>, source: std::io::Error) -> Error {
        Error::Io { path: path.into(), source }
    }
}

/// The commands' result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Prints `PROGRAM: error: MESSAGE` for a failed run and returns its exit code; a broken
/// pipe on stdout is success.
#[must_use]
pub fn finish(program: &str, result: Result<u8>) -> ExitCode {
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) if e.is_broken_pipe() => ExitCode::from(exit::OK),
        // Whatever failed after SIGINT/SIGTERM failed because of it (a guarded write,
        // a killed solver): report the signal.
        Err(_) if mapf_sat::interrupt::pending().is_some() => {
            let signal = mapf_sat::interrupt::pending().unwrap_or(libc::SIGTERM);
            let code = Error::Interrupted(signal).exit_code();
            let name = mapf_sat::interrupt::name(signal);
            if let Some((output, bytes)) = mapf_sat::output::cut_off() {
                crate::diag!(
                    "{program}: interrupted by {name}; the result on {output} is cut off after {bytes} bytes"
                );
                // What is left in stdout's buffer is more of a cut-off result, and its
                // flush at exit would block on the reader that stalled: end here.
                // SAFETY: _exit ends the process at once; nothing is left to clean up.
                unsafe { libc::_exit(i32::from(code)) }
            }
            crate::diag!("{program}: interrupted by {name}; no result written");
            ExitCode::from(code)
        }
        Err(e) => {
            crate::diag!("{program}: error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mapf_sat::instance::InputErrorKind;
    use std::io;

    /// Returns the exit code of a module's error, checking that the top layer prints
    /// its message unchanged.
    fn code(e: impl Into<Error> + std::fmt::Display) -> u8 {
        let message = e.to_string();
        let e: Error = e.into();
        assert_eq!(e.to_string(), message);
        e.exit_code()
    }

    #[test]
    fn search_errors_keep_their_message_and_code() {
        assert_eq!(code(search::Error::Limit("time".into())), exit::LIMIT);
        assert_eq!(code(search::Error::Interrupted(libc::SIGINT)), exit::SIGINT);
        assert_eq!(code(search::Error::Unsolvable("agent 0".into())), exit::NO);
        assert_eq!(code(search::Error::Solver(SolverError::EmptySpec)), exit::SOLVER);
        let short = mapf_sat::encode::EncodeError::HorizonTooShort { mu: 1, agent: 0, distance: 2, mu0: 2 };
        assert_eq!(code(search::Error::from(short)), exit::ERROR);
        let large = mapf_sat::encode::EncodeError::TooLarge { delta: 0, estimate: 9, nodes: 3, max: 1 };
        assert!(matches!(search::Error::from(large.clone()), search::Error::Limit(_)));
        assert_eq!(code(search::Error::from(large)), exit::LIMIT);
    }

    #[test]
    fn batch_errors_keep_their_message_and_code() {
        assert_eq!(code(BatchError::Locked { path: "r.csv".into() }), exit::ERROR);
        assert_eq!(code(BatchError::Contradictions(vec!["a".into()])), exit::NO);
        assert_eq!(code(BatchError::Usage("--plans".into())), exit::ERROR);
        let input = InputError::file("r.csv", InputErrorKind::Message("not UTF-8 text".into()));
        assert_eq!(code(BatchError::Input(input)), exit::ERROR);
        assert_eq!(code(BatchError::Interrupted(libc::SIGTERM)), exit::SIGTERM);
        assert_eq!(code(BatchError::Lock(LockError::Interrupted(libc::SIGHUP))), exit::SIGHUP);
        let pipe = BatchError::io("<stdout>", io::Error::from(io::ErrorKind::BrokenPipe));
        assert!(Error::from(pipe).is_broken_pipe());
        // Built by hand rather than by `From`, the kinds `From` sorts out keep their code.
        let by_hand = Error::Batch(Box::new(BatchError::Interrupted(libc::SIGINT)));
        assert_eq!(by_hand.exit_code(), exit::SIGINT);
    }

    #[test]
    fn export_errors_keep_their_message_and_code() {
        assert_eq!(code(ExportError::Options("--export-xz-level".into())), exit::ERROR);
        assert_eq!(code(ExportError::io("out", io::Error::other("full"))), exit::ERROR);
        assert_eq!(code(ExportError::Lock(LockError::Interrupted(libc::SIGINT))), exit::SIGINT);
    }
}
