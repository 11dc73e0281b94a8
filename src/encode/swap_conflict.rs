//! # swap_conflict: no two agents cross one edge in opposite directions (standard model)
//!
//! For edge {u, v} and step t -> t+1, let F be the agents whose MDDs move u -> v and B
//! those moving v -> u, and p the number of pairs (a in F, b in B, a != b). When p > 0:
//! - if p <= |F| + |B|: p clauses -at(a,u,t) | -at(a,v,t+1) | -at(b,v,t) | -at(b,u,t+1);
//! - else one variable e ("someone moves u -> v"): |F| clauses
//!   -at(a,u,t) | -at(a,v,t+1) | e and |B| clauses -at(b,v,t) | -at(b,u,t+1) | -e.
//!
//! So the family is linear, not quadratic, in the number of agents sharing an edge.
//! (An agent in both F and B cannot clash with itself in a plan: it is in one place at a time.)

use super::{Nodes, Shared};
use crate::cnf::Cnf;
use crate::graph::Vertex;

/// A move of one agent along an edge: (low end, high end, upward?, agent, from var, to var).
type Move = (Vertex, Vertex, bool, usize, i32, i32);

pub(super) fn encode(nodes: &Nodes<'_>, cnf: &mut Cnf) {
    let mut shared = Shared::new(nodes.graph.num_vertices());
    let mut moves: Vec<Move> = Vec::new();
    for t in 0..nodes.mu {
        moves.clear();
        // A swap over {u, v} needs other agents at u and at v in layers t and t + 1, so
        // both ends are shared; edges with an unshared end add nothing.
        nodes.mark_shared(t..t + 2, &mut shared);
        for (a, mdd) in nodes.mdds.iter().enumerate() {
            for (j, &u) in mdd.layer(t).iter().enumerate() {
                if !shared.is_shared(u) {
                    continue;
                }
                let from = nodes.var(a, t, j);
                mdd.for_each_successor(nodes.graph, t, u, |k, v| {
                    if v != u && shared.is_shared(v) {
                        moves.push((u.min(v), u.max(v), u < v, a, from, nodes.var(a, t + 1, k)));
                    }
                });
            }
        }
        nodes.unmark_shared(t..t + 2, &mut shared);
        moves.sort_unstable();
        for edge in moves.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
            let split = edge.partition_point(|m| !m.2);
            let (down, up) = edge.split_at(split);
            if down.is_empty() || up.is_empty() {
                continue;
            }
            let pairs = up.len() * down.len() - up.iter().filter(|m| down.iter().any(|d| d.3 == m.3)).count();
            if pairs == 0 {
                continue;
            }
            if pairs <= up.len() + down.len() {
                for f in up {
                    for b in down.iter().filter(|b| b.3 != f.3) {
                        cnf.add(&[-f.4, -f.5, -b.4, -b.5]);
                    }
                }
            } else {
                let e = cnf.fresh();
                for f in up {
                    cnf.add(&[-f.4, -f.5, e]);
                }
                for b in down {
                    cnf.add(&[-b.4, -b.5, -e]);
                }
            }
        }
    }
}
