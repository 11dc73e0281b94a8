//! One agent alone: its plans come from a search of the time-expanded graph instead of
//! a formula, as independence detection's single-agent groups do (Standley, AAAI 2010,
//! plans them with A*). The rules are the formula's, node for node: a node (v, t) of
//! slack `cap` has d(s, v) <= t and t + d(v, g) <= xi0 + cap; the agent may be done at
//! its goal once nobody else comes there later; and around other groups' plans
//! ([`Avoid`]) it keeps off their vertices, swaps and (pebble model) entries exactly as
//! the formula's avoidance clauses forbid.

use super::formula::Avoid;
use super::{Context, FastMap};
use crate::graph::Vertex;
use crate::model::Model;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Returns a plan of least cost (at most xi0 + `cap`) for agent `id` that keeps clear
/// of `avoid`, or `None` if there is none.
pub(super) fn plan(ctx: &Context<'_>, id: usize, cap: u32, avoid: Option<&Avoid>) -> Option<Vec<Vertex>> {
    let (ds, dg) = (ctx.dist.from_start(id), ctx.dist.to_goal(id));
    let agent = ctx.instance.agents[id];
    let latest = ctx.dist.xi0_of(id) + cap;
    let pebble = ctx.config.model == Model::Pebble;
    let graph = &ctx.instance.graph;
    let key = |t: u32, v: Vertex| (u64::from(t) << 32) | u64::from(v);
    let free = |t: u32, v: Vertex| {
        avoid.map_or(true, |a| {
            !(a.holds(t, v) || (pebble && t > 0 && a.holds(t - 1, v)) || (pebble && a.entered(t + 1, v)))
        })
    };
    let done = |t: u32| avoid.map_or(true, |a| a.times_at(agent.goal).iter().all(|&s| s < t));
    if !free(0, agent.start) {
        return None;
    }
    // A* over (vertex, time): a node's cost is its time, d(v, g) is the heuristic, so
    // the first node popped that may be done is a plan of least cost.
    let mut parent: FastMap<u64, Vertex> = FastMap::default();
    let mut open = BinaryHeap::new();
    parent.insert(key(0, agent.start), agent.start);
    open.push(Reverse((dg[agent.start as usize], Reverse(0u32), agent.start)));
    while let Some(Reverse((_, Reverse(t), v))) = open.pop() {
        if v == agent.goal && t >= ctx.dist.xi0_of(id) && done(t) {
            let mut path = vec![v];
            let mut at = v;
            for s in (1..=t).rev() {
                at = parent.get(&key(s, at)).copied().unwrap_or(at);
                path.push(at);
            }
            path.reverse();
            return Some(path);
        }
        for &u in std::iter::once(&v).chain(graph.neighbors(v)) {
            let fits = ds[u as usize] <= t + 1 && t + 1 + dg[u as usize] <= latest;
            if !fits || parent.contains_key(&key(t + 1, u)) || !free(t + 1, u) {
                continue;
            }
            if u != v && avoid.is_some_and(|a| a.moved(t, u, v)) {
                continue;
            }
            parent.insert(key(t + 1, u), v);
            open.push(Reverse((t + 1 + dg[u as usize], Reverse(t + 1), u)));
        }
    }
    None
}
