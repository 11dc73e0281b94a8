//! # mapf_sat (Python)
//!
//! The Python package `mapf_sat` over the library's public API, the way the binaries
//! sit over it: conversions ((row, col) cells, string and numpy grids, dicts) and
//! Python errors, never a second copy of the search. [`instance`] owns `Instance`,
//! [`solve`] the search with the GIL released and Ctrl-C watched, [`check`]
//! `validate` and `encode`. Every call into the library runs under [`guard`], so a
//! panic becomes a `RuntimeError`, not a `PanicException`.
#![deny(clippy::unwrap_used, clippy::expect_used)]

mod check;
mod instance;
mod solve;

use mapf_sat::instance::InputErrorKind;
use mapf_sat::names::Named;
use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

create_exception!(
    mapf_sat,
    InputError,
    PyValueError,
    "A malformed map, scen, grid, start or goal; the message starts with the file and line where there is one."
);
create_exception!(
    mapf_sat,
    SolverError,
    PyRuntimeError,
    "A SAT solver gave no trustworthy answer: it is missing, crashed, printed garbage or a wrong model."
);

/// A library error as the Python exception it raises: the library's modules own their
/// errors, and each front door words them for its world (the binaries as exit codes,
/// this package as exceptions).
pub(crate) trait ToPyErr {
    /// Returns the exception.
    fn to_py(self) -> PyErr;
}

impl ToPyErr for mapf_sat::distances::Unreachable {
    fn to_py(self) -> PyErr {
        PyValueError::new_err(format!("no plan exists: {self}"))
    }
}

impl ToPyErr for mapf_sat::encode::EncodeError {
    fn to_py(self) -> PyErr {
        match self {
            e @ mapf_sat::encode::EncodeError::TooLarge { .. } => {
                PyRuntimeError::new_err(format!("limit reached: {e}"))
            }
            e => PyValueError::new_err(e.to_string()),
        }
    }
}

impl ToPyErr for mapf_sat::output::OutputError {
    fn to_py(self) -> PyErr {
        match self {
            mapf_sat::output::OutputError::Io { path, source } => os_err(&path, &source),
            e => PyValueError::new_err(e.to_string()),
        }
    }
}

impl ToPyErr for mapf_sat::plan::format::WriteError {
    fn to_py(self) -> PyErr {
        match self {
            mapf_sat::plan::format::WriteError::Input(e) => input_err(e),
            e => PyValueError::new_err(e.to_string()),
        }
    }
}

impl ToPyErr for mapf_sat::search::Error {
    fn to_py(self) -> PyErr {
        use mapf_sat::search::Error;
        match self {
            Error::Interrupted(_) | Error::Solver(mapf_sat::SolverError::Interrupted { .. }) => {
                PyKeyboardInterrupt::new_err(self.to_string())
            }
            Error::Unsolvable(_) => PyValueError::new_err(self.to_string()),
            Error::Solver(_) | Error::Decode(_) => SolverError::new_err(self.to_string()),
            Error::Encode(e) => e.to_py(),
            e @ (Error::Limit(_) | Error::Stopped(_)) => PyRuntimeError::new_err(e.to_string()),
        }
    }
}

/// Returns the Python exception for an input error: `OSError` naming the path for an
/// unreadable file, `InputError` (a `ValueError`) with `path:line:` for the others.
pub(crate) fn input_err(e: mapf_sat::InputError) -> PyErr {
    match &e.kind {
        InputErrorKind::Io(source) => os_err(&e.path, source),
        // The library words it for the command line's flag.
        InputErrorKind::TooFewAgents { requested, available } => InputError::new_err(format!(
            "{}: agents={requested} asks for more agents than the {available} the file has",
            e.path
        )),
        _ => InputError::new_err(e.to_string()),
    }
}

/// Returns `OSError(errno, strerror, path)`, which Python turns into its subclass
/// (`FileNotFoundError` for ENOENT); without an errno, an `OSError` naming the path.
pub(crate) fn os_err(path: &str, source: &std::io::Error) -> PyErr {
    match source.raw_os_error() {
        Some(errno) => {
            // strerror without Rust's " (os error N)" suffix.
            let text = source.to_string();
            let strerror = text.split(" (os error").next().unwrap_or(&text).to_owned();
            PyOSError::new_err((errno, strerror, path.to_owned()))
        }
        None => PyOSError::new_err(format!("{path}: {source}")),
    }
}

/// Runs `f`, turning a panic into a `RuntimeError` (the library does not panic by
/// design; this keeps a bug from reaching Python as a `PanicException`).
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| Err(panic_err(payload.as_ref())))
}

/// Returns the `RuntimeError` for a caught panic.
pub(crate) fn panic_err(payload: &(dyn std::any::Any + Send)) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown".to_owned());
    PyRuntimeError::new_err(format!("mapf_sat: internal error (please report it): {what}"))
}

/// Returns a keyword's value as the library's choice of that name ([`mapf_sat::names`]),
/// or `ValueError` naming the choices.
pub(crate) fn choice<T: Named>(keyword: &str, value: &str) -> PyResult<T> {
    mapf_sat::names::choice_of(value).ok_or_else(|| {
        let names =
            mapf_sat::names::names::<T>().iter().map(|n| format!("{n:?}")).collect::<Vec<_>>().join(", ");
        PyValueError::new_err(format!("{keyword}={value:?}: expected one of {names}"))
    })
}

/// The native module; `mapf_sat/__init__.py` re-exports it.
#[pymodule]
#[pyo3(name = "_mapf_sat")]
fn native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("SolverError", py.get_type::<SolverError>())?;
    m.add_class::<instance::Instance>()?;
    m.add_class::<solve::SolveResult>()?;
    m.add_class::<check::Validation>()?;
    m.add_function(wrap_pyfunction!(solve::solve, m)?)?;
    m.add_function(wrap_pyfunction!(check::validate, m)?)?;
    m.add_function(wrap_pyfunction!(check::encode, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
