//! # Pairwise at-most-one
//!
//! One binary clause (-x_i | -x_j) per pair: n(n-1)/2 clauses, no auxiliary variables.

use crate::cnf::Cnf;

/// Adds the pairwise at-most-one clauses over `lits`.
pub fn encode(lits: &[i32], cnf: &mut Cnf) {
    for (i, &a) in lits.iter().enumerate() {
        for &b in &lits[i + 1..] {
            cnf.add(&[-a, -b]);
        }
    }
}
