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
//! - PIBT (module `pibt`) completes each successor configuration, steered by each
//!   agent's space-use path (module `space_use`); of `PIBT_TRIES` runs, the one that
//!   costs least (its step plus the distance to go) is kept.
//! - A configuration reached again from another adds that edge, and every node a
//!   cheaper way now reaches takes it (LaCAM*'s rewiring, `Nodes::rewrite`), so the plan
//!   backed up from the goal is the cheapest the search knows. Under [`Model::Pebble`] PIBT never
//!   pushes; the constraint trees keep the search complete. Every generated transition
//!   is checked against the model.
//!
//! Memory is linear in explored configurations: 8 bytes per agent per configuration
//! (its vertices and priorities) plus the popped part of its constraint tree (12 bytes
//! per constraint node).

use super::pibt::Pibt;
use super::NONE;
use crate::distances::Distances;
use crate::graph::{Graph, Vertex};
use crate::instance::Instance;
use crate::model::Model;
use crate::rng::Rng;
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

/// How often a revisit restarts from the initial configuration instead of re-pushing the
/// revisited one (LaCAM3's random insertion at its default rate, 0.1%: it shakes the
/// search out of a region it keeps returning to, and the stack still holds every
/// unfinished configuration). At 10% a maze's first plan took 2,400 configurations
/// where 370 do.
const RESTART_PER_MILLE: usize = 1;

/// The same once the search goes round in circles (more revisits than configurations):
/// LaCAM's own 10%, which crowded grids need.
const LOOPING_RESTART_PER_MILLE: usize = 100;

/// PIBT runs per expansion, their random ties apart; the successor with the least
/// [`step_cost`] plus [`to_go`] is kept (LaCAM3's "Monte-Carlo configuration generation").
/// One run gave first plans 3-14% dearer than LaCAM3's on crowded maps; ten, within a few
/// percent (docs/engine.md).
const PIBT_TRIES: usize = 10;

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
    let mut pibt = Pibt::new(&instance.graph, tables.clone(), goals.clone(), model, rng.next_u64());
    let space_use = super::space_use::paths(&instance.graph, &tables, &starts, &goals, rng.next_u64());
    for (a, path) in space_use.iter().enumerate() {
        pibt.prefer[a].extend(path.windows(2).map(|w| (w[0], w[1])));
    }
    let mut nodes = Nodes::new(n);
    nodes.add(&starts, None, &tables, &goals);
    let mut stack: Vec<u32> = vec![0];
    let mut successor: Vec<Vertex> = vec![NONE; n];
    let mut trial: Vec<Vertex> = vec![NONE; n];
    // Steps that found no new configuration, and whether the search went round in circles.
    let (mut revisits, mut looping) = (0u64, false);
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
        // The best of a few PIBT runs (their random ties differ): the successor with the
        // least step cost plus distance to go, as LaCAM3 keeps the best of its PIBTs, while
        // the search finds new configurations; once more of its steps find none (a crowded
        // instance, where greedy steps go round in circles), one random run a step and
        // restarts at LaCAM's own rate shake it out, for the rest of the search.
        looping = looping || revisits > nodes.len() as u64 + 1000;
        let tries = if looping { 1 } else { PIBT_TRIES };
        let mut best = u64::MAX;
        for _ in 0..tries {
            if pibt.generate(nodes.config(h), &nodes.order, &constraints, &mut trial) {
                let f = step_cost(nodes.config(h), &trial, &goals) + to_go(&trial, &tables);
                if f < best {
                    best = f;
                    std::mem::swap(&mut successor, &mut trial);
                }
            }
        }
        if best == u64::MAX {
            // A constraint no run could complete: as good as going round.
            revisits += 1;
            continue;
        }
        if let Some(k) = nodes.find(&successor) {
            revisits += 1;
            nodes.rewrite(h, k, &goals);
            let per_mille = if looping { LOOPING_RESTART_PER_MILLE } else { RESTART_PER_MILLE };
            let restart = rng.below(1000) < per_mille;
            stack.push(if restart { 0 } else { k });
            continue;
        }
        let k = nodes.add(&successor, Some(h), &tables, &goals);
        if successor == goals {
            return Found::Plan(nodes.paths_to(k, &goals));
        }
        stack.push(k);
    }
}

/// Returns the cost of the step `from` -> `to`: the agents not at their goal in either.
fn step_cost(from: &[Vertex], to: &[Vertex], goals: &[Vertex]) -> u64 {
    from.iter().zip(to).zip(goals).filter(|((&f, &t), &g)| f != g || t != g).count() as u64
}

/// Returns the sum of the agents' distances to their goals from `config`.
fn to_go(config: &[Vertex], tables: &[&[u32]]) -> u64 {
    config.iter().zip(tables).map(|(&v, table)| u64::from(table[v as usize])).sum()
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
    /// The cost of the cheapest known way from the initial configuration (sum of step
    /// costs along the parents).
    g: Vec<u64>,
    /// The known successors of each node (the edges rewiring follows).
    successors: Vec<Vec<u32>>,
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
            g: Vec::new(),
            successors: Vec::new(),
            trees: Vec::new(),
            by_hash: FxHashMap::default(),
        }
    }

    /// Returns the number of configurations explored.
    fn len(&self) -> usize {
        self.parents.len()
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
    fn add(&mut self, config: &[Vertex], parent: Option<usize>, tables: &[&[u32]], goals: &[Vertex]) -> u32 {
        let n = self.n;
        let k = self.parents.len();
        let g = parent.map_or(0, |p| self.g[p] + step_cost(self.config(p), config, goals));
        if let Some(p) = parent {
            self.successors[p].push(k as u32);
        }
        self.g.push(g);
        self.successors.push(Vec::new());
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

    /// Notes that `to` (known) is a successor of `from`, and moves every node a cheaper way
    /// now reaches to it (its parent, its cost), as LaCAM* does: the path the search backs
    /// up from the goal is the cheapest known when it gets there.
    fn rewrite(&mut self, from: usize, to: u32, goals: &[Vertex]) {
        if !self.successors[from].contains(&to) {
            self.successors[from].push(to);
        }
        let mut queue = std::collections::VecDeque::from([from as u32]);
        while let Some(a) = queue.pop_front() {
            let a = a as usize;
            for i in 0..self.successors[a].len() {
                let b = self.successors[a][i] as usize;
                let g = self.g[a] + step_cost(self.config(a), self.config(b), goals);
                if g < self.g[b] {
                    self.g[b] = g;
                    self.parents[b] = a as u32;
                    queue.push_back(b as u32);
                }
            }
        }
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
                let j = rng.below(i + 1);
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
