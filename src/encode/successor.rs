//! # successor: every node leads on
//!
//! at(a, v, t) -> OR of at(a, u, t+1) over the MDD successors u of (v, t) (wait or move
//! along an edge). One clause per node of layers 0..mu-1.

use super::Nodes;
use crate::cnf::Cnf;

pub(super) fn encode(nodes: &Nodes<'_>, cnf: &mut Cnf) {
    let mut clause = Vec::with_capacity(8);
    // pos[u]: 1 + the index of u in the agent's layer t + 1, 0 if absent (a scratch
    // array over the vertices: a lookup per candidate instead of a binary search).
    let mut pos = vec![0u32; nodes.graph.num_vertices()];
    for (a, mdd) in nodes.mdds.iter().enumerate() {
        for t in 0..nodes.mu {
            let next = mdd.layer(t + 1);
            for (k, &u) in next.iter().enumerate() {
                pos[u as usize] = k as u32 + 1;
            }
            for (j, &v) in mdd.layer(t).iter().enumerate() {
                clause.clear();
                clause.push(-nodes.var(a, t, j));
                // Waiting first, then the neighbours in id order.
                for u in std::iter::once(v).chain(nodes.graph.neighbors(v).iter().copied()) {
                    if let Some(k) = pos[u as usize].checked_sub(1) {
                        clause.push(nodes.var(a, t + 1, k as usize));
                    }
                }
                debug_assert!(clause.len() >= 2, "every MDD node below the horizon has a successor");
                cnf.add(&clause);
            }
            for &u in next {
                pos[u as usize] = 0;
            }
        }
    }
}
