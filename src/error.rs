//! The crate's error type, and the one place that maps an error to its exit code
//! ([`Error::exit_code`]; the codes are named in [`crate::exit`]).

use crate::exit;
use crate::instance::InputError;
use crate::search;
use crate::solver::SolverError;

/// Everything that can stop a mapf-sat command.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A malformed or inconsistent input file.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A plan that the asked-for format cannot hold (see [`crate::plan::write`]).
    #[error(transparent)]
    PlanWrite(#[from] crate::plan::WriteError),
    /// A picture that cannot be made (see [`crate::render`]).
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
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
    #[error("interrupted by {}", crate::interrupt::name(*.0))]
    Interrupted(i32),
    /// A model that satisfies its formula but gives no plan (see [`crate::decode`]).
    #[error("model gives no plan: {0}")]
    Decode(#[from] crate::decode::DecodeError),
    /// A plan that breaks the rules of its instance (see [`crate::validate`]).
    #[error("invalid plan: {0}")]
    InvalidPlan(#[from] crate::validate::Violation),
    /// The SAT solver gave no trustworthy answer (or reached its time limit).
    #[error(transparent)]
    Solver(#[from] SolverError),
    /// The proof checker `--certify` needs cannot be used.
    #[error(transparent)]
    Checker(#[from] crate::certify::CheckError),
    /// A batch's list cannot be run, its results file is locked, or the files to merge
    /// contradict each other.
    #[error(transparent)]
    Batch(#[from] crate::batch::BatchError),
}

impl From<crate::encode::EncodeError> for Error {
    fn from(e: crate::encode::EncodeError) -> Error {
        match e {
            too_large @ crate::encode::EncodeError::TooLarge { .. } => Error::Limit(too_large.to_string()),
            other => Error::Usage(other.to_string()),
        }
    }
}

impl From<crate::distances::Unreachable> for Error {
    fn from(e: crate::distances::Unreachable) -> Error {
        Error::Unsolvable(e.to_string())
    }
}

impl From<crate::lock::LockError> for Error {
    fn from(e: crate::lock::LockError) -> Error {
        match e {
            crate::lock::LockError::Io { path, source } => Error::Io { path, source },
            crate::lock::LockError::Interrupted(signal) => Error::Interrupted(signal),
        }
    }
}

impl From<crate::output::OutputError> for Error {
    fn from(e: crate::output::OutputError) -> Error {
        match e {
            crate::output::OutputError::Io { path, source } => Error::Io { path, source },
            refused @ crate::output::OutputError::Refused(_) => Error::Usage(refused.to_string()),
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

impl Error {
    /// Returns the exit code for this error (the table of [`crate::exit`]).
    #[must_use]
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Input(_)
            | Error::PlanWrite(_)
            | Error::Render(_)
            | Error::Io { .. }
            | Error::Usage(_)
            | Error::Checker(_) => exit::ERROR,
            Error::Batch(crate::batch::BatchError::Locked { .. } | crate::batch::BatchError::List(_)) => {
                exit::ERROR
            }
            Error::Batch(crate::batch::BatchError::Contradictions(_)) => exit::NO,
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

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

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
        let short = crate::encode::EncodeError::HorizonTooShort { mu: 1, agent: 0, distance: 2, mu0: 2 };
        assert_eq!(code(search::Error::from(short)), exit::ERROR);
        let large = crate::encode::EncodeError::TooLarge { delta: 0, estimate: 9, nodes: 3, max: 1 };
        assert!(matches!(search::Error::from(large.clone()), search::Error::Limit(_)));
        assert_eq!(code(search::Error::from(large)), exit::LIMIT);
    }
}
