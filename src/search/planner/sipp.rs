//! One agent's cheapest path around everyone else's reserved paths, by safe-interval
//! path planning (SIPP, Phillips and Likhachev, ICRA 2011): a state is a vertex and one
//! of its safe intervals (a stretch of time nobody else is there), reached as early as
//! possible, so a long wait is one state instead of one per time step. On a 256x256
//! map with hundreds of reserved paths this is what keeps a replan of every agent
//! (prioritized planning) inside its node budget.
//!
//! The rules are the formula's: no shared vertex, no swap, in the pebble model no
//! moving into a vertex someone leaves at that step nor out of one someone enters, and
//! done at the goal only in its last safe interval (nobody comes there later).

use crate::graph::{Graph, Vertex};
use crate::search::reserve::Reservations;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The search's question: one agent's endpoints, distances to its goal, its cost cap
/// and node budget.
pub(super) struct Query<'q> {
    pub start: Vertex,
    pub goal: Vertex,
    /// Each vertex's distance to `goal` (the heuristic).
    pub to_goal: &'q [u32],
    /// The largest arrival time at the goal accepted.
    pub cap: u32,
    /// Whether the pebble model's rules hold.
    pub pebble: bool,
    /// States the search may make before it gives up.
    pub nodes: usize,
}

/// A state: `v` during its safe interval that starts at `first`, entered at `t`.
#[derive(Clone, Copy)]
struct State {
    v: Vertex,
    first: u32,
    last: u32,
    t: u32,
    parent: usize,
}

/// Returns the cheapest path (t = 0 ..= arrival at the goal for good) of at most
/// `query.cap` around `reserved`, or `None` if there is none within the budget.
pub(super) fn path(graph: &Graph, reserved: &Reservations, query: &Query<'_>) -> Option<Vec<Vertex>> {
    let (start, goal, h) = (query.start, query.goal, query.to_goal);
    let mut free = Vec::new();
    reserved.free(start, 0, 0, &mut free);
    let &(first, last) = free.first().filter(|i| i.0 == 0)?;
    let mut states = vec![State { v: start, first, last, t: 0, parent: usize::MAX }];
    let mut done: rustc_hash::FxHashSet<(Vertex, u32)> = Default::default();
    let mut open = BinaryHeap::new();
    open.push(Reverse((h[start as usize], Reverse(0u32), 0usize)));
    while let Some(Reverse((_, _, i))) = open.pop() {
        let s = states[i];
        if !done.insert((s.v, s.first)) {
            continue;
        }
        if s.v == goal && s.last == u32::MAX {
            return Some(unwind(&states, i));
        }
        for &u in graph.neighbors(s.v) {
            // Arrival at u at time a means leaving s.v at a - 1, within its interval.
            let (lo, hi) = if query.pebble {
                // s.v must stay free at a (nobody follows in), u free at a - 1 too.
                (s.t + 1, s.last)
            } else {
                (s.t + 1, s.last.saturating_add(1))
            };
            if lo > hi {
                continue;
            }
            reserved.free(u, lo.saturating_sub(u32::from(query.pebble)), hi, &mut free);
            for &(c, d) in &free {
                let a = if query.pebble { lo.max(c + 1) } else { lo.max(c) };
                if a > hi.min(d) || a.saturating_add(h[u as usize]) > query.cap {
                    continue;
                }
                // A swap: whoever leaves u as we arrive came from s.v's next taker.
                if !query.pebble && a == c && a == s.last.saturating_add(1) {
                    let leaving = reserved.at(a - 1, u);
                    if leaving.is_some() && leaving == reserved.at(a, s.v) {
                        continue;
                    }
                }
                if done.contains(&(u, c)) {
                    continue;
                }
                if states.len() >= query.nodes {
                    return None;
                }
                states.push(State { v: u, first: c, last: d, t: a, parent: i });
                open.push(Reverse((a + h[u as usize], Reverse(a), states.len() - 1)));
            }
        }
    }
    None
}

/// Returns the path that ends in state `i`: each state's vertex from its arrival until
/// the next state's arrival.
fn unwind(states: &[State], i: usize) -> Vec<Vertex> {
    let mut chain = vec![i];
    while let Some(&j) = chain.last().map(|&j| &states[j].parent).filter(|&&p| p != usize::MAX) {
        chain.push(j);
    }
    chain.reverse();
    let mut path = Vec::with_capacity(states[i].t as usize + 1);
    for pair in chain.windows(2) {
        let (s, next) = (states[pair[0]], states[pair[1]]);
        path.extend(std::iter::repeat(s.v).take((next.t - s.t) as usize));
    }
    path.push(states[i].v);
    path
}

#[cfg(test)]
mod tests {
    use super::{path, Query};
    use crate::graph::Graph;
    use crate::search::reserve::Reservations;

    #[test]
    fn waits_out_a_swap_and_follows_only_in_the_standard_model() {
        // A corridor 0-1-2-3 with a niche 4 at 1. The other agent comes 3, 2, 1 and
        // parks in the niche at t = 3: ours from 0 to 3 must let it pass.
        let graph = Graph::explicit(5, &[(0, 1), (1, 2), (2, 3), (1, 4)]);
        let mut reserved = Reservations::default();
        reserved.add(1, &[vec![3, 2, 1, 4]]);
        let to_goal = [3, 2, 1, 0, 3];
        let query = |pebble| Query { start: 0, goal: 3, to_goal: &to_goal, cap: 20, pebble, nodes: 1000 };
        // Standard: into 1 as the other leaves it (following is allowed).
        assert_eq!(path(&graph, &reserved, &query(false)), Some(vec![0, 0, 0, 1, 2, 3]));
        // Pebble: one step later, once 1 has been empty for a step.
        assert_eq!(path(&graph, &reserved, &query(true)), Some(vec![0, 0, 0, 0, 1, 2, 3]));
        // A cap below the cheapest arrival: no path.
        assert_eq!(path(&graph, &reserved, &Query { cap: 4, ..query(false) }), None);
    }
}
