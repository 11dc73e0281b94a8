//! SAT solvers: external processes and the embedded default, behind one interface.
//!
//! A [`Solve`] takes a [`Cnf`], header comment lines and [`Limits`], and returns an
//! [`Answer`] or a [`SolverError`]. [`from_spec`] turns a `--solver` value into one:
//! `embedded` ([`Embedded`], the default, in-process), a preset name ([`PRESETS`]:
//! kissat, cadical, minisat, picosat, cryptominisat5, glucose) or any command line
//! ([`External`]). The modules split the work: `process` runs a child (own process
//! group, drained pipes, wall-clock limit, kill, reap), `presets` knows each solver's
//! conventions, [`output`] parses what solvers print, [`check`] checks models,
//! `embedded` wraps the in-process solver.
//!
//! # Guarantees
//! An [`Answer::Sat`] model has been checked against every clause of the formula. A
//! crash, a time limit, garbage, a missing status line, an exit code that contradicts
//! the status line, an incomplete model or a wrong one is a [`SolverError`] saying so,
//! never [`Answer::Unsat`]. No temp file outlives a call (unless the calling process
//! itself is killed). Exit codes 10/20 stay inside this module: callers see `Answer`.

#[cfg(feature = "cadical")]
mod cadical;
pub mod check;
mod embedded;
pub mod incremental;
pub mod output;
mod presets;
pub(crate) mod process;

#[cfg(feature = "cadical")]
pub use cadical::EmbeddedCadical;
pub use embedded::Embedded;
pub use presets::{External, Output, Preset, PRESETS};
pub use process::TERM_GRACE;

/// What a solver call gives: an answer, or why there is none.
pub type Answered = Result<Answer, SolverError>;

use crate::cnf::Cnf;
use std::cell::Cell;
use std::fmt;
use std::io;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What a solver decided.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Answer {
    /// Satisfiable: `[v]` is variable `v`'s value, `[0]` is unused (false); the vector
    /// has `num_vars + 1` entries and satisfies every clause.
    Sat(Vec<bool>),
    /// Unsatisfiable.
    Unsat,
}

/// Limits on one [`Solve::solve`] call.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Limits {
    /// Wall-clock time for the call, formula writing included; `None` is no limit.
    pub timeout: Option<Duration>,
    /// Raised from another thread to abandon the call ([`SolverError::Cancelled`]).
    pub cancel: Cancel,
    /// The run's stop flag (a signal, or its own: [`crate::interrupt::Interrupt`]):
    /// ends the call as [`SolverError::Interrupted`].
    pub interrupt: crate::interrupt::Interrupt,
}

impl Limits {
    /// Returns limits of `timeout` that nothing cancels.
    #[must_use]
    pub fn timeout(timeout: Option<Duration>) -> Limits {
        Limits { timeout, ..Limits::default() }
    }

    /// Returns whether a call should stop now: SIGINT/SIGTERM arrived or the call was
    /// cancelled (the deadline is the caller's to watch).
    pub(crate) fn interrupted(&self) -> bool {
        self.interrupt.pending().is_some() || self.cancel.is_raised()
    }

    /// Returns why a call that `solver` stopped before its answer ended: a signal, a
    /// cancel, the time limit, or (no limit at all) the solver's own giving up.
    pub(crate) fn stopped(&self, solver: String) -> SolverError {
        if let Some(signal) = self.interrupt.pending() {
            SolverError::Interrupted { solver, signal }
        } else if self.cancel.is_raised() {
            SolverError::Cancelled { solver }
        } else if let Some(limit) = self.timeout {
            SolverError::Timeout { solver, limit }
        } else {
            SolverError::Unknown { solver, said: "no answer".into() }
        }
    }
}

