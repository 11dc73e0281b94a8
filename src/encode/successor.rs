//! # successor: every node leads on
//!
//! at(a, v, t) -> OR of at(a, u, t+1) over the MDD successors u of (v, t) (wait or move
//! along an edge). One clause per node of layers 0..mu-1.

use super::Nodes;
use crate::cnf::Cnf;

pub(super) fn encode(nodes: &Nodes<'_>, cnf: &mut Cnf) {
    let mut clause = Vec::with_capacity(8);
    for (a, mdd) in nodes.mdds.iter().enumerate() {
        for t in 0..nodes.mu {
            for (j, &v) in mdd.layer(t).iter().enumerate() {
                clause.clear();
                clause.push(-nodes.var(a, t, j));
                mdd.for_each_successor(nodes.graph, t, v, |k, _| clause.push(nodes.var(a, t + 1, k)));
                debug_assert!(clause.len() >= 2, "every MDD node below the horizon has a successor");
                cnf.add(&clause);
            }
        }
    }
}
