//! # vertex_conflict: one agent per vertex and time
//!
//! For each (v, t) held by the MDDs of m >= 2 agents, at most one of their
//! at(., v, t): one at-most-one group of size m, encoded by size like `one_position`.

use super::{Nodes, Shared};
use crate::amo::Amo;
use crate::cnf::Cnf;

pub(super) fn encode(nodes: &Nodes<'_>, amo: Amo, cnf: &mut Cnf) {
    let mut shared = Shared::new(nodes.graph.num_vertices());
    let mut layer = Vec::new();
    let mut group = Vec::new();
    for t in 0..=nodes.mu {
        nodes.mark_shared(t..t + 1, &mut shared);
        nodes.shared_nodes(t, &mut shared, &mut layer);
        nodes.unmark_shared(t..t + 1, &mut shared);
        for run in layer.chunk_by(|x, y| x.0 == y.0) {
            group.clear();
            group.extend(run.iter().map(|&(_, _, var)| var));
            amo.encode(&group, cnf);
        }
    }
}
