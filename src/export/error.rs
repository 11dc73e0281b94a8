//! What can stop an export: flags that leave nothing to export, a folder or file that
//! cannot be written, a manifest that is not one, or a signal while waiting for the
//! folder's lock. The messages are the ones `mapf-drive --export` prints; the top layer
//! (the crate's `Error`, which this module does not know) sorts each variant into its
//! kind and exit code.

use crate::instance::InputError;
use crate::lock::LockError;

/// What can stop an export.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// Creating the folder, or writing a formula, the manifest or the description,
    /// failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Export options that do not fit together (an xz level above 9, an empty hardness
    /// window).
    #[error("{0}")]
    Options(String),
    /// A `manifest.json` that is not a manifest.
    #[error(transparent)]
    Manifest(#[from] InputError),
    /// The folder's lock could not be taken (a signal arrived while waiting for it).
    #[error(transparent)]
    Lock(#[from] LockError),
}

impl ExportError {
    /// Wraps an I/O error on `path`.
    pub fn io(path: impl Into<String>, source: std::io::Error) -> ExportError {
        ExportError::Io { path: path.into(), source }
    }
}

/// The export module's result type.
pub type Result<T, E = ExportError> = std::result::Result<T, E>;
