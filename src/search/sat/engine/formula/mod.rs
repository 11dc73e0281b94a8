//! The formula of one group of agents, grown in place for an incremental solver.
//!
//! It is the MDD-SAT formula reorganised so that every step of the search only adds
//! clauses. A node (v, t) of agent a has the *level* t + d(v, g_a) - xi0(a): the
//! extra steps of the fastest walk through it, so the MDD of slack w is exactly the
//! nodes of level <= w with d(s_a, v) <= t. Nodes of level <= the agent's *width* are
//! real: they have a successor clause, take part in conflicts and are counted. Every
//! successor a real node names is created, and the ones above the width are *pending*:
//! an agent may go there, which ends its path (an escape), at the cost of its level.
//! A pending node is made real by widening, which only adds clauses, so the formula
//! of a smaller width is a relaxation of the one of a larger width, and any width is a
//! relaxation of the MDD-SAT formula F(mu, Delta') of the same bounds: UNSAT here is
//! UNSAT there, and a model without escapes is a plan of it.
//!
//! Cost variables c(a, t) (t >= xi0(a)) say "a is not done at t": it is off its goal
//! at t or later. c(a, t + 1) -> c(a, t); a node (v, t) off the goal implies c(a, t')
//! for t' = t + d(v, g_a) - 1 (it cannot be home before); a goal node may end the path
//! where c(a, t) is false (the agent stays from then on), and another agent at g_a at t
//! needs c(a, t). The window of slack w is the assumption -c(a, xi0(a) + w); the sum of
//! costs bound is an incremental counter over the cost variables ([`super::counter`]).
//!
//! Conflicts (vertex, swap, following) are written for real nodes at *active*
//! locations: all of them eagerly, or (lazy conflicts) only where a decoded plan had a
//! collision. A location activated later gets the clauses of the nodes already there.

mod avoid;
mod conflicts;

pub(crate) use avoid::{Avoid, Others};
pub(crate) use conflicts::Location;
use conflicts::{Edge, Place};

use super::FastMap;
use crate::amo::Amo;
use crate::cardinality::Cardinality;
use crate::cardinality::Counter;
use crate::cnf::Cnf;
use crate::distances::{Distances, UNREACHABLE};
use crate::graph::{Graph, Vertex};
use crate::instance::Instance;
use crate::model::Model;

/// A node's key: time and vertex.
fn key(t: u32, v: Vertex) -> u64 {
    (u64::from(t) << 32) | u64::from(v)
}

/// An edge's key for the step t -> t + 1: time and its two ends, low first.
fn edge_key(t: u32, u: Vertex, v: Vertex) -> u128 {
    let (lo, hi) = if u < v { (u, v) } else { (v, u) };
    (u128::from(t) << 64) | (u128::from(lo) << 32) | u128::from(hi)
}

/// Each agent's vertices on some start-goal walk, by d(s, v) + d(v, g) - xi0 (the
/// lowest level of a node at v), computed once per run and shared by every group the
/// agent is in.
pub(crate) struct Excess(Vec<std::cell::OnceCell<Vec<(u32, Vertex)>>>);

impl Excess {
    /// Returns an empty cache for `agents` agents.
    pub fn new(agents: usize) -> Excess {
        Excess((0..agents).map(|_| std::cell::OnceCell::new()).collect())
    }

    /// Returns agent `id`'s vertices sorted by excess.
    pub fn of(&self, dist: &Distances, id: usize) -> &[(u32, Vertex)] {
        self.0[id].get_or_init(|| {
            let (ds, dg) = (dist.from_start(id), dist.to_goal(id));
            let xi0 = dist.xi0_of(id);
            let mut list: Vec<(u32, Vertex)> = ds
                .iter()
                .zip(dg)
                .enumerate()
                .filter(|(_, (&s, &g))| s != UNREACHABLE && g != UNREACHABLE)
                .map(|(v, (&s, &g))| (s + g - xi0, v as Vertex))
                .collect();
            list.sort_unstable();
            list
        })
    }
}

/// Returns the vertices of `by_excess` (an agent's, [`Excess::of`]) within `cap` extra
/// steps.
pub(super) fn band(by_excess: &[(u32, Vertex)], cap: u32) -> rustc_hash::FxHashSet<Vertex> {
    let count = by_excess.partition_point(|&(e, _)| e <= cap);
    by_excess[..count].iter().map(|&(_, v)| v).collect()
}

