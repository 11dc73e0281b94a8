//! # Certified bounds: every UNSAT answer backed by a checked DRAT refutation
//!
//! The lower bound of the Delta loop rests on its UNSAT answers. [`Certifier`] sits
//! between the loop and the solver (it is a [`Solve`] that forwards every call): for
//! each call it asks the solver for a DRAT proof ([`Solve::solve_proving`]; kissat and
//! cadical write binary DRAT to a second path), and when the answer is UNSAT it writes
//! the formula once more from the same [`Cnf`] and runs an independent [`Checker`]
//! (`rate` by default) on formula and proof. The verdict becomes a [`Record`]; [`apply`]
//! copies the records into the plan's iterations and returns the plan's top-level
//! flag: certified only when every UNSAT iteration's refutation was accepted.
//!
//! Nothing is hidden: a solver that writes no proof (the embedded one), a proof file
//! that is missing, a checker that rejects the proof, fails or times out, each gives a
//! record with `certified: false` and the reason. SAT answers need no certificate: the
//! model is checked against every clause before it is believed.
//!
//! Under `mapf-drive --jobs` the certifier's forks certify side by side, each with its
//! own proof and formula files, into one list of records.
//!
//! What "certified" covers: that each UNSAT formula, as written, is unsatisfiable. That
//! it encodes "no plan within these bounds" rests on the encoder (tested against a
//! brute-force reference), not on the checker.

pub mod checker;

pub use checker::{CheckError, Checker, Verdict};

use crate::cnf::Cnf;
use crate::header;
use crate::plan::{self, Certificate, Iteration};
use crate::solver::{fork_wrapped, Answer, Answered, Inner, Limits, Solve, SolverError};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How to certify.
#[derive(Debug, Clone)]
pub struct Options {
    /// The proof checker.
    pub checker: Checker,
    /// Wall-clock limit for one check; `None` is none.
    pub timeout: Option<Duration>,
    /// Where proofs and formula copies go while they are checked (the system temp
    /// directory if `None`). Each is removed after its check.
    pub temp_dir: Option<PathBuf>,
}

/// The outcome of certifying one UNSAT answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Delta of the iteration.
    pub delta: u64,
    /// Whether the refutation was checked and accepted.
    pub certified: bool,
    /// How, or why not.
    pub certificate: Certificate,
}

/// A [`Solve`] that forwards every call to `inner` and certifies its UNSAT answers
/// (see the module documentation). With no [`Options`] it only forwards. It forks
/// ([`Solve::fork`]) when `inner` does: the forks add their records to the same list.
pub struct Certifier<I> {
    inner: I,
    state: Option<Arc<State>>,
}

/// What a certifier and its forks share.
struct State {
    options: Options,
    dir: tempfile::TempDir,
    records: Mutex<Vec<Record>>,
    /// Numbers the calls, so that concurrent calls use their own proof and formula files.
    calls: AtomicU64,
}

impl<I: Inner> Certifier<I> {
    /// Returns a certifier in front of `inner`; `None` certifies nothing.
    ///
    /// # Errors
    /// An I/O error creating its temp directory.
    pub fn new(inner: I, options: Option<Options>) -> std::io::Result<Certifier<I>> {
        let state = match options {
            Some(options) => {
                let mut b = tempfile::Builder::new();
                b.prefix("mapf-sat-proof-");
                let dir = match &options.temp_dir {
                    Some(d) => b.tempdir_in(d)?,
                    None => b.tempdir()?,
                };
                Some(Arc::new(State { options, dir, records: Mutex::default(), calls: AtomicU64::new(0) }))
            }
            None => None,
        };
        Ok(Certifier { inner, state })
    }

    /// Returns whether the solver behind it writes proofs (if not, every UNSAT answer
    /// will be recorded as not certified).
    #[must_use]
    pub fn solver_writes_proofs(&self) -> bool {
        self.inner.solver().writes_proofs()
    }

    /// Returns one record per UNSAT answer, in the order the answers came, ending the
    /// certifier (and so its forks' share in the records: call it after the search).
    #[must_use]
    pub fn into_records(self) -> Vec<Record> {
        self.state.map(|s| std::mem::take(&mut *s.lock())).unwrap_or_default()
    }
}

