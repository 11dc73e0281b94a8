//! At-most-k constraints over the cost variables, behind one enum so that new
//! encodings (totalizer, cardinality networks) are one file and one variant each.

pub mod seqcounter;

use crate::cnf::Cnf;

/// How the cost bound sum(x) <= k is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, clap::ValueEnum)]
pub enum Cardinality {
    /// Sinz's sequential counter with n*k registers.
    #[default]
    Seqcounter,
}

impl Cardinality {
    /// Returns the name used on the command line and in headers.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Cardinality::Seqcounter => "seqcounter",
        }
    }

    /// Adds clauses allowing at most `k` of `lits` to be true. Adds nothing when
    /// `k >= lits.len()` (the bound cannot bind).
    pub fn at_most(self, lits: &[i32], k: u64, cnf: &mut Cnf) {
        if k >= lits.len() as u64 {
            return;
        }
        match self {
            Cardinality::Seqcounter => seqcounter::encode(lits, k as usize, cnf),
        }
    }
}
