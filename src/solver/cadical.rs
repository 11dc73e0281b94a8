//! The embedded CaDiCaL (cargo feature `cadical`, off by default): CaDiCaL 3.0.1 through
//! the `cadical-sys` crate, run in process as `--solver embedded-cadical`. Unlike the
//! batsat default it writes DRAT proofs, so `--certify` works with no solver installed
//! (the checker still runs as its own process). The feature costs a C++ build of
//! CaDiCaL with g++ (about 80 s), which is why it is not the default.
//!
//! A proof is binary DRAT (CaDiCaL's `binary` option), opened before the first clause
//! and closed after `solve`. The time limit is a deadline that CaDiCaL's terminator
//! checks, with signals and cancels ([`super::Stopper`]); reaching it is
//! [`SolverError::Timeout`].
//! The model is checked against the clauses like any other.
//!
//! [`IncrementalCadical`] is the default engine's solver under `embedded-cadical`: one
//! CaDiCaL kept across calls, fed only the clauses added since the last one, deciding
//! under assumptions (no proof: the engine's answers are not what `--certify` checks).

use super::{check, Answer, Answered, Incremental, Limits, Solve, SolverError, Stopper, Verdict};
use crate::cnf::Cnf;
use cadical_sys::{CaDiCal, Status, Terminator};
use std::path::Path;

/// The name errors and plans show.
const NAME: &str = super::EMBEDDED_CADICAL;

/// CaDiCaL, in process.
#[derive(Debug, Clone, Copy, Default)]
pub struct EmbeddedCadical;

/// A terminator that stops the search at the deadline, a signal or a cancel.
struct Stop(Stopper);

impl Terminator for Stop {
    fn terminated(&mut self) -> bool {
        self.0.stop()
    }
}

impl EmbeddedCadical {
    /// Returns the embedded CaDiCaL.
    #[must_use]
    pub fn new() -> EmbeddedCadical {
        EmbeddedCadical
    }

    fn run(&self, cnf: &Cnf, limits: &Limits, proof: Option<&Path>) -> Answered {
        let io = |what: &str, source: std::io::Error| SolverError::Io {
            solver: NAME.into(),
            what: what.into(),
            source,
        };
        let mut solver = CaDiCal::new();
        if let Some(proof) = proof {
            let path = proof.to_str().ok_or_else(|| {
                io("opening the proof file", std::io::Error::other("the path is not UTF-8"))
            })?;
            if !solver.set("binary", 1) || !solver.trace_proof2(path) {
                return Err(io("opening the proof file", std::io::Error::other(path.to_owned())));
            }
        }
        solver.connect_terminator(Stop(Stopper::new(limits)));
        let max = max_var(cnf)?;
        if max > 0 {
            solver.resize(max);
        }
        for clause in cnf.clauses() {
            solver.clause6(clause);
        }
        let status = solver.solve();
        if proof.is_some() {
            solver.close_proof_trace(false);
        }
        match status {
            Status::UNSATISFIABLE => Ok(Answer::Unsat),
            Status::SATISFIABLE => {
                let mut values = vec![false; cnf.num_vars() as usize + 1];
                for (v, value) in (1..=max).zip(values.iter_mut().skip(1)) {
                    *value = solver.val(v) > 0;
                }
                check::satisfies(cnf, &values).map_err(|e| SolverError::check(NAME, e))?;
                Ok(Answer::Sat(values))
            }
            Status::UNKNOWN => Err(limits.stopped(NAME.into())),
        }
    }
}

/// Returns the largest variable of `cnf` as CaDiCaL numbers it.
fn max_var(cnf: &Cnf) -> Result<i32, SolverError> {
    i32::try_from(cnf.num_vars()).map_err(|_| SolverError::Garbage {
        solver: NAME.into(),
        place: "formula".into(),
        line: cnf.num_vars().to_string(),
        reason: "more variables than CaDiCaL can number".into(),
    })
}

/// CaDiCaL kept across the default engine's calls.
pub struct IncrementalCadical {
    solver: CaDiCal,
    /// Where the clauses not yet given to the solver start ([`Cnf::end`]).
    fed: usize,
    /// The largest variable the solver has room for.
    vars: i32,
}

impl IncrementalCadical {
    /// Returns an empty solver.
    #[must_use]
    pub fn new() -> IncrementalCadical {
        IncrementalCadical { solver: CaDiCal::new(), fed: 0, vars: 0 }
    }
}

impl Default for IncrementalCadical {
    fn default() -> IncrementalCadical {
        IncrementalCadical::new()
    }
}

impl Incremental for IncrementalCadical {
    fn name(&self) -> String {
        NAME.into()
    }

    fn decide(&mut self, cnf: &Cnf, assumptions: &[i32], limits: &Limits) -> Result<Verdict, SolverError> {
        let max = max_var(cnf)?;
        if max > self.vars {
            self.solver.resize(max);
            self.vars = max;
        }
        for (i, clause) in cnf.clauses_from(self.fed).enumerate() {
            if i % 4096 == 4095 && limits.interrupted() {
                return Err(limits.stopped(NAME.into()));
            }
            self.solver.clause6(clause);
        }
        self.fed = cnf.end();
        for &l in assumptions {
            self.solver.assume(l);
        }
        self.solver.connect_terminator(Stop(Stopper::new(limits)));
        let status = self.solver.solve();
        self.solver.disconnect_terminator();
        match status {
            Status::UNSATISFIABLE => {
                let failed = assumptions.iter().copied().filter(|&l| self.solver.failed(l)).collect();
                Ok(Verdict::Unsat { failed })
            }
            Status::SATISFIABLE => {
                let values =
                    std::iter::once(false).chain((1..=max).map(|v| self.solver.val(v) > 0)).collect();
                Ok(Verdict::Sat(values))
            }
            Status::UNKNOWN => Err(limits.stopped(NAME.into())),
        }
    }
}

impl Solve for EmbeddedCadical {
    fn name(&self) -> String {
        NAME.into()
    }

    fn solve(&mut self, cnf: &Cnf, _comments: &[String], limits: &Limits) -> Answered {
        self.run(cnf, limits, None)
    }

    fn writes_proofs(&self) -> bool {
        true
    }

    fn solve_proving(&mut self, cnf: &Cnf, _comments: &[String], limits: &Limits, proof: &Path) -> Answered {
        self.run(cnf, limits, Some(proof))
    }

    fn fork(&self) -> Option<Box<dyn Solve + Send>> {
        Some(Box::new(EmbeddedCadical))
    }
}
