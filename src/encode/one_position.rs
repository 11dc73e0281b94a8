//! # one_position: an agent is in one place at a time
//!
//! At most one of agent a's nodes in each layer t: one at-most-one group per layer of
//! width w >= 2 (pairwise w(w-1)/2 clauses for w <= 5, ladder 3w - 4 clauses and w - 1
//! variables above).

use super::Nodes;
use crate::amo::Amo;
use crate::cnf::Cnf;

pub(super) fn encode(nodes: &Nodes<'_>, amo: Amo, cnf: &mut Cnf) {
    let mut group = Vec::new();
    for (a, mdd) in nodes.mdds.iter().enumerate() {
        for t in 0..mdd.num_layers() {
            let width = mdd.layer(t).len();
            if width >= 2 {
                group.clear();
                group.extend((0..width).map(|j| nodes.var(a, t, j)));
                amo.encode(&group, cnf);
            }
        }
    }
}
