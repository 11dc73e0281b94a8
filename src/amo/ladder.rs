//! # Ladder (sequential) at-most-one
//!
//! Register s_i means "one of x_1..x_i is true": x_i -> s_i, s_{i-1} -> s_i, and
//! x_i -> -s_{i-1}. For n >= 2 literals: n - 1 variables, 3n - 4 clauses.
//!
//! ## References
//! - C. Sinz, "Towards an Optimal CNF Encoding of Boolean Cardinality Constraints", CP 2005.

use crate::cnf::Cnf;

/// Adds the sequential at-most-one clauses over `lits` (at least 2).
pub fn encode(lits: &[i32], cnf: &mut Cnf) {
    let n = lits.len();
    debug_assert!(n >= 2);
    let first = cnf.fresh_block(n as u32 - 1);
    let s = |i: usize| first + i as i32; // register after the first i + 1 literals
    cnf.add(&[-lits[0], s(0)]);
    for (i, &x) in lits.iter().enumerate().take(n - 1).skip(1) {
        cnf.add(&[-x, s(i)]);
        cnf.add(&[-s(i - 1), s(i)]);
        cnf.add(&[-x, -s(i - 1)]);
    }
    cnf.add(&[-lits[n - 1], -s(n - 2)]);
}