/// A flag that abandons solver calls from another thread: the search raises it when
/// another Delta's answer makes a running one moot. Clones share the flag.
#[derive(Debug, Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// Abandons every call that holds this flag (or a clone of it).
    pub fn raise(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Returns whether the flag is raised.
    #[must_use]
    pub fn is_raised(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

impl PartialEq for Cancel {
    fn eq(&self, other: &Cancel) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Eq for Cancel {}

/// The stop test of the in-process solvers' callbacks, which they call at every
/// decision and conflict: the deadline, a signal or a cancel. The clock and the flags
/// are read every 64th call; once it says stop it keeps saying so (batsat asks again
/// after the search returns, and would resume if the answer changed).
pub(crate) struct Stopper {
    limits: Limits,
    at: Option<Instant>,
    calls: Cell<u32>,
    stopped: Cell<bool>,
}

impl Stopper {
    /// Starts the clock of `limits`.
    pub(crate) fn new(limits: &Limits) -> Stopper {
        let at = limits.timeout.and_then(|t| Instant::now().checked_add(t));
        Stopper { limits: limits.clone(), at, calls: Cell::new(0), stopped: Cell::new(false) }
    }

    /// Returns whether the solver should stop.
    pub(crate) fn stop(&self) -> bool {
        if !self.stopped.get() {
            let calls = self.calls.get().wrapping_add(1);
            self.calls.set(calls);
            self.stopped.set(
                calls % 64 == 0
                    && (self.limits.interrupted() || self.at.is_some_and(|at| Instant::now() >= at)),
            );
        }
        self.stopped.get()
    }
}

/// A SAT solver.
pub trait Solve {
    /// Returns the solver's name as errors and logs show it.
    fn name(&self) -> String;

    /// Returns whether `cnf` is satisfiable, with a checked model if it is.
    /// `comments` become the formula's `c` header lines where the formula is written
    /// out (each line without the `c `; external solvers only).
    ///
    /// # Errors
    /// A [`SolverError`] for everything that is not a trustworthy answer; see there.
    fn solve(&mut self, cnf: &Cnf, comments: &[String], limits: &Limits) -> Answered;

    /// Returns whether [`Solve::solve`] uses its `comments` (it writes the formula out);
    /// callers may skip building them when not.
    fn reads_comments(&self) -> bool {
        true
    }

    /// Returns whether [`Solve::solve_proving`] writes a DRAT proof (kissat and cadical
    /// presets, command lines with `{proof}`). The default is no.
    fn writes_proofs(&self) -> bool {
        false
    }

    /// Returns what [`Solve::solve`] returns. When [`Solve::writes_proofs`] is true and
    /// the answer is [`Answer::Unsat`], the solver has also written a DRAT refutation of
    /// the formula (as [`Cnf::write_dimacs`] prints it) to `proof`. The default ignores
    /// `proof`: callers that need one check [`Solve::writes_proofs`] and the file.
    ///
    /// # Errors
    /// As [`Solve::solve`].
    fn solve_proving(&mut self, cnf: &Cnf, comments: &[String], limits: &Limits, proof: &Path) -> Answered {
        let _ = proof;
        self.solve(cnf, comments, limits)
    }

    /// Returns an independent solver of the same kind for another thread, so that the
    /// search can solve several Deltas at once (`--jobs`); `None` (the default) keeps
    /// the search to one call at a time, as the export and certify wrappers need.
    fn fork(&self) -> Option<Box<dyn Solve + Send>> {
        None
    }
}

/// The solver a wrapper (export, certify) forwards to: the caller's, borrowed, or a
/// fork's, owned; so one wrapper type serves the search's main thread and its workers.
pub trait Inner {
    /// Returns the solver.
    fn solver(&self) -> &dyn Solve;
    /// Returns the solver, to call.
    fn solver_mut(&mut self) -> &mut dyn Solve;
}

impl Inner for &mut (dyn Solve + '_) {
    fn solver(&self) -> &dyn Solve {
        &**self
    }

    fn solver_mut(&mut self) -> &mut dyn Solve {
        &mut **self
    }
}

impl Inner for Box<dyn Solve + Send> {
    fn solver(&self) -> &dyn Solve {
        self.as_ref()
    }

    fn solver_mut(&mut self) -> &mut dyn Solve {
        self.as_mut()
    }
}

/// Returns the fork of a wrapper around `inner` for another thread: `inner`'s fork,
/// wrapped by `wrap` if the wrapper has state to share (else the bare fork).
pub(crate) fn fork_wrapped<W>(inner: &dyn Solve, wrap: Option<W>) -> Option<Box<dyn Solve + Send>>
where
    W: FnOnce(Box<dyn Solve + Send>) -> Box<dyn Solve + Send>,
{
    let inner = inner.fork()?;
    Some(match wrap {
        Some(wrap) => wrap(inner),
        None => inner,
    })
}

/// The `--solver` value that names the default solver.
pub const DEFAULT_SPEC: &str = "embedded";

/// The `--solver` value of the embedded CaDiCaL, which writes DRAT proofs; built only
/// with the cargo feature `cadical`.
pub const EMBEDDED_CADICAL: &str = "embedded-cadical";

/// Returns whether a `--solver` value names a solver in this process (the embedded
/// ones), which can keep what it learned from one call to the next.
#[must_use]
pub fn in_process(spec: &str) -> bool {
    matches!(spec.trim(), DEFAULT_SPEC | EMBEDDED_CADICAL)
}

/// Returns the solver a `--solver` value names: `embedded`, a preset name (see
/// [`PRESETS`]) or a command line, split on whitespace, in which `{}` stands for the
/// formula's path; without `{}` the formula goes to the command's stdin. A command
/// whose program is a preset's (`kissat --time=60`) keeps that preset's conventions.
///
/// # Errors
/// [`SolverError::EmptySpec`] for a blank value, [`SolverError::NotFound`] if the
/// program is not installed.
pub fn from_spec(spec: &str) -> Result<Box<dyn Solve>, SolverError> {
    let spec = spec.trim();
    if spec == DEFAULT_SPEC {
        return Ok(Box::new(Embedded::new()));
    }
    if spec == EMBEDDED_CADICAL {
        return embedded_cadical();
    }
    if PRESETS.iter().any(|p| p.name == spec) {
        return Ok(Box::new(External::preset(spec)?));
    }
    Ok(Box::new(External::command(spec)?))
}

#[cfg(feature = "cadical")]
fn embedded_cadical() -> Result<Box<dyn Solve>, SolverError> {
    Ok(Box::new(EmbeddedCadical::new()))
}

#[cfg(not(feature = "cadical"))]
fn embedded_cadical() -> Result<Box<dyn Solve>, SolverError> {
    Err(SolverError::NotBuiltIn { name: EMBEDDED_CADICAL.into(), feature: "cadical" })
}

/// How a solver process ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// It exited with this code.
    Code(i32),
    /// A signal killed it.
    Signal(i32),
}

impl From<std::process::ExitStatus> for Exit {
    fn from(status: std::process::ExitStatus) -> Exit {
        use std::os::unix::process::ExitStatusExt;
        match (status.code(), status.signal()) {
            (Some(code), _) => Exit::Code(code),
            (None, Some(signal)) => Exit::Signal(signal),
            (None, None) => Exit::Code(-1),
        }
    }
}

fn signal_name(signal: i32) -> &'static str {
    match signal {
        1 => "SIGHUP",
        2 => "SIGINT",
        4 => "SIGILL",
        6 => "SIGABRT",
        7 => "SIGBUS",
        8 => "SIGFPE",
        9 => "SIGKILL",
        11 => "SIGSEGV",
        13 => "SIGPIPE",
        15 => "SIGTERM",
        24 => "SIGXCPU",
        25 => "SIGXFSZ",
        _ => "signal",
    }
}

impl fmt::Display for Exit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Exit::Code(code) if code > 128 && code < 160 => {
                write!(f, "exit code {code} (128 + {})", signal_name(code - 128))
            }
            Exit::Code(code) => write!(f, "exit code {code}"),
            Exit::Signal(signal) => write!(f, "killed by signal {signal} ({})", signal_name(signal)),
        }
    }
}

