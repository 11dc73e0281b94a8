//! # one_position: an agent is in one place at a time (optional, `--one-position`)
//!
//! At most one of agent a's nodes in each layer t: one at-most-one group per layer of
//! width w >= 2 (pairwise w(w-1)/2 clauses for w <= 5, ladder 3w - 4 clauses and w - 1
//! variables above).
//!
//! The family is implied for what the formula is used for. Every other family is
//! anti-monotone in the node variables except `endpoints` and `successor`, with one
//! exception, the stay literal of the linear `following` form, which is only needed
//! when the occupier is the agent itself (`vertex_conflict` excludes anyone else). So
//! the one path per agent that the decoder follows through true successor nodes
//! satisfies every clause of any model, and each plan within the bounds gives a model.
//! It is off by default: it doubles the formula, and measured solve times are no
//! better with it (docs/encoding.md).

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
