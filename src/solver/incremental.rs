//! Solvers that are called again and again on one growing formula: the search engine
//! adds clauses between calls and changes the assumptions, and the solver keeps what
//! it learned. [`Incremental`] is that interface; [`incremental`] makes one from a
//! `--solver` value: batsat (the embedded default) and CaDiCaL (feature `cadical`) in
//! process, and any other solver through [`Replay`], which hands the whole formula,
//! assumptions as unit clauses, to a fresh call each time (a solver process keeps
//! nothing between calls). The search engine runs in process only (solver processes get
//! the classic loop, `search::run`); it uses [`Replay`] for `--no-incremental`.
//!
//! # Guarantees
//! [`solve`] checks every model against every clause of the formula and every
//! assumption before it returns it, as [`super::Solve`] does; failures, limits and
//! cancels are [`SolverError`]s, never [`Verdict::Unsat`].

use super::{check, Answer, Limits, Solve, SolverError, Stopper};
use crate::cnf::Cnf;
use batsat::{lbool, Callbacks, Lit, SolverInterface, SolverOpts};
use std::cell::RefCell;

// The interface lives in the solver module, which both this file and cadical.rs
// implement it from: neither imports the other for it.
pub use super::{Incremental, Verdict};

/// Decides `cnf` under `assumptions` with `solver` and checks a model against every
/// clause and assumption.
///
/// # Errors
/// As [`Incremental::decide`], and [`SolverError::WrongModel`] for a model that falsifies
/// a clause or an assumption (an assumption's index counts after the clauses).
pub fn solve(
    solver: &mut dyn Incremental,
    cnf: &Cnf,
    assumptions: &[i32],
    limits: &Limits,
) -> Result<Verdict, SolverError> {
    let verdict = solver.decide(cnf, assumptions, limits)?;
    if let Verdict::Sat(values) = &verdict {
        check::satisfies(cnf, values).map_err(|e| SolverError::check(&solver.name(), e))?;
        let holds = |l: i32| values.get(l.unsigned_abs() as usize).is_some_and(|&v| v == (l > 0));
        if let Some(i) = assumptions.iter().position(|&l| !holds(l)) {
            return Err(SolverError::WrongModel {
                solver: solver.name(),
                clause_index: cnf.num_clauses() + i,
            });
        }
    }
    Ok(verdict)
}

/// Returns the incremental solver a `--solver` value names: batsat for `embedded`, the
/// in-process CaDiCaL for `embedded-cadical` (feature `cadical`), and [`Replay`] around
/// [`super::from_spec`] for everything else.
///
/// # Errors
/// As [`super::from_spec`].
pub fn incremental(spec: &str) -> Result<Box<dyn Incremental>, SolverError> {
    match spec.trim() {
        super::DEFAULT_SPEC => Ok(Box::new(Batsat::new())),
        #[cfg(feature = "cadical")]
        super::EMBEDDED_CADICAL => Ok(Box::new(super::cadical::IncrementalCadical::new())),
        spec => Ok(Box::new(Replay::new(super::from_spec(spec)?))),
    }
}

/// batsat's stop callback: the current call's [`Stopper`], if a call runs.
#[derive(Default)]
struct Stop(RefCell<Option<Stopper>>);

impl Callbacks for Stop {
    fn stop(&self) -> bool {
        self.0.borrow().as_ref().is_some_and(Stopper::stop)
    }
}

/// batsat, kept across calls.
pub struct Batsat {
    solver: batsat::Solver<Stop>,
    /// Where the clauses not yet given to the solver start ([`Cnf::end`]).
    fed: usize,
    /// The formula is already unsatisfiable without assumptions.
    refuted: bool,
}

impl Batsat {
    /// Returns an empty solver.
    #[must_use]
    pub fn new() -> Batsat {
        Batsat { solver: batsat::Solver::new(SolverOpts::default(), Stop::default()), fed: 0, refuted: false }
    }

    fn lit(&mut self, l: i32) -> Lit {
        let var = self.solver.var_of_int(l.unsigned_abs() - 1);
        Lit::new(var, l > 0)
    }
}

impl Default for Batsat {
    fn default() -> Batsat {
        Batsat::new()
    }
}

impl Incremental for Batsat {
    fn name(&self) -> String {
        super::DEFAULT_SPEC.into()
    }

