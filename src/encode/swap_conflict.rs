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

use super::shared::{Node, Shared};
use super::Nodes;
use crate::cnf::Cnf;
use crate::graph::Vertex;
use std::cmp::Ordering;

/// One agent's move along an edge: (agent, from variable, to variable).
type Move = (usize, i32, i32);

pub(super) fn encode(nodes: &Nodes<'_>, shared: &Shared, cnf: &mut Cnf) {
    let n = nodes.graph.num_vertices();
    // Each vertex's run of nodes in `now` and `next`, set for the vertices listed; layer
    // t + 1's runs become layer t's at the next step instead of being found again.
    let (mut in_now, mut in_next) = (vec![(0, 0); n], vec![(0, 0); n]);
    let (mut up, mut down) = (Vec::new(), Vec::new());
    runs(shared.layer(0), &mut in_now, true);
    for t in 0..nodes.mu {
        // A swap over {u, v} needs other agents at u and at v in layers t and t + 1, so
        // both ends are shared; edges with an unshared end add nothing.
        let (now, next) = (shared.layer(t), shared.layer(t + 1));
        runs(next, &mut in_next, true);
        // An MDD moves u -> v exactly when it has nodes (u, t) and (v, t + 1) of an edge,
        // so the movers are the agents both runs share; edges come in (u, v) order.
        for here in now.chunk_by(|x, y| x.0 == y.0) {
            let u = here[0].0;
            // Nobody at u in layer t + 1: nobody moves v -> u, so no edge of u has a pair.
            let back = run(next, &in_next, u);
            if back.is_empty() {
                continue;
            }
            for &v in nodes.graph.neighbors(u).iter().filter(|&&v| v > u) {
                let there = run(now, &in_now, v);
                if there.is_empty() {
                    continue;
                }
                // Without moves one way there is no pair: skip the other way.
                movers(here, run(next, &in_next, v), &mut up);
                if !up.is_empty() {
                    movers(there, back, &mut down);
                    edge(&up, &down, cnf);
                }
            }
        }
        runs(now, &mut in_now, false);
        std::mem::swap(&mut in_now, &mut in_next);
    }
}

/// Records (`set`) or forgets each vertex's run of `list` (sorted by vertex) in `at`.
fn runs(list: &[Node], at: &mut [(u32, u32)], set: bool) {
    let mut start = 0;
    for run in list.chunk_by(|x, y| x.0 == y.0) {
        let end = start + run.len();
        at[run[0].0 as usize] = if set { (start as u32, end as u32) } else { (0, 0) };
        start = end;
    }
}

/// Returns `v`'s run of `list`, empty if it has none.
fn run<'a>(list: &'a [Node], at: &[(u32, u32)], v: Vertex) -> &'a [Node] {
    let (start, end) = at[v as usize];
    &list[start as usize..end as usize]
}

/// Sets `out` to the moves of the agents with a node in both `from` and `to` (each
/// sorted by agent), in agent order.
fn movers(from: &[Node], to: &[Node], out: &mut Vec<Move>) {
    out.clear();
    let (mut i, mut j) = (0, 0);
    while let (Some(f), Some(n)) = (from.get(i), to.get(j)) {
        match f.1.cmp(&n.1) {
            Ordering::Less => i += 1,
            Ordering::Greater => j += 1,
            Ordering::Equal => {
                out.push((f.1, f.2, n.2));
                (i, j) = (i + 1, j + 1);
            }
        }
    }
}

/// Returns how many agents both `up` and `down` (each in agent order) hold.
fn common(up: &[Move], down: &[Move]) -> usize {
    let (mut i, mut j, mut both) = (0, 0, 0);
    while let (Some(f), Some(b)) = (up.get(i), down.get(j)) {
        match f.0.cmp(&b.0) {
            Ordering::Less => i += 1,
            Ordering::Greater => j += 1,
            Ordering::Equal => (i, j, both) = (i + 1, j + 1, both + 1),
        }
    }
    both
}

/// Writes the clauses of one edge, `up` the moves from its low end, `down` from its high end.
fn edge(up: &[Move], down: &[Move], cnf: &mut Cnf) {
    if up.is_empty() || down.is_empty() {
        return;
    }
    let pairs = up.len() * down.len() - common(up, down);
    if pairs == 0 {
        return;
    }
    if pairs <= up.len() + down.len() {
        for f in up {
            for b in down.iter().filter(|b| b.0 != f.0) {
                cnf.add(&[-f.1, -f.2, -b.1, -b.2]);
            }
        }
    } else {
        let e = cnf.fresh();
        for f in up {
            cnf.add(&[-f.1, -f.2, e]);
        }
        for b in down {
            cnf.add(&[-b.1, -b.2, -e]);
        }
    }
}