/// Formats a kept stderr tail after a message, or nothing if it is empty.
fn stderr_note(tail: &str) -> String {
    if tail.trim().is_empty() {
        String::new()
    } else {
        format!("\nsolver stderr:\n{tail}")
    }
}

/// Formats the kept stdout lines after a message, or nothing if there are none.
fn stdout_note(tail: &str) -> String {
    if tail.trim().is_empty() {
        String::new()
    } else {
        format!("\nsolver stdout:\n{tail}")
    }
}

/// Returns the last 5 lines of `stdout` that are neither empty nor `c` lines.
fn stdout_tail(stdout: &str) -> String {
    let lines: Vec<&str> = stdout.lines().filter(|l| !l.trim().is_empty() && !l.starts_with('c')).collect();
    lines.get(lines.len().saturating_sub(5)..).unwrap_or_default().join("\n")
}

/// Why a solver call gave no trustworthy answer.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SolverError {
    /// The `--solver` value is blank.
    #[error("empty solver command line")]
    EmptySpec,
    /// The program is not installed (not on PATH, or no such file).
    #[error("solver `{program}` not found (not on PATH); `--solver embedded` needs no install")]
    NotFound {
        /// The program.
        program: String,
    },
    /// An embedded solver this build leaves out.
    #[error("solver `{name}` is not built in: build mapf-sat with `--features {feature}`")]
    NotBuiltIn {
        /// The `--solver` name.
        name: String,
        /// The cargo feature that builds it.
        feature: &'static str,
    },
    /// The program exists but could not be started.
    #[error("could not start solver `{program}`: {source}")]
    Spawn {
        /// The program.
        program: String,
        /// The cause.
        source: io::Error,
    },
    /// Writing the formula, reading the output or waiting for the process failed.
    #[error("solver `{solver}`: {what}: {source}")]
    Io {
        /// The solver.
        solver: String,
        /// What was being done.
        what: String,
        /// The cause.
        source: io::Error,
    },
    /// The process died by a signal, or exited with a code its conventions don't have
    /// (a parse error, an abort, a shell's 128 + signal).
    #[error("solver `{solver}` failed: {exit}{}", stderr_note(.stderr_tail))]
    Crashed {
        /// The solver.
        solver: String,
        /// How it ended.
        exit: Exit,
        /// The last lines of its stderr.
        stderr_tail: String,
    },
    /// SIGINT or SIGTERM arrived while the solver ran; it was stopped (its process
    /// group killed).
    #[error("solver `{solver}` stopped: interrupted by {}", crate::interrupt::name(*.signal))]
    Interrupted {
        /// The solver.
        solver: String,
        /// The signal.
        signal: i32,
    },
    /// Another thread cancelled the call ([`Cancel`]): the search no longer needs its
    /// answer. The search never reports it.
    #[error("solver `{solver}` cancelled: another Delta decided this one")]
    Cancelled {
        /// The solver.
        solver: String,
    },
    /// The wall-clock limit was reached; the process group was killed.
    #[error("solver `{solver}` reached the time limit of {} s", .limit.as_secs_f64())]
    Timeout {
        /// The solver.
        solver: String,
        /// The limit.
        limit: Duration,
    },
    /// The solver stopped without an answer (its own limit: `s UNKNOWN`,
    /// `s INDETERMINATE`, cadical's `c UNKNOWN`, minisat's `INDET`).
    #[error("solver `{solver}` stopped without an answer (`{said}`)")]
    Unknown {
        /// The solver.
        solver: String,
        /// What it said.
        said: String,
    },
    /// No status line, e.g. picosat's exit 0 after a parse error (which it prints on
    /// stdout).
    #[error(
        "solver `{solver}` printed no status line ({exit}){}{}",
        stdout_note(.stdout_tail),
        stderr_note(.stderr_tail)
    )]
    NoStatusLine {
        /// The solver.
        solver: String,
        /// How it ended.
        exit: Exit,
        /// The last lines of its stdout that are not `c` lines.
        stdout_tail: String,
        /// The last lines of its stderr.
        stderr_tail: String,
    },
    /// Output that breaks the format.
    #[error("solver `{solver}` printed garbage: {place}: {reason}: `{line}`")]
    Garbage {
        /// The solver.
        solver: String,
        /// Where: `stdout line 7`, `result file line 2`, `model`.
        place: String,
        /// The offending text, cut to 100 characters.
        line: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The exit code contradicts the status line (kissat-style 10 = SAT, 20 = UNSAT).
    #[error("solver `{solver}` said `{said}` but ended with {exit}")]
    ExitMismatch {
        /// The solver.
        solver: String,
        /// The status it printed.
        said: String,
        /// How it ended.
        exit: Exit,
    },
    /// SATISFIABLE without a complete model.
    #[error("solver `{solver}` said SATISFIABLE without a complete model: {reason}")]
    IncompleteModel {
        /// The solver.
        solver: String,
        /// What is missing.
        reason: String,
    },
    /// A model that falsifies a clause.
    #[error("solver `{solver}` gave a wrong model: clause {clause_index} is false")]
    WrongModel {
        /// The solver.
        solver: String,
        /// 0-based index of the first false clause, in the order clauses were added.
        clause_index: usize,
    },
}

