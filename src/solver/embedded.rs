//! The embedded default: batsat 0.6, a pure-Rust MiniSat-style CDCL solver, run in
//! process, so mapf-sat works with no solver installed. `docs/solvers.md` says why
//! batsat and not the `cadical` crate, with measurements.
//!
//! The time limit is a deadline that batsat's `stop` callback checks at each decision
//! and conflict (the clock is read every 64th call); reaching it is
//! [`SolverError::Timeout`]. Building the solver from the clauses is not interrupted.
//! Header comments are ignored (nothing is written out). The model is checked against
//! the clauses like any other.

use super::{check, Answer, Limits, Solve, SolverError};
use crate::cnf::Cnf;
use batsat::{lbool, Callbacks, Lit, SolverInterface, SolverOpts};
use std::cell::Cell;
use std::time::Instant;

/// The in-process solver (batsat).
#[derive(Debug, Clone, Copy, Default)]
pub struct Embedded;

impl Embedded {
    /// Returns the embedded solver.
    #[must_use]
    pub fn new() -> Embedded {
        Embedded
    }
}

/// batsat callbacks that stop the search at a deadline.
struct Deadline {
    at: Option<Instant>,
    calls: Cell<u32>,
    /// Once true, stays true: batsat asks again right after the search returns, and
    /// restarts the search if the answer changed.
    expired: Cell<bool>,
}

impl Callbacks for Deadline {
    fn stop(&self) -> bool {
        if crate::interrupt::pending().is_some() {
            self.expired.set(true);
        }
        let Some(at) = self.at else {
            return self.expired.get();
        };
        if !self.expired.get() {
            let calls = self.calls.get().wrapping_add(1);
            self.calls.set(calls);
            self.expired.set(calls % 64 == 0 && Instant::now() >= at);
        }
        self.expired.get()
    }
}

impl Solve for Embedded {
    fn name(&self) -> String {
        "embedded".into()
    }

    fn reads_comments(&self) -> bool {
        false
    }

    fn solve(&mut self, cnf: &Cnf, _comments: &[String], limits: &Limits) -> Result<Answer, SolverError> {
        let at = limits.timeout.and_then(|t| Instant::now().checked_add(t));
        let mut solver = batsat::Solver::new(
            SolverOpts::default(),
            Deadline { at, calls: Cell::new(0), expired: Cell::new(false) },
        );
        // vars[v - 1] is DIMACS variable v.
        let vars: Vec<batsat::Var> = (0..cnf.num_vars()).map(|_| solver.new_var_default()).collect();
        let mut clause: Vec<Lit> = Vec::new();
        for lits in cnf.clauses() {
            clause.clear();
            for &l in lits {
                let Some(&var) = vars.get((l.unsigned_abs() as usize).wrapping_sub(1)) else {
                    return Err(SolverError::Garbage {
                        solver: self.name(),
                        place: "formula".into(),
                        line: l.to_string(),
                        reason: "literal beyond the formula's variables".into(),
                    });
                };
                clause.push(Lit::new(var, l > 0));
            }
            // `false` means the formula is already unsatisfiable; solve() then says so.
            if !solver.add_clause_reuse(&mut clause) {
                break;
            }
        }
        let result = solver.solve_limited(&[]);
        if result == lbool::FALSE {
            return Ok(Answer::Unsat);
        }
        if result != lbool::TRUE {
            if let Some(signal) = crate::interrupt::pending() {
                return Err(SolverError::Interrupted { solver: self.name(), signal });
            }
            return Err(match limits.timeout {
                Some(limit) => SolverError::Timeout { solver: self.name(), limit },
                None => SolverError::Unknown { solver: self.name(), said: "no answer".into() },
            });
        }
        let mut values = vec![false; vars.len() + 1];
        for (value, &var) in values.iter_mut().skip(1).zip(&vars) {
            *value = solver.value_var(var) == lbool::TRUE;
        }
        check::satisfies(cnf, &values).map_err(|e| SolverError::check(&self.name(), e))?;
        Ok(Answer::Sat(values))
    }
}
