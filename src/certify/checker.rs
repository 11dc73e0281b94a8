//! Proof checkers, run as child processes through the solver module's one process
//! path, and their conventions.
//!
//! | checker | command | verified | rejected | notes |
//! |---|---|---|---|---|
//! | `rate` 0.3.0 (`cargo install rate`) | `rate F P.drat` | `s VERIFIED`, exit 0 | `s NOT VERIFIED`, exit 1 | reads text and binary DRAT; measured |
//! | `drat-trim` | `drat-trim F P.drat` | `s VERIFIED`, exit 0 | `s NOT VERIFIED` | not packaged for Debian; from its documentation, not measured |
//!
//! Anything else (another exit code, no `s` line, death by a signal, the time limit)
//! is a [`CheckError`]: the refutation is then not certified, and the error says why.

use crate::solver::process::{self, Job};
use crate::solver::{Exit, Limits};
use std::ffi::OsString;
use std::path::Path;
use std::time::Duration;

/// The checker `--certify` uses unless told otherwise.
pub const DEFAULT: &str = "rate";

/// Which conventions a checker follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Rate,
    DratTrim,
}

/// An installed DRAT proof checker.
#[derive(Debug, Clone)]
pub struct Checker {
    program: String,
    kind: Kind,
    /// The name with its version, as certificates show it.
    label: String,
}

/// What a checker said about a proof.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    /// The proof refutes the formula.
    Verified,
    /// The checker rejected the proof; its `s` line and last lines.
    Rejected(String),
}

/// Why a check gave no verdict.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CheckError {
    /// The checker is not one this module knows.
    #[error("unknown proof checker `{0}`: use rate (cargo install rate) or drat-trim")]
    Unknown(String),
    /// The checker is not installed.
    #[error("proof checker `{program}` not found (not on PATH); {hint}")]
    NotFound {
        /// The program.
        program: String,
        /// How to install it.
        hint: &'static str,
    },
    /// It could not be started or its output not read.
    #[error("proof checker `{checker}`: {source}")]
    Run {
        /// The checker.
        checker: String,
        /// The cause, from the process runner.
        source: crate::solver::SolverError,
    },
    /// It reached the time limit and was killed.
    #[error("proof checker `{checker}` reached the time limit of {} s", .limit.as_secs_f64())]
    Timeout {
        /// The checker.
        checker: String,
        /// The limit.
        limit: Duration,
    },
    /// It ended in a way its conventions don't have.
    #[error("proof checker `{checker}` failed: {exit}, {said}")]
    Failed {
        /// The checker.
        checker: String,
        /// How it ended.
        exit: String,
        /// Its `s` line, or its last lines.
        said: String,
    },
}

impl Checker {
    /// Returns the checker `spec` names: `rate` or `drat-trim`, or a path to one.
    ///
    /// # Errors
    /// [`CheckError::Unknown`] for another name, [`CheckError::NotFound`] if it is not
    /// installed.
    pub fn new(spec: &str) -> Result<Checker, CheckError> {
        let program = spec.trim().to_owned();
        let base =
            Path::new(&program).file_name().map(|b| b.to_string_lossy().into_owned()).unwrap_or_default();
        let (kind, hint) = match base.as_str() {
            "rate" => (Kind::Rate, "install it with `cargo install rate` (scripts/install-solvers.sh does)"),
            "drat-trim" => {
                (Kind::DratTrim, "build it from its sources (not packaged for Debian), or use rate")
            }
            _ => return Err(CheckError::Unknown(program)),
        };
        if !process::on_path(&program) {
            return Err(CheckError::NotFound { program, hint });
        }
        let label = match kind {
            Kind::Rate => version(&program).unwrap_or_else(|| "rate".to_owned()),
            Kind::DratTrim => "drat-trim".to_owned(),
        };
        Ok(Checker { program, kind, label })
    }

    /// Returns the checker's name and version, e.g. `rate 0.3.0`.
    #[must_use]
    pub fn label(&self) -> &str {
        &self.label
    }

    /// Returns the checker's verdict on `proof` as a refutation of the DIMACS file
    /// `formula`, within `limits` (a cancelled check ends like a timed-out one).
    ///
    /// # Errors
    /// A [`CheckError`] when the checker gives no verdict.
    pub fn check(&self, formula: &Path, proof: &Path, limits: &Limits) -> Result<Verdict, CheckError> {
        let args: Vec<OsString> = vec![formula.into(), proof.into()];
        let finished = process::run(&Job {
            solver: &self.label,
            program: &self.program,
            args,
            stdin: None,
            timeout: limits.timeout,
            cancel: &limits.cancel,
            interrupt: &limits.interrupt,
            memory: None,
            env: Vec::new(),
            cpus: None,
        })
        .map_err(|source| CheckError::Run { checker: self.label.clone(), source })?;
        let Some(exit) = finished.exit else {
            return Err(CheckError::Timeout {
                checker: self.label.clone(),
                limit: limits.timeout.unwrap_or_default(),
            });
        };
        let s_line = finished.stdout.lines().rev().find(|l| l.starts_with("s ")).map(str::trim_end);
        let said = || match s_line {
            Some(s) => s.to_owned(),
            None => last_lines(&finished.stdout, &finished.stderr_tail),
        };
        let rejected_exit = match self.kind {
            Kind::Rate => exit == Exit::Code(1),
            Kind::DratTrim => matches!(exit, Exit::Code(0 | 1)),
        };
        match s_line {
            Some("s VERIFIED") if exit == Exit::Code(0) => Ok(Verdict::Verified),
            Some("s NOT VERIFIED") if rejected_exit => {
                let why = last_lines(&finished.stdout, "");
                Ok(Verdict::Rejected(if why.is_empty() { said() } else { why }))
            }
            _ => {
                Err(CheckError::Failed { checker: self.label.clone(), exit: exit.to_string(), said: said() })
            }
        }
    }
}

/// Returns the last 3 lines of `stdout`, then of `stderr`, that are neither empty nor
/// statistics (`c name: number`), joined by ` / `.
fn last_lines(stdout: &str, stderr: &str) -> String {
    let statistic = |l: &str| {
        l.starts_with("c ") && l.rsplit_once(':').is_some_and(|(_, v)| v.trim().parse::<f64>().is_ok())
    };
    let pick = |text: &str| {
        let lines: Vec<&str> =
            text.lines().map(str::trim).filter(|l| !l.is_empty() && !statistic(l)).collect();
        lines.get(lines.len().saturating_sub(3)..).unwrap_or_default().join(" / ")
    };
    [pick(stdout), pick(stderr)].into_iter().filter(|s| !s.is_empty()).collect::<Vec<_>>().join(" / ")
}

/// Returns the first line `PROGRAM --version` prints, prefixed by the program's name
/// unless it already is.
fn version(program: &str) -> Option<String> {
    let out = std::process::Command::new(program).arg("--version").output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().next()?.trim();
    (!line.is_empty()).then(|| line.to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_only_known_checkers() {
        assert!(matches!(Checker::new("lrat-check"), Err(CheckError::Unknown(_))));
        assert!(matches!(Checker::new("/no/such/rate"), Err(CheckError::NotFound { .. })));
        assert_eq!(last_lines("a\n\nb\nc\nd\n", "e"), "b / c / d / e");
        assert_eq!(
            last_lines("c x:1 conflict\nc memory (MB):   0\ns NOT VERIFIED\n", ""),
            "c x:1 conflict / s NOT VERIFIED"
        );
    }
}