impl SolverError {
    /// Returns whether the error is a limit reached (timeout or the solver's own
    /// limit) rather than a failure.
    #[must_use]
    pub fn is_limit(&self) -> bool {
        matches!(self, SolverError::Timeout { .. } | SolverError::Unknown { .. })
    }

    /// Wraps an output parse error of `solver`.
    fn output(
        solver: &str,
        place: &str,
        exit: Exit,
        stdout: &str,
        stderr_tail: String,
        e: output::OutputError,
    ) -> Self {
        let solver = solver.to_string();
        match e {
            output::OutputError::NoStatusLine => {
                SolverError::NoStatusLine { solver, exit, stdout_tail: stdout_tail(stdout), stderr_tail }
            }
            output::OutputError::Garbage { line_no, line, reason } => SolverError::Garbage {
                solver,
                place: format!("{place} line {line_no}"),
                line,
                reason: reason.to_string(),
            },
            output::OutputError::IncompleteModel { reason } => {
                SolverError::IncompleteModel { solver, reason: reason.to_string() }
            }
        }
    }

    /// Wraps a model check error of `solver`.
    fn check(solver: &str, e: check::CheckError) -> Self {
        let solver = solver.to_string();
        match e {
            check::CheckError::OutOfRange { literal, .. } => SolverError::Garbage {
                solver,
                place: "model".into(),
                line: literal.to_string(),
                reason: e.to_string(),
            },
            check::CheckError::Conflicting { var } => SolverError::Garbage {
                solver,
                place: "model".into(),
                line: var.to_string(),
                reason: e.to_string(),
            },
            check::CheckError::Missing { .. } => {
                SolverError::IncompleteModel { solver, reason: e.to_string() }
            }
            check::CheckError::Falsified { clause_index } => SolverError::WrongModel { solver, clause_index },
        }
    }
}