    fn decide(&mut self, cnf: &Cnf, assumptions: &[i32], limits: &Limits) -> Result<Verdict, SolverError> {
        if cnf.num_vars() > 0 {
            self.solver.var_of_int(cnf.num_vars() - 1);
        }
        let mut clause = Vec::new();
        for (i, lits) in cnf.clauses_from(self.fed).enumerate() {
            if i % 4096 == 4095 && limits.interrupted() {
                return Err(limits.stopped(self.name()));
            }
            if self.refuted {
                break;
            }
            clause.clear();
            for &l in lits {
                let lit = self.lit(l);
                clause.push(lit);
            }
            self.refuted = !self.solver.add_clause_reuse(&mut clause);
        }
        self.fed = cnf.end();
        if self.refuted {
            return Ok(Verdict::Unsat { failed: Vec::new() });
        }
        let assumed: Vec<Lit> = assumptions.iter().map(|&l| self.lit(l)).collect();
        *self.solver.cb().0.borrow_mut() = Some(Stopper::new(limits));
        let result = self.solver.solve_limited(&assumed);
        *self.solver.cb().0.borrow_mut() = None;
        if result == lbool::FALSE {
            let failed = assumptions
                .iter()
                .zip(&assumed)
                .filter(|(_, &lit)| self.solver.unsat_core_contains_lit(!lit))
                .map(|(&l, _)| l)
                .collect();
            return Ok(Verdict::Unsat { failed });
        }
        if result != lbool::TRUE {
            return Err(limits.stopped(self.name()));
        }
        // get_model()[i] is variable i + 1.
        let model = self.solver.get_model();
        let values = std::iter::once(false)
            .chain((0..cnf.num_vars() as usize).map(|i| model.get(i) == Some(&lbool::TRUE)))
            .collect();
        Ok(Verdict::Sat(values))
    }
}

/// Any [`Solve`] as an incremental solver: each call decides the whole formula with the
/// assumptions as unit clauses, so nothing is learned across calls and every
/// assumption counts as failed on UNSAT.
pub struct Replay {
    inner: Box<dyn Solve>,
}

impl Replay {
    /// Wraps `inner`.
    #[must_use]
    pub fn new(inner: Box<dyn Solve>) -> Replay {
        Replay { inner }
    }
}

impl Incremental for Replay {
    fn name(&self) -> String {
        self.inner.name()
    }

    fn decide(&mut self, cnf: &Cnf, assumptions: &[i32], limits: &Limits) -> Result<Verdict, SolverError> {
        let answer = if assumptions.is_empty() {
            self.inner.solve(cnf, &[], limits)?
        } else {
            let mut whole = cnf.clone();
            for &l in assumptions {
                whole.add(&[l]);
            }
            self.inner.solve(&whole, &[], limits)?
        };
        Ok(match answer {
            Answer::Sat(mut values) => {
                values.truncate(cnf.num_vars() as usize + 1);
                Verdict::Sat(values)
            }
            Answer::Unsat => Verdict::Unsat { failed: assumptions.to_vec() },
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn each(mut check: impl FnMut(&mut dyn Incremental)) {
        check(&mut Batsat::new());
        check(&mut Replay::new(Box::new(super::super::Embedded::new())));
    }

    #[test]
    fn keeps_clauses_across_calls_and_names_failed_assumptions() {
        each(|s| {
            let mut cnf = Cnf::new();
            let (a, b, c) = (cnf.fresh(), cnf.fresh(), cnf.fresh());
            cnf.add(&[a, b]);
            let limits = Limits::default();
            assert!(matches!(solve(s, &cnf, &[-a], &limits).unwrap(), Verdict::Sat(v) if v[2]));
            cnf.add(&[-b, c]);
            match solve(s, &cnf, &[-a, -c], &limits).unwrap() {
                Verdict::Unsat { failed } => assert_eq!(failed, vec![-a, -c]),
                v => panic!("{v:?}"),
            }
            // The assumptions were for one call only.
            assert!(matches!(solve(s, &cnf, &[], &limits).unwrap(), Verdict::Sat(_)));
            let d = cnf.fresh();
            cnf.add(&[d]);
            cnf.add(&[-d]);
            assert!(matches!(solve(s, &cnf, &[a], &limits).unwrap(), Verdict::Unsat { .. }));
        });
    }

    #[test]
    fn the_core_leaves_out_assumptions_it_did_not_need() {
        let mut cnf = Cnf::new();
        let (a, b, c) = (cnf.fresh(), cnf.fresh(), cnf.fresh());
        cnf.add(&[-a, -b]);
        let _ = c;
        match solve(&mut Batsat::new(), &cnf, &[c, a, b], &Limits::default()).unwrap() {
            Verdict::Unsat { failed } => assert_eq!(failed, vec![a, b]),
            v => panic!("{v:?}"),
        }
    }
}