/// One agent's part of the formula.
struct Agent<'a> {
    /// The agent's index in the instance.
    id: usize,
    start: Vertex,
    goal: Vertex,
    xi0: u32,
    /// Nodes of level <= width are real.
    width: u32,
    /// Every node created: its variable and whether it is real.
    nodes: FastMap<u64, Node>,
    /// `cost[j]` is c(a, xi0 + j).
    cost: Vec<i32>,
    /// The vertices on some start-goal walk, by excess ([`Excess`]).
    by_excess: &'a [(u32, Vertex)],
}

#[derive(Clone, Copy)]
struct Node {
    var: i32,
    real: bool,
}

/// A model read back: each agent's path, and the agents that escaped.
pub(super) struct Decoded {
    /// Each agent's path from t = 0 to its arrival; for an escaped agent, up to the
    /// last real node before the escape.
    pub paths: Vec<Vec<Vertex>>,
    /// (local agent, level of the pending node it went to).
    pub escapes: Vec<(usize, u32)>,
}

/// How a group's formula is written.
#[derive(Debug, Clone, Copy)]
pub(super) struct Style {
    /// Conflict model.
    pub model: Model,
    /// Conflicts only where a plan collided.
    pub lazy: bool,
    /// At-most-one encoding of vertex conflicts.
    pub amo: Amo,
    /// Cost bound encoding.
    pub cardinality: Cardinality,
    /// Whether there is a sum-of-costs bound (optimal and bounded).
    pub counted: bool,
}

/// The formula of a group.
pub(super) struct Formula<'a> {
    instance: &'a Instance,
    graph: &'a Graph,
    dist: &'a Distances,
    excess: &'a Excess,
    style: Style,
    agents: Vec<Agent<'a>>,
    /// Local agent whose goal a vertex is.
    owner: FastMap<Vertex, u32>,
    places: FastMap<u64, Place>,
    edges: FastMap<u128, Edge>,
    counter: Counter,
    /// The avoidance query in progress.
    avoid: Option<Avoid>,
    /// Every clause, for the solver and the model check.
    pub cnf: Cnf,
}

