//! Reference MAPF solver: an exhaustive joint-state search for tiny instances that
//! shares no code with the library (std only), plus a random instance generator, an
//! independent plan checker and writers for the library's input formats. Other test
//! modules compare the SAT encodings against the optima computed here.
//!
//! Semantics (the ones the library must implement):
//! - The graph is undirected; every time step each agent waits or moves along an edge.
//! - [`Model::Standard`]: no two agents on one vertex at one time, no two agents
//!   swapping along an edge in one step. Following and rotations are allowed.
//! - [`Model::Pebble`]: no two agents on one vertex at one time, and an agent may only
//!   move into a vertex that was empty at the previous time step.
//! - An agent's cost is the time it arrives at its goal for the last time (0 if it
//!   starts there and never moves); sum of costs (SoC) sums them, makespan is their max.
//!
//! Searches:
//! - SoC: Dijkstra over joint states, each agent either *active* at a vertex or
//!   *finished* (parked at its goal forever). An active agent at its goal may finish
//!   (cost 0); a time step costs the number of active agents, so each agent is
//!   charged the time it finishes. Both minima agree: a plan gives a search path that
//!   finishes every agent at its cost, and a search path gives a plan in which every
//!   agent costs at most its finishing time (it stays at its goal from then on).
//!   `tests::soc_matches_brute_force_on_small_instances` checks this against plain
//!   enumeration of plans.
//! - Makespan: breadth-first search over joint positions until all agents are at
//!   their goals (from then on everybody waits, which is always legal).

#![allow(dead_code)]

use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

// ---------------------------------------------------------------------------------
// Instances
// ---------------------------------------------------------------------------------

/// The conflict model a plan must respect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// Vertex and swap conflicts forbidden; following and rotations allowed.
    Standard,
    /// Vertex conflicts forbidden; an agent may only enter a vertex empty one step before.
    Pebble,
}

/// Both models, for tests that loop over them.
pub const MODELS: [Model; 2] = [Model::Standard, Model::Pebble];

/// A grid cell `(x, y)`: column, row; (0, 0) is the top-left corner.
pub type Cell = (usize, usize);

/// A tiny MAPF instance: vertices `0..n`, undirected edges, agent `i` goes from
/// `starts[i]` to `goals[i]`.
#[derive(Clone, Debug)]
pub struct Tiny {
    /// Number of vertices.
    pub n: usize,
    /// Undirected edges, each listed once.
    pub edges: Vec<(usize, usize)>,
    /// Start vertex per agent (pairwise distinct).
    pub starts: Vec<usize>,
    /// Goal vertex per agent (pairwise distinct).
    pub goals: Vec<usize>,
    /// For grid instances: width, height and row-major passability. Vertices are the
    /// passable cells numbered row-major and `edges` is their 4-connected adjacency.
    pub grid: Option<(usize, usize, Vec<bool>)>,
}

impl Tiny {
    /// A graph instance from edges and `(start, goal)` per agent.
    pub fn graph(n: usize, edges: &[(usize, usize)], agents: &[(usize, usize)]) -> Tiny {
        let t = Tiny {
            n,
            edges: edges.to_vec(),
            starts: agents.iter().map(|a| a.0).collect(),
            goals: agents.iter().map(|a| a.1).collect(),
            grid: None,
        };
        check_tiny(&t);
        t
    }

    /// A grid instance from rows of `.` (passable) and `@` (blocked) and
    /// `((start_x, start_y), (goal_x, goal_y))` per agent, x the column, y the row.
    pub fn from_rows(rows: &[&str], agents: &[(Cell, Cell)]) -> Tiny {
        let height = rows.len();
        let width = rows.first().map_or(0, |r| r.len());
        let mut passable = Vec::new();
        for row in rows {
            assert_eq!(row.len(), width, "ragged grid row {row:?}");
            assert!(row.chars().all(|c| c == '.' || c == '@'), "grid row {row:?} is not `.` and `@`");
            passable.extend(row.chars().map(|c| c == '.'));
        }
        let mut t = grid_tiny(width, height, passable);
        for &(s, g) in agents {
            t.starts.push(t.vertex_at(s.0, s.1).expect("start on a blocked cell"));
            t.goals.push(t.vertex_at(g.0, g.1).expect("goal on a blocked cell"));
        }
        check_tiny(&t);
        t
    }

    /// Number of agents.
    pub fn agents(&self) -> usize {
        self.starts.len()
    }

