//! At-most-k constraints over the cost variables, behind one enum so that a new
//! encoding (cardinality networks, ...) is one file and one variant: the one home of
//! the cost bound for the formulas written whole (`mapf-encode`, the classic loop:
//! [`Cardinality::at_most`]) and for the formulas grown in place (the default engine's
//! groups: [`Counter`]).
//!
//! Inputs come as unary numbers: each group's j-th literal implies its (j-1)-th, as the
//! cost variables of one agent do. Encodings may use that structure (the totalizer takes
//! the groups as leaves) or ignore it (the sequential counter reads them in order).
//!
//! A [`Counter`] grows: inputs (cost variables) and the largest bound asked for only
//! grow, and both only add clauses, so the bound itself is one assumption, "fewer than
//! k + 1 inputs are true". The totalizer written whole is that counter's tree over every
//! group at once, with the assumption as a unit clause; the sequential counter written
//! whole is Sinz's exact encoding (its overflow clauses instead of a k + 1-th register).

pub mod seqcounter;
pub mod totalizer;

use crate::cnf::Cnf;
use seqcounter::Sequential;
use totalizer::Tree;

/// How the cost bound sum(x) <= k is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Cardinality {
    /// Sinz's sequential counter: about n * k registers and 2nk clauses.
    #[default]
    Seqcounter,
    /// Bailleux and Boufkhad's totalizer over the agents' unary costs, outputs capped at k + 1.
    Totalizer,
}

crate::names::named!(Cardinality, "cardinality encoding", [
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

/// The bound's encoding and its state.
pub enum Counter {
    /// The totalizer tree.
    Totalizer(Tree),
    /// The sequential counter.
    Sequential(Sequential),
}

impl Counter {
    /// Returns an empty counter of the given encoding.
    pub fn new(kind: Cardinality) -> Counter {
        match kind {
            Cardinality::Totalizer => Counter::Totalizer(Tree::default()),
            Cardinality::Seqcounter => Counter::Sequential(Sequential::default()),
        }
    }

    /// Adds the agents `locals` (a subtree of their own, joined to the root).
    pub fn add_leaves(&mut self, locals: &[usize]) {
        match self {
            Counter::Totalizer(tree) => tree.add_leaves(locals),
            Counter::Sequential(_) => {}
        }
    }

    /// Brings the counter up to `leaves` (each agent's counted cost variables, which
    /// only grow) and returns the literal to assume for "at most `k` are true", `None`
    /// when there are no more than `k` inputs.
    pub fn bound(&mut self, leaves: &[Vec<i32>], k: u64, cnf: &mut Cnf) -> Option<i32> {
        let cap = usize::try_from(k).ok()?.checked_add(1)?;
        match self {
            Counter::Totalizer(tree) => tree.bound(leaves, cap, cnf),
            Counter::Sequential(seq) => seq.bound(leaves, cap, cnf),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::solver::incremental::{solve, Batsat, Verdict};
    use crate::solver::Limits;

    /// Every assignment of 5 inputs split over 3 agents, each agent's a unary number
    /// (its later inputs imply its earlier ones, as cost variables do), bounds 0..=5,
    /// the counter grown by a longer agent and a new agent in between.
    #[test]
    fn both_encodings_count_exactly_while_growing() {
        for kind in [Cardinality::Totalizer, Cardinality::Seqcounter] {
            for mask in 0u32..32 {
                let mut cnf = Cnf::new();
                let x: Vec<i32> = (0..5).map(|_| cnf.fresh()).collect();
                // Agent 0 is x0, x3; agent 1 is x1, x2; agent 2 is x4.
                cnf.add(&[-x[3], x[0]]);
                cnf.add(&[-x[2], x[1]]);
                if (mask >> 3 & 1 == 1 && mask & 1 == 0) || (mask >> 2 & 1 == 1 && mask >> 1 & 1 == 0) {
                    continue;
                }
                let mut counter = Counter::new(kind);
                counter.add_leaves(&[0, 1]);
                let mut solver = Batsat::new();
                let small = vec![vec![x[0]], vec![x[1], x[2]]];
                let units: Vec<i32> = (0..5).map(|i| if mask >> i & 1 == 1 { x[i] } else { -x[i] }).collect();
                let ones = |n: usize| (0..n).filter(|&i| mask >> i & 1 == 1).count() as u64;
                for k in 0..=3 {
                    let mut assume = units[..3].to_vec();
                    assume.extend(counter.bound(&small, k, &mut cnf));
                    let sat = matches!(
                        solve(&mut solver, &cnf, &assume, &Limits::default()).unwrap(),
                        Verdict::Sat(_)
                    );
                    assert_eq!(sat, ones(3) <= k, "{kind:?} mask {mask:05b} k {k} (3 inputs)");
                }
                counter.add_leaves(&[2]);
                let large = vec![vec![x[0], x[3]], vec![x[1], x[2]], vec![x[4]]];
                for k in (0..=5).rev() {
                    let mut assume = units.clone();
                    assume.extend(counter.bound(&large, k, &mut cnf));
                    let sat = matches!(
                        solve(&mut solver, &cnf, &assume, &Limits::default()).unwrap(),
                        Verdict::Sat(_)
                    );
                    assert_eq!(sat, ones(5) <= k, "{kind:?} mask {mask:05b} k {k} (5 inputs)");
                }
            }
        }
    }
}
