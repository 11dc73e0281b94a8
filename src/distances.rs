//! BFS distances on the graph: from each agent's start and to each agent's goal, and
//! the lower bounds they give, xi0 (sum of the agents' distances) and mu0 (their maximum).
//!
//! Computed once per instance and reused by every iteration of the search: the MDDs of
//! all Delta values are cut from these tables.

use crate::graph::{Graph, Vertex};
use crate::instance::Instance;

/// The distance of a vertex that cannot be reached.
pub const UNREACHABLE: u32 = u32::MAX;

/// Returns the BFS distance from `source` to every vertex ([`UNREACHABLE`] if none).
#[must_use]
pub fn bfs(graph: &Graph, source: Vertex) -> Vec<u32> {
    let mut dist = vec![UNREACHABLE; graph.num_vertices()];
    // Each vertex enters the queue once, so a vector read from the front is the queue.
    let mut queue = Vec::with_capacity(graph.num_vertices());
    dist[source as usize] = 0;
    queue.push(source);
    let mut head = 0;
    while let Some(&v) = queue.get(head) {
        head += 1;
        let d = dist[v as usize] + 1;
        for &u in graph.neighbors(v) {
            if let Some(du) = dist.get_mut(u as usize).filter(|du| **du == UNREACHABLE) {
                *du = d;
                queue.push(u);
            }
        }
    }
    dist
}

/// Per-agent distance tables and the bounds xi0 and mu0.
#[derive(Debug, Clone)]
pub struct Distances {
    from_start: Vec<Vec<u32>>,
    to_goal: Vec<Vec<u32>>,
    xi0: Vec<u32>,
}

/// An agent whose goal cannot be reached from its start: the instance has no plan.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("agent {agent}'s goal {goal} cannot be reached from its start {start}")]
pub struct Unreachable {
    /// The agent.
    pub agent: usize,
    /// Its goal, as the instance names vertices (a cell `(x,y)` or a vertex id).
    pub goal: String,
    /// Its start, named the same way.
    pub start: String,
}

impl Distances {
    /// Returns the distance tables of every agent of `instance`.
    ///
    /// # Errors
    /// [`Unreachable`] for the first agent whose goal cannot be reached from its start.
    pub fn new(instance: &Instance) -> Result<Distances, Unreachable> {
        let mut from_start = Vec::with_capacity(instance.agents.len());
        let mut to_goal = Vec::with_capacity(instance.agents.len());
        let mut xi0 = Vec::with_capacity(instance.agents.len());
        for (i, a) in instance.agents.iter().enumerate() {
            let ds = bfs(&instance.graph, a.start);
            let d = ds[a.goal as usize];
            if d == UNREACHABLE {
                return Err(Unreachable {
                    agent: i,
                    goal: instance.vertex_name(a.goal),
                    start: instance.vertex_name(a.start),
                });
            }
            from_start.push(ds);
            to_goal.push(bfs(&instance.graph, a.goal));
            xi0.push(d);
        }
        Ok(Distances { from_start, to_goal, xi0 })
    }

    /// Returns the number of agents.
    #[must_use]
    pub fn agents(&self) -> usize {
        self.xi0.len()
    }

    /// Returns agent `a`'s distances from its start.
    #[must_use]
    pub fn from_start(&self, a: usize) -> &[u32] {
        &self.from_start[a]
    }

    /// Returns agent `a`'s distances to its goal.
    #[must_use]
    pub fn to_goal(&self, a: usize) -> &[u32] {
        &self.to_goal[a]
    }

    /// Returns xi0(a): agent `a`'s shortest path length, a lower bound on its cost.
    #[must_use]
    pub fn xi0_of(&self, a: usize) -> u32 {
        self.xi0[a]
    }

    /// Returns xi0: the sum of the agents' shortest path lengths, a lower bound on the sum of costs.
    #[must_use]
    pub fn xi0(&self) -> u64 {
        self.xi0.iter().map(|&d| u64::from(d)).sum()
    }

    /// Returns mu0: the longest shortest path, a lower bound on the makespan.
    #[must_use]
    pub fn mu0(&self) -> u32 {
        self.xi0.iter().copied().max().unwrap_or(0)
    }
}
