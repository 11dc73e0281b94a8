//! # following: enter only vertices that were empty (pebble model)
//!
//! For vertex v and step t -> t+1, let A be the agents whose MDDs hold (v, t) and E
//! those holding (v, t+1), and p the number of pairs (a in E, b in A, a != b). When p > 0:
//! - if p <= |A| + |E|: p binary clauses -at(a,v,t+1) | -at(b,v,t);
//! - else one variable o ("v occupied at t"): |A| clauses -at(b,v,t) | o and |E| clauses
//!   -at(a,v,t+1) | -o | at(a,v,t) (the last literal only when a is in A: staying is fine).
//!
//! Together with `vertex_conflict` this forbids following, swaps and rotations.

use super::shared::Shared;
use super::Nodes;
use crate::cnf::Cnf;

pub(super) fn encode(nodes: &Nodes<'_>, shared: &Shared, cnf: &mut Cnf) {
    for t in 0..nodes.mu {
        // Only a vertex two agents hold at t or t + 1 can have a pair.
        let (now, mut rest) = (shared.layer(t), shared.layer(t + 1));
        for here in now.chunk_by(|x, y| x.0 == y.0) {
            let v = here[0].0;
            let start = rest.partition_point(|n| n.0 < v);
            let len = rest[start..].partition_point(|n| n.0 == v);
            let enter = &rest[start..start + len];
            rest = &rest[start + len..];
            if enter.is_empty() {
                continue;
            }
            let pairs =
                enter.len() * here.len() - enter.iter().filter(|e| here.iter().any(|h| h.1 == e.1)).count();
            if pairs == 0 {
                continue;
            }
            if pairs <= here.len() + enter.len() {
                for e in enter {
                    for h in here.iter().filter(|h| h.1 != e.1) {
                        cnf.add(&[-e.2, -h.2]);
                    }
                }
            } else {
                let o = cnf.fresh();
                for h in here {
                    cnf.add(&[-h.2, o]);
                }
                for e in enter {
                    match here.iter().find(|h| h.1 == e.1) {
                        Some(stay) => cnf.add(&[-e.2, -o, stay.2]),
                        None => cnf.add(&[-e.2, -o]),
                    }
                }
            }
        }
    }
}
