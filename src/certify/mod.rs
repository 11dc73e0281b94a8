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
//! What "certified" covers: that each UNSAT formula, as written, is unsatisfiable. That
//! it encodes "no plan within these bounds" rests on the encoder (tested against a
//! brute-force reference), not on the checker.

pub mod checker;

pub use checker::{CheckError, Checker, Verdict};

use crate::cnf::Cnf;
use crate::header;
use crate::plan::{self, Certificate, Iteration};
use crate::solver::{Answer, Limits, Solve, SolverError};
use std::path::{Path, PathBuf};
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
/// (see the module documentation). With no [`Options`] it only forwards.
pub struct Certifier<'a> {
    inner: &'a mut dyn Solve,
    options: Option<Options>,
    dir: Option<tempfile::TempDir>,
    records: Vec<Record>,
}

impl<'a> Certifier<'a> {
    /// Returns a certifier in front of `inner`; `None` certifies nothing.
    ///
    /// # Errors
    /// An I/O error creating its temp directory.
    pub fn new(inner: &'a mut dyn Solve, options: Option<Options>) -> std::io::Result<Certifier<'a>> {
        let dir = match &options {
            Some(o) => {
                let mut b = tempfile::Builder::new();
                b.prefix("mapf-sat-proof-");
                Some(match &o.temp_dir {
                    Some(d) => b.tempdir_in(d)?,
                    None => b.tempdir()?,
                })
            }
            None => None,
        };
        Ok(Certifier { inner, options, dir, records: Vec::new() })
    }

    /// Returns whether the solver behind it writes proofs (if not, every UNSAT answer
    /// will be recorded as not certified).
    #[must_use]
    pub fn solver_writes_proofs(&self) -> bool {
        self.inner.writes_proofs()
    }

    /// Returns one record per UNSAT answer so far, in order.
    #[must_use]
    pub fn records(&self) -> &[Record] {
        &self.records
    }

    /// Returns the records, ending the certifier.
    #[must_use]
    pub fn into_records(self) -> Vec<Record> {
        self.records
    }

    /// Returns the certificate of an UNSAT answer whose proof should be at `proof`.
    fn certify(&self, options: &Options, dir: &Path, cnf: &Cnf, comments: &[String], proof: &Path) -> Record {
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
        if !self.inner.writes_proofs() {
            let why = format!("not checked: solver `{}` writes no DRAT proof", self.inner.name());
            return record(false, "none", why);
        }
        if proof_bytes.is_none() {
            let why = format!("not checked: solver `{}` wrote no proof file", self.inner.name());
            return record(false, "none", why);
        }
        let label = options.checker.label();
        let formula = dir.join("formula.cnf");
        let written = std::fs::File::create(&formula).and_then(|f| {
            let mut out = std::io::BufWriter::with_capacity(1 << 16, f);
            cnf.write_dimacs(comments, &mut out)
        });
        if let Err(e) = written {
            return record(false, label, format!("not checked: writing {}: {e}", formula.display()));
        }
        let verdict = options.checker.check(&formula, proof, options.timeout);
        let _ = std::fs::remove_file(&formula);
        match verdict {
            Ok(Verdict::Verified) => record(true, label, "s VERIFIED".to_owned()),
            Ok(Verdict::Rejected(why)) => record(false, label, format!("rejected: {why}")),
            Err(e) => record(false, label, format!("not checked: {e}")),
        }
    }
}

impl Solve for Certifier<'_> {
    fn name(&self) -> String {
        self.inner.name()
    }

    fn solve(&mut self, cnf: &Cnf, comments: &[String], limits: &Limits) -> Result<Answer, SolverError> {
        let (Some(options), Some(dir)) = (&self.options, &self.dir) else {
            return self.inner.solve(cnf, comments, limits);
        };
        let dir = dir.path().to_path_buf();
        let proof = dir.join("proof.drat");
        let _ = std::fs::remove_file(&proof);
        let answer = self.inner.solve_proving(cnf, comments, limits, &proof);
        if let Ok(Answer::Unsat) = answer {
            let record = self.certify(options, &dir, cnf, comments, &proof);
            self.records.push(record);
        }
        let _ = std::fs::remove_file(&proof);
        answer
    }

    /// Certifying keeps its records in order: only a pass-through forks.
    fn fork(&self) -> Option<Box<dyn Solve + Send>> {
        self.options.is_none().then(|| self.inner.fork()).flatten()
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