    /// For grid instances, the vertex at column `x`, row `y` (`None` if blocked or outside).
    pub fn vertex_at(&self, x: usize, y: usize) -> Option<usize> {
        let (w, h, passable) = self.grid.as_ref()?;
        if x >= *w || y >= *h || !passable[y * w + x] {
            return None;
        }
        Some(passable[..y * w + x].iter().filter(|&&p| p).count())
    }

    /// For grid instances, the cell `(x, y)` of vertex `v`.
    pub fn cell_of(&self, v: usize) -> Option<Cell> {
        let (w, _, passable) = self.grid.as_ref()?;
        let index = passable.iter().enumerate().filter(|(_, &p)| p).nth(v)?.0;
        Some((index % w, index / w))
    }
}

/// A grid instance without agents: vertices are the passable cells in row-major
/// order, edges join horizontally or vertically adjacent passable cells.
fn grid_tiny(width: usize, height: usize, passable: Vec<bool>) -> Tiny {
    assert_eq!(passable.len(), width * height);
    let mut id = vec![usize::MAX; width * height];
    let mut n = 0;
    for (cell, &p) in passable.iter().enumerate() {
        if p {
            id[cell] = n;
            n += 1;
        }
    }
    let mut edges = Vec::new();
    for y in 0..height {
        for x in 0..width {
            let c = y * width + x;
            if !passable[c] {
                continue;
            }
            if x + 1 < width && passable[c + 1] {
                edges.push((id[c], id[c + 1]));
            }
            if y + 1 < height && passable[c + width] {
                edges.push((id[c], id[c + width]));
            }
        }
    }
    Tiny { n, edges, starts: Vec::new(), goals: Vec::new(), grid: Some((width, height, passable)) }
}

/// Panics unless the instance is well formed: vertices in range, no self-loops,
/// one goal per start, starts distinct, goals distinct.
fn check_tiny(t: &Tiny) {
    for &(u, v) in &t.edges {
        assert!(u < t.n && v < t.n, "edge ({u}, {v}) out of range 0..{}", t.n);
        assert_ne!(u, v, "self-loop at {u}");
    }
    assert_eq!(t.starts.len(), t.goals.len(), "one goal per start");
    for list in [&t.starts, &t.goals] {
        for (i, &v) in list.iter().enumerate() {
            assert!(v < t.n, "vertex {v} out of range 0..{}", t.n);
            assert!(!list[..i].contains(&v), "vertex {v} used twice in {list:?}");
        }
    }
}

/// Sorted, deduplicated neighbour lists.
fn neighbours(t: &Tiny) -> Vec<Vec<usize>> {
    let mut adj = vec![Vec::new(); t.n];
    for &(u, v) in &t.edges {
        adj[u].push(v);
        adj[v].push(u);
    }
    for list in &mut adj {
        list.sort_unstable();
        list.dedup();
    }
    adj
}

/// Single-agent shortest-path distances from `from` (`None` if unreachable).
pub fn distances(t: &Tiny, from: usize) -> Vec<Option<u64>> {
    let adj = neighbours(t);
    let mut dist = vec![None; t.n];
    dist[from] = Some(0);
    let mut queue = VecDeque::from([from]);
    while let Some(u) = queue.pop_front() {
        for &v in &adj[u] {
            if dist[v].is_none() {
                dist[v] = Some(dist[u].unwrap() + 1);
                queue.push_back(v);
            }
        }
    }
    dist
}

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

// ---------------------------------------------------------------------------------
// Plan checking (written independently of the search above)
// ---------------------------------------------------------------------------------

/// Checks that `plan` (per agent, its vertex at times `0..=T`, one common `T`) solves
/// `t` under `m`; the error says what is wrong first.
pub fn check_plan(t: &Tiny, m: Model, plan: &[Vec<usize>]) -> Result<(), String> {
    let k = t.agents();
    if plan.len() != k {
        return Err(format!("{} paths for {k} agents", plan.len()));
    }
    let len = plan.first().map_or(1, Vec::len);
    for (i, path) in plan.iter().enumerate() {
        if path.len() != len || len == 0 {
            return Err(format!("agent {i}: path of {} positions, expected {len}", path.len()));
        }
        if path[0] != t.starts[i] || path[len - 1] != t.goals[i] {
            return Err(format!("agent {i}: path {path:?} is not from {} to {}", t.starts[i], t.goals[i]));
        }
    }
    let at = |time: usize| -> Vec<usize> { plan.iter().map(|p| p[time]).collect() };
    for time in 1..len {
        check_step(t, m, &at(time - 1), &at(time)).map_err(|e| format!("time {time}: {e}"))?;
    }
    Ok(())
}