/// Returns the model in `literals` as the answer, after checking it against `cnf`.
fn checked(solver: &str, cnf: &Cnf, literals: &[i32]) -> Answered {
    check::model(cnf, literals).map(Answer::Sat).map_err(|e| SolverError::check(solver, e))
}

/// What one call decided.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    /// Satisfiable: `[v]` is variable `v`'s value (`[0]` unused), checked.
    Sat(Vec<bool>),
    /// Unsatisfiable under the assumptions: the assumptions in the solver's final
    /// conflict (all of them where the solver cannot say).
    Unsat {
        /// The failed assumptions.
        failed: Vec<i32>,
    },
}

/// A solver that keeps its clauses and learned clauses across calls.
pub trait Incremental {
    /// Returns the solver's name as errors and plans show it.
    fn name(&self) -> String;

    /// Decides `cnf` under `assumptions` (literals taken as true for this call only).
    /// `cnf` holds every clause of every earlier call to this solver, and maybe more:
    /// the solver takes the new ones. Call [`incremental::solve`], which checks the model.
    ///
    /// # Errors
    /// A [`SolverError`] for everything that is not a trustworthy answer.
    fn decide(&mut self, cnf: &Cnf, assumptions: &[i32], limits: &Limits) -> Result<Verdict, SolverError>;
}