impl State {
    /// Returns the records, whatever a panicking holder of the lock left.
    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<Record>> {
        self.records.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Solves with `inner`, asking for a proof, and certifies an UNSAT answer.
    fn solve(&self, inner: &mut dyn Solve, cnf: &Cnf, comments: &[String], limits: &Limits) -> Answered {
        let call = self.calls.fetch_add(1, Ordering::Relaxed);
        let proof = self.dir.path().join(format!("proof-{call}.drat"));
        let answer = inner.solve_proving(cnf, comments, limits, &proof);
        let answer = match answer {
            Ok(Answer::Unsat) => {
                let record = self.certify(&*inner, call, cnf, comments, &proof, limits);
                // A cancelled check proves nothing either way, and the search no
                // longer needs this answer: no record, as for any cancelled call.
                if limits.cancel.is_raised() {
                    Err(SolverError::Cancelled { solver: inner.name() })
                } else {
                    self.lock().push(record);
                    Ok(Answer::Unsat)
                }
            }
            other => other,
        };
        let _ = std::fs::remove_file(&proof);
        answer
    }

    /// Returns the certificate of an UNSAT answer of `inner` whose proof should be at `proof`.
    fn certify(
        &self,
        inner: &dyn Solve,
        call: u64,
        cnf: &Cnf,
        comments: &[String],
        proof: &Path,
        limits: &Limits,
    ) -> Record {
        let options = &self.options;
        let t0 = Instant::now();
        let delta = header::param(comments, "delta").and_then(|d| d.parse().ok()).unwrap_or_default();
        let proof_bytes = std::fs::metadata(proof).ok().map(|m| m.len());
        let record = |certified: bool, checker: &str, verdict: String| Record {
            delta,
            certified,
            certificate: Certificate {
                checker: checker.to_owned(),
                proof_bytes,
                check_seconds: t0.elapsed().as_secs_f64(),
                verdict,
            },
        };
        if !inner.writes_proofs() {
            let why = format!("not checked: solver `{}` writes no DRAT proof", inner.name());
            return record(false, "none", why);
        }
        if proof_bytes.is_none() {
            let why = format!("not checked: solver `{}` wrote no proof file", inner.name());
            return record(false, "none", why);
        }
        let label = options.checker.label();
        let formula = self.dir.path().join(format!("formula-{call}.cnf"));
        let written = std::fs::File::create(&formula).and_then(|f| {
            let mut out = std::io::BufWriter::with_capacity(1 << 16, f);
            cnf.write_dimacs(comments, &mut out)
        });
        if let Err(e) = written {
            return record(false, label, format!("not checked: writing {}: {e}", formula.display()));
        }
        let limits = Limits { timeout: options.timeout, ..limits.clone() };
        let verdict = options.checker.check(&formula, proof, &limits);
        let _ = std::fs::remove_file(&formula);
        match verdict {
            Ok(Verdict::Verified) => record(true, label, "s VERIFIED".to_owned()),
            Ok(Verdict::Rejected(why)) => record(false, label, format!("rejected: {why}")),
            Err(e) => record(false, label, format!("not checked: {e}")),
        }
    }
}

impl<I: Inner> Solve for Certifier<I> {
    fn name(&self) -> String {
        self.inner.solver().name()
    }

    fn solve(&mut self, cnf: &Cnf, comments: &[String], limits: &Limits) -> Answered {
        match &self.state {
            Some(state) => state.solve(self.inner.solver_mut(), cnf, comments, limits),
            None => self.inner.solver_mut().solve(cnf, comments, limits),
        }
    }

    fn fork(&self) -> Option<Box<dyn Solve + Send>> {
        let wrap = self.state.as_ref().map(|state| {
            |inner| Box::new(Certifier { inner, state: Some(Arc::clone(state)) }) as Box<dyn Solve + Send>
        });
        fork_wrapped(self.inner.solver(), wrap)
    }
}

/// Copies `records` into the UNSAT `iterations` (matched by Delta) and returns the
/// plan's top-level flag: `true` only if every UNSAT iteration is certified. An UNSAT
/// iteration without a record is marked not certified. The check's seconds are taken
/// out of the iteration's `solve_seconds` (the loop timed solve and check together).
pub fn apply(records: &[Record], iterations: &mut [Iteration]) -> bool {
    let mut all = true;
    for it in iterations.iter_mut().filter(|it| it.answer == plan::Answer::Unsat) {
        let record = records.iter().find(|r| r.delta == it.delta);
        // The loop timed the whole call, check included: move the check's share out.
        if let Some(r) = record {
            let seconds = (it.solve_seconds - r.certificate.check_seconds).max(0.0);
            it.solve_seconds = (seconds * 1e6).round() / 1e6;
        }
        it.certified = Some(record.is_some_and(|r| r.certified));
        it.certificate = Some(record.map_or_else(
            || Certificate {
                checker: "none".to_owned(),
                proof_bytes: None,
                check_seconds: 0.0,
                verdict: "not checked: no record of this iteration".to_owned(),
            },
            |r| r.certificate.clone(),
        ));
        all &= it.certified == Some(true);
    }
    all
}

/// Returns one line per UNSAT iteration that is not certified: `Delta D: VERDICT`.
#[must_use]
pub fn failures(iterations: &[Iteration]) -> Vec<String> {
    iterations
        .iter()
        .filter(|it| it.answer == plan::Answer::Unsat && it.certified != Some(true))
        .map(|it| {
            let verdict = it.certificate.as_ref().map_or("not checked", |c| c.verdict.as_str());
            format!("Delta {}: {verdict}", it.delta)
        })
        .collect()
}

/// Returns the one-line report of a certified lower bound `lower_bound` over
/// `iterations` (all certified).
#[must_use]
pub fn certified_line(iterations: &[Iteration], lower_bound: u64) -> String {
    let unsat: Vec<&Iteration> = iterations.iter().filter(|it| it.answer == plan::Answer::Unsat).collect();
    let checkers: std::collections::BTreeSet<&str> =
        unsat.iter().filter_map(|it| it.certificate.as_ref()).map(|c| c.checker.as_str()).collect();
    match unsat.len() {
        0 => format!("lower bound {lower_bound} certified: no UNSAT iteration, the bound is the shortest paths'"),
        n => format!(
            "lower bound {lower_bound} certified: {n} UNSAT iteration(s), every DRAT refutation accepted by {}",
            checkers.into_iter().collect::<Vec<_>>().join(", ")
        ),
    }
}