/// Checks one joint time step: agents at `before` (distinct vertices) are at `after`
/// one step later.
pub fn check_step(t: &Tiny, m: Model, before: &[usize], after: &[usize]) -> Result<(), String> {
    let k = before.len();
    let is_edge = |u: usize, v: usize| t.edges.iter().any(|&(a, b)| (a, b) == (u, v) || (a, b) == (v, u));
    for i in 0..k {
        let (u, v) = (before[i], after[i]);
        if v >= t.n || (u != v && !is_edge(u, v)) {
            return Err(format!("agent {i}: {u} -> {v} is not a move"));
        }
    }
    for i in 0..k {
        if let Some(j) = (i + 1..k).find(|&j| after[j] == after[i]) {
            return Err(format!("agents {i} and {j} both at {}", after[i]));
        }
    }
    for i in 0..k {
        let (u, v) = (before[i], after[i]);
        if u == v {
            continue;
        }
        if m == Model::Standard {
            if let Some(j) = (0..k).find(|&j| before[j] == v && after[j] == u) {
                return Err(format!("agents {i} and {j} swap over {u}-{v}"));
            }
        }
        if m == Model::Pebble && before.contains(&v) {
            return Err(format!("agent {i} enters {v}, occupied one step before"));
        }
    }
    Ok(())
}

/// Cost of one path ending at its goal: the time of its last arrival there.
pub fn path_cost(path: &[usize]) -> u64 {
    let goal = *path.last().expect("a non-empty path");
    let mut arrival = path.len() - 1;
    while arrival > 0 && path[arrival - 1] == goal {
        arrival -= 1;
    }
    arrival as u64
}

/// Sum of costs of a plan whose paths end at their goals.
pub fn plan_soc(plan: &[Vec<usize>]) -> u64 {
    plan.iter().map(|p| path_cost(p)).sum()
}

/// Makespan of a plan whose paths end at their goals.
pub fn plan_makespan(plan: &[Vec<usize>]) -> u64 {
    plan.iter().map(|p| path_cost(p)).max().unwrap_or(0)
}

// ---------------------------------------------------------------------------------
// Random instances
// ---------------------------------------------------------------------------------

/// Largest `(n + 1)^agents` the generator emits, so every search stays fast.
pub const MAX_JOINT_STATES: usize = 20_000;

/// splitmix64 (Steele, Lea, Flood 2014): tiny, deterministic, good enough here.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform-ish in `0..n` (`n > 0`).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    /// True with probability `percent / 100`.
    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }

    fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            items.swap(i, self.below(i + 1));
        }
    }
}

/// `count` random tiny instances, the same for the same `seed`: about half small
/// grids (2..=4 by 2..=4, 0-30% blocked cells), half small graphs (4..=8 vertices:
/// paths, cycles, stars, trees, random and two-component graphs), each with 2..=4
/// agents whose starts and goals are random distinct vertices. Some are unsolvable.
pub fn random_instances(seed: u64, count: usize) -> Vec<Tiny> {
    let mut rng = SplitMix64(seed);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let t = if rng.chance(50) { random_grid(&mut rng) } else { random_graph(&mut rng) };
        let wanted = random_agent_count(&mut rng);
        if let Some(t) = with_agents(&mut rng, t, wanted) {
            out.push(t);
        }
    }
    out
}

/// 2 agents half the time, 3 a third of the time, otherwise 4.
fn random_agent_count(rng: &mut SplitMix64) -> usize {
    match rng.below(20) {
        0..=9 => 2,
        10..=16 => 3,
        _ => 4,
    }
}

/// Places up to `wanted` agents (fewer if the state space would exceed
/// [`MAX_JOINT_STATES`]); `None` if fewer than 2 fit or no vertex would stay free.
fn with_agents(rng: &mut SplitMix64, mut t: Tiny, wanted: usize) -> Option<Tiny> {
    let mut k = wanted;
    while k >= 2 && (t.n + 1).checked_pow(k as u32).map_or(true, |s| s > MAX_JOINT_STATES) {
        k -= 1;
    }
    if k < 2 || t.n < k + 1 {
        return None;
    }
    let mut starts: Vec<usize> = (0..t.n).collect();
    let mut goals: Vec<usize> = (0..t.n).collect();
    rng.shuffle(&mut starts);
    rng.shuffle(&mut goals);
    t.starts = starts[..k].to_vec();
    t.goals = goals[..k].to_vec();
    check_tiny(&t);
    Some(t)
}

