//! # Lower bounds before the first formula
//!
//! The pairwise bound (after CBSH's weighted dependency graph, Li, Felner, Boyarski,
//! Ma, Koenig, IJCAI 2019): two agents whose shortest-path MDDs cannot hold
//! collision-free paths for both (their level-0 nodes meet at a vertex, on an edge, or
//! one passes the other's goal after it arrived) have a joint optimum above the sum of
//! their distances. That optimum is found by the engine itself on the two alone
//! (cached for the whole run). Any plan charges each agent once, so over disjoint
//! pairs (a greedy maximum-weight matching) the extra costs add up: xi0 plus the
//! matched pairs' extra costs is a lower bound on the sum of costs. For makespan, the
//! largest pairwise optimal makespan bounds the group's.

use super::group::Group;
use super::{Context, FastMap};
use crate::algorithm::Algorithm;
use crate::graph::Vertex;
use crate::model::Model;
use crate::search::{Error, Result};

/// The largest Delta a pair is solved to: past it the pair counts what it proved.
const PAIR_MAX_DELTA: u32 = 24;

/// Returns a lower bound on the objective of the group of `agents` (sum of costs, or
/// makespan for [`Algorithm::Makespan`]) from its pairs of agents.
///
/// # Errors
/// Limits and solver failures while solving pairs.
pub(super) fn pairwise(ctx: &Context<'_>, agents: &[usize]) -> Result<u64> {
    let makespan = ctx.config.algorithm == Algorithm::Makespan;
    let shortest: Vec<Shortest> = agents.iter().map(|&a| Shortest::of(ctx, a)).collect();
    let mut pairs = Vec::new();
    for i in 0..agents.len() {
        for j in i + 1..agents.len() {
            if shortest[i].may_collide(&shortest[j], ctx) {
                let (a, b) = (agents[i], agents[j]);
                let joint = pair_optimum(ctx, a, b)?;
                let (xa, xb) = (u64::from(ctx.dist.xi0_of(a)), u64::from(ctx.dist.xi0_of(b)));
                let extra = if makespan { joint } else { joint.saturating_sub(xa + xb) };
                pairs.push((extra, i, j));
            }
        }
    }
    if makespan {
        let mu0 = agents.iter().map(|&a| u64::from(ctx.dist.xi0_of(a))).max().unwrap_or(0);
        return Ok(pairs.iter().map(|p| p.0).max().unwrap_or(0).max(mu0));
    }
    // Heaviest pairs first, each agent in at most one.
    pairs.sort_unstable_by_key(|p| std::cmp::Reverse(p.0));
    let mut used = vec![false; agents.len()];
    let mut extra = 0;
    for (w, i, j) in pairs {
        if w > 0 && !used[i] && !used[j] {
            used[i] = true;
            used[j] = true;
            extra += w;
        }
    }
    let xi0: u64 = agents.iter().map(|&a| u64::from(ctx.dist.xi0_of(a))).sum();
    Ok(xi0 + extra)
}

/// Returns the optimum of agents `a` and `b` alone (sum of costs, or makespan), or the
/// bound proved when it lies beyond [`PAIR_MAX_DELTA`].
fn pair_optimum(ctx: &Context<'_>, a: usize, b: usize) -> Result<u64> {
    let key = (a.min(b), a.max(b));
    if let Some(&known) = ctx.pairs.borrow().get(&key) {
        return Ok(known);
    }
    let algorithm =
        if ctx.config.algorithm == Algorithm::Makespan { Algorithm::Makespan } else { Algorithm::Optimal };
    let mut config = ctx.config.clone();
    config.algorithm = algorithm;
    config.techniques.independence = false;
    config.techniques.lower_bound = false;
    config.max_delta = Some(PAIR_MAX_DELTA);
    let sub = ctx.sub(&config);
    let mut group = Group::new(&sub, &[a, b])?;
    let value = match group.solve(&sub, &|_| 0) {
        Ok(()) => group.proven(algorithm),
        // Past the pair's Delta cap (not the run's time limit) the pair counts its bound.
        Err(Error::Limit(_)) if !ctx.out_of_time() => group.proven(algorithm),
        Err(e) => return Err(e),
    };
    ctx.pairs.borrow_mut().insert(key, value);
    let mut stats = ctx.stats.borrow_mut();
    stats.pairs += 1;
    stats.calls += sub.stats.borrow().calls;
    Ok(value)
}

/// An agent's level-0 nodes: the (t, v) of its shortest paths, and where it parks.
struct Shortest {
    nodes: rustc_hash::FxHashSet<(u32, Vertex)>,
    goal: Vertex,
    arrival: u32,
}

impl Shortest {
    fn of(ctx: &Context<'_>, a: usize) -> Shortest {
        let (ds, dg) = (ctx.dist.from_start(a), ctx.dist.to_goal(a));
        let xi0 = ctx.dist.xi0_of(a);
        let nodes = ds
            .iter()
            .zip(dg)
            .enumerate()
            .filter(|(_, (&s, &g))| s != u32::MAX && g != u32::MAX && s + g == xi0)
            .map(|(v, (&s, _))| (s, v as Vertex))
            .collect();
        Shortest { nodes, goal: ctx.instance.agents[a].goal, arrival: xi0 }
    }

    /// Returns whether some pair of shortest paths of the two agents might collide
    /// (a necessary condition for their joint optimum to exceed their distances).
    fn may_collide(&self, other: &Shortest, ctx: &Context<'_>) -> bool {
        let graph = &ctx.instance.graph;
        let pebble = ctx.config.model == Model::Pebble;
        let meets = |x: &Shortest, y: &Shortest| {
            x.nodes.iter().any(|&(t, v)| {
                y.nodes.contains(&(t, v))
                    || (v == y.goal && t >= y.arrival)
                    || (pebble && (y.nodes.contains(&(t + 1, v)) || (v == y.goal && t + 1 >= y.arrival)))
                    || graph.neighbors(v).iter().any(|&u| {
                        x.nodes.contains(&(t + 1, u))
                            && y.nodes.contains(&(t, u))
                            && y.nodes.contains(&(t + 1, v))
                    })
            })
        };
        meets(self, other) || meets(other, self)
    }
}

/// A cache of pairs' optima, by (smaller, larger) agent.
pub(super) type PairCache = FastMap<(usize, usize), u64>;
