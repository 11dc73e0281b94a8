//! Space-use paths for the constructive planner: each agent's path, at most a few steps
//! longer than its shortest, chosen to cross the other agents' paths as rarely as
//! possible (the idea of LaCAM3's "SUO", Okumura, AAMAS 2024; the code is written
//! here). PIBT then tries an agent's next vertex on its path first, so agents spread
//! over the map instead of all taking the same shortest corridors, which is where
//! PIBT's first plans lose most of their cost.
//!
//! Each round replans every agent in a random order by a best-first search over
//! vertices (not time): fewest collisions with everyone else's current path first
//! (same vertex at the same step, a swap, or passing a vertex after its owner parked
//! there), then shortest. Rounds go on while they remove collisions, within a budget
//! of expanded vertices, so equal inputs give equal paths.

use crate::graph::{Graph, Vertex};
use crate::rng::Rng;
use rustc_hash::FxHashMap;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Steps an agent's path may take beyond its shortest (LaCAM3's default margin).
const MARGIN: u32 = 10;
/// Vertices all rounds together may expand before the paths are kept as they are.
const BUDGET: usize = 4_000_000;
/// Rounds at most.
const ROUNDS: usize = 4;

/// Who is where when, over every agent's current path.
#[derive(Default)]
struct Table {
    /// Agents at (t, v), by [`key`].
    at: FxHashMap<u64, u16>,
    /// Agents moving out of `.0` at t into `.1`, by ([`key`] of (t, from), to).
    moves: FxHashMap<(u64, Vertex), u16>,
    /// Per vertex, the times agents park there (their paths' last step).
    parked: FxHashMap<Vertex, Vec<u32>>,
}

fn key(t: u32, v: Vertex) -> u64 {
    (u64::from(t) << 32) | u64::from(v)
}

impl Table {
    fn enroll(&mut self, path: &[Vertex], sign: i32) {
        let change = |count: &mut u16| *count = (i32::from(*count) + sign).max(0) as u16;
        for (t, &v) in path.iter().enumerate() {
            change(self.at.entry(key(t as u32, v)).or_default());
            if let Some(&next) = path.get(t + 1) {
                change(self.moves.entry((key(t as u32, v), next)).or_default());
            }
        }
        if let Some(&end) = path.last() {
            let list = self.parked.entry(end).or_default();
            let t = path.len() as u32 - 1;
            if sign > 0 {
                list.push(t);
            } else if let Some(i) = list.iter().position(|&x| x == t) {
                list.swap_remove(i);
            }
        }
    }

    /// Collisions of a move from `v` at `t` into `u` at `t + 1`.
    fn cost(&self, v: Vertex, u: Vertex, t: u32) -> u32 {
        let count = |c: Option<&u16>| u32::from(c.copied().unwrap_or(0));
        let mut c = count(self.at.get(&key(t + 1, u)));
        if u != v {
            c += count(self.moves.get(&(key(t, u), v)));
        }
        c + self.parked.get(&u).map_or(0, |ends| ends.iter().filter(|&&e| e <= t).count() as u32)
    }
}

/// Returns each agent's space-use path (`tables[i]`: agent i's distances to its goal),
/// or an empty path for an agent whose search ran out of budget before its first path.
pub(super) fn paths(
    graph: &Graph,
    tables: &[&[u32]],
    starts: &[Vertex],
    goals: &[Vertex],
    seed: u64,
) -> Vec<Vec<Vertex>> {
    let n = starts.len();
    let mut paths: Vec<Vec<Vertex>> = vec![Vec::new(); n];
    let mut table = Table::default();
    let mut parent: Vec<Vertex> = vec![Vertex::MAX; graph.num_vertices()];
    let mut used: Vec<Vertex> = Vec::new();
    let mut open = BinaryHeap::new();
    let mut order: Vec<usize> = (0..n).collect();
    let mut rng = Rng::new(seed);
    let mut budget = BUDGET;
    let mut last_collisions = u64::MAX;
    for round in 0..ROUNDS {
        // A seeded shuffle, so each round plans in a new order.
        rng.shuffle(&mut order);
        let mut collisions = 0u64;
        for &a in &order {
            let (start, goal, dist) = (starts[a], goals[a], tables[a]);
            let cap = dist[start as usize].saturating_add(MARGIN);
            table.enroll(&paths[a], -1);
            open.clear();
            // (collisions, f, g, vertex, from)
            open.push(Reverse((0u32, dist[start as usize], 0u32, start, start)));
            let mut found = None;
            while let Some(Reverse((c, _, g, v, from))) = open.pop() {
                if parent[v as usize] != Vertex::MAX {
                    continue;
                }
                parent[v as usize] = from;
                used.push(v);
                budget = budget.saturating_sub(1);
                if v == goal {
                    found = Some((c, g));
                    break;
                }
                if budget == 0 {
                    break;
                }
                for &u in graph.neighbors(v) {
                    let f = g + 1 + dist[u as usize];
                    if parent[u as usize] == Vertex::MAX && f <= cap {
                        open.push(Reverse((c + table.cost(v, u, g), f, g + 1, u, v)));
                    }
                }
            }
            if let Some((c, g)) = found {
                let mut path = Vec::with_capacity(g as usize + 1);
                let mut v = goal;
                while v != start {
                    path.push(v);
                    v = parent[v as usize];
                }
                path.push(start);
                path.reverse();
                paths[a] = path;
                collisions += u64::from(c);
            }
            for &v in &used {
                parent[v as usize] = Vertex::MAX;
            }
            used.clear();
            table.enroll(&paths[a], 1);
            if budget == 0 {
                return paths;
            }
        }
        if collisions == 0 || (round > 0 && collisions >= last_collisions) {
            break;
        }
        last_collisions = collisions;
    }
    paths
}