fn random_grid(rng: &mut SplitMix64) -> Tiny {
    let width = 2 + rng.below(3);
    let height = 2 + rng.below(3);
    let blocked = [0, 10, 20, 30][rng.below(4)];
    let passable = (0..width * height).map(|_| !rng.chance(blocked)).collect();
    grid_tiny(width, height, passable)
}

fn random_graph(rng: &mut SplitMix64) -> Tiny {
    let n = 4 + rng.below(5);
    let mut edges = Vec::new();
    match rng.below(10) {
        0 => path_edges(0, n, &mut edges),
        1 | 2 => cycle_edges(0, n, &mut edges),
        3 => (1..n).for_each(|v| edges.push((0, v))), // star
        4 | 5 => (1..n).for_each(|v| edges.push((rng.below(v), v))), // random tree
        6..=8 => {
            let density = [30, 50][rng.below(2)];
            for u in 0..n {
                for v in u + 1..n {
                    if rng.chance(density) {
                        edges.push((u, v));
                    }
                }
            }
        }
        _ => {
            // Two components: a cycle (or path) and a path.
            let split = 2 + rng.below(n - 3);
            if rng.chance(50) {
                cycle_edges(0, split, &mut edges);
            } else {
                path_edges(0, split, &mut edges);
            }
            path_edges(split, n, &mut edges);
        }
    }
    for _ in 0..rng.below(3) {
        let (u, v) = (rng.below(n), rng.below(n));
        if u != v {
            edges.push((u, v)); // a chord
        }
    }
    // Random vertex names, each edge once with the smaller end first.
    let mut name: Vec<usize> = (0..n).collect();
    rng.shuffle(&mut name);
    let mut edges: Vec<(usize, usize)> =
        edges.iter().map(|&(u, v)| (name[u].min(name[v]), name[u].max(name[v]))).collect();
    edges.sort_unstable();
    edges.dedup();
    Tiny { n, edges, starts: Vec::new(), goals: Vec::new(), grid: None }
}

/// A path through vertices `from..to`.
fn path_edges(from: usize, to: usize, edges: &mut Vec<(usize, usize)>) {
    edges.extend((from + 1..to).map(|v| (v - 1, v)));
}

/// A cycle through vertices `from..to` (a path if fewer than 3 vertices).
fn cycle_edges(from: usize, to: usize, edges: &mut Vec<(usize, usize)>) {
    path_edges(from, to, edges);
    if to - from >= 3 {
        edges.push((from, to - 1));
    }
}

// ---------------------------------------------------------------------------------
// Writers for the library's input formats
// ---------------------------------------------------------------------------------

/// The instance in the library's JSON format:
/// `{"vertices":N,"edges":[[u,v],...],"agents":[{"start":s,"goal":g},...]}`.
pub fn to_json(t: &Tiny) -> String {
    let edges: Vec<String> = t.edges.iter().map(|(u, v)| format!("[{u},{v}]")).collect();
    let agents: Vec<String> =
        t.starts.iter().zip(&t.goals).map(|(s, g)| format!("{{\"start\":{s},\"goal\":{g}}}")).collect();
    format!("{{\"vertices\":{},\"edges\":[{}],\"agents\":[{}]}}", t.n, edges.join(","), agents.join(","))
}

/// For grid instances, the MovingAI `.map` text and a `.scen` text (naming the map
/// `tiny.map`) with one row per agent; `None` for graph instances.
pub fn to_movingai(t: &Tiny) -> Option<(String, String)> {
    let (width, height, passable) = t.grid.as_ref()?;
    let mut map = format!("type octile\nheight {height}\nwidth {width}\nmap\n");
    for row in passable.chunks(*width) {
        map.extend(row.iter().map(|&p| if p { '.' } else { '@' }));
        map.push('\n');
    }
    let mut scen = String::from("version 1\n");
    for (&s, &g) in t.starts.iter().zip(&t.goals) {
        let ((sx, sy), (gx, gy)) = (t.cell_of(s)?, t.cell_of(g)?);
        scen.push_str(&format!("0\ttiny.map\t{width}\t{height}\t{sx}\t{sy}\t{gx}\t{gy}\t0\n"));
    }
    Some((map, scen))
}

