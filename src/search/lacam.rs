//! A constructive planner: LaCAM's configuration search with PIBT as its successor
//! generator, for a first plan on instances far past the SAT engine's frontier.
//!
//! This module owns [`solve`] and its answer [`Found`]. The ideas follow Okumura's
//! papers (LaCAM, AAAI 2023; Improving LaCAM, IJCAI 2023; PIBT, AIJ 2022); the code is
//! written here:
//!
//! - The high level is a depth-first search over configurations (one vertex per agent).
//!   Each explored configuration is stored once, flat, with its parent and its agents'
//!   priorities (the order they give is recomputed for the node being expanded); a hash
//!   of the configuration finds it again.
//! - Each configuration owns a lazy breadth-first tree of low-level constraints: a node at
//!   depth d fixes the next vertex of the d agents first in that configuration's order.
//!   Every expansion pops one constraint node, lets PIBT complete the successor
//!   configuration around it, and pushes the result (a configuration seen before is
//!   pushed again). A configuration leaves the stack when its tree is exhausted; the tree
//!   at full depth enumerates every successor, so an empty stack proves that no plan
//!   exists.
//! - PIBT moves agents in priority order towards their goals, each trying first the next
//!   vertex of its space-use path (module `scatter`), then the others by distance
//!   (random ties); an agent that needs a vertex another agent holds lends it its
//!   priority (inheritance). Priorities grow each step an agent is away from its goal.
//!   The swap technique of LaCAM2/3 detects two agents that must pass each other in a
//!   corridor, reverses the first one's preference and pulls the other behind it.
//! - Under [`Model::Pebble`] an agent may not enter a vertex that is occupied now, so
//!   PIBT there never pushes (inheritance relies on following); the constraint trees keep
//!   the search complete. Every generated transition is checked against the model.
//!
//! Memory is linear in explored configurations: 8 bytes per agent per configuration
//! (its vertices and priorities) plus the popped part of its constraint tree (12 bytes
//! per constraint node).

use crate::distances::Distances;
use crate::graph::{Graph, Vertex};
use crate::instance::Instance;
use crate::model::Model;
use rustc_hash::FxHashMap;

/// What the configuration search ended with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Found {
    /// Each agent's path, t = 0 ..= its last arrival at its goal (trailing goal steps
    /// trimmed; an agent that starts at its goal and never leaves has the one-vertex path).
    Plan(Vec<Vec<Vertex>>),
    /// The search space is exhausted: no plan exists (a proof).
    Unsolvable,
    /// `stop()` said so before either.
    Stopped,
}

/// "No agent" / "no vertex" / "no node" in the flat tables below.
const NONE: u32 = u32::MAX;

/// How often a revisit restarts from the initial configuration instead of re-pushing the
/// revisited one (LaCAM3's random insertion: it shakes the search out of a region it
/// keeps returning to, and the stack still holds every unfinished configuration).
const RESTART_PER_MILLE: u64 = 100;

