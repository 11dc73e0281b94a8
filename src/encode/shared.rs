//! The nodes where agents can meet, found once per formula for all conflict families.
//!
//! Agents clash only at a vertex that the MDDs of two or more agents hold in one layer
//! (`vertex_conflict`) or in two consecutive layers (`swap_conflict`, `following`; one
//! agent in both layers counts once). For each layer t this lists the nodes of t at
//! the vertices shared in t alone, with t - 1 or with t + 1: the union of what the
//! families need, and a node outside it adds no clause to any of them (all agents
//! touching its vertex in its step are one agent), so every family may read it whole.
//! Built with per-vertex scratch arrays over three layers at a time, walking each layer
//! four times in all (the families used to re-mark their own layers, eight walks per
//! layer for `swap_conflict` alone).

use super::Nodes;
use crate::graph::Vertex;

/// A node at a shared vertex: (vertex, agent, variable).
pub(super) type Node = (Vertex, usize, i32);

/// The shared nodes of every layer, each layer's sorted by vertex then agent.
pub(super) struct Shared {
    nodes: Vec<Node>,
    /// Layer t's nodes are `nodes[starts[t]..starts[t + 1]]`.
    starts: Vec<usize>,
}

/// An `owner` entry: 0 no agent, a + 1 agent a only, [`MANY`] two or more.
const MANY: u32 = u32::MAX;

/// A `slot` entry of a vertex that is not shared in the layer being listed.
const NONE: u32 = u32::MAX;

impl Shared {
    /// Returns the shared nodes of layers `0..=mu` of `nodes`.
    pub fn new(nodes: &Nodes<'_>) -> Shared {
        let n = nodes.graph.num_vertices();
        // owner[k * n + v]: who holds v in the layer t with t % 3 == k, for t - 1, t, t + 1.
        let mut owner = vec![0u32; 3 * n];
        let mut slot = vec![NONE; n];
        let mut many = Vec::new();
        let mut shared = Shared { nodes: Vec::new(), starts: vec![0] };
        let part = |t: usize| (t % 3) * n..(t % 3 + 1) * n;
        mark(nodes, 0, &mut owner[part(0)]);
        mark(nodes, 1, &mut owner[part(1)]);
        for t in 0..=nodes.mu {
            let (prev, now, next) = (&owner[part(t + 2)], &owner[part(t)], &owner[part(t + 1)]);
            let clash = |v: Vertex| {
                let (p, o, x) = (prev[v as usize], now[v as usize], next[v as usize]);
                o == MANY || (p != 0 && p != o) || (x != 0 && x != o)
            };
            shared.push_layer(nodes, t, clash, &mut slot, &mut many);
            // Layer t - 1's part (zero when t = 0) takes layer t + 2.
            let free = &mut owner[part(t + 2)];
            if let Some(done) = t.checked_sub(1) {
                for mdd in nodes.mdds {
                    for &v in mdd.layer(done) {
                        free[v as usize] = 0;
                    }
                }
            }
            mark(nodes, t + 2, free);
        }
        shared
    }

    /// Appends layer `t`'s nodes at the vertices where `clash` holds, sorted by vertex
    /// then agent (a counting sort over those vertices: the agents come in order already).
    fn push_layer(
        &mut self,
        nodes: &Nodes<'_>,
        t: usize,
        clash: impl Fn(Vertex) -> bool,
        slot: &mut [u32],
        many: &mut Vec<Vertex>,
    ) {
        many.clear();
        for mdd in nodes.mdds {
            for &v in mdd.layer(t).iter().filter(|&&v| clash(v)) {
                let count = &mut slot[v as usize];
                if *count == NONE {
                    *count = 0;
                    many.push(v);
                }
                *count += 1;
            }
        }
        many.sort_unstable();
        let mut end = self.nodes.len() as u32;
        for &v in many.iter() {
            let count = slot[v as usize];
            slot[v as usize] = end;
            end += count;
        }
        self.nodes.resize(end as usize, (0, 0, 0));
        for (a, mdd) in nodes.mdds.iter().enumerate() {
            for (j, &v) in mdd.layer(t).iter().enumerate() {
                let k = &mut slot[v as usize];
                if *k != NONE {
                    self.nodes[*k as usize] = (v, a, nodes.var(a, t, j));
                    *k += 1;
                }
            }
        }
        for &v in many.iter() {
            slot[v as usize] = NONE;
        }
        self.starts.push(self.nodes.len());
    }

    /// Returns layer `t`'s shared nodes (none past the last layer).
    pub fn layer(&self, t: usize) -> &[Node] {
        match (self.starts.get(t), self.starts.get(t + 1)) {
            (Some(&start), Some(&end)) => &self.nodes[start..end],
            _ => &[],
        }
    }
}

/// Records in `owner` (all 0) who holds each vertex of layer `t` (none past the last layer).
fn mark(nodes: &Nodes<'_>, t: usize, owner: &mut [u32]) {
    for (a, mdd) in nodes.mdds.iter().enumerate() {
        let me = a as u32 + 1;
        for &v in mdd.layer(t) {
            let o = &mut owner[v as usize];
            if *o == 0 {
                *o = me;
            } else if *o != me {
                *o = MANY;
            }
        }
    }
}