// ---------------------------------------------------------------------------------
// Tests of the reference itself
// ---------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;

    /// Asserts SoC and makespan optima under `m`, and that the plan is valid and optimal.
    fn expect(t: &Tiny, m: Model, soc: Option<u64>, makespan: Option<u64>) {
        assert_eq!(optimal_soc(t, m), soc, "SoC under {m:?} of {t:?}");
        assert_eq!(optimal_makespan(t, m), makespan, "makespan under {m:?} of {t:?}");
        let plan = optimal_soc_plan(t, m);
        assert_eq!(plan.is_some(), soc.is_some());
        if let Some(plan) = plan {
            check_plan(t, m, &plan).unwrap();
            assert_eq!(Some(plan_soc(&plan)), soc, "{plan:?}");
        }
    }

    #[test]
    fn swap_on_an_edge_is_unsolvable() {
        let t = Tiny::graph(2, &[(0, 1)], &[(0, 1), (1, 0)]);
        for m in MODELS {
            expect(&t, m, None, None);
        }
    }

    #[test]
    fn unreachable_goal_is_unsolvable() {
        let t = Tiny::graph(4, &[(0, 1), (2, 3)], &[(0, 2), (3, 3)]);
        for m in MODELS {
            expect(&t, m, None, None);
        }
    }

    #[test]
    fn agents_already_home_cost_nothing() {
        let t = Tiny::graph(3, &[(0, 1), (1, 2)], &[(0, 0), (2, 2)]);
        for m in MODELS {
            expect(&t, m, Some(0), Some(0));
            assert_eq!(optimal_soc_plan(&t, m).unwrap(), vec![vec![0], vec![2]]);
        }
    }

    /// Path 0-1-2 with pocket 3 at 1; agents swap ends 0 and 2.
    /// Standard: one agent ducks 1, 3, 1 (4 moves), the other waits one step while the
    /// ducker leaves 1 (it can't pass straight through: that would swap). 4 + 3 = 7;
    /// the ducker's 4 moves bound the makespan.
    /// Pebble: the ducker D enters 3 at t3 >= 2; the other enters 1 at >= t3 + 1 and
    /// leaves at >= t3 + 2; D re-enters 1 at >= t3 + 3 and is home at >= t3 + 4 >= 6,
    /// the other at >= t3 + 2 >= 4: SoC 10, makespan 6.
    #[test]
    fn swap_through_a_side_pocket() {
        let t = Tiny::graph(4, &[(0, 1), (1, 2), (1, 3)], &[(0, 2), (2, 0)]);
        expect(&t, Model::Standard, Some(7), Some(4));
        expect(&t, Model::Pebble, Some(10), Some(6));
    }

    /// Triangle, everybody one step clockwise: a rotation. Pebble: no vertex is ever
    /// empty, so nobody can move.
    #[test]
    fn rotation_on_a_triangle() {
        let t = Tiny::graph(3, &[(0, 1), (1, 2), (2, 0)], &[(0, 1), (1, 2), (2, 0)]);
        expect(&t, Model::Standard, Some(3), Some(1));
        expect(&t, Model::Pebble, None, None);
    }

    /// 4-cycle, three agents one step forward into the free vertex. Pebble must
    /// move them one after the other: 1 + 2 + 3.
    #[test]
    fn train_on_a_square() {
        let t = Tiny::graph(4, &[(0, 1), (1, 2), (2, 3), (3, 0)], &[(0, 1), (1, 2), (2, 3)]);
        expect(&t, Model::Standard, Some(3), Some(1));
        expect(&t, Model::Pebble, Some(6), Some(3));
    }

    /// Path 0-1-2: a 0->1 follows b 1->2.
    #[test]
    fn following_on_a_line() {
        let t = Tiny::graph(3, &[(0, 1), (1, 2)], &[(0, 1), (1, 2)]);
        expect(&t, Model::Standard, Some(2), Some(1));
        expect(&t, Model::Pebble, Some(3), Some(2));
    }

    /// Corridor 0-1-2-3 with pocket 4 at 2. b starts on its goal 2 and must step into
    /// the pocket to let a (0 -> 3) pass, so b costs its return time, not 0.
    /// Standard: a at 2 at t2; b leaves at t2 (a follows) and returns at t3 (b follows
    /// a): 3 + 3. Pebble: b may re-enter 2 only one step after a left it at t3: 3 + 4.
    #[test]
    fn agent_leaves_its_goal_to_let_another_pass() {
        let t = Tiny::graph(5, &[(0, 1), (1, 2), (2, 3), (2, 4)], &[(0, 3), (2, 2)]);
        expect(&t, Model::Standard, Some(6), Some(3));
        expect(&t, Model::Pebble, Some(7), Some(4));
        let plan = optimal_soc_plan(&t, Model::Standard).unwrap();
        assert_eq!(plan[1][3], 2);
        assert_ne!(plan[1][2], 2, "b is out of a's way at t2: {plan:?}");
    }

    /// Path 0-1-2-3, a: 1 -> 2, b: 0 -> 3: b would have to pass a on a path.
    #[test]
    fn agents_cannot_pass_on_a_path() {
        let t = Tiny::graph(4, &[(0, 1), (1, 2), (2, 3)], &[(1, 2), (0, 3)]);
        for m in MODELS {
            expect(&t, m, None, None);
        }
    }

    /// Star with centre 0 and leaves 1, 2, 3: a: 1 -> 0, b: 2 -> 3 crosses a's goal.
    /// a can't arrive for good before b has passed (b is at 0 at t >= 1).
    /// Standard: b 0 at t1, 3 at t2; a follows into 0 at t2: 2 + 2.
    /// Pebble: a may enter 0 only at t3, after it was empty at t2: 3 + 2.
    #[test]
    fn crossing_anothers_goal() {
        let t = Tiny::graph(4, &[(0, 1), (0, 2), (0, 3)], &[(1, 0), (2, 3)]);
        expect(&t, Model::Standard, Some(4), Some(2));
        expect(&t, Model::Pebble, Some(5), Some(3));
    }

    #[test]
    fn path_cost_is_the_last_arrival() {
        assert_eq!(path_cost(&[4]), 0);
        assert_eq!(path_cost(&[4, 4, 4]), 0);
        assert_eq!(path_cost(&[4, 5, 4, 4]), 2);
        assert_eq!(path_cost(&[1, 4, 5, 4]), 3);
        assert_eq!(plan_soc(&[vec![1, 4, 5, 4], vec![2, 2, 2, 2]]), 3);
        assert_eq!(plan_makespan(&[vec![1, 4, 4, 4], vec![3, 2, 0, 0]]), 2);
    }

    #[test]
    fn checker_rejects_each_conflict() {
        let line = Tiny::graph(3, &[(0, 1), (1, 2)], &[(0, 1), (1, 2)]);
        let follow = [vec![0, 1], vec![1, 2]];
        assert!(check_plan(&line, Model::Standard, &follow).is_ok());
        assert!(check_plan(&line, Model::Pebble, &follow).unwrap_err().contains("occupied"));
        let swap = Tiny::graph(3, &[(0, 1), (1, 2)], &[(0, 1), (1, 0)]);
        assert!(check_plan(&swap, Model::Standard, &[vec![0, 1], vec![1, 0]]).unwrap_err().contains("swap"));
        let meet = Tiny::graph(3, &[(0, 1), (1, 2)], &[(0, 1), (2, 2)]);
        let collide = [vec![0, 1, 1], vec![2, 1, 2]];
        assert!(check_plan(&meet, Model::Standard, &collide).unwrap_err().contains("both at 1"));
        assert!(check_plan(&meet, Model::Standard, &[vec![0, 2], vec![2, 2]]).is_err(), "jump");
        assert!(check_plan(&meet, Model::Standard, &[vec![0, 0], vec![2, 2]]).is_err(), "not at goal");
        assert!(check_plan(&meet, Model::Standard, &[vec![0, 1], vec![2]]).is_err(), "ragged");
    }

    #[test]
    fn grid_numbering_edges_and_writers() {
        // . . @
        // . . .
        let t = Tiny::from_rows(&["..@", "..."], &[((0, 0), (2, 1)), ((1, 1), (0, 0))]);
        assert_eq!(t.n, 5);
        assert_eq!(t.edges, vec![(0, 1), (0, 2), (1, 3), (2, 3), (3, 4)]);
        assert_eq!((t.starts.clone(), t.goals.clone()), (vec![0, 3], vec![4, 0]));
        assert_eq!(t.cell_of(4), Some((2, 1)));
        assert_eq!(t.vertex_at(2, 0), None);
        let (map, scen) = to_movingai(&t).unwrap();
        assert_eq!(map, "type octile\nheight 2\nwidth 3\nmap\n..@\n...\n");
        assert_eq!(scen, "version 1\n0\ttiny.map\t3\t2\t0\t0\t2\t1\t0\n0\ttiny.map\t3\t2\t1\t1\t0\t0\t0\n");
        assert_eq!(
            to_json(&t),
            r#"{"vertices":5,"edges":[[0,1],[0,2],[1,3],[2,3],[3,4]],"agents":[{"start":0,"goal":4},{"start":3,"goal":0}]}"#
        );
        assert_eq!(to_movingai(&Tiny::graph(2, &[(0, 1)], &[(0, 1)])), None);
    }

    #[test]
    fn random_instances_are_deterministic_and_well_formed() {
        let a: Vec<String> = random_instances(7, 300).iter().map(to_json).collect();
        let b: Vec<String> = random_instances(7, 300).iter().map(to_json).collect();
        assert_eq!(a, b);
        assert_ne!(a, random_instances(8, 300).iter().map(to_json).collect::<Vec<_>>());
        let list = random_instances(7, 300);
        for t in &list {
            check_tiny(t);
            let k = t.agents();
            assert!((2..=4).contains(&k) && t.n > k);
            assert!((t.n + 1).pow(k as u32) <= MAX_JOINT_STATES);
            if let Some((w, h, passable)) = &t.grid {
                assert!((2..=4).contains(w) && (2..=4).contains(h));
                // Edges are exactly the pairs of passable cells at Manhattan distance 1.
                let cells: Vec<(usize, usize)> = (0..t.n).map(|v| t.cell_of(v).unwrap()).collect();
                assert_eq!(cells.len(), passable.iter().filter(|&&p| p).count());
                let mut expected = Vec::new();
                for u in 0..t.n {
                    for v in u + 1..t.n {
                        let (a, b) = (cells[u], cells[v]);
                        if a.0.abs_diff(b.0) + a.1.abs_diff(b.1) == 1 {
                            expected.push((u, v));
                        }
                    }
                }
                let mut edges = t.edges.clone();
                edges.sort_unstable();
                assert_eq!(edges, expected);
            } else {
                assert!((4..=8).contains(&t.n));
            }
        }
        // The mix has every kind of instance.
        assert!(list.iter().any(|t| t.grid.is_some()) && list.iter().any(|t| t.grid.is_none()));
        for k in 2..=4 {
            assert!(list.iter().any(|t| t.agents() == k), "no instance with {k} agents");
        }
    }

    /// Brute force straight from the definitions, sharing nothing with the searches:
    /// the cheapest SoC (by [`plan_soc`]) over all plans of exactly `horizon` steps
    /// accepted by [`check_step`], among those costing at most `limit`. Depth-first
    /// over joint trajectories, pruned by a lower bound on each agent's final arrival.
    fn brute_force_soc(t: &Tiny, m: Model, horizon: usize, limit: u64) -> Option<u64> {
        let dist: Vec<Vec<Option<u64>>> = (0..t.n).map(|v| distances(t, v)).collect();
        let mut plan: Vec<Vec<usize>> = t.starts.iter().map(|&s| vec![s]).collect();
        let mut best = None;
        brute_force_dfs(t, m, horizon, limit, &dist, &mut plan, &mut best);
        best
    }

    fn brute_force_dfs(
        t: &Tiny,
        m: Model,
        horizon: usize,
        limit: u64,
        dist: &[Vec<Option<u64>>],
        plan: &mut Vec<Vec<usize>>,
        best: &mut Option<u64>,
    ) {
        let now = plan[0].len() - 1;
        // An agent at its goal costs at least its last arrival so far, any other one
        // at least now plus its distance to the goal.
        let mut bound = 0;
        for (i, path) in plan.iter().enumerate() {
            let here = *path.last().unwrap();
            bound += if here == t.goals[i] {
                path_cost(path)
            } else {
                match dist[here][t.goals[i]] {
                    Some(d) if now as u64 + d <= horizon as u64 => now as u64 + d,
                    _ => return,
                }
            };
        }
        if bound > best.map_or(limit, |b| b.min(limit)) {
            return;
        }
        if now == horizon {
            // All agents are at their goals here (the bound said so).
            check_plan(t, m, plan).unwrap();
            *best = Some(plan_soc(plan));
            return;
        }
        let before: Vec<usize> = plan.iter().map(|p| *p.last().unwrap()).collect();
        // Every combination of "wait or any neighbour" per agent, filtered by check_step.
        let options: Vec<Vec<usize>> = before
            .iter()
            .map(|&u| {
                (0..t.n)
                    .filter(|&v| v == u || t.edges.contains(&(u, v)) || t.edges.contains(&(v, u)))
                    .collect()
            })
            .collect();
        let mut choice = vec![0; before.len()];
        loop {
            let after: Vec<usize> = choice.iter().zip(&options).map(|(&c, o)| o[c]).collect();
            if check_step(t, m, &before, &after).is_ok() {
                for (path, &v) in plan.iter_mut().zip(&after) {
                    path.push(v);
                }
                brute_force_dfs(t, m, horizon, limit, dist, plan, best);
                for path in plan.iter_mut() {
                    path.pop();
                }
            }
            // Next combination, like an odometer.
            let mut i = 0;
            while i < choice.len() && choice[i] + 1 == options[i].len() {
                choice[i] = 0;
                i += 1;
            }
            if i == choice.len() {
                break;
            }
            choice[i] += 1;
        }
    }

    /// On small random instances the Dijkstra optimum is exactly the brute-force
    /// optimum: a plan of that cost exists and none cheaper. Plans costing `S` have a
    /// makespan of at most `S`, so searching horizon `S` (longer plans padded by
    /// waiting at the goals) covers them all.
    #[test]
    fn soc_matches_brute_force_on_small_instances() {
        let mut checked = 0;
        for t in random_instances(99, 400).into_iter().filter(|t| t.agents() <= 3 && t.n <= 6) {
            for m in MODELS {
                let Some(soc) = optimal_soc(&t, m) else { continue };
                if soc > 9 {
                    continue;
                }
                assert_eq!(brute_force_soc(&t, m, soc as usize, soc), Some(soc), "{m:?} {t:?}");
                let makespan = optimal_makespan(&t, m).unwrap() as usize;
                if makespan > 0 {
                    assert_eq!(brute_force_soc(&t, m, makespan - 1, u64::MAX), None, "{m:?} {t:?}");
                }
                checked += 1;
            }
        }
        eprintln!("reference: {checked} optima checked by brute force");
        assert!(checked > 100, "{checked}");
    }

    /// The consistency properties of the optima on random instances.
    #[test]
    fn optima_are_consistent_on_random_instances() {
        let (mut unsolvable, mut pebble_only_harder, mut pebble_unsolvable) = (0, 0, 0);
        for t in random_instances(2024, 200) {
            let lower: Option<Vec<u64>> =
                (0..t.agents()).map(|i| distances(&t, t.starts[i])[t.goals[i]]).collect();
            let mut socs = Vec::new();
            for m in MODELS {
                let soc = optimal_soc(&t, m);
                let makespan = optimal_makespan(&t, m);
                let plan = optimal_soc_plan(&t, m);
                socs.push(soc);
                assert_eq!(soc.is_some(), makespan.is_some(), "{m:?} {t:?}");
                assert_eq!(soc.is_some(), plan.is_some(), "{m:?} {t:?}");
                let (Some(soc), Some(makespan), Some(plan)) = (soc, makespan, plan) else {
                    continue;
                };
                check_plan(&t, m, &plan).unwrap_or_else(|e| panic!("{m:?} {t:?} {plan:?}: {e}"));
                assert_eq!(plan_soc(&plan), soc, "{m:?} {t:?} {plan:?}");
                assert_eq!(plan_makespan(&plan), plan[0].len() as u64 - 1, "horizon is the plan's makespan");
                assert!(makespan <= plan_makespan(&plan), "{m:?} {t:?}");
                let lower = lower.as_ref().expect("solvable implies every goal reachable");
                assert!(soc >= lower.iter().sum::<u64>(), "{m:?} {t:?}");
                assert!(makespan >= *lower.iter().max().unwrap(), "{m:?} {t:?}");
            }
            // Pebble forbids more than standard.
            match (socs[0], socs[1]) {
                (None, None) => unsolvable += 1,
                (Some(_), None) => pebble_unsolvable += 1,
                (Some(s), Some(p)) => {
                    assert!(p >= s, "{t:?}");
                    pebble_only_harder += usize::from(p > s);
                }
                (None, Some(_)) => panic!("pebble solvable but standard not: {t:?}"),
            }
        }
        assert!(unsolvable > 0 && pebble_only_harder > 0, "{unsolvable} {pebble_only_harder}");
        eprintln!(
            "reference: {unsolvable} unsolvable, {pebble_unsolvable} pebble-only unsolvable, \
             {pebble_only_harder} costlier in pebble"
        );
    }
}