/// Searches for a plan of `instance` under `model`.
///
/// `dist` gives each agent's BFS distance table to its goal
/// ([`Distances::to_goal`]). `stop` is polled at every expansion of the search (it
/// must be cheap). `seed` makes runs reproducible: equal inputs and seeds give equal
/// answers.
pub fn solve(
    instance: &Instance,
    dist: &Distances,
    model: Model,
    seed: u64,
    stop: &dyn Fn() -> bool,
) -> Found {
    let n = instance.agents.len();
    let starts: Vec<Vertex> = instance.agents.iter().map(|a| a.start).collect();
    let goals: Vec<Vertex> = instance.agents.iter().map(|a| a.goal).collect();
    if starts == goals {
        return Found::Plan(starts.iter().map(|&v| vec![v]).collect());
    }
    let tables: Vec<&[u32]> = (0..n).map(|a| dist.to_goal(a)).collect();
    let mut rng = Rng::new(seed);
    let mut pibt = Pibt::new(&instance.graph, tables.clone(), goals.clone(), model, rng.next());
    for (a, path) in super::scatter::paths(&instance.graph, &tables, &starts, &goals, seed).iter().enumerate()
    {
        pibt.prefer[a].extend(path.windows(2).map(|w| (w[0], w[1])));
    }
    let mut nodes = Nodes::new(n);
    nodes.add(&starts, None, &tables);
    let mut stack: Vec<u32> = vec![0];
    let mut successor: Vec<Vertex> = vec![NONE; n];
    let mut constraints: Vec<(u32, Vertex)> = Vec::new();
    loop {
        if stop() {
            return Found::Stopped;
        }
        let Some(&h) = stack.last() else {
            return Found::Unsolvable;
        };
        let h = h as usize;
        nodes.focus(h);
        let Some(leaf) = nodes.next_constraint(h, &instance.graph, &mut rng) else {
            stack.pop();
            continue;
        };
        nodes.constraints_of(h, leaf, &mut constraints);
        if !pibt.generate(nodes.config(h), &nodes.order, &constraints, &mut successor) {
            continue;
        }
        if let Some(k) = nodes.find(&successor) {
            let restart = rng.next() % 1000 < RESTART_PER_MILLE;
            stack.push(if restart { 0 } else { k });
            continue;
        }
        let k = nodes.add(&successor, Some(h), &tables);
        if successor == goals {
            return Found::Plan(nodes.paths_to(k, &goals));
        }
        stack.push(k);
    }
}

/// splitmix64: small, fast and good enough for tie-breaking.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x6a09_e667_f3bc_c908)
    }

    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

/// One node of a configuration's constraint tree: its parent's index in the same tree,
/// the vertex it fixes, and its depth (how many agents it fixes, counting its ancestors).
#[derive(Clone, Copy)]
struct Constraint {
    parent: u32,
    vertex: Vertex,
    depth: u32,
}

/// A configuration's constraint tree, breadth first. Nodes are popped in creation order,
/// so the node list is its own queue: `head` is the next to pop. Entry 0 is the root (no
/// constraint), created at the first pop.
#[derive(Default)]
struct Tree {
    nodes: Vec<Constraint>,
    head: usize,
}

/// Every explored configuration, in flat tables indexed by node id.
struct Nodes {
    n: usize,
    configs: Vec<Vertex>,
    priorities: Vec<f32>,
    /// The agent order of node `order_of` (priorities, highest first). It is recomputed
    /// when the search moves to another node rather than stored per node: that saves a
    /// third of the memory, and the depth-first search mostly stays on one node.
    order: Vec<u32>,
    order_of: u32,
    parents: Vec<u32>,
    /// The next node whose configuration has the same hash (a chain ending in NONE).
    same_hash: Vec<u32>,
    trees: Vec<Tree>,
    by_hash: FxHashMap<u64, u32>,
}

impl Nodes {
    fn new(n: usize) -> Nodes {
        Nodes {
            n,
            configs: Vec::new(),
            priorities: Vec::new(),
            order: (0..n as u32).collect(),
            order_of: NONE,
            parents: Vec::new(),
            same_hash: Vec::new(),
            trees: Vec::new(),
            by_hash: FxHashMap::default(),
        }
    }

    fn config(&self, k: usize) -> &[Vertex] {
        &self.configs[k * self.n..(k + 1) * self.n]
    }

    /// Makes `order` node `k`'s agent order.
    fn focus(&mut self, k: usize) {
        if self.order_of == k as u32 {
            return;
        }
        let prio = &self.priorities[k * self.n..(k + 1) * self.n];
        // A stable sort from the identity, so equal priorities keep index order and the order
        // of a node is the same each time it is computed.
        self.order.clear();
        self.order.extend(0..self.n as u32);
        self.order.sort_by(|&i, &j| prio[j as usize].total_cmp(&prio[i as usize]));
        self.order_of = k as u32;
    }

