//! # bound: at most Delta' cost variables true
//!
//! The cardinality constraint sum(c) <= Delta' over all cost variables, in the chosen
//! [`Cardinality`] encoding (default: Sinz's sequential counter, n * Delta' registers),
//! given one unary group per agent. Not written when Delta' >= the number of cost
//! variables.

use crate::cardinality::Cardinality;
use crate::cnf::Cnf;

pub(super) fn encode(cost_vars: &[(usize, u32, i32)], k: u64, encoding: Cardinality, cnf: &mut Cnf) {
    let groups: Vec<Vec<i32>> =
        cost_vars.chunk_by(|x, y| x.0 == y.0).map(|g| g.iter().map(|c| c.2).collect()).collect();
    encoding.at_most(&groups, k, cnf);
}
