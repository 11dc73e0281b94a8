//! Checking a model against the formula before anyone believes it: every literal names
//! a variable of the formula, no variable gets both values, every variable that occurs
//! in a clause gets a value, and every clause has a true literal.
//!
//! Variables that occur in no clause may be left out (minisat and glucose print only
//! the variables they saw); they come back as false.

use crate::cnf::Cnf;

/// Why a model is not a model of the formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum CheckError {
    /// A literal whose variable is beyond the formula's variables.
    #[error("literal {literal} is beyond the formula's {num_vars} variables")]
    OutOfRange {
        /// The literal.
        literal: i32,
        /// The formula's highest variable.
        num_vars: u32,
    },
    /// A variable given as both true and false.
    #[error("variable {var} is given as both true and false")]
    Conflicting {
        /// The variable.
        var: u32,
    },
    /// A variable that occurs in a clause but has no value.
    #[error("variable {var} occurs in a clause but has no value")]
    Missing {
        /// The first such variable.
        var: u32,
    },
    /// A clause with no true literal.
    #[error("clause {clause_index} is false")]
    Falsified {
        /// 0-based index of the first false clause, in the order clauses were added.
        clause_index: usize,
    },
}

/// Returns the model as values (`[v]` is variable `v`, `[0]` unused and false) after
/// checking `literals` (as a solver printed them) against `cnf`.
///
/// # Errors
/// The first [`CheckError`] found, in the order the variants are listed.
///
/// # Guarantees
/// On success the result has `cnf.num_vars() + 1` entries and satisfies every clause.
pub fn model(cnf: &Cnf, literals: &[i32]) -> Result<Vec<bool>, CheckError> {
    let num_vars = cnf.num_vars();
    // 0 = no value yet, 1 = false, 2 = true.
    let mut given = vec![0u8; num_vars as usize + 1];
    for &literal in literals {
        let var = literal.unsigned_abs();
        let Some(slot) = given.get_mut(var as usize).filter(|_| var != 0) else {
            return Err(CheckError::OutOfRange { literal, num_vars });
        };
        let value = if literal > 0 { 2 } else { 1 };
        if *slot != 0 && *slot != value {
            return Err(CheckError::Conflicting { var });
        }
        *slot = value;
    }
    for clause in cnf.clauses() {
        for &l in clause {
            let var = l.unsigned_abs();
            if given.get(var as usize).copied().unwrap_or(0) == 0 {
                return Err(CheckError::Missing { var });
            }
        }
    }
    let values: Vec<bool> = given.iter().map(|&g| g == 2).collect();
    satisfies(cnf, &values)?;
    Ok(values)
}

/// Returns `Ok` if `values` (`[v]` is variable `v`) satisfies every clause of `cnf`.
///
/// # Errors
/// [`CheckError::Falsified`] with the first false clause.
pub fn satisfies(cnf: &Cnf, values: &[bool]) -> Result<(), CheckError> {
    match cnf.first_falsified(values) {
        None => Ok(()),
        Some(clause_index) => Err(CheckError::Falsified { clause_index }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cnf() -> Cnf {
        let mut cnf = Cnf::new();
        let (a, b, _) = (cnf.fresh(), cnf.fresh(), cnf.fresh());
        cnf.add(&[a, b]);
        cnf.add(&[-a]);
        cnf
    }

    #[test]
    fn accepts_a_model_without_unused_variables() {
        assert_eq!(model(&cnf(), &[-1, 2]), Ok(vec![false, false, true, false]));
    }

    #[test]
    fn rejects() {
        let cnf = cnf();
        assert_eq!(model(&cnf, &[-1, 4]), Err(CheckError::OutOfRange { literal: 4, num_vars: 3 }));
        assert_eq!(model(&cnf, &[-1, 1, 2]), Err(CheckError::Conflicting { var: 1 }));
        assert_eq!(model(&cnf, &[-1]), Err(CheckError::Missing { var: 2 }));
        assert_eq!(model(&cnf, &[1, 2]), Err(CheckError::Falsified { clause_index: 1 }));
    }
}