    fn hash(config: &[Vertex]) -> u64 {
        let mut h: u64 = 0x243f_6a88_85a3_08d3;
        for &v in config {
            h = (h.rotate_left(5) ^ u64::from(v)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        }
        h ^ (h >> 29)
    }

    /// Returns the node holding `config`, if it was explored.
    fn find(&self, config: &[Vertex]) -> Option<u32> {
        let mut k = *self.by_hash.get(&Self::hash(config))?;
        while k != NONE {
            if self.config(k as usize) == config {
                return Some(k);
            }
            k = self.same_hash[k as usize];
        }
        None
    }

    /// Stores `config` (not explored before) as a child of `parent` and returns its id.
    fn add(&mut self, config: &[Vertex], parent: Option<usize>, tables: &[&[u32]]) -> u32 {
        let n = self.n;
        let k = self.parents.len();
        self.configs.extend_from_slice(config);
        // Dynamic priorities (PIBT): an agent away from its goal gains one each step, one at
        // its goal drops back to its tie-breaking fraction; the first one is d/(big) so
        // farther agents go first.
        for (a, &v) in config.iter().enumerate() {
            let p = match parent {
                None => tables[a][v as usize] as f32 / 1.0e6,
                Some(p) => {
                    let old = self.priorities[p * n + a];
                    if tables[a][v as usize] == 0 {
                        old - old.floor()
                    } else {
                        old + 1.0
                    }
                }
            };
            self.priorities.push(p);
        }
        self.parents.push(parent.map_or(NONE, |p| p as u32));
        let id = k as u32;
        let previous = self.by_hash.insert(Self::hash(config), id);
        self.same_hash.push(previous.unwrap_or(NONE));
        self.trees.push(Tree::default());
        id
    }

    /// Pops the next node of `k`'s constraint tree (expanding it one level lazily), or
    /// `None` when the tree is exhausted. `k` must be the focused node.
    fn next_constraint(&mut self, k: usize, graph: &Graph, rng: &mut Rng) -> Option<usize> {
        let n = self.n;
        let tree = &mut self.trees[k];
        if tree.nodes.is_empty() && tree.head == 0 {
            tree.nodes.push(Constraint { parent: NONE, vertex: NONE, depth: 0 });
        }
        let index = tree.head;
        let Some(&node) = tree.nodes.get(index) else {
            // Exhausted: a revisit may push this node again, but its tree stays empty, so its
            // memory can go (head > 0 keeps the root from being made again).
            tree.nodes = Vec::new();
            return None;
        };
        tree.head += 1;
        let depth = node.depth as usize;
        if depth < n {
            let agent = self.order[depth] as usize;
            let here = self.configs[k * n + agent];
            let first = tree.nodes.len();
            for &u in graph.neighbors(here).iter().chain(std::iter::once(&here)) {
                tree.nodes.push(Constraint { parent: index as u32, vertex: u, depth: node.depth + 1 });
            }
            // Random order among siblings, as LaCAM3 does, so that no direction is favoured.
            let siblings = &mut tree.nodes[first..];
            for i in (1..siblings.len()).rev() {
                let j = (rng.next() % (i as u64 + 1)) as usize;
                siblings.swap(i, j);
            }
        }
        Some(index)
    }

    /// Writes the (agent, vertex) pairs fixed by node `leaf` of `k`'s tree into `out`;
    /// `k` must be the focused node.
    fn constraints_of(&self, k: usize, leaf: usize, out: &mut Vec<(u32, Vertex)>) {
        out.clear();
        let tree = &self.trees[k];
        let order = &self.order;
        let mut i = leaf;
        while let Some(c) = tree.nodes.get(i) {
            if c.depth == 0 {
                break;
            }
            out.push((order[c.depth as usize - 1], c.vertex));
            i = c.parent as usize;
        }
    }

    /// Returns every agent's path from the initial configuration to node `k`'s, each cut
    /// after its last arrival at its goal.
    fn paths_to(&self, k: u32, goals: &[Vertex]) -> Vec<Vec<Vertex>> {
        let mut chain = Vec::new();
        let mut at = k;
        while at != NONE {
            chain.push(at as usize);
            at = self.parents[at as usize];
        }
        chain.reverse();
        (0..self.n)
            .map(|a| {
                let last_away = chain.iter().rposition(|&c| self.configs[c * self.n + a] != goals[a]);
                let len = last_away.map_or(1, |t| t + 2).min(chain.len());
                chain[..len].iter().map(|&c| self.configs[c * self.n + a]).collect()
            })
            .collect()
    }
}

/// PIBT as a successor generator: given a configuration, an order and constraints on
/// some agents' next vertices, completes the next configuration or fails.
struct Pibt<'a> {
    graph: &'a Graph,
    dist: Vec<&'a [u32]>,
    goals: Vec<Vertex>,
    pebble: bool,
    swap: bool,
    rng: Rng,
    /// Per vertex: the agent on it now, or NONE.
    now_occupant: Vec<u32>,
    /// Per vertex: the agent reserving it next, or NONE.
    next_occupant: Vec<u32>,
    /// Vertices written in `next_occupant`, to reset them.
    touched: Vec<Vertex>,
    now: Vec<Vertex>,
    next: Vec<Vertex>,
    /// Candidate stack shared by the recursion: (sort key, vertex).
    candidates: Vec<(u64, Vertex)>,
    /// Per agent, the next vertex its space-use path (module `scatter`) takes from a
    /// vertex: tried first.
    prefer: Vec<FxHashMap<Vertex, Vertex>>,
}

