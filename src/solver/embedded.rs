//! The embedded default: batsat 0.6, a pure-Rust MiniSat-style CDCL solver, run in
//! process, so mapf-sat works with no solver installed. `docs/solvers.md` says why
//! batsat and not the `cadical` crate, with measurements.
//!
//! The time limit is a deadline that batsat's `stop` callback checks at each decision
//! and conflict, with signals and cancels ([`Stopper`]); reaching it is
//! [`SolverError::Timeout`]. Building the solver from the clauses is not interrupted.
//! Header comments are ignored (nothing is written out). The model is checked against
//! the clauses like any other.

use super::{check, Answer, Answered, Limits, Solve, SolverError, Stopper};
use crate::cnf::Cnf;
use batsat::{lbool, Callbacks, Lit, SolverInterface, SolverOpts};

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

/// batsat callbacks that stop the search at the deadline, a signal or a cancel.
struct Stop(Stopper);

impl Callbacks for Stop {
    fn stop(&self) -> bool {
        self.0.stop()
    }
}

impl Solve for Embedded {
    fn name(&self) -> String {
        "embedded".into()
    }

    fn reads_comments(&self) -> bool {
        false
    }

    fn solve(&mut self, cnf: &Cnf, _comments: &[String], limits: &Limits) -> Answered {
        let mut solver = batsat::Solver::new(SolverOpts::default(), Stop(Stopper::new(limits)));
        // vars[v - 1] is DIMACS variable v.
        let vars: Vec<batsat::Var> = (0..cnf.num_vars()).map(|_| solver.new_var_default()).collect();
        let mut clause: Vec<Lit> = Vec::new();
        for (i, lits) in cnf.clauses().enumerate() {
            // Loading a large formula takes a while: a cancel or signal need not wait.
            if i % 4096 == 0 && limits.interrupted() {
                return Err(limits.stopped(self.name()));
            }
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
            return Err(limits.stopped(self.name()));
        }
        let mut values = vec![false; vars.len() + 1];
        for (value, &var) in values.iter_mut().skip(1).zip(&vars) {
            *value = solver.value_var(var) == lbool::TRUE;
        }
        check::satisfies(cnf, &values).map_err(|e| SolverError::check(&self.name(), e))?;
        Ok(Answer::Sat(values))
    }

    fn fork(&self) -> Option<Box<dyn Solve + Send>> {
        Some(Box::new(Embedded))
    }
}
