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
//!
//! Two choices keep it fast where plans are crowded, with the same costs: no state's
//! f is below the goal's holding time (the last other visit there, plus one), and only
//! an earlier arrival in a safe interval makes a new state. Of the cheapest paths it
//! returns the one whose waits come latest ([`late_waits`]).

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
    // The agent is at its goal for good only after the last other visit there, so no
    // path costs less than `hold`: a bound on every state's f (the holding time of
    // MAPF-LNS's SIPP). Without it, an agent whose goal someone crosses late expands
    // every safe interval of the map that an earlier arrival could use.
    let hold = reserved.last_at(goal).0.map_or(0, |t| t + 1);
    if hold > query.cap {
        return None;
    }
    let f = |a: u32, u: Vertex| (a + h[u as usize]).max(hold);
    // Ties go to the state nearest the goal: where `hold` sets f, that heads for the
    // goal instead of wandering; elsewhere it is the latest arrival, as usual.
    let mut free = Vec::new();
    reserved.free(start, 0, 0, &mut free);
    let &(first, last) = free.first().filter(|i| i.0 == 0)?;
    let mut states = vec![State { v: start, first, last, t: 0, parent: usize::MAX }];
    // Per (vertex, interval start): the earliest arrival pushed, and whether expanded.
    let mut best: rustc_hash::FxHashMap<(Vertex, u32), (u32, bool)> = Default::default();
    best.insert((start, first), (0, false));
    let mut open = BinaryHeap::new();
    open.push(Reverse((f(0, start), h[start as usize], 0usize)));
    while let Some(Reverse((_, _, i))) = open.pop() {
        let s = states[i];
        match best.get_mut(&(s.v, s.first)) {
            Some(b) if !b.1 && b.0 == s.t => b.1 = true,
            _ => continue,
        }
        if s.v == goal && s.last == u32::MAX {
            return Some(late_waits(unwind(&states, i), reserved, query.pebble));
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
                // Only an earlier arrival in an interval is worth a state.
                let seen = best.entry((u, c)).or_insert((u32::MAX, false));
                if seen.1 || seen.0 <= a {
                    continue;
                }
                *seen = (a, false);
                if states.len() >= query.nodes {
                    return None;
                }
                states.push(State { v: u, first: c, last: d, t: a, parent: i });
                open.push(Reverse((f(a, u), h[u as usize], states.len() - 1)));
            }
        }
    }
    None
}

/// Moves every wait of `path` as late as `reserved` lets it go, the moves before it
/// made a step earlier: of the cheapest paths the search finds the one that hurries and
/// waits near the goal, out of the others' way (ordered by their floor `hold`, it may
/// wait anywhere; waiting early in crowds blocks the agents replanned after it).
fn late_waits(mut path: Vec<Vertex>, reserved: &Reservations, pebble: bool) -> Vec<Vertex> {
    let mut moved = true;
    while moved {
        moved = false;
        // The last step, into the goal, stays: it is the earliest there is.
        for t in 0..path.len().saturating_sub(3) {
            let (v, w) = (path[t], path[t + 2]);
            if path[t + 1] != v || w == v {
                continue;
            }
            // At w one step earlier: free then, and in the pebble model nobody leaving w
            // as we enter. No swap can arise: nobody else is at v at t + 1, where the
            // path still has us.
            let t1 = t as u32 + 1;
            if reserved.at(t1, w).is_none() && !(pebble && reserved.at(t1 - 1, w).is_some()) {
                path[t + 1] = w;
                moved = true;
            }
        }
    }
    path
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
    use super::{late_waits, path, Query};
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

    #[test]
    fn a_goal_crossed_late_is_waited_for_near_it_within_a_few_states() {
        // A 10x10 grid; ours goes from corner 0 to corner 9, which the other agent
        // crosses at t = 60 from its neighbour 19 (and parks back there). The cheapest
        // arrival is 61: every state of the grid could arrive earlier, and ten times as
        // many states as the path has steps would not do without the goal's floor.
        let mut edges = Vec::new();
        for v in 0..100u32 {
            if v % 10 < 9 {
                edges.push((v, v + 1));
            }
            if v < 90 {
                edges.push((v, v + 10));
            }
        }
        let graph = Graph::explicit(100, &edges);
        let mut other = vec![19; 60];
        other.extend([9, 19]);
        let mut reserved = Reservations::default();
        reserved.add(1, &[other]);
        let to_goal: Vec<u32> = (0..100).map(|v| (9 - v % 10) + v / 10).collect();
        let query = Query { start: 0, goal: 9, to_goal: &to_goal, cap: 100, pebble: false, nodes: 30 };
        let found = path(&graph, &reserved, &query).unwrap();
        assert_eq!(found.len(), 62);
        // It hurries along the edge and waits beside the goal.
        assert_eq!(found[..9], [0, 1, 2, 3, 4, 5, 6, 7, 8]);
        assert!(found[9..61].iter().all(|&v| v == 8));
        // A cap below the floor: no path, before any search.
        assert_eq!(path(&graph, &reserved, &Query { cap: 60, ..query }), None);
    }

    #[test]
    fn waits_move_as_late_as_the_others_let_them() {
        // A corridor 0-1-2-3 with a niche 4 at 3, where the other agent is at t = 3.
        let mut reserved = Reservations::default();
        reserved.add(1, &[vec![4, 4, 4, 3, 4]]);
        assert_eq!(late_waits(vec![0, 0, 1, 2, 3], &reserved, false), [0, 1, 2, 2, 3]);
        // The other passes 2 at t = 1 and 3 at t = 2: into 2 at t = 2 follows it out,
        // which only the standard model allows.
        let mut reserved = Reservations::default();
        reserved.add(1, &[vec![5, 2, 3, 4]]);
        assert_eq!(late_waits(vec![0, 0, 1, 2, 3], &reserved, false), [0, 1, 2, 2, 3]);
        assert_eq!(late_waits(vec![0, 0, 1, 2, 3], &reserved, true), [0, 1, 1, 2, 3]);
    }
}
