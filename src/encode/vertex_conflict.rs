//! # vertex_conflict: one agent per vertex and time
//!
//! For each (v, t) held by the MDDs of m >= 2 agents, at most one of their
//! at(., v, t): one at-most-one group of size m, encoded by size like `one_position`.

use super::shared::Shared;
use super::Nodes;
use crate::amo::Amo;
use crate::cnf::Cnf;

pub(super) fn encode(nodes: &Nodes<'_>, shared: &Shared, amo: Amo, cnf: &mut Cnf) {
    let mut group = Vec::new();
    for t in 0..=nodes.mu {
        // A run of one is a vertex shared with a neighbouring layer only.
        for run in shared.layer(t).chunk_by(|x, y| x.0 == y.0).filter(|run| run.len() >= 2) {
            group.clear();
            group.extend(run.iter().map(|&(_, _, var)| var));
            amo.encode(&group, cnf);
        }
    }
}
