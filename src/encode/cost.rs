//! # cost: charge every extra layer an agent is not yet done in
//!
//! For agent a, cost variable c(a, t) for t from xi0(a) to the last layer whose MDD
//! holds a vertex other than g_a (at most Delta of them). Marking: at(a, v, t) -> c(a, t)
//! for v != g_a, t >= xi0(a); monotone: c(a, t+1) -> c(a, t). So if a is off its goal at
//! time T - 1 (its last arrival is T), all of c(a, xi0(a)..T-1) are true: the true cost
//! variables count at least sum(cost) - xi0, and an agent that leaves its goal and
//! returns is charged. Clauses: one per off-goal node at t >= xi0(a), plus one per
//! cost variable after the first of each agent.

use super::Nodes;
use crate::cnf::Cnf;
use crate::distances::Distances;

/// Returns the layers [xi0(a), last] that get cost variables for agent `a`, if any.
fn range(nodes: &Nodes<'_>, dist: &Distances, a: usize) -> Option<(usize, usize)> {
    let mdd = &nodes.mdds[a];
    let first = dist.xi0_of(a) as usize;
    let last = (first..mdd.num_layers()).rev().find(|&t| mdd.layer(t).iter().any(|&v| v != mdd.goal()))?;
    Some((first, last))
}

/// Returns how many cost variables [`encode`] would allocate.
pub(super) fn count(nodes: &Nodes<'_>, dist: &Distances) -> usize {
    (0..nodes.mdds.len()).filter_map(|a| range(nodes, dist, a)).map(|(f, l)| l - f + 1).sum()
}

/// Adds the cost variables and clauses; returns them as (agent, time, variable).
pub(super) fn encode(nodes: &Nodes<'_>, dist: &Distances, cnf: &mut Cnf) -> Vec<(usize, u32, i32)> {
    let mut vars = Vec::new();
    for (a, mdd) in nodes.mdds.iter().enumerate() {
        let Some((first, last)) = range(nodes, dist, a) else { continue };
        let base = cnf.fresh_block((last - first + 1) as u32);
        for t in first..=last {
            let c = base + (t - first) as i32;
            vars.push((a, t as u32, c));
            for (j, &v) in mdd.layer(t).iter().enumerate() {
                if v != mdd.goal() {
                    cnf.add(&[-nodes.var(a, t, j), c]);
                }
            }
            if t > first {
                cnf.add(&[-c, c - 1]);
            }
        }
    }
    vars
}
