//! At-most-k constraints over the cost variables, behind one enum so that a new
//! encoding (cardinality networks, ...) is one file and one variant.
//!
//! Inputs come as unary numbers: each group's j-th literal implies its (j-1)-th, as the
//! cost variables of one agent do. Encodings may use that structure (the totalizer takes
//! the groups as leaves) or ignore it (the sequential counter reads them in order).

pub mod seqcounter;
pub mod totalizer;

use crate::cnf::Cnf;

/// How the cost bound sum(x) <= k is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Cardinality {
    /// Sinz's sequential counter: about n * k registers and 2nk clauses.
    #[default]
    Seqcounter,
    /// Bailleux and Boufkhad's totalizer over the agents' unary costs, outputs capped at k + 1.
    Totalizer,
}

crate::named!(Cardinality, "cardinality encoding", [
    Cardinality::Seqcounter => "seqcounter", "Sinz's sequential counter: about n * k registers and 2nk clauses",
    Cardinality::Totalizer => "totalizer",
        "Bailleux and Boufkhad's totalizer over the agents' unary costs, outputs capped at k + 1",
]);

impl Cardinality {
    /// Adds clauses allowing at most `k` of the literals of `groups` to be true. Adds
    /// nothing when `k` is at least their number (the bound cannot bind).
    pub fn at_most(self, groups: &[Vec<i32>], k: u64, cnf: &mut Cnf) {
        let n: usize = groups.iter().map(Vec::len).sum();
        if k >= n as u64 {
            return;
        }
        match self {
            Cardinality::Seqcounter => {
                let lits: Vec<i32> = groups.iter().flatten().copied().collect();
                seqcounter::encode(&lits, k as usize, cnf);
            }
            Cardinality::Totalizer => totalizer::encode(groups, k as usize, cnf),
        }
    }
}
