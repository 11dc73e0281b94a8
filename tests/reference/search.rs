//! The exhaustive searches: optimal makespan by breadth-first search over joint
//! positions, optimal sum of costs (and a plan) by Dijkstra over joint states.

use super::tiny::{check_tiny, neighbours, Tiny};
use super::Model;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

// ---------------------------------------------------------------------------------
// One joint time step
// ---------------------------------------------------------------------------------

/// Whether two agents, one going `a.0 -> a.1` and the other `b.0 -> b.1` in the same
/// time step (each a wait or a move along an edge, `a.0 != b.0`), are compatible
/// under `m`. A joint step is legal iff every pair of agents is compatible.
fn compatible(m: Model, a: (usize, usize), b: (usize, usize)) -> bool {
    if a.1 == b.1 {
        return false; // vertex conflict
    }
    match m {
        // Swap: both move, along the same edge in opposite directions.
        Model::Standard => !(a.1 == b.0 && b.1 == a.0),
        // One moves into the vertex the other occupied one step before.
        Model::Pebble => {
            let enters = |x: (usize, usize), y: (usize, usize)| x.1 != x.0 && x.1 == y.0;
            !enters(a, b) && !enters(b, a)
        }
    }
}

/// Calls `visit` with every legal next joint position from `from`: each agent waits
/// or (if `movable[i]`) moves along an edge, and every pair is [`compatible`]. Agents
/// are placed one at a time, each checked against all agents placed before it.
fn for_each_step(
    adj: &[Vec<usize>],
    m: Model,
    from: &[usize],
    movable: &[bool],
    visit: &mut dyn FnMut(&[usize]),
) {
    fn extend(
        adj: &[Vec<usize>],
        m: Model,
        from: &[usize],
        movable: &[bool],
        to: &mut Vec<usize>,
        visit: &mut dyn FnMut(&[usize]),
    ) {
        let i = to.len();
        if i == from.len() {
            visit(to);
            return;
        }
        let here = from[i];
        let moves = if movable[i] { &adj[here][..] } else { &[] };
        for &v in std::iter::once(&here).chain(moves) {
            if (0..i).all(|j| compatible(m, (here, v), (from[j], to[j]))) {
                to.push(v);
                extend(adj, m, from, movable, to, visit);
                to.pop();
            }
        }
    }
    let mut to = Vec::with_capacity(from.len());
    extend(adj, m, from, movable, &mut to, visit);
}

/// Refuses state spaces too big for dense tables.
const MAX_STATES: usize = 4_000_000;

/// `base^k`, panicking if above [`MAX_STATES`].
fn state_count(base: usize, k: usize) -> usize {
    let mut size: usize = 1;
    for _ in 0..k {
        size = size.checked_mul(base).filter(|&s| s <= MAX_STATES).unwrap_or_else(|| {
            panic!("reference solver: {base}^{k} joint states is too many for an exhaustive search")
        });
    }
    size
}

// ---------------------------------------------------------------------------------
// Makespan: breadth-first search over joint positions
// ---------------------------------------------------------------------------------

/// Minimum makespan, `None` if unsolvable.
pub fn optimal_makespan(t: &Tiny, m: Model) -> Option<u64> {
    check_tiny(t);
    let (n, k) = (t.n, t.agents());
    let adj = neighbours(t);
    // State code: sum of pos[i] * n^i.
    let size = state_count(n, k);
    let encode = |pos: &[usize]| pos.iter().rev().fold(0, |code, &p| code * n + p);
    let decode = |mut code: usize| {
        (0..k)
            .map(|_| {
                let p = code % n;
                code /= n;
                p
            })
            .collect::<Vec<_>>()
    };
    let target = encode(&t.goals);
    let mut dist = vec![u64::MAX; size];
    let start = encode(&t.starts);
    dist[start] = 0;
    let mut queue = VecDeque::from([start]);
    let all = vec![true; k];
    while let Some(s) = queue.pop_front() {
        if s == target {
            return Some(dist[s]);
        }
        let pos = decode(s);
        for_each_step(&adj, m, &pos, &all, &mut |to| {
            let c = encode(to);
            if dist[c] == u64::MAX {
                dist[c] = dist[s] + 1;
                queue.push_back(c);
            }
        });
    }
    None
}