impl<'a> Pibt<'a> {
    fn new(graph: &'a Graph, dist: Vec<&'a [u32]>, goals: Vec<Vertex>, model: Model, seed: u64) -> Pibt<'a> {
        let v = graph.num_vertices();
        let n = goals.len();
        Pibt {
            graph,
            dist,
            goals,
            pebble: model == Model::Pebble,
            swap: model == Model::Standard,
            rng: Rng::new(seed),
            now_occupant: vec![NONE; v],
            next_occupant: vec![NONE; v],
            touched: Vec::new(),
            now: vec![NONE; n],
            next: vec![NONE; n],
            candidates: Vec::new(),
            prefer: vec![FxHashMap::default(); n],
        }
    }

    /// Completes the successor of `from` under `constraints` into `out`; false when
    /// the constraints conflict or PIBT cannot place every agent.
    fn generate(
        &mut self,
        from: &[Vertex],
        order: &[u32],
        constraints: &[(u32, Vertex)],
        out: &mut [Vertex],
    ) -> bool {
        self.now.copy_from_slice(from);
        self.next.fill(NONE);
        for (a, &v) in from.iter().enumerate() {
            self.now_occupant[v as usize] = a as u32;
        }
        let ok = self.place(order, constraints) && self.transition_is_valid();
        if ok {
            out.copy_from_slice(&self.next);
        }
        for &v in from {
            self.now_occupant[v as usize] = NONE;
        }
        for &v in &self.touched {
            self.next_occupant[v as usize] = NONE;
        }
        self.touched.clear();
        ok
    }

    fn reserve(&mut self, v: Vertex, a: usize) {
        self.next_occupant[v as usize] = a as u32;
        self.next[a] = v;
        self.touched.push(v);
    }

    fn place(&mut self, order: &[u32], constraints: &[(u32, Vertex)]) -> bool {
        for &(a, v) in constraints {
            if self.next_occupant[v as usize] != NONE {
                return false;
            }
            self.reserve(v, a as usize);
        }
        // Constraints are applied all at once, then checked for swaps and (Pebble) entries
        // into occupied vertices, so their order does not matter.
        for &(a, v) in constraints {
            let a = a as usize;
            let j = self.now_occupant[v as usize];
            if j != NONE && j as usize != a && (self.pebble || self.next[j as usize] == self.now[a]) {
                return false;
            }
        }
        for &a in order {
            let a = a as usize;
            if self.next[a] != NONE {
                continue;
            }
            if self.pebble {
                // Staying is always possible there (nobody enters an occupied vertex).
                self.pibt_pebble(a, false);
            } else if !self.pibt(a) {
                return false;
            }
        }
        true
    }

    /// The generator's output checked against the model, independently of how it was
    /// built: one agent per vertex, no swap, and (Pebble) no entry into a vertex occupied now.
    fn transition_is_valid(&self) -> bool {
        for (a, (&from, &to)) in self.now.iter().zip(&self.next).enumerate() {
            if to == NONE || self.next_occupant[to as usize] != a as u32 {
                return false;
            }
            if from == to {
                continue;
            }
            if !self.graph.neighbors(from).contains(&to) {
                return false;
            }
            let j = self.now_occupant[to as usize];
            if j != NONE && (self.pebble || self.next[j as usize] == from) {
                return false;
            }
        }
        true
    }

    /// Plans agent `i`'s next vertex with priority inheritance; false when it had to stay
    /// (its vertex is then reserved for it, which a caller above may have wanted).
    fn pibt(&mut self, i: usize) -> bool {
        let from = self.now[i];
        let base = self.candidates.len();
        let end = self.push_candidates(i, from);
        let mut partner = NONE;
        if self.swap {
            partner = self.swap_partner(i, self.candidates[base].1);
            if partner != NONE {
                self.candidates[base..end].reverse();
            }
        }
        for k in base..end {
            let u = self.candidates[k].1;
            if self.next_occupant[u as usize] != NONE {
                continue;
            }
            let j = self.now_occupant[u as usize];
            let other = j != NONE && j as usize != i;
            if other && (self.pebble || self.next[j as usize] == from) {
                continue;
            }
            self.reserve(u, i);
            if other && self.next[j as usize] == NONE && !self.pibt(j as usize) {
                continue;
            }
            if k == base && partner != NONE {
                self.pull(partner as usize, from);
            }
            self.candidates.truncate(base);
            return true;
        }
        self.reserve(from, i);
        self.candidates.truncate(base);
        false
    }

    /// Sorts agent `i`'s candidates (its neighbours and its own vertex) by distance to its
    /// goal, ties at random, pushed on the candidate stack from `base`; returns the end.
    fn push_candidates(&mut self, i: usize, from: Vertex) -> usize {
        let table = self.dist[i];
        let base = self.candidates.len();
        let preferred = self.prefer[i].get(&from).copied();
        for &u in self.graph.neighbors(from).iter().chain(std::iter::once(&from)) {
            let key = if preferred == Some(u) {
                0
            } else {
                (u64::from(table[u as usize]) << 32) | (self.rng.next() >> 32)
            };
            self.candidates.push((key, u));
        }
        let end = self.candidates.len();
        self.candidates[base..end].sort_unstable_by_key(|c| c.0);
        end
    }

    /// PIBT under Pebble, where nobody may enter a vertex occupied now: an agent whose
    /// preferred vertex is held asks the holder to move away (lending its priority, as
    /// inheritance does) and waits one step for it; `pushed` agents do not count staying
    /// as a choice. Returns whether `i` moved or set its blocker moving.
    fn pibt_pebble(&mut self, i: usize, pushed: bool) -> bool {
        let from = self.now[i];
        let base = self.candidates.len();
        let end = self.push_candidates(i, from);
        // Decided to stay until something better is found, so no request comes back to i.
        self.reserve(from, i);
        let mut result = false;
        for k in base..end {
            let u = self.candidates[k].1;
            if u == from {
                if pushed {
                    continue;
                }
                result = true;
                break;
            }
            if self.next_occupant[u as usize] != NONE {
                continue;
            }
            let j = self.now_occupant[u as usize];
            if j == NONE {
                self.reserve(u, i);
                result = true;
                break;
            }
            if self.next[j as usize] == NONE && self.pibt_pebble(j as usize, true) {
                result = true;
                break;
            }
        }
        self.candidates.truncate(base);
        result
    }

    /// Moves `partner` into `into` (the vertex its swap mate just left) if it is still free.
    fn pull(&mut self, partner: usize, into: Vertex) {
        if self.next[partner] == NONE && self.next_occupant[into as usize] == NONE {
            self.reserve(into, partner);
        }
    }

    /// Returns the agent `i` should swap with (LaCAM2's swap technique), or NONE. Two
    /// cases: the agent on `i`'s preferred vertex must pass `i` in a corridor; or an agent
    /// behind `i` must pass it once `i` has moved ahead (clearing the way).
    fn swap_partner(&self, i: usize, best: Vertex) -> u32 {
        let here = self.now[i];
        let j = self.now_occupant[best as usize];
        if j != NONE
            && j as usize != i
            && self.next[j as usize] == NONE
            && self.swap_required(i, j as usize, here, best)
            && self.swap_possible(best, here)
        {
            return j;
        }
        if best != here {
            for &u in self.graph.neighbors(here) {
                let k = self.now_occupant[u as usize];
                if k != NONE
                    && self.now[k as usize] != best
                    && self.swap_required(k as usize, i, here, best)
                    && self.swap_possible(best, here)
                {
                    return k;
                }
            }
        }
        NONE
    }

    /// Counts the ways forward from `at` when coming from `back`, ignoring dead ends held
    /// by agents already at their goals; returns the count and one of them.
    fn ways_forward(&self, at: Vertex, back: Vertex) -> (usize, Vertex) {
        let mut count = 0;
        let mut way = NONE;
        for &u in self.graph.neighbors(at) {
            if u == back {
                continue;
            }
            let a = self.now_occupant[u as usize];
            if self.graph.neighbors(u).len() == 1 && a != NONE && self.goals[a as usize] == u {
                continue;
            }
            count += 1;
            way = u;
        }
        (count, way)
    }

    /// Whether `pusher` (at `pusher_at`) and `puller` (at `puller_at`, ahead of it) must
    /// exchange places: walking the corridor the pusher is heading down finds no room to
    /// pass before a dead end, and each wants to be where the other is.
    fn swap_required(&self, pusher: usize, puller: usize, pusher_at: Vertex, puller_at: Vertex) -> bool {
        let dp = self.dist[pusher];
        let dl = self.dist[puller];
        let (mut back, mut ahead) = (pusher_at, puller_at);
        // The walk goes strictly down the pusher's distances, so it ends; the bound only
        // guards against a broken table.
        for _ in 0..self.graph.num_vertices() {
            if dp[ahead as usize] >= dp[back as usize] {
                break;
            }
            let (count, way) = self.ways_forward(ahead, back);
            if count >= 2 {
                return false;
            }
            if count == 0 {
                break;
            }
            back = ahead;
            ahead = way;
        }
        dl[back as usize] < dl[ahead as usize]
            && (dp[back as usize] == 0 || dp[ahead as usize] < dp[back as usize])
    }

    /// Whether the puller can back out of the corridor from `puller_at` (away from
    /// `pusher_at`) to a vertex with room to let the pusher by.
    fn swap_possible(&self, pusher_at: Vertex, puller_at: Vertex) -> bool {
        let (mut back, mut ahead) = (pusher_at, puller_at);
        for _ in 0..self.graph.num_vertices() {
            if ahead == pusher_at {
                return false;
            }
            let (count, way) = self.ways_forward(ahead, back);
            if count >= 2 {
                return true;
            }
            if count == 0 {
                return false;
            }
            back = ahead;
            ahead = way;
        }
        false
    }
}
