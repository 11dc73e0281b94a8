//! What can stop a batch: its own refusals (a locked results file, rows that contradict
//! each other, a list that cannot be run) and the lower-level errors it meets. The
//! messages are the ones `mapf-batch` prints; the top layer (the crate's `Error`, which
//! batch does not know) sorts each variant into its kind and exit code.

use super::list::ListError;
use crate::instance::InputError;
use crate::lock::LockError;
use crate::output::OutputError;
use crate::plan::format::WriteError;

/// What can stop a batch, a merge or a row's run.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// Another run holds the results file's lock.
    #[error(
        "{path}: in use by another mapf-batch run (locked); wait for it to end, or give each run its own -o and join the files with mapf-batch merge"
    )]
    Locked {
        /// The results file.
        path: String,
    },
    /// Rows of the files to merge contradict each other.
    #[error("the rows contradict each other (nothing written):\n  {}", .0.join("\n  "))]
    Contradictions(Vec<String>),
    /// A list (or `--scen` flags) that cannot be run, refused before anything runs.
    #[error(transparent)]
    List(#[from] ListError),
    /// A `mapf-drive` that cannot be run or refuses a list's flags, a `mapf-validate`
    /// that cannot be run, or a `--plans` folder that cannot hold every row's plan.
    #[error("{0}")]
    Usage(String),
    /// A file that is not a results file, or an instance or plan JSON that does not load.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Reading or writing a results file, or making the `--plans` folder, failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A plan the `--plans` format cannot hold.
    #[error(transparent)]
    PlanWrite(#[from] WriteError),
    /// The results file's lock could not be taken.
    #[error(transparent)]
    Lock(#[from] LockError),
    /// A plan file or merged results file that cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// SIGINT, SIGTERM or SIGHUP arrived (the signal number); the running children
    /// were killed and their rows not written.
    #[error("interrupted by {}", crate::interrupt::name(*.0))]
    Interrupted(i32),
}

impl BatchError {
    /// Wraps an I/O error on `path`.
    pub fn io(path: impl Into<String>, source: std::io::Error) -> BatchError {
        BatchError::Io { path: path.into(), source }
    }
}

/// The batch module's result type.
pub type Result<T, E = BatchError> = std::result::Result<T, E>;