// ---------------------------------------------------------------------------------
// Sum of costs: Dijkstra over (positions, finished flags)
// ---------------------------------------------------------------------------------

/// Minimum sum of costs, `None` if unsolvable.
pub fn optimal_soc(t: &Tiny, m: Model) -> Option<u64> {
    soc_search(t, m).map(|(cost, _)| cost)
}

/// One SoC-optimal plan: per agent its vertex at times `0..=T`, `T` the plan's
/// makespan (every agent is at its goal from its cost on). `None` if unsolvable.
pub fn optimal_soc_plan(t: &Tiny, m: Model) -> Option<Vec<Vec<usize>>> {
    soc_search(t, m).map(|(_, plan)| plan)
}

/// How a state was reached on a shortest path.
#[derive(Clone, Copy)]
enum Via {
    /// One time step from the parent state.
    Step(usize),
    /// An agent of the parent state finished (no time passes).
    Finish(usize),
}

fn soc_search(t: &Tiny, m: Model) -> Option<(u64, Vec<Vec<usize>>)> {
    check_tiny(t);
    let (n, k) = (t.n, t.agents());
    let adj = neighbours(t);
    // Agent slot: its vertex while active, `n` once finished (then it is at its goal).
    // State code: sum of slot[i] * (n + 1)^i.
    let base = n + 1;
    let size = state_count(base, k);
    let encode = |pos: &[usize], done: &[bool]| {
        (0..k).rev().fold(0, |code, i| code * base + if done[i] { n } else { pos[i] })
    };
    let decode = |mut code: usize| {
        let (mut pos, mut done) = (Vec::with_capacity(k), Vec::with_capacity(k));
        for i in 0..k {
            let slot = code % base;
            code /= base;
            pos.push(if slot == n { t.goals[i] } else { slot });
            done.push(slot == n);
        }
        (pos, done)
    };

    let start = encode(&t.starts, &vec![false; k]);
    let target = encode(&t.goals, &vec![true; k]);
    let mut dist = vec![u64::MAX; size];
    let mut via: Vec<Option<Via>> = vec![None; size];
    let mut heap = BinaryHeap::from([Reverse((0u64, start))]);
    dist[start] = 0;
    while let Some(Reverse((d, s))) = heap.pop() {
        if d > dist[s] {
            continue; // stale entry
        }
        if s == target {
            return Some((d, rebuild_plan(t, start, target, &via, &decode)));
        }
        let (pos, done) = decode(s);
        let mut relax = |c: usize, cost: u64, how: Via| {
            if cost < dist[c] {
                dist[c] = cost;
                via[c] = Some(how);
                heap.push(Reverse((cost, c)));
            }
        };
        // An active agent at its goal may finish, for free.
        for i in 0..k {
            if !done[i] && pos[i] == t.goals[i] {
                let mut now_done = done.clone();
                now_done[i] = true;
                relax(encode(&pos, &now_done), d, Via::Finish(s));
            }
        }
        // A time step: finished agents wait, every active agent pays 1.
        let active: Vec<bool> = done.iter().map(|&f| !f).collect();
        let step_cost = active.iter().filter(|&&a| a).count() as u64;
        for_each_step(&adj, m, &pos, &active, &mut |to| {
            relax(encode(to, &done), d + step_cost, Via::Step(s))
        });
    }
    None
}

/// Turns the shortest path ending in `target` into per-agent vertex sequences.
fn rebuild_plan(
    t: &Tiny,
    start: usize,
    target: usize,
    via: &[Option<Via>],
    decode: &dyn Fn(usize) -> (Vec<usize>, Vec<bool>),
) -> Vec<Vec<usize>> {
    // Joint positions after each time step, newest first.
    let mut snapshots = Vec::new();
    let mut s = target;
    while s != start {
        match via[s].expect("a state on the path has a parent") {
            Via::Step(parent) => {
                snapshots.push(decode(s).0);
                s = parent;
            }
            Via::Finish(parent) => s = parent,
        }
    }
    snapshots.push(t.starts.clone());
    snapshots.reverse();
    (0..t.agents()).map(|i| snapshots.iter().map(|p| p[i]).collect()).collect()
}
