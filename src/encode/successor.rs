//! # successor: every node leads on
//!
//! at(a, v, t) -> OR of at(a, u, t+1) over the MDD successors u of (v, t) (wait or move
//! along an edge). One clause per node of layers 0..mu-1.

use super::Nodes;
use crate::cnf::Cnf;
use crate::graph::Vertex;

pub(super) fn encode(nodes: &Nodes<'_>, cnf: &mut Cnf) {
    let graph = nodes.graph;
    let n = graph.num_vertices();
    // Room for the node, waiting and every neighbour, written by index (cheaper than pushes).
    let widest = (0..n as Vertex).map(|v| graph.neighbors(v).len()).max().unwrap_or(0);
    let mut clause = vec![0; widest + 2];
    // next[u]: the variable of u in the agent's layer t + 1, 0 if absent (a scratch array
    // over the vertices: a lookup per candidate instead of a binary search).
    let mut next = vec![0i32; n];
    for (a, mdd) in nodes.mdds.iter().enumerate() {
        for t in 0..nodes.mu {
            let layer = mdd.layer(t + 1);
            for (k, &u) in layer.iter().enumerate() {
                next[u as usize] = nodes.var(a, t + 1, k);
            }
            for (j, &v) in mdd.layer(t).iter().enumerate() {
                clause[0] = -nodes.var(a, t, j);
                let mut len = 1;
                // Waiting first, then the neighbours in id order.
                for u in std::iter::once(v).chain(graph.neighbors(v).iter().copied()) {
                    let x = next[u as usize];
                    if x != 0 {
                        clause[len] = x;
                        len += 1;
                    }
                }
                debug_assert!(len >= 2, "every MDD node below the horizon has a successor");
                cnf.add(&clause[..len]);
            }
            for &u in layer {
                next[u as usize] = 0;
            }
        }
    }
}
