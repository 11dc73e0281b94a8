//! At-most-one constraints over a group of literals, and the choice of encoding.
//!
//! Two encodings: [`pairwise`] (n(n-1)/2 binary clauses, no variables) and [`ladder`]
//! (Sinz's sequential AMO: 3n - 4 clauses, n - 1 variables). [`Amo::BySize`], the
//! default, takes whichever writes fewer clauses: pairwise up to 5 literals, the
//! ladder above.

pub mod ladder;
pub mod pairwise;

use crate::cnf::Cnf;

/// Largest group [`Amo::BySize`] encodes pairwise (10 clauses vs the ladder's 11).
pub const PAIRWISE_MAX: usize = 5;

/// How at-most-one groups are encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Amo {
    /// Pairwise for groups of at most 5 literals, ladder above.
    #[default]
    BySize,
    /// Always pairwise.
    Pairwise,
    /// Always the ladder (sequential) encoding.
    Ladder,
}

crate::names::named!(Amo, "at-most-one encoding", [
    Amo::BySize => "by-size", "Pairwise for groups of at most 5 literals, ladder above",
    Amo::Pairwise => "pairwise", "Always pairwise",
    Amo::Ladder => "ladder", "Always the ladder (sequential) encoding",
]);

impl Amo {
    /// Adds clauses allowing at most one of `lits` to be true. Groups of 0 or 1
    /// literals add nothing.
    pub fn encode(self, lits: &[i32], cnf: &mut Cnf) {
        if lits.len() < 2 {
            return;
        }
        match self {
            Amo::Pairwise => pairwise::encode(lits, cnf),
            Amo::Ladder => ladder::encode(lits, cnf),
            Amo::BySize if lits.len() <= PAIRWISE_MAX => pairwise::encode(lits, cnf),
            Amo::BySize => ladder::encode(lits, cnf),
        }
    }
}