impl<'a> Formula<'a> {
    /// Returns the formula of the `agents` (instance indices), each at width 0.
    pub fn new(
        instance: &'a Instance,
        dist: &'a Distances,
        excess: &'a Excess,
        style: Style,
        agents: &[usize],
    ) -> Formula<'a> {
        let mut f = Formula {
            instance,
            graph: &instance.graph,
            dist,
            excess,
            style,
            agents: Vec::new(),
            owner: FastMap::default(),
            places: FastMap::default(),
            edges: FastMap::default(),
            counter: Counter::new(style.cardinality),
            avoid: None,
            cnf: Cnf::new(),
        };
        f.add_agents(agents);
        f
    }

    /// Returns the number of agents.
    pub fn len(&self) -> usize {
        self.agents.len()
    }

    /// Adds agents (instance indices) at width 0, with their conflicts with the agents
    /// already here; their costs join the bound as one more subtree.
    pub fn add_agents(&mut self, ids: &[usize]) {
        let first = self.agents.len();
        for &id in ids {
            let xi0 = self.dist.xi0_of(id);
            let by_excess = self.excess.of(self.dist, id);
            let (start, goal) = (self.instance.agents[id].start, self.instance.agents[id].goal);
            self.owner.insert(goal, self.agents.len() as u32);
            self.agents.push(Agent {
                id,
                start,
                goal,
                xi0,
                width: 0,
                nodes: FastMap::default(),
                cost: Vec::new(),
                by_excess,
            });
        }
        let locals: Vec<usize> = (first..self.agents.len()).collect();
        self.counter.add_leaves(&locals);
        for a in locals {
            let start = self.agents[a].start;
            let s = self.node(a, 0, start);
            self.cnf.add(&[s]);
            self.widen_to(a, 0, true);
            // A goal taken by a newcomer constrains the agents already parked there.
            let goal = self.agents[a].goal;
            let times: Vec<u32> = self
                .places
                .keys()
                .filter(|&&k| (k & 0xffff_ffff) as Vertex == goal)
                .map(|&k| (k >> 32) as u32)
                .collect();
            for t in times {
                self.sync_place(t, goal);
            }
        }
    }

    /// Returns c(a, t), created (with the chain) if needed; `t` >= xi0(a).
    fn cost(&mut self, a: usize, t: u32) -> i32 {
        let j = (t - self.agents[a].xi0) as usize;
        while self.agents[a].cost.len() <= j {
            let c = self.cnf.fresh();
            if let Some(&prev) = self.agents[a].cost.last() {
                self.cnf.add(&[-c, prev]);
            }
            self.agents[a].cost.push(c);
        }
        self.agents[a].cost[j]
    }

    /// Returns the level of node (v, t) of local agent `a`.
    fn level(&self, a: usize, t: u32, v: Vertex) -> u32 {
        let ag = &self.agents[a];
        (t + self.dist.to_goal(ag.id)[v as usize]).saturating_sub(ag.xi0)
    }

    /// Returns the variable of node (v, t) of agent `a`, created pending if new; the
    /// node must be reachable in time (d(s, v) <= t).
    fn node(&mut self, a: usize, t: u32, v: Vertex) -> i32 {
        if let Some(n) = self.agents[a].nodes.get(&key(t, v)) {
            return n.var;
        }
        let x = self.cnf.fresh();
        self.agents[a].nodes.insert(key(t, v), Node { var: x, real: false });
        let (goal, xi0, id) = (self.agents[a].goal, self.agents[a].xi0, self.agents[a].id);
        let dg = self.dist.to_goal(id)[v as usize];
        if v != goal && t + dg > xi0 {
            let c = self.cost(a, t + dg - 1);
            self.cnf.add(&[-x, c]);
        }
        x
    }

    /// Widens local agent `a` to `width` (no narrower than it is).
    pub fn widen(&mut self, a: usize, width: u32) {
        if width > self.agents[a].width {
            self.widen_to(a, width, false);
        }
    }

    fn widen_to(&mut self, a: usize, width: u32, first: bool) {
        let old = self.agents[a].width;
        self.agents[a].width = width;
        let (id, xi0) = (self.agents[a].id, self.agents[a].xi0);
        let lowest = if first { 0 } else { old + 1 };
        // Level L holds, for each vertex of excess <= L, its node at t = xi0 + L - d(v, g)
        // (the latest time it can be left and still be home within L extra steps).
        let mut new: Vec<(u32, Vertex)> = Vec::new();
        let count = self.agents[a].by_excess.partition_point(|&(e, _)| e <= width);
        for &(excess, v) in &self.agents[a].by_excess[..count] {
            let dg = self.dist.to_goal(id)[v as usize];
            new.extend((lowest.max(excess)..=width).map(|level| (xi0 + level - dg, v)));
        }
        // Earlier times first, so that a move finds its source node real.
        new.sort_unstable();
        for (t, v) in new {
            self.make_real(a, t, v);
        }
    }

    /// Makes node (v, t) of agent `a` real: its successor clause, conflicts, moves.
    fn make_real(&mut self, a: usize, t: u32, v: Vertex) {
        let x = self.node(a, t, v);
        if let Some(n) = self.agents[a].nodes.get_mut(&key(t, v)) {
            n.real = true;
        }
        let (id, goal, xi0) = (self.agents[a].id, self.agents[a].goal, self.agents[a].xi0);
        let graph = self.graph;
        let mut clause = vec![-x];
        for &u in std::iter::once(&v).chain(graph.neighbors(v)) {
            if self.dist.from_start(id)[u as usize] <= t + 1 {
                clause.push(self.node(a, t + 1, u));
            }
        }
        if v == goal && t >= xi0 {
            let c = self.cost(a, t);
            clause.push(-c);
        }
        self.cnf.add(&clause);
        self.place(t, v).members.push((a as u32, x));
        self.sync_place(t, v);
        if self.style.model == Model::Pebble && t > 0 {
            self.sync_follow(t - 1, v);
        }
        for &u in graph.neighbors(v) {
            let before = t.checked_sub(1).and_then(|s| self.real(a, s, u));
            if let Some(from) = before {
                self.add_move(a, t - 1, u, v, from, x);
            }
            if let Some(to) = self.real(a, t + 1, u) {
                self.add_move(a, t, v, u, x, to);
            }
        }
        if let Some(avoid) = &self.avoid {
            let sel = avoid.selector;
            let pebble = self.style.model == Model::Pebble;
            let forbid = avoid.holds(t, v)
                || (pebble && t > 0 && avoid.holds(t - 1, v))
                || (pebble && avoid.entered.contains(&key(t + 1, v)));
            if forbid {
                self.cnf.add(&[-sel, -x]);
            }
        }
    }

    /// Returns the variable of agent `a`'s real node (v, t), if it has one.
    fn real(&self, a: usize, t: u32, v: Vertex) -> Option<i32> {
        self.agents[a].nodes.get(&key(t, v)).filter(|n| n.real).map(|n| n.var)
    }

    /// Returns the assumptions that cap every agent at `caps(a)` extra steps (its
    /// window) and, with `bound`, the sum of the counted extra steps at `bound`.
    pub fn assumptions(&mut self, caps: &dyn Fn(usize) -> u32, bound: Option<u64>) -> Vec<i32> {
        let mut out = Vec::with_capacity(self.agents.len() + 2);
        for a in 0..self.agents.len() {
            let t = self.agents[a].xi0 + caps(a);
            out.push(-self.cost(a, t));
        }
        if let (true, Some(k)) = (self.style.counted, bound) {
            let leaves: Vec<Vec<i32>> =
                (0..self.agents.len()).map(|a| self.agents[a].cost[..caps(a) as usize].to_vec()).collect();
            if let Some(lit) = self.counter.bound(&leaves, k, &mut self.cnf) {
                out.push(lit);
            }
        }
        if let Some(avoid) = &self.avoid {
            out.push(avoid.selector);
        }
        out
    }

    /// Returns a fresh selector for an avoidance query.
    pub fn selector(&mut self) -> i32 {
        self.cnf.fresh()
    }

    /// Returns the vertices the agents can reach within `caps(a)` extra steps (where an
    /// avoidance query needs to know the others' positions).
    pub fn band(&self, caps: &[u32]) -> rustc_hash::FxHashSet<Vertex> {
        let mut near = rustc_hash::FxHashSet::default();
        for (ag, &cap) in self.agents.iter().zip(caps) {
            near.extend(band(ag.by_excess, cap));
        }
        near
    }

    /// Reads the model `values` back: each agent's path through true nodes from its
    /// start, preferring real successors, up to where it is done; or its escape.
    pub fn decode(&self, values: &[bool]) -> Decoded {
        let truth = |x: i32| values.get(x as usize).copied().unwrap_or(false);
        let mut paths = Vec::with_capacity(self.agents.len());
        let mut escapes = Vec::new();
        for (a, ag) in self.agents.iter().enumerate() {
            let (mut v, mut t) = (ag.start, 0u32);
            let mut path = vec![v];
            loop {
                if v == ag.goal && t >= ag.xi0 && !truth(ag.cost[(t - ag.xi0) as usize]) {
                    break;
                }
                let mut pending = None;
                let mut next = None;
                for &u in std::iter::once(&v).chain(self.graph.neighbors(v)) {
                    if let Some(n) = ag.nodes.get(&key(t + 1, u)).filter(|n| truth(n.var)) {
                        if n.real {
                            next = Some(u);
                            break;
                        }
                        pending.get_or_insert(u);
                    }
                }
                match (next, pending) {
                    (Some(u), _) => {
                        v = u;
                        t += 1;
                        path.push(v);
                    }
                    (None, Some(u)) => {
                        escapes.push((a, self.level(a, t + 1, u)));
                        break;
                    }
                    // The successor clause rules this out in a checked model.
                    (None, None) => {
                        escapes.push((a, ag.width + 1));
                        break;
                    }
                }
            }
            // Waiting at the goal before being done costs nothing once done.
            if !escapes.last().is_some_and(|e| e.0 == a) {
                while path.len() >= 2 && path[path.len() - 1] == path[path.len() - 2] {
                    path.pop();
                }
            }
            paths.push(path);
        }
        Decoded { paths, escapes }
    }
}
